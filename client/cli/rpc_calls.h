// The three RPCs as blocking calls, written once for the commands and the
// load generator: stream the prepared requests, half-close, collect the
// reply. Stylize's reply stream is checked as it arrives (Progress first,
// then one OutputHeader, its frame batches in order, then the summary); the
// output clip goes through the same ClipReceiver the server uses on input
// (wire/clip_codec.h, in the wire library both ends share), so a malformed
// reply is caught rather than written to disk.
#ifndef CIRCUMPLEX_CLIENT_CLI_RPC_CALLS_H_
#define CIRCUMPLEX_CLIENT_CLI_RPC_CALLS_H_

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "circumplex/v1/stylizer.grpc.pb.h"
#include "engine/motion/bvh.h"

namespace circumplex::cli {

namespace pb = ::circumplex::v1;

grpc::Status CallAnalyze(pb::StylizerService::Stub& stub, grpc::ClientContext* context,
                         const std::vector<pb::AnalyzeEmotionRequest>& requests,
                         pb::AnalyzeEmotionResponse* report);

struct StylizeOutcome {
  pb::StylizeSummary summary;
  std::optional<RawBvh> output;  // the edited clip, in the input's layout
  int progress_messages = 0;
  int output_batches = 0;
};

// `on_progress` (may be empty) sees every Progress message.
grpc::Status CallStylize(pb::StylizerService::Stub& stub, grpc::ClientContext* context,
                         const std::vector<pb::StylizeRequest>& requests,
                         const std::function<void(const pb::Progress&)>& on_progress,
                         StylizeOutcome* outcome);

grpc::Status CallGetModelInfo(pb::StylizerService::Stub& stub, grpc::ClientContext* context,
                              pb::GetModelInfoResponse* info);

// grpc.health.v1.Health/Check for `service` ("" is the whole server). The
// health proto is not shipped with Debian's gRPC, so its two one-field
// messages are encoded by hand over the generic stub. `serving` is true for
// SERVING only.
grpc::Status CallHealthCheck(const std::shared_ptr<grpc::Channel>& channel,
                             grpc::ClientContext* context, const std::string& service,
                             bool* serving, std::string* status_name);

}  // namespace circumplex::cli

#endif  // CIRCUMPLEX_CLIENT_CLI_RPC_CALLS_H_
