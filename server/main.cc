// circumplex-server: flags (each with an environment variable, for
// containers) -> Server::Options -> BuildAndStart; SIGINT/SIGTERM shut down
// gracefully (exit 0), SIGHUP reloads the bundle (as --watch does when the
// file changes). Prints "listening on <host>:<port>" on stdout once serving
// (scripts and tests read the port from it when listening on port 0), then
// "metrics on <host>:<port>" when --metrics-port is set; logs go to stderr.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include <pthread.h>

#include <CLI/CLI.hpp>

#include "circumplex/build_info.h"
#include "engine/common/allocator_tuning.h"
#include "engine/model/manifest.h"
#include "server/bearer_auth.h"
#include "server/bundle_watcher.h"
#include "server/request_log.h"
#include "server/server.h"

namespace {

using circumplex::server::Server;

// Everything the flags set: the server's own options and what main does
// around them (logging, the auth token's file, the bundle watcher, malloc).
struct Settings {
  Server::Options options;
  std::string log_format = "text";
  std::string log_level = "info";
  std::string auth_token_file;
  bool watch = false;
  int watch_interval_ms = 1000;
  int malloc_arenas = 0;
};

// Declares every flag (with its environment variable) on `app`, writing to
// `s`; the defaults shown by --help are the values `s` holds now.
void DeclareFlags(CLI::App& app, Settings* s) {
  Server::Options& options = s->options;
  app.add_option("--listen", options.listen_address, "host:port to listen on (port 0: any)")
      ->envname("CIRCUMPLEX_LISTEN")
      ->capture_default_str();
  app.add_option("--bundle", options.bundle_path, "Model bundle (circumplex-offline train)")
      ->envname("CIRCUMPLEX_BUNDLE")
      ->capture_default_str();
  app.add_option("--workers", options.workers, "Engine threads (0: hardware concurrency)")
      ->envname("CIRCUMPLEX_WORKERS")
      ->capture_default_str();
  app.add_option("--malloc-arenas", s->malloc_arenas,
                 "glibc malloc arenas at most (0: glibc's default, 8 per core); fewer hold the "
                 "resident memory lower under load at some throughput (allocator_tuning.h)")
      ->envname("CIRCUMPLEX_MALLOC_ARENAS")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  app.add_option("--queue-length", options.queue_length,
                 "Calls that may wait for a worker; beyond: RESOURCE_EXHAUSTED")
      ->envname("CIRCUMPLEX_QUEUE_LENGTH")
      ->capture_default_str();
  app.add_option("--max-inflight-bytes", options.max_inflight_bytes,
                 "Bytes of clip data all calls may hold together, charged as each call's "
                 "estimated resident memory; beyond: RESOURCE_EXHAUSTED (0: half the cgroup "
                 "memory limit, else half the physical memory)")
      ->envname("CIRCUMPLEX_MAX_INFLIGHT_BYTES")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--max-client-share", options.max_client_share,
                 "Share of the in-flight budget and of the worker places one client (peer "
                 "host) may hold, (0, 1]; 1: no per-client limit (behind a proxy every call "
                 "has the proxy's address)")
      ->envname("CIRCUMPLEX_MAX_CLIENT_SHARE")
      ->check(CLI::Range(1e-6, 1.0))
      ->capture_default_str();
  app.add_option("--max-frames", options.limits.max_frames, "Frames per clip")
      ->envname("CIRCUMPLEX_MAX_FRAMES")
      ->capture_default_str();
  app.add_option("--max-joints", options.limits.max_joints, "Joints per skeleton")
      ->envname("CIRCUMPLEX_MAX_JOINTS")
      ->capture_default_str();
  app.add_option("--max-values", options.limits.max_values, "Frames x channels per clip")
      ->envname("CIRCUMPLEX_MAX_VALUES")
      ->capture_default_str();
  app.add_option("--max-clip-seconds", options.limits.max_clip_seconds, "Clip duration, seconds")
      ->envname("CIRCUMPLEX_MAX_CLIP_SECONDS")
      ->capture_default_str();
  app.add_option("--max-message-bytes", options.max_message_bytes,
                 "Largest received message, bytes (clients split frames into batches)")
      ->envname("CIRCUMPLEX_MAX_MESSAGE_BYTES")
      ->capture_default_str();
  app.add_option("--default-deadline-ms", options.default_deadline_ms,
                 "Engine time for calls that set no deadline, ms")
      ->envname("CIRCUMPLEX_DEFAULT_DEADLINE_MS")
      ->capture_default_str();
  app.add_option("--shutdown-grace-ms", options.shutdown_grace_ms,
                 "On SIGTERM, time given to calls in flight before they are cancelled, ms")
      ->envname("CIRCUMPLEX_SHUTDOWN_GRACE_MS")
      ->capture_default_str();
  app.add_option("--idle-trim-ms", options.idle_trim_ms,
                 "Return free memory to the kernel once no call has run for this long, ms "
                 "(0: never)")
      ->envname("CIRCUMPLEX_IDLE_TRIM_MS")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--stream-idle-timeout-ms", options.stream_idle_timeout_ms,
                 "Longest pause in a request stream before the call is closed, ms (0: none)")
      ->envname("CIRCUMPLEX_STREAM_IDLE_TIMEOUT_MS")
      ->capture_default_str();
  app.add_option("--max-concurrent-streams", options.max_concurrent_streams,
                 "Calls one connection may have open at once (HTTP/2 streams)")
      ->envname("CIRCUMPLEX_MAX_CONCURRENT_STREAMS")
      ->capture_default_str();
  app.add_option("--tls-cert", options.tls.cert_file, "PEM certificate chain: serve TLS")
      ->envname("CIRCUMPLEX_TLS_CERT");
  app.add_option("--tls-key", options.tls.key_file, "PEM private key of --tls-cert")
      ->envname("CIRCUMPLEX_TLS_KEY");
  app.add_option("--tls-client-ca", options.tls.client_ca_file,
                 "PEM CA certificates: require client certificates signed by them (mTLS)")
      ->envname("CIRCUMPLEX_TLS_CLIENT_CA");
  app.add_option("--auth-token-file", s->auth_token_file,
                 "File holding the bearer token Stylizer calls must present "
                 "(or the token itself in CIRCUMPLEX_AUTH_TOKEN)")
      ->envname("CIRCUMPLEX_AUTH_TOKEN_FILE");
  app.add_option("--metrics-port", options.metrics_port,
                 "Serve Prometheus metrics on http://HOST:PORT/metrics (-1: off, 0: any port)")
      ->envname("CIRCUMPLEX_METRICS_PORT")
      ->capture_default_str();
  app.add_option("--metrics-host", options.metrics_host, "Address the metrics endpoint binds")
      ->envname("CIRCUMPLEX_METRICS_HOST")
      ->capture_default_str();
  app.add_flag("--watch", s->watch, "Reload the bundle when its file changes (as SIGHUP does)")
      ->envname("CIRCUMPLEX_WATCH");
  app.add_option("--watch-interval-ms", s->watch_interval_ms, "How often --watch looks, ms")
      ->envname("CIRCUMPLEX_WATCH_INTERVAL_MS")
      ->check(CLI::Range(10, 3'600'000))
      ->capture_default_str();
  app.add_option("--log-format", s->log_format, "text or json")
      ->envname("CIRCUMPLEX_LOG_FORMAT")
      ->check(CLI::IsMember({"text", "json"}))
      ->capture_default_str();
  app.add_option("--log-level", s->log_level, "trace, debug, info, warn, error, critical, off")
      ->envname("CIRCUMPLEX_LOG_LEVEL")
      ->capture_default_str();
}

