#include "server/status.h"

#include <cctype>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"

namespace circumplex::server {

grpc::StatusCode ToGrpcCode(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return grpc::StatusCode::OK;
    case StatusCode::kCancelled: return grpc::StatusCode::CANCELLED;
    case StatusCode::kInvalidArgument: return grpc::StatusCode::INVALID_ARGUMENT;
    case StatusCode::kDeadlineExceeded: return grpc::StatusCode::DEADLINE_EXCEEDED;
    case StatusCode::kNotFound: return grpc::StatusCode::NOT_FOUND;
    case StatusCode::kFailedPrecondition: return grpc::StatusCode::FAILED_PRECONDITION;
    case StatusCode::kResourceExhausted: return grpc::StatusCode::RESOURCE_EXHAUSTED;
    case StatusCode::kUnavailable: return grpc::StatusCode::UNAVAILABLE;
    case StatusCode::kDataLoss: return grpc::StatusCode::DATA_LOSS;
    case StatusCode::kInternal: return grpc::StatusCode::INTERNAL;
    case StatusCode::kOutOfRange: return grpc::StatusCode::OUT_OF_RANGE;
  }
  return grpc::StatusCode::UNKNOWN;
}

std::string ScrubPaths(std::string_view message) {
  std::string out;
  out.reserve(message.size());
  size_t i = 0;
  while (i < message.size()) {
    const bool token_start = i == 0 || message[i - 1] == ' ' || message[i - 1] == '\'' ||
                             message[i - 1] == '"' || message[i - 1] == '(';
    if (message[i] != '/' || !token_start) {
      out += message[i++];
      continue;
    }
    size_t end = i;
    while (end < message.size() && message[end] != ' ' && message[end] != '\'' &&
           message[end] != '"' && message[end] != ')') {
      ++end;
    }
    // Keep separators that follow a path ("file.bvh:12:" stays, "x," too).
    std::string_view token = message.substr(i, end - i);
    size_t tail = token.size();
    while (tail > 0 && (token[tail - 1] == ':' || token[tail - 1] == ',')) --tail;
    const std::string_view path = token.substr(0, tail);
    if (path.find('/', 1) != std::string_view::npos) {
      out += path.substr(path.rfind('/') + 1);
    } else {
      out += path;
    }
    out += token.substr(tail);
    i = end;
  }
  return out;
}

std::string TruncateMessage(std::string_view message, size_t max_bytes) {
  if (message.size() <= max_bytes) return std::string(message);
  constexpr std::string_view kMarker = "...";
  size_t cut = max_bytes > kMarker.size() ? max_bytes - kMarker.size() : 0;
  // Step back over UTF-8 continuation bytes (10xxxxxx) so no code point is split.
  while (cut > 0 && (static_cast<unsigned char>(message[cut]) & 0xC0) == 0x80) --cut;
  return std::string(message.substr(0, cut)) + std::string(kMarker.substr(0, max_bytes - cut));
}

ErrorReason ReasonFor(const Status& status) {
  if (status.reason() != ErrorReason::kUnspecified) return status.reason();
  switch (status.code()) {
    case StatusCode::kOk: return ErrorReason::kUnspecified;
    case StatusCode::kCancelled: return ErrorReason::kCancelled;
    case StatusCode::kDeadlineExceeded: return ErrorReason::kDeadlineExceeded;
    case StatusCode::kInvalidArgument:
    case StatusCode::kOutOfRange: return ErrorReason::kInvalidField;
    case StatusCode::kNotFound:
    case StatusCode::kFailedPrecondition: return ErrorReason::kClipNotProcessable;
    case StatusCode::kResourceExhausted: return ErrorReason::kQueueFull;
    case StatusCode::kUnavailable: return ErrorReason::kModelLoading;
    case StatusCode::kDataLoss:
    case StatusCode::kInternal: return ErrorReason::kInternal;
  }
  return ErrorReason::kInternal;
}

std::chrono::milliseconds RetryDelayFor(ErrorReason reason) {
  using std::chrono::milliseconds;
  switch (reason) {
    case ErrorReason::kQueueFull: return milliseconds(200);  // about one short call
    case ErrorReason::kMemoryBudgetFull:
    case ErrorReason::kClientShareFull: return milliseconds(500);  // a large call finishing
    case ErrorReason::kModelLoading: return milliseconds(1000);    // a bundle load
    default: return milliseconds(0);
  }
}

namespace {

bool IsFieldChar(char c) {
  return std::islower(static_cast<unsigned char>(c)) ||
         std::isdigit(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '[' ||
         c == ']';
}

}  // namespace

std::string FieldFor(const Status& status) {
  if (!status.field().empty()) return status.field();
  const std::string& m = status.message();
  size_t end = 0;
  while (end < m.size() && IsFieldChar(m[end])) ++end;
  std::string path = m.substr(0, end);
  while (!path.empty() && path.back() == '.') path.pop_back();
  const bool rooted = path == "header" || path == "frames" || path.rfind("header.", 0) == 0 ||
                      path.rfind("frames.", 0) == 0;
  return rooted ? path : "";
}

namespace {

google::rpc::ErrorInfo MakeErrorInfo(ErrorReason reason) {
  google::rpc::ErrorInfo info;
  info.set_reason(ErrorReasonName(reason));
  info.set_domain(kErrorDomain);
  return info;
}

}  // namespace

grpc::Status ToGrpcStatus(const Status& status) {
  if (status.ok()) return grpc::Status::OK;
  const grpc::StatusCode code = ToGrpcCode(status.code());
  const std::string message = TruncateMessage(ScrubPaths(status.message()), kMaxStatusMessageBytes);
  google::rpc::Status details;
  details.set_code(static_cast<int>(code));
  details.set_message(message);
  const ErrorReason reason = ReasonFor(status);
  details.add_details()->PackFrom(MakeErrorInfo(reason));
  const std::string field = FieldFor(status);
  if (!field.empty() &&
      (code == grpc::StatusCode::INVALID_ARGUMENT || code == grpc::StatusCode::OUT_OF_RANGE)) {
    google::rpc::BadRequest bad;
    google::rpc::BadRequest::FieldViolation* v = bad.add_field_violations();
    v->set_field(field);
    v->set_description(message);
    details.add_details()->PackFrom(bad);
  }
  const auto delay = RetryDelayFor(reason);
  if (delay.count() > 0) {
    google::rpc::RetryInfo retry;
    retry.mutable_retry_delay()->set_seconds(delay.count() / 1000);
    retry.mutable_retry_delay()->set_nanos(static_cast<int32_t>(delay.count() % 1000) * 1000000);
    details.add_details()->PackFrom(retry);
  }
  if (!status.subjects().empty()) {
    google::rpc::PreconditionFailure failure;
    for (const Status::Subject& s : status.subjects()) {
      google::rpc::PreconditionFailure::Violation* v = failure.add_violations();
      v->set_type(reason == ErrorReason::kMissingBodyPart ? "BODY_PART" : "SUBJECT");
      v->set_subject(s.name);
      v->set_description(TruncateMessage(s.description, 256));
    }
    details.add_details()->PackFrom(failure);
  }
  return grpc::Status(code, message, details.SerializeAsString());
}

grpc::Status WithErrorInfo(const grpc::Status& status, ErrorReason reason) {
  if (status.ok()) return status;
  google::rpc::Status details;
  details.set_code(static_cast<int>(status.error_code()));
  details.set_message(status.error_message());
  details.add_details()->PackFrom(MakeErrorInfo(reason));
  return grpc::Status(status.error_code(), status.error_message(), details.SerializeAsString());
}

}  // namespace circumplex::server
