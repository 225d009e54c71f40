#include "engine/common/status.h"

#include <cstdio>

namespace circumplex {

const char* StatusCodeName(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return "ok";
    case StatusCode::kCancelled: return "cancelled";
    case StatusCode::kInvalidArgument: return "invalid argument";
    case StatusCode::kDeadlineExceeded: return "deadline exceeded";
    case StatusCode::kNotFound: return "not found";
    case StatusCode::kFailedPrecondition: return "failed precondition";
    case StatusCode::kResourceExhausted: return "resource exhausted";
    case StatusCode::kUnavailable: return "unavailable";
    case StatusCode::kDataLoss: return "data loss";
    case StatusCode::kInternal: return "internal";
    case StatusCode::kOutOfRange: return "out of range";
  }
  return "unknown";
}

const char* ErrorReasonName(ErrorReason reason) {
  switch (reason) {
    case ErrorReason::kUnspecified: return "";
    case ErrorReason::kQueueFull: return "QUEUE_FULL";
    case ErrorReason::kMemoryBudgetFull: return "MEMORY_BUDGET_FULL";
    case ErrorReason::kClientShareFull: return "CLIENT_SHARE_FULL";
    case ErrorReason::kModelLoading: return "MODEL_LOADING";
    case ErrorReason::kClipTooLong: return "CLIP_TOO_LONG";
    case ErrorReason::kSkeletonTooLarge: return "SKELETON_TOO_LARGE";
    case ErrorReason::kClipTooLarge: return "CLIP_TOO_LARGE";
    case ErrorReason::kBvhTextTooLarge: return "BVH_TEXT_TOO_LARGE";
    case ErrorReason::kBadBvh: return "BAD_BVH";
    case ErrorReason::kInvalidField: return "INVALID_FIELD";
    case ErrorReason::kBadStream: return "BAD_STREAM";
    case ErrorReason::kMissingBodyPart: return "MISSING_BODY_PART";
    case ErrorReason::kClipNotProcessable: return "CLIP_NOT_PROCESSABLE";
    case ErrorReason::kStreamIdle: return "STREAM_IDLE";
    case ErrorReason::kDeadlineExceeded: return "DEADLINE_EXCEEDED";
    case ErrorReason::kCancelled: return "CANCELLED";
    case ErrorReason::kUnauthenticated: return "UNAUTHENTICATED";
    case ErrorReason::kInternal: return "INTERNAL";
  }
  return "";
}

std::string MessageNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

std::string Status::ToString() const {
  if (ok()) return "ok";
  return std::string(StatusCodeName(code_)) + ": " + message_;
}

Status Status::WithContext(const std::string& context) const {
  if (ok()) return *this;
  return Rephrased(code_, context + ": " + message_);
}

Status Status::WithReason(ErrorReason reason) const {
  Status out = *this;
  out.reason_ = reason;
  return out;
}

Status Status::WithField(std::string field) const {
  Status out = *this;
  out.field_ = std::move(field);
  return out;
}

Status Status::WithSubjects(std::vector<Subject> subjects) const {
  Status out = *this;
  out.subjects_ = std::move(subjects);
  return out;
}

Status Status::Rephrased(StatusCode code, std::string message) const {
  Status out(code, std::move(message));
  out.reason_ = reason_;
  out.field_ = field_;
  out.subjects_ = subjects_;
  return out;
}

}  // namespace circumplex