// Applies --log-format and --log-level. False, after saying why on stderr,
// when the level is not one spdlog knows.
bool SetUpLogging(const Settings& s) {
  circumplex::server::LogFormat format;
  circumplex::server::ParseLogFormat(s.log_format, &format);
  const circumplex::Status logging = circumplex::server::ConfigureLogging(format, s.log_level);
  if (!logging.ok()) {
    std::fprintf(stderr, "circumplex-server: %s\n", logging.message().c_str());
    return false;
  }
  return true;
}

// Sets the bearer token Stylizer calls must present, from --auth-token-file
// or CIRCUMPLEX_AUTH_TOKEN (neither: authentication off). False, after
// saying why on stderr, when the file cannot be used or both are given.
bool SetAuthToken(Settings* s) {
  auto token = circumplex::server::ResolveAuthToken(s->auth_token_file,
                                                    std::getenv("CIRCUMPLEX_AUTH_TOKEN"));
  if (!token.ok()) {
    std::fprintf(stderr, "circumplex-server: %s\n", token.status().message().c_str());
    return false;
  }
  s->options.auth_token = *token;
  return true;
}

// Blocks SIGINT, SIGTERM and SIGHUP in this thread, so in every thread
// started after (gRPC's and the pool's inherit the mask), and returns them
// for WaitForShutdown to take synchronously.
sigset_t BlockSignals() {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  return signals;
}

