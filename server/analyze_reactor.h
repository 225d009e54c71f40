// AnalyzeReactor: one AnalyzeEmotion call (client streaming).
//
// Reads run on gRPC's callback threads and only check and append frames
// (wire/clip_codec.h's ClipReceiver); when the client half-closes, the analysis is
// posted to the WorkPool and the worker calls Finish. So at any moment
// exactly one party owns the call's state: the read chain until the job is
// posted, the job after. The header claims a WorkPool slot before the
// upload (refused at once with RESOURCE_EXHAUSTED when none is free), so a
// busy server never buffers clips it cannot serve and the post at the end
// cannot fail. The reactor deletes itself in OnDone, after logging the request.
//
// The upload has an idle limit (idle_watchdog.h): the watchdog's callback
// and the read callbacks serialise on mu_, and whichever sees the upload
// still open first decides the call's fate; the other then does nothing
// (in particular no read is started after the watchdog's Finish).
#ifndef CIRCUMPLEX_SERVER_ANALYZE_REACTOR_H_
#define CIRCUMPLEX_SERVER_ANALYZE_REACTOR_H_

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <optional>

#include <grpcpp/grpcpp.h>

#include "circumplex/v1/stylizer.grpc.pb.h"
#include "engine/model/analyzer.h"
#include "server/call_env.h"
#include "server/request_log.h"
#include "server/request_stream.h"
#include "wire/clip_codec.h"

namespace circumplex::server {

class AnalyzeReactor final : public grpc::ServerReadReactor<pb::AnalyzeEmotionRequest> {
 public:
  AnalyzeReactor(grpc::CallbackServerContext* context, pb::AnalyzeEmotionResponse* reply,
                 CallEnv env);

  void OnReadDone(bool ok) override;
  void OnCancel() override;
  void OnDone() override;

 private:
  void OnIdle();  // on the watchdog's thread
  Status HandleMessage();
  void StartJob();
  void RunJob();  // on a worker
  void FinishWith(const Status& status);

  grpc::CallbackServerContext* const context_;
  pb::AnalyzeEmotionResponse* const reply_;
  const CallEnv env_;
  const std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point posted_;
  std::atomic<bool> cancelled_{false};
  std::atomic<bool> finished_{false};
  std::mutex mu_;          // read callbacks vs. the idle watchdog
  bool uploading_ = true;  // guarded by mu_: until the job is posted or the call ends
  std::shared_ptr<IdleWatch> watch_;

  // Declared before the clip's buffers, so they are freed before the place.
  Admission admission_;  // the worker place and the bytes of the budget
  std::string client_;   // ClientKey of the peer
  pb::AnalyzeEmotionRequest request_;
  AnalyzeUpload upload_;  // the stream's checks (request_stream.h)
  AnalyzeOptions options_;
  std::optional<ReceivedClip> clip_;
  RequestRecord record_;
};

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_SERVER_ANALYZE_REACTOR_H_
