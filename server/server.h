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
// Shutdown gives calls in flight a grace period, then cancels them; the
// engine sees the cancellation and stops, so shutdown is prompt.
#ifndef CIRCUMPLEX_SERVER_SERVER_H_
#define CIRCUMPLEX_SERVER_SERVER_H_

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include <grpcpp/grpcpp.h>

#include "engine/common/status.h"
#include "engine/model/model.h"
#include "server/call_env.h"
#include "server/circumplex_service.h"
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
    RequestLimits limits;
    size_t max_message_bytes = size_t{4} << 20;  // per received message
    int64_t default_deadline_ms = 600'000;       // engine time when a call sets none
    int64_t shutdown_grace_ms = 5'000;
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
  // Installs a model (hot reload is this one call); SERVING afterwards.
  void SetModel(std::shared_ptr<const Model> model, BundleInfo bundle);

  // Stops accepting calls, waits up to shutdown_grace_ms for calls in
  // flight, cancels the rest, and waits for them. Idempotent.
  void Shutdown();
  // Blocks until Shutdown has run (from another thread).
  void Wait();

  CircumplexService& service() { return *service_; }
  WorkPool& pool() { return *pool_; }
  const Options& options() const { return options_; }

 private:
  explicit Server(const Options& options) : options_(options) {}

  Options options_;
  int port_ = 0;
  // Destroyed in reverse: the gRPC server first (it waits for every
  // reactor), then the service, then the pool (which drains its tasks).
  std::unique_ptr<WorkPool> pool_;
  std::unique_ptr<CircumplexService> service_;
  std::unique_ptr<grpc::Server> server_;
  bool shut_down_ = false;
};

// Full name of the service for health checks: "circumplex.v1.Stylizer".
const std::string& ServiceName();

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_SERVER_SERVER_H_
