#include "server/status.h"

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

grpc::Status ToGrpcStatus(const Status& status) {
  if (status.ok()) return grpc::Status::OK;
  return grpc::Status(ToGrpcCode(status.code()),
                      TruncateMessage(ScrubPaths(status.message()), kMaxStatusMessageBytes));
}

}  // namespace circumplex::server
