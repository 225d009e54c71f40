#include "server/bearer_auth.h"

#include "server/status.h"

#include <fstream>
#include <sstream>

namespace circumplex::server {

Result<std::string> ReadTokenFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError("cannot read the auth token file " + path);
  std::stringstream text;
  text << in.rdbuf();
  std::string token = text.str();
  while (!token.empty() && (token.back() == '\n' || token.back() == '\r' || token.back() == ' ' ||
                            token.back() == '\t')) {
    token.pop_back();
  }
  if (token.empty()) return InvalidArgumentError("the auth token file " + path + " is empty");
  for (const char c : token) {
    // Metadata values are printable ASCII; a token outside it could never match.
    if (c < 0x20 || c > 0x7e) {
      return InvalidArgumentError("the auth token in " + path +
                                  " holds a character outside printable ASCII");
    }
  }
  return token;
}

Result<std::string> ResolveAuthToken(const std::string& token_file, const char* env_value) {
  const bool from_env = env_value != nullptr && env_value[0] != '\0';
  if (!token_file.empty() && from_env) {
    return InvalidArgumentError(
        "both --auth-token-file and CIRCUMPLEX_AUTH_TOKEN are set; give the token one way");
  }
  if (!token_file.empty()) return ReadTokenFile(token_file);
  return std::string(from_env ? env_value : "");
}

bool ConstantTimeEquals(std::string_view a, std::string_view b) {
  // volatile keeps the compiler from turning the loop into an early exit.
  volatile unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (size_t i = 0; i < b.size(); ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    diff = diff | (x ^ static_cast<unsigned char>(b[i]));
  }
  return diff == 0;
}

namespace {

grpc::Status Unauthenticated(const std::string& message) {
  return WithErrorInfo(grpc::Status(grpc::StatusCode::UNAUTHENTICATED, message),
                       ErrorReason::kUnauthenticated);
}

}  // namespace

grpc::Status CheckBearerToken(const std::multimap<grpc::string_ref, grpc::string_ref>& metadata,
                              const std::string& expected) {
  if (expected.empty()) return grpc::Status::OK;
  const auto it = metadata.find(kAuthorizationMetadataKey);
  if (it == metadata.end()) {
    return Unauthenticated(
        "missing 'authorization: Bearer <token>' metadata; this server requires a token");
  }
  const std::string_view value(it->second.data(), it->second.size());
  const std::string_view prefix(kBearerPrefix);
  if (value.size() < prefix.size() || value.substr(0, prefix.size()) != prefix) {
    return Unauthenticated(
        "the authorization metadata is not a bearer token "
        "(expected 'Bearer <token>')");
  }
  if (!ConstantTimeEquals(value.substr(prefix.size()), expected)) {
    return Unauthenticated("the bearer token is not valid for this server");
  }
  return grpc::Status::OK;
}

}  // namespace circumplex::server
