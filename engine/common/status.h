// Status and Result<T>: how engine functions report failure without
// exceptions or aborts.
//
// The engine never throws across its API and never calls abort on bad input:
// every function that can fail on data it did not create returns a Status (or
// a Result<T> holding either a value or a non-OK Status). The codes mirror
// gRPC's canonical codes so the server can map them one-to-one, but nothing
// here depends on gRPC.
#ifndef CIRCUMPLEX_ENGINE_COMMON_STATUS_H_
#define CIRCUMPLEX_ENGINE_COMMON_STATUS_H_

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/common/error_reason.h"

namespace circumplex {

enum class StatusCode {
  kOk = 0,
  kCancelled,
  kInvalidArgument,
  kDeadlineExceeded,
  kNotFound,
  kFailedPrecondition,
  kResourceExhausted,
  kUnavailable,
  kDataLoss,
  kInternal,
  kOutOfRange,  // over a limit: permanent, unlike kResourceExhausted
};

// Lower-case name of a code ("invalid argument"), for messages and logs.
const char* StatusCodeName(StatusCode code);

class [[nodiscard]] Status final {
 public:
  Status() = default;  // OK
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

  // "invalid argument: <message>", or "ok".
  std::string ToString() const;

  // Returns a copy whose message is "<context>: <message>" (same code and
  // details), so a caller can say which file or field an inner error
  // belongs to.
  Status WithContext(const std::string& context) const;

  // Details a program can act on (the server sends them as google.rpc
  // details). Each With* returns a copy with one detail set.
  //   reason:   why, from a closed set (error_reason.h)
  //   field:    the request field at fault, as a path ("header.target_word");
  //             empty: the server takes the message's leading path
  //   subjects: what a precondition is about (body parts), each with what
  //             is wrong with it
  struct Subject {
    std::string name;
    std::string description;
  };
  Status WithReason(ErrorReason reason) const;
  Status WithField(std::string field) const;
  Status WithSubjects(std::vector<Subject> subjects) const;
  // Same details, another code and message (a wrapper that rephrases).
  Status Rephrased(StatusCode code, std::string message) const;

  ErrorReason reason() const { return reason_; }
  const std::string& field() const { return field_; }
  const std::vector<Subject>& subjects() const { return subjects_; }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
  ErrorReason reason_ = ErrorReason::kUnspecified;
  std::string field_;
  std::vector<Subject> subjects_;
};

inline Status InvalidArgumentError(std::string m) {
  return Status(StatusCode::kInvalidArgument, std::move(m));
}
inline Status NotFoundError(std::string m) { return Status(StatusCode::kNotFound, std::move(m)); }
inline Status FailedPreconditionError(std::string m) {
  return Status(StatusCode::kFailedPrecondition, std::move(m));
}
inline Status ResourceExhaustedError(std::string m) {
  return Status(StatusCode::kResourceExhausted, std::move(m));
}
inline Status OutOfRangeError(std::string m) {
  return Status(StatusCode::kOutOfRange, std::move(m));
}
inline Status CancelledError(std::string m) { return Status(StatusCode::kCancelled, std::move(m)); }
inline Status DeadlineExceededError(std::string m) {
  return Status(StatusCode::kDeadlineExceeded, std::move(m));
}
inline Status DataLossError(std::string m) { return Status(StatusCode::kDataLoss, std::move(m)); }
inline Status InternalError(std::string m) { return Status(StatusCode::kInternal, std::move(m)); }

// A number as error messages print it: the shortest %g form ("0.25", "1e-05").
std::string MessageNumber(double v);

// Either a T or a non-OK Status. Accessing value() of an error is a
// programming bug (checked by assert in debug builds), never a data error.
template <typename T>
class [[nodiscard]] Result final {
 public:
  Result(T value) : value_(std::move(value)) {}         // NOLINT: implicit by design
  Result(Status status) : status_(std::move(status)) {  // NOLINT
    if (status_.ok()) status_ = InternalError("Result built from OK status");
  }

  bool ok() const { return value_.has_value(); }
  const Status& status() const { return status_; }

  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }
  T& operator*() & { return *value_; }
  const T& operator*() const& { return *value_; }

 private:
  std::optional<T> value_;
  Status status_;
};

}  // namespace circumplex

// Propagates a non-OK Status from an expression returning Status.
#define CIRCUMPLEX_RETURN_IF_ERROR(expr)                     \
  do {                                                       \
    ::circumplex::Status circumplex_status_ = (expr);        \
    if (!circumplex_status_.ok()) return circumplex_status_; \
  } while (0)

#define CIRCUMPLEX_CONCAT_INNER_(a, b) a##b
#define CIRCUMPLEX_CONCAT_(a, b) CIRCUMPLEX_CONCAT_INNER_(a, b)

// `CIRCUMPLEX_ASSIGN_OR_RETURN(auto x, MakeX());` binds the value or returns
// the error.
#define CIRCUMPLEX_ASSIGN_OR_RETURN(lhs, expr) \
  CIRCUMPLEX_ASSIGN_OR_RETURN_IMPL_(CIRCUMPLEX_CONCAT_(result_, __LINE__), lhs, expr)
#define CIRCUMPLEX_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                                      \
  if (!tmp.ok()) return tmp.status();                     \
  lhs = std::move(tmp).value()

#endif  // CIRCUMPLEX_ENGINE_COMMON_STATUS_H_
