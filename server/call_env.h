// What every reactor of the service needs, handed over at the call's start.
//
// The model is copied into each call (a shared_ptr to an immutable Model),
// so the call keeps the snapshot it started with even if the service swaps
// in another bundle meanwhile; nothing else about the service is shared
// mutable state.
#ifndef CIRCUMPLEX_SERVER_CALL_ENV_H_
#define CIRCUMPLEX_SERVER_CALL_ENV_H_

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include <grpcpp/server_context.h>

#include "engine/common/status.h"
#include "engine/model/model.h"
#include "server/idle_watchdog.h"
#include "server/inflight_budget.h"
#include "server/metrics.h"
#include "server/request_log.h"
#include "server/work_pool.h"
#include "wire/clip_codec.h"

namespace circumplex::server {

struct ServiceOptions {
  RequestLimits limits;
  // The server's receive limit per message (grpc max receive size); output
  // batches and BVH text replies are kept under it too.
  size_t max_message_bytes = size_t{4} << 20;
  // Engine time allowed to a call that sets no deadline.
  int64_t default_deadline_ms = 600'000;
  // Longest pause between two messages of an upload (from the stream's
  // start to its half-close) before the call is closed; 0: no limit.
  int64_t stream_idle_timeout_ms = 30'000;
  // Bearer token every Stylizer call must present; empty: no authentication.
  std::string auth_token;
};

// A loaded, validated bundle.
struct LoadedModel {
  std::shared_ptr<const Model> model;
  BundleInfo bundle;
};

struct CallEnv {
  const ServiceOptions* options = nullptr;
  WorkPool* pool = nullptr;
  InflightBudget* budget = nullptr;
  std::shared_ptr<const LoadedModel> model;  // null while loading
  IdleWatchdog* watchdog = nullptr;
  Metrics* metrics = nullptr;  // may be null (tests of a bare service)
};

// The end of every call, from OnDone: its log line and its metrics.
void ReportCall(const CallEnv& env, const RequestRecord& record);

// DEADLINE_EXCEEDED for an upload that paused longer than the idle limit.
Status StreamIdleError(int64_t timeout_ms, int frames_received);

// The engine's deadline for a call: the client's, or now + the default when
// it set none (gRPC reports "none" as the far future).
std::chrono::steady_clock::time_point EngineDeadline(const grpc::CallbackServerContext& context,
                                                     int64_t default_deadline_ms);

// An engine failure on input the service accepted, as the client should see
// it: the clip passed every check of wire/clip_codec.h, so an invalid-argument or
// not-found from analysis (no left hand found, clip shorter than a window,
// ...) means the request cannot be served as sent: FAILED_PRECONDITION.
// A stopped engine is reported from the call's own state: DEADLINE_EXCEEDED
// when the deadline passed, else CANCELLED.
Status ClientStatusForEngineError(const Status& engine, bool client_cancelled,
                                  bool deadline_passed);

// RESOURCE_EXHAUSTED naming the pool's size.
Status PoolFullError(const WorkPool& pool);
// UNAVAILABLE while the bundle loads.
Status ModelLoadingError();

double MillisecondsSince(std::chrono::steady_clock::time_point start);

// What an admitted call holds: its worker place (moved into the pool with
// the job) and its bytes of the in-flight budget (held until the call ends,
// replies included).
struct Admission {
  InflightBudget::Lease bytes;
  WorkPool::Slot slot;
};

// Claims the call's place and its bytes, charged for `values` channel
// values; counts a refusal in the metrics by reason.
Status Admit(const CallEnv& env, CallKind kind, const std::string& client, int64_t values,
             Admission* admission);

// One message of an upload (request_stream.h's AnalyzeUpload or
// StylizeUpload): checked into `upload`, the log record brought up to date,
// and at the header the call admitted (Admit), so a busy or full server
// refuses at once and never buffers clips it cannot serve.
template <typename Upload, typename Request>
Status AcceptUploadMessage(const Request& request, const CallEnv& env, CallKind kind,
                           const std::string& client, Upload* upload, RequestRecord* record,
                           Admission* admission) {
  bool was_header = false;
  const Status accepted = upload->Accept(request, &was_header);
  record->clip_id = upload->receiver().clip_id();
  record->frames_in = upload->receiver().frames_received();
  CIRCUMPLEX_RETURN_IF_ERROR(accepted);
  if (!was_header) return Status::Ok();
  return Admit(env, kind, client, upload->receiver().declared_values(), admission);
}

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_SERVER_CALL_ENV_H_
