// MetricsHttpServer: GET /metrics on its own port, for Prometheus.
//
// cpp-httplib (Debian's libcpp-httplib) does the HTTP; the body is
// whatever `render` returns (Metrics::Render). It runs on its own thread
// with one worker, so a scrape never competes with gRPC's threads for more
// than a core, and it serves nothing but /metrics (404 elsewhere).
#ifndef CIRCUMPLEX_SERVER_METRICS_HTTP_H_
#define CIRCUMPLEX_SERVER_METRICS_HTTP_H_

#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "engine/common/status.h"

namespace httplib {
class Server;
}

namespace circumplex::server {

class MetricsHttpServer final {
 public:
  // Listens on host:port (port 0: any free one) and serves in the background.
  static Result<std::unique_ptr<MetricsHttpServer>> Start(const std::string& host, int port,
                                                          std::function<std::string()> render);
  ~MetricsHttpServer();  // Stop()
  void Stop();           // idempotent
  int port() const { return port_; }

 private:
  MetricsHttpServer();
  std::unique_ptr<httplib::Server> http_;
  std::thread thread_;
  int port_ = 0;
};

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_SERVER_METRICS_HTTP_H_
