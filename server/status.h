// The one place engine Status becomes grpc::Status.
//
// Codes map one-to-one (the engine's codes mirror gRPC's canonical ones).
// Every failure carries google.rpc details (the grpc-status-details-bin
// trailer): an ErrorInfo with the status's reason (or the default for its
// code) in kErrorDomain; a BadRequest naming the field for INVALID_ARGUMENT
// and OUT_OF_RANGE (the status's field, else the message's leading request
// path such as "header.clip.skeleton.joints[3].offset"); a RetryInfo for
// the transient reasons; a PreconditionFailure listing the status's
// subjects (body parts).
// Messages are made safe to show a remote client: absolute file paths are
// cut to their file name (a bundle path or a build path says nothing useful
// to a client and tells an attacker about the host), and the text is cut to
// kMaxStatusMessageBytes on a UTF-8 boundary with a "..." marker, as TF
// Serving's grpc_status_util does, so a long validation message cannot
// bloat trailers.
#ifndef CIRCUMPLEX_SERVER_STATUS_H_
#define CIRCUMPLEX_SERVER_STATUS_H_

#include <chrono>
#include <cstddef>
#include <string>
#include <string_view>

#include <grpcpp/support/status.h>

#include "engine/common/status.h"

namespace circumplex::server {

constexpr size_t kMaxStatusMessageBytes = 1024;

constexpr char kErrorDomain[] = "circumplex.v1";

grpc::StatusCode ToGrpcCode(StatusCode code);

// Maps the code, sanitises the message (ScrubPaths, then the length cut)
// and attaches the details.
grpc::Status ToGrpcStatus(const Status& status);

// For the failures the server builds as grpc::Status (authentication): the
// same status with an ErrorInfo of `reason`.
grpc::Status WithErrorInfo(const grpc::Status& status, ErrorReason reason);

// The reason sent for a status: its own, else the default for its code.
ErrorReason ReasonFor(const Status& status);

// How long a client should wait before retrying a transient failure;
// zero for a permanent reason.
std::chrono::milliseconds RetryDelayFor(ErrorReason reason);

// The request field a status is about: its field, else the message's
// leading path when that starts at "header" or "frames"; "" if neither.
std::string FieldFor(const Status& status);

// Replaces every absolute path ("/a/b/c.bundle") with its last component
// ("c.bundle"). A path is a run of non-space characters starting with '/'
// and containing a second '/'; a trailing ':' or ',' is kept outside it.
std::string ScrubPaths(std::string_view message);

// Cuts `message` to at most max_bytes bytes, ending in "..." when cut, never
// inside a UTF-8 sequence.
std::string TruncateMessage(std::string_view message, size_t max_bytes);

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_SERVER_STATUS_H_
