// The canonical names of gRPC status codes, shared by both ends of the wire:
// the server's request log and metrics label codes with them, the client's
// error lines and bench report print them, so both name a code the same way.
//
// Namespace circumplex::server, like the clip codec (wire/clip_codec.h):
// the code moved here from server/request_log.h unchanged.
#ifndef CIRCUMPLEX_WIRE_GRPC_CODE_NAMES_H_
#define CIRCUMPLEX_WIRE_GRPC_CODE_NAMES_H_

#include <grpcpp/support/status_code_enum.h>

namespace circumplex::server {

// Canonical upper-case name of a gRPC code ("INVALID_ARGUMENT").
const char* GrpcCodeName(grpc::StatusCode code);

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_WIRE_GRPC_CODE_NAMES_H_
