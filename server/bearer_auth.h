// Bearer-token authentication of the Stylizer service.
//
// When the server has a token (--auth-token-file, or CIRCUMPLEX_AUTH_TOKEN),
// every call to circumplex.v1.StylizerService must carry the metadata
// "authorization: Bearer <token>"; a missing, malformed or wrong one is
// UNAUTHENTICATED before any request message is read. grpc.health.v1 and
// server reflection are other services and stay open: probes and load
// balancers hold no secret, and reflection only describes the public API.
//
// The comparison takes the same time whatever the presented token is (it
// runs over the expected token's length and never stops early), so timing
// does not reveal how much of a guess was right.
#ifndef CIRCUMPLEX_SERVER_BEARER_AUTH_H_
#define CIRCUMPLEX_SERVER_BEARER_AUTH_H_

#include <map>
#include <string>
#include <string_view>

#include <grpcpp/support/status.h>
#include <grpcpp/support/string_ref.h>

#include "engine/common/status.h"

namespace circumplex::server {

// Metadata key (gRPC lower-cases keys) and scheme.
constexpr char kAuthorizationMetadataKey[] = "authorization";
constexpr char kBearerPrefix[] = "Bearer ";

// The token in `path`: the file's text without trailing whitespace (so an
// `echo`-written file works). Empty or unreadable files are errors naming
// the file.
Result<std::string> ReadTokenFile(const std::string& path);

// The server's token from the flag's file or the environment's value; at
// most one may be given. Empty result: authentication off.
Result<std::string> ResolveAuthToken(const std::string& token_file, const char* env_value);

// a == b in time that depends only on b's length.
bool ConstantTimeEquals(std::string_view a, std::string_view b);

// OK when `expected` is empty (no authentication) or the metadata holds
// "authorization: Bearer <expected>"; otherwise UNAUTHENTICATED saying what
// was wrong (missing, not a bearer token, wrong token), never the token.
// (A grpc::Status: the engine's codes have no UNAUTHENTICATED.)
grpc::Status CheckBearerToken(const std::multimap<grpc::string_ref, grpc::string_ref>& metadata,
                              const std::string& expected);

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_SERVER_BEARER_AUTH_H_
