#include "server/call_env.h"

#include <algorithm>
#include <utility>

namespace circumplex::server {

std::chrono::steady_clock::time_point EngineDeadline(const grpc::CallbackServerContext& context,
                                                     int64_t default_deadline_ms) {
  const auto steady_now = std::chrono::steady_clock::now();
  const auto system_now = std::chrono::system_clock::now();
  const auto fallback = steady_now + std::chrono::milliseconds(default_deadline_ms);
  const auto deadline = context.deadline();
  // Far future (or an absurd distance) means the client set no deadline.
  if (deadline - system_now > std::chrono::hours(24 * 365)) return fallback;
  const auto remaining =
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(deadline - system_now);
  return std::min(fallback, steady_now + remaining);
}

Status ClientStatusForEngineError(const Status& engine, bool client_cancelled,
                                  bool deadline_passed) {
  // gRPC cancels a call whose deadline passed, so the deadline is checked
  // first: the client then learns why, not merely that it was cancelled.
  const bool stopped =
      engine.code() == StatusCode::kCancelled || engine.code() == StatusCode::kDeadlineExceeded;
  if (stopped && (deadline_passed || engine.code() == StatusCode::kDeadlineExceeded)) {
    return DeadlineExceededError("the deadline passed while the engine worked (" +
                                 engine.message() + "); the work was stopped")
        .WithReason(ErrorReason::kDeadlineExceeded);
  }
  if (stopped || client_cancelled) {
    return CancelledError("cancelled by the client; the work was stopped");
  }
  switch (engine.code()) {
    case StatusCode::kInvalidArgument:
    case StatusCode::kNotFound:
    case StatusCode::kFailedPrecondition: {
      // The request passed the wire checks, so what the engine refuses is
      // the clip itself; a reason it gave (MISSING_BODY_PART) stays.
      const Status rephrased = engine.Rephrased(
          StatusCode::kFailedPrecondition, "the clip cannot be processed: " + engine.message());
      return engine.reason() == ErrorReason::kUnspecified
                 ? rephrased.WithReason(ErrorReason::kClipNotProcessable)
                 : rephrased;
    }
    default: return engine;
  }
}

Status PoolFullError(const WorkPool& pool) {
  return ResourceExhaustedError("all " + std::to_string(pool.num_threads()) + " workers and " +
                                std::to_string(pool.queue_length()) +
                                " queue slots are busy; retry later with backoff")
      .WithReason(ErrorReason::kQueueFull);
}

Status ModelLoadingError() {
  return Status(StatusCode::kUnavailable,
                "the server is still loading its model bundle; retry shortly")
      .WithReason(ErrorReason::kModelLoading);
}

void ReportCall(const CallEnv& env, const RequestRecord& record) {
  LogRequest(record);
  if (env.metrics != nullptr) env.metrics->ObserveRequest(record);
}

Status StreamIdleError(int64_t timeout_ms, int frames_received) {
  return DeadlineExceededError("no request message for " + std::to_string(timeout_ms) +
                               " ms (the server's stream idle limit) after " +
                               std::to_string(frames_received) +
                               " frames; the stream was closed. Send the header at once, the "
                               "frame batches without pauses, then half-close")
      .WithReason(ErrorReason::kStreamIdle);
}

Status Admit(const CallEnv& env, CallKind kind, const std::string& client, int64_t values,
             Admission* admission) {
  admission->slot = env.pool->TryReserve();
  if (!admission->slot.valid()) {
    if (env.metrics != nullptr) env.metrics->CountRefusal("queue_full");
    return PoolFullError(*env.pool);
  }
  if (env.budget == nullptr) return Status::Ok();
  InflightBudget::Refusal why = InflightBudget::Refusal::kNone;
  Result<InflightBudget::Lease> lease =
      env.budget->TryAcquire(client, ChargedBytes(kind, values), &why);
  if (!lease.ok()) {
    admission->slot = WorkPool::Slot();  // the place goes back at once
    if (env.metrics != nullptr) env.metrics->CountRefusal(InflightBudget::RefusalName(why));
    return lease.status();
  }
  admission->bytes = std::move(lease).value();
  return Status::Ok();
}

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace circumplex::server
