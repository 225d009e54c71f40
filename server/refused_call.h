// RefusedCall: a streaming call turned away before its first read
// (UNAUTHENTICATED: no or a wrong bearer token). It finishes at once with
// the given status, and is logged and counted like any other call.
#ifndef CIRCUMPLEX_SERVER_REFUSED_CALL_H_
#define CIRCUMPLEX_SERVER_REFUSED_CALL_H_

#include <chrono>
#include <string>
#include <utility>

#include <grpcpp/grpcpp.h>

#include "server/call_env.h"
#include "server/request_id.h"
#include "server/request_log.h"

namespace circumplex::server {

// Reactor is grpc::ServerReadReactor<...> or grpc::ServerBidiReactor<...>.
template <class Reactor>
class RefusedCall final : public Reactor {
 public:
  RefusedCall(grpc::CallbackServerContext* context, const char* method, grpc::Status status,
              CallEnv env)
      : env_(std::move(env)), start_(std::chrono::steady_clock::now()) {
    record_.id = RequestIdFor(context->client_metadata());
    record_.peer = context->peer();
    record_.method = method;
    record_.code = status.error_code();
    record_.message = status.error_message();
    if (status.error_code() == grpc::StatusCode::UNAUTHENTICATED) {
      record_.reason = ErrorReasonName(ErrorReason::kUnauthenticated);
    }
    AddRequestIdTrailers(context, record_.id);
    this->Finish(std::move(status));
  }

  void OnDone() override {
    record_.duration_ms = MillisecondsSince(start_);
    ReportCall(env_, record_);
    delete this;
  }

 private:
  const CallEnv env_;
  const std::chrono::steady_clock::time_point start_;
  RequestRecord record_;
};

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_SERVER_REFUSED_CALL_H_
