// ErrorReason: why a call failed, as a closed set a program can switch on.
//
// The server sends the name (ErrorReasonName) as google.rpc.ErrorInfo.reason
// in the domain "circumplex.v1"; the table of reasons with their codes and
// the details each carries is in proto/circumplex/v1/stylizer.proto. The
// names are part of the API: add new ones, never rename or reuse one.
//
// Engine code sets the reasons it can tell apart (a BVH that does not
// parse, a clip over a limit, a body part that cannot be mapped); the
// server sets the ones only it knows (a full queue, a model still loading).
// kUnspecified lets the server derive a reason from the status code.
#ifndef CIRCUMPLEX_ENGINE_COMMON_ERROR_REASON_H_
#define CIRCUMPLEX_ENGINE_COMMON_ERROR_REASON_H_

namespace circumplex {

enum class ErrorReason {
  kUnspecified,
  // Transient: retry after the delay the server suggests.
  kQueueFull,         // every worker and queue slot is busy
  kMemoryBudgetFull,  // the in-flight byte budget holds no room now
  kClientShareFull,   // this client's share of the budget is used up
  kModelLoading,      // the server is still loading its bundle
  // Permanent: the request is over a limit (OUT_OF_RANGE).
  kClipTooLong,       // frames, frames x channels or seconds
  kSkeletonTooLarge,  // joints, or a joint name's bytes
  kClipTooLarge,      // the clip can never fit the in-flight budget
  kBvhTextTooLarge,   // bvh_text or a BVH file's bytes
  // Permanent: the request is malformed (INVALID_ARGUMENT).
  kBadBvh,        // BVH text that does not parse
  kInvalidField,  // a field out of its range or inconsistent with another
  kBadStream,     // messages out of order (header first, once)
  // The clip is well-formed but cannot be processed (FAILED_PRECONDITION).
  kMissingBodyPart,     // the skeleton cannot be mapped to a humanoid
  kClipNotProcessable,  // e.g. shorter than one analysis window
  // The call stopped.
  kStreamIdle,        // no request message within the idle limit
  kDeadlineExceeded,  // the deadline passed while waiting or working
  kCancelled,         // the client cancelled
  kUnauthenticated,   // no or a wrong bearer token
  kInternal,          // a bug: report it
};

// "QUEUE_FULL", ...; "" for kUnspecified.
const char* ErrorReasonName(ErrorReason reason);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_COMMON_ERROR_REASON_H_
