#include "server/request_stream.h"

#include <string>
#include <utility>

namespace circumplex::server {
namespace {

// The ordering rules both streams share; `Request` is AnalyzeEmotionRequest or
// StylizeRequest, `kind` its message name for the errors.
template <class Request>
Status CheckOrder(const Request& request, const ClipReceiver& receiver, const char* kind) {
  const bool is_header = request.kind_case() == Request::kHeader;
  const bool is_frames = request.kind_case() == Request::kFrames;
  if (!receiver.has_header()) {
    if (is_header) return Status::Ok();
    return InvalidArgumentError(std::string("the first message must be the header (") + kind +
                                ".header), got " + (is_frames ? "frames" : "an empty message"))
        .WithReason(ErrorReason::kBadStream)
        .WithField("header");
  }
  if (is_frames) return Status::Ok();
  if (is_header) {
    return InvalidArgumentError("a second header after " +
                                std::to_string(receiver.frames_received()) +
                                " frames; send the header only first")
        .WithReason(ErrorReason::kBadStream)
        .WithField("header");
  }
  return InvalidArgumentError("a message with neither header nor frames after " +
                              std::to_string(receiver.frames_received()) + " frames")
      .WithReason(ErrorReason::kBadStream);
}

}  // namespace

Status AnalyzeUpload::Accept(const pb::AnalyzeEmotionRequest& request, bool* was_header) {
  *was_header = false;
  CIRCUMPLEX_RETURN_IF_ERROR(CheckOrder(request, receiver_, "AnalyzeEmotionRequest"));
  if (request.kind_case() == pb::AnalyzeEmotionRequest::kFrames) {
    return receiver_.AcceptBatch(request.frames());
  }
  const pb::AnalyzeHeader& header = request.header();
  CIRCUMPLEX_RETURN_IF_ERROR(receiver_.AcceptHeader(header.clip(), "header.clip"));
  CIRCUMPLEX_ASSIGN_OR_RETURN(options_, AnalyzeOptionsFromProto(header));
  *was_header = true;
  return Status::Ok();
}

Result<ReceivedClip> AnalyzeUpload::Finish() { return receiver_.Finish(); }

Status StylizeUpload::Accept(const pb::StylizeRequest& request, bool* was_header) {
  *was_header = false;
  CIRCUMPLEX_RETURN_IF_ERROR(CheckOrder(request, receiver_, "StylizeRequest"));
  if (request.kind_case() == pb::StylizeRequest::kFrames) {
    return receiver_.AcceptBatch(request.frames());
  }
  const pb::StylizeHeader& header = request.header();
  CIRCUMPLEX_RETURN_IF_ERROR(receiver_.AcceptHeader(header.clip(), "header.clip"));
  CIRCUMPLEX_ASSIGN_OR_RETURN(options_, StylizeOptionsFromProto(header));
  *was_header = true;
  return Status::Ok();
}

Result<ReceivedClip> StylizeUpload::Finish() { return receiver_.Finish(); }

}  // namespace circumplex::server
