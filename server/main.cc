// circumplex-server: flags (each with an environment variable, for
// containers) -> Server::Options -> BuildAndStart; SIGINT/SIGTERM shut down.
// Prints "listening on <host>:<port>" on stdout once serving (scripts and
// tests read the port from it when listening on port 0); logs go to stderr.
#include <csignal>
#include <cstdio>
#include <string>

#include <pthread.h>

#include <CLI/CLI.hpp>

#include "server/request_log.h"
#include "server/server.h"

namespace {

using circumplex::server::Server;

int Run(int argc, char** argv) {
  Server::Options options;
  std::string log_format = "text";
  std::string log_level = "info";
  CLI::App app{"circumplex-server: the gRPC service (AnalyzeEmotion, Stylize, GetModelInfo)"};
  app.add_option("--listen", options.listen_address, "host:port to listen on (port 0: any)")
      ->envname("CIRCUMPLEX_LISTEN")->capture_default_str();
  app.add_option("--bundle", options.bundle_path, "Model bundle (circumplex-offline train)")
      ->envname("CIRCUMPLEX_BUNDLE")->capture_default_str();
  app.add_option("--workers", options.workers, "Engine threads (0: hardware concurrency)")
      ->envname("CIRCUMPLEX_WORKERS")->capture_default_str();
  app.add_option("--queue-length", options.queue_length,
                 "Calls that may wait for a worker; beyond: RESOURCE_EXHAUSTED")
      ->envname("CIRCUMPLEX_QUEUE_LENGTH")->capture_default_str();
  app.add_option("--max-frames", options.limits.max_frames, "Frames per clip")
      ->envname("CIRCUMPLEX_MAX_FRAMES")->capture_default_str();
  app.add_option("--max-joints", options.limits.max_joints, "Joints per skeleton")
      ->envname("CIRCUMPLEX_MAX_JOINTS")->capture_default_str();
  app.add_option("--max-values", options.limits.max_values, "Frames x channels per clip")
      ->envname("CIRCUMPLEX_MAX_VALUES")->capture_default_str();
  app.add_option("--max-clip-seconds", options.limits.max_clip_seconds, "Clip duration, seconds")
      ->envname("CIRCUMPLEX_MAX_CLIP_SECONDS")->capture_default_str();
  app.add_option("--max-message-bytes", options.max_message_bytes,
                 "Largest received message, bytes (clients split frames into batches)")
      ->envname("CIRCUMPLEX_MAX_MESSAGE_BYTES")->capture_default_str();
  app.add_option("--default-deadline-ms", options.default_deadline_ms,
                 "Engine time for calls that set no deadline, ms")
      ->envname("CIRCUMPLEX_DEFAULT_DEADLINE_MS")->capture_default_str();
  app.add_option("--shutdown-grace-ms", options.shutdown_grace_ms,
                 "On SIGTERM, time given to calls in flight before they are cancelled, ms")
      ->envname("CIRCUMPLEX_SHUTDOWN_GRACE_MS")->capture_default_str();
  app.add_option("--log-format", log_format, "text or json")
      ->envname("CIRCUMPLEX_LOG_FORMAT")->check(CLI::IsMember({"text", "json"}))
      ->capture_default_str();
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, critical, off")
      ->envname("CIRCUMPLEX_LOG_LEVEL")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  circumplex::server::LogFormat format;
  circumplex::server::ParseLogFormat(log_format, &format);
  const circumplex::Status logging = circumplex::server::ConfigureLogging(format, log_level);
  if (!logging.ok()) {
    std::fprintf(stderr, "circumplex-server: %s\n", logging.message().c_str());
    return 2;
  }

  // Block the shutdown signals in every thread (gRPC's and the pool's
  // inherit this mask), and take them synchronously below.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  auto server = Server::BuildAndStart(options);
  if (!server.ok()) {
    std::fprintf(stderr, "circumplex-server: %s\n", server.status().ToString().c_str());
    return 1;
  }
  const std::string& address = options.listen_address;
  const std::string host = address.substr(0, address.rfind(':'));
  std::printf("listening on %s:%d\n", host.c_str(), (*server)->port());
  std::fflush(stdout);

  int signal_number = 0;
  sigwait(&signals, &signal_number);
  nlohmann::ordered_json fields;
  fields["signal"] = signal_number == SIGINT ? "SIGINT" : "SIGTERM";
  circumplex::server::LogEvent(spdlog::level::info, "shutdown", fields);
  (*server)->Shutdown();
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return Run(argc, argv); }
