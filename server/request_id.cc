#include "server/request_id.h"

#include <cstdio>
#include <random>
#include <string_view>

namespace circumplex::server {
namespace {

constexpr size_t kMaxRequestIdBytes = 128;

bool IsIdChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
         c == '_' || c == ':' || c == '-';
}

bool IsLowerHex(std::string_view s) {
  for (char c : s) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return !s.empty();
}

bool IsToken(std::string_view s) {
  if (s.empty() || s.size() > kMaxRequestIdBytes) return false;
  for (char c : s) {
    if (!IsIdChar(c)) return false;
  }
  return true;
}

// The trace id of "00-<trace id: 32 hex>-<parent id: 16 hex>-<flags: 2 hex>";
// "" when malformed or all zero (invalid by the W3C spec).
std::string TraceId(std::string_view traceparent) {
  if (traceparent.size() != 55 || traceparent[2] != '-' || traceparent[35] != '-' ||
      traceparent[52] != '-') {
    return "";
  }
  const std::string_view version = traceparent.substr(0, 2);
  const std::string_view trace = traceparent.substr(3, 32);
  if (!IsLowerHex(version) || version == "ff" || !IsLowerHex(trace) ||
      !IsLowerHex(traceparent.substr(36, 16)) || !IsLowerHex(traceparent.substr(53, 2)) ||
      trace.find_first_not_of('0') == std::string_view::npos) {
    return "";
  }
  return std::string(trace);
}

std::string_view Value(const std::multimap<grpc::string_ref, grpc::string_ref>& metadata,
                       std::string_view key) {
  const auto it = metadata.find(grpc::string_ref(key.data(), key.size()));
  if (it == metadata.end()) return {};
  return std::string_view(it->second.data(), it->second.size());
}

}  // namespace

std::string RequestIdFor(const std::multimap<grpc::string_ref, grpc::string_ref>& client_metadata) {
  const std::string_view given = Value(client_metadata, kXRequestIdMetadataKey);
  if (IsToken(given)) return std::string(given);
  const std::string trace = TraceId(Value(client_metadata, "traceparent"));
  if (!trace.empty()) return trace;
  return RandomRequestId();
}

std::string RandomRequestId() {
  thread_local std::mt19937_64 engine{std::random_device{}()};
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(engine()));
  return buf;
}

void AddRequestIdTrailers(grpc::ServerContextBase* context, const std::string& id) {
  context->AddTrailingMetadata(kRequestIdMetadataKey, id);
  context->AddTrailingMetadata(kXRequestIdMetadataKey, id);
}

}  // namespace circumplex::server
