// The checks of one request stream, message by message, exactly as the
// reactors run them but without a call: the first message must be the
// header (checked and converted by wire/clip_codec.h), every later one a frame
// batch in order, and the half-close completes the clip. The reactors add
// only what needs the call (the worker place, the log record); the request
// validation fuzzer (fuzz/request_validation_fuzzer.cc) drives these same
// classes with arbitrary bytes.
#ifndef CIRCUMPLEX_SERVER_REQUEST_STREAM_H_
#define CIRCUMPLEX_SERVER_REQUEST_STREAM_H_

#include "circumplex/v1/stylizer.pb.h"
#include "engine/common/status.h"
#include "wire/clip_codec.h"

namespace circumplex::server {

class AnalyzeUpload final {
 public:
  explicit AnalyzeUpload(const RequestLimits& limits) : receiver_(limits) {}
  // One message; *was_header is set when it was the (accepted) header.
  Status Accept(const pb::AnalyzeEmotionRequest& request, bool* was_header);
  // At the half-close: the whole clip.
  Result<ReceivedClip> Finish();
  const AnalyzeOptions& options() const { return options_; }
  const ClipReceiver& receiver() const { return receiver_; }

 private:
  ClipReceiver receiver_;
  AnalyzeOptions options_;
};

class StylizeUpload final {
 public:
  explicit StylizeUpload(const RequestLimits& limits) : receiver_(limits) {}
  Status Accept(const pb::StylizeRequest& request, bool* was_header);
  Result<ReceivedClip> Finish();
  const StylizeRequestOptions& options() const { return options_; }
  const ClipReceiver& receiver() const { return receiver_; }

 private:
  ClipReceiver receiver_;
  StylizeRequestOptions options_;
};

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_SERVER_REQUEST_STREAM_H_