// Prints where the server listens (and serves metrics) on stdout, which
// scripts and tests read the ports from.
void AnnounceAddresses(const Server& server, const Server::Options& options) {
  const std::string& address = options.listen_address;
  const std::string host = address.substr(0, address.rfind(':'));
  std::printf("listening on %s:%d\n", host.c_str(), server.port());
  if (server.metrics_port() > 0) {
    std::printf("metrics on %s:%d\n", options.metrics_host.c_str(), server.metrics_port());
  }
  std::fflush(stdout);
}

// Serves until SIGINT or SIGTERM, reloading the bundle on SIGHUP (and, with
// --watch, when its file changes). Returns the signal that ended it; the
// watcher is stopped by then, so no reload runs during the drain.
int WaitForShutdown(Server* serving, const Settings& s, const sigset_t& signals) {
  std::unique_ptr<circumplex::server::BundleWatcher> watcher;
  if (s.watch) {
    watcher = std::make_unique<circumplex::server::BundleWatcher>(
        s.options.bundle_path, std::chrono::milliseconds(s.watch_interval_ms),
        [serving] { (void)serving->ReloadBundle(); });
  }
  int signal_number = 0;
  for (;;) {
    sigwait(&signals, &signal_number);
    if (signal_number != SIGHUP) break;
    (void)serving->ReloadBundle();  // logged and counted; a bad bundle leaves the old serving
  }
  return signal_number;
}

// --version: the build, and the bundle this command line would serve.
int PrintVersion(const std::string& bundle_path) {
  std::printf("%s\n", CIRCUMPLEX_VERSION_TEXT("circumplex-server"));
  std::ifstream in(bundle_path, std::ios::binary);
  if (!in) {
    std::printf("bundle %s: cannot read it\n", bundle_path.c_str());
    return 0;
  }
  std::ostringstream bytes;
  bytes << in.rdbuf();
  std::printf("bundle %s: %s\n", bundle_path.c_str(),
              circumplex::FormatHash(circumplex::Fnv1a64(bytes.str())).c_str());
  return 0;
}

// Flags, then the steps: logging, the auth token, process set-up, start,
// serve until a signal, drain. Exit codes: 0 after a signalled shutdown,
// 1 when the server does not start, 2 for settings it cannot use (CLI11
// picks its own for flags it refuses).
int Run(int argc, char** argv) {
  Settings settings;
  CLI::App app{"circumplex-server: the gRPC service (AnalyzeEmotion, Stylize, GetModelInfo)"};
  DeclareFlags(app, &settings);
  bool version = false;
  app.add_flag("--version", version,
               "Print the version, commit and API package, and the hash of the --bundle file; "
               "then exit");
  CLI11_PARSE(app, argc, argv);
  if (version) return PrintVersion(settings.options.bundle_path);

  if (!SetUpLogging(settings) || !SetAuthToken(&settings)) return 2;
  // Before any thread starts (gRPC's, the pool's, the watcher's).
  circumplex::LimitAllocatorArenas(settings.malloc_arenas);
  const sigset_t signals = BlockSignals();

  auto server = Server::BuildAndStart(settings.options);
  if (!server.ok()) {
    std::fprintf(stderr, "circumplex-server: %s\n", server.status().ToString().c_str());
    return 1;
  }
  AnnounceAddresses(**server, settings.options);
  const int signal_number = WaitForShutdown(server->get(), settings, signals);
  nlohmann::ordered_json fields;
  fields["signal"] = signal_number == SIGINT ? "SIGINT" : "SIGTERM";
  circumplex::server::LogEvent(spdlog::level::info, "shutdown", fields);
  (*server)->Shutdown();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Engine buffers stay in the heap between calls (allocator_tuning.h).
  circumplex::TuneAllocatorForEngine();
  return Run(argc, argv);
}
