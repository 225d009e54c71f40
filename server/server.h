// Server: builds, starts and stops circumplex-server (TF Serving's shape:
// an Options struct, BuildAndStart, Wait/Shutdown; main only parses flags).
//
// Start-up order: listen (so health checks get an answer at once), report
// NOT_SERVING, load and validate the bundle, then SERVING. Calls that arrive
// before the model is in answer UNAVAILABLE. A bundle that fails to load
// makes BuildAndStart fail (the binary exits non-zero): the server never
// serves without its model.
//
// Message size: the server refuses any received message over
// max_message_bytes (default 4 MiB, as gRPC's own default) with
// RESOURCE_EXHAUSTED; clients split frames into batches (stylizer.proto).
// Shutdown turns health NOT_SERVING, stops accepting calls, gives calls in
// flight a grace period, then cancels them; the engine sees the
// cancellation and stops, so shutdown is prompt.
//
// Security (tls_credentials.h, bearer_auth.h): TLS or mutual TLS from PEM
// files, and an optional bearer token on the Stylizer service; health and
// reflection stay open. Limits a stranger controls, beyond the per-clip
// ones: concurrent streams per connection (HTTP/2 SETTINGS), the upload's
// idle limit (idle_watchdog.h), and the worker places (work_pool.h).
//
// Hot reload (ReloadBundle, from SIGHUP or --watch): the new bundle is read
// and validated off to the side and swapped in with one atomic store;
// calls in flight finish on the model they started with, and a bundle that
// fails to load is refused (logged, counted) while the old one serves on.
#ifndef CIRCUMPLEX_SERVER_SERVER_H_
#define CIRCUMPLEX_SERVER_SERVER_H_

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include <grpcpp/grpcpp.h>

#include "engine/common/status.h"
#include "engine/model/model.h"
#include "server/call_env.h"
#include "server/circumplex_service.h"
#include "server/idle_memory_trimmer.h"
#include "server/inflight_budget.h"
#include "server/metrics.h"
#include "server/metrics_http.h"
#include "server/tls_credentials.h"
#include "server/work_pool.h"

namespace circumplex::server {

class Server final {
 public:
  struct Options {
    // host:port; port 0 picks a free one (see port()).
    std::string listen_address = "0.0.0.0:50051";
    std::string bundle_path = "models/default.bundle";
    int workers = 0;        // engine threads; 0: hardware concurrency
    int queue_length = 16;  // calls that may wait for a worker
    // Bytes of clip data all calls may hold together (inflight_budget.h);
    // 0: DefaultInflightBudget (half the cgroup limit or physical memory).
    int64_t max_inflight_bytes = 0;
    // The share of that budget, and of the worker places, one client (peer
    // host) may hold, (0, 1]; 1: no per-client limit.
    double max_client_share = 1.0;
    RequestLimits limits;
    size_t max_message_bytes = size_t{4} << 20;  // per received message
    int64_t default_deadline_ms = 600'000;       // engine time when a call sets none
    int64_t shutdown_grace_ms = 5'000;
    // Upload idle limit per stream, ms (0: none).
    int64_t stream_idle_timeout_ms = 30'000;
    // Free memory goes back to the kernel once no call has run for this
    // long, ms (0: never; idle_memory_trimmer.h).
    int64_t idle_trim_ms = 1'000;
    // HTTP/2 streams one connection may have open at once.
    int max_concurrent_streams = 32;
    TlsFiles tls;
    // Bearer token for the Stylizer service; empty: no authentication.
    std::string auth_token;
    // Prometheus /metrics on metrics_host:metrics_port; -1: off, 0: any port.
    int metrics_port = -1;
    std::string metrics_host = "0.0.0.0";
    // For tests: start without loading bundle_path; the server then answers
    // UNAVAILABLE (health NOT_SERVING) until SetModel.
    bool start_without_model = false;

    Status Validate() const;
  };

  static Result<std::unique_ptr<Server>> BuildAndStart(const Options& options);
  ~Server();  // Shutdown()
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // The bound port (the chosen one when listening on port 0).
  int port() const { return port_; }
  // Loads, validates and installs a bundle; SERVING afterwards.
  Status LoadBundle(const std::string& path);
  // Hot reload: LoadBundle of options().bundle_path, logged and counted in
  // the metrics; on failure the serving model stays. Serialised: a reload
  // arriving during another waits for it.
  Status ReloadBundle();
  // The bound metrics port, or 0 when metrics are off.
  int metrics_port() const { return metrics_http_ ? metrics_http_->port() : 0; }
  Metrics& metrics() { return metrics_; }
  // Installs a model (hot reload is this one call); SERVING afterwards.
  void SetModel(std::shared_ptr<const Model> model, BundleInfo bundle);

  // Stops accepting calls, waits up to shutdown_grace_ms for calls in
  // flight, cancels the rest, and waits for them. Idempotent.
  void Shutdown();
  // Blocks until Shutdown has run (from another thread).
  void Wait();

  CircumplexService& service() { return *service_; }
  WorkPool& pool() { return *pool_; }
  const InflightBudget& budget() const { return *budget_; }
  const Options& options() const { return options_; }

 private:
  explicit Server(const Options& options) : options_(options) {}

  Options options_;
  int port_ = 0;
  Metrics metrics_;
  std::mutex reload_mu_;
  // Destroyed in reverse: the gRPC server first (it waits for every
  // reactor), then the pool (which drains its tasks and joins its threads:
  // a task still runs for a moment after its reactor finished), and only
  // then the service and the model those tasks read. (TSan caught the
  // opposite order: the service died while a pool thread finished a task.)
  std::unique_ptr<CircumplexService> service_;
  std::unique_ptr<InflightBudget> budget_;  // outlives every call's lease
  std::unique_ptr<WorkPool> pool_;
  std::unique_ptr<grpc::Server> server_;
  // Started last and stopped last, so scrapes see the drain.
  std::unique_ptr<MetricsHttpServer> metrics_http_;
  // Reads the pool: destroyed first.
  std::unique_ptr<IdleMemoryTrimmer> trimmer_;
  bool shut_down_ = false;
};

// Full name of the service for health checks: "circumplex.v1.StylizerService".
const std::string& ServiceName();

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_SERVER_SERVER_H_
