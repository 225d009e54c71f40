// Request ids: the name a call goes by in the server's log line and in the
// trailing metadata the client gets back, so one call can be followed
// through a client's logs, a proxy's and ours.
//
// A client (or a proxy in front) may choose it: `x-request-id` when it is a
// token of 1 to 128 characters from [A-Za-z0-9._:-]; else the trace id of a
// W3C `traceparent` ("00-<32 hex>-<16 hex>-<2 hex>"); else the server makes
// a random one (16 hex digits). Anything else in those headers is ignored,
// never echoed: they are untrusted input.
#ifndef CIRCUMPLEX_SERVER_REQUEST_ID_H_
#define CIRCUMPLEX_SERVER_REQUEST_ID_H_

#include <map>
#include <string>

#include <grpcpp/server_context.h>
#include <grpcpp/support/string_ref.h>

namespace circumplex::server {

// Metadata keys the id is returned under (both, in the trailers).
constexpr char kRequestIdMetadataKey[] = "circumplex-request-id";
constexpr char kXRequestIdMetadataKey[] = "x-request-id";

std::string RequestIdFor(const std::multimap<grpc::string_ref, grpc::string_ref>& client_metadata);

// A fresh random id: 16 lower-case hex digits.
std::string RandomRequestId();

void AddRequestIdTrailers(grpc::ServerContextBase* context, const std::string& id);

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_SERVER_REQUEST_ID_H_
