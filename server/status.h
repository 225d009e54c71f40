// The one place engine Status becomes grpc::Status.
//
// Codes map one-to-one (the engine's codes mirror gRPC's canonical ones).
// Messages are made safe to show a remote client: absolute file paths are
// cut to their file name (a bundle path or a build path says nothing useful
// to a client and tells an attacker about the host), and the text is cut to
// kMaxStatusMessageBytes on a UTF-8 boundary with a "..." marker, as TF
// Serving's grpc_status_util does, so a long validation message cannot
// bloat trailers.
#ifndef CIRCUMPLEX_SERVER_STATUS_H_
#define CIRCUMPLEX_SERVER_STATUS_H_

#include <cstddef>
#include <string>
#include <string_view>

#include <grpcpp/support/status.h>

#include "engine/common/status.h"

namespace circumplex::server {

constexpr size_t kMaxStatusMessageBytes = 1024;

grpc::StatusCode ToGrpcCode(StatusCode code);

// Maps the code and sanitises the message (ScrubPaths, then the length cut).
grpc::Status ToGrpcStatus(const Status& status);

// Replaces every absolute path ("/a/b/c.bundle") with its last component
// ("c.bundle"). A path is a run of non-space characters starting with '/'
// and containing a second '/'; a trailing ':' or ',' is kept outside it.
std::string ScrubPaths(std::string_view message);

// Cuts `message` to at most max_bytes bytes, ending in "..." when cut, never
// inside a UTF-8 sequence.
std::string TruncateMessage(std::string_view message, size_t max_bytes);

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_SERVER_STATUS_H_
