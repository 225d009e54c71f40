// A real circumplex-server for client tests: the built binary, started as a
// child process on 127.0.0.1 port 0 with the test bundle, its port read
// from the "listening on host:port" line it prints once serving, stopped
// with SIGTERM. Its log (stderr) goes to a file so a failing test can show
// it. Processes, files, ports and the tools' paths:
// tests/support/child_process.h.
//
// The bundle: CIRCUMPLEX_TEST_BUNDLE when set, else the committed
// models/default.bundle, else a tiny hand-built model saved to a temporary
// file (tests/engine/model/tiny_model.h), so the tests never need training.
#ifndef CIRCUMPLEX_TESTS_CLIENT_SERVER_PROCESS_H_
#define CIRCUMPLEX_TESTS_CLIENT_SERVER_PROCESS_H_

#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/model/bundle.h"
#include "tests/engine/model/tiny_model.h"
#include "tests/support/child_process.h"
#include "tests/support/test_data.h"

namespace circumplex::testing {

inline std::string TestBundlePath() {
  const char* env = std::getenv("CIRCUMPLEX_TEST_BUNDLE");
  if (env != nullptr && *env != '\0') return env;
  const std::string committed = SourceDir() + "/models/default.bundle";
  if (FileExists(committed)) return committed;
  const std::string tiny = ::testing::TempDir() + "/tiny_model.bundle";
  if (!FileExists(tiny)) {
    const Status saved = SaveBundle(TinyModel(), tiny);
    if (!saved.ok()) ADD_FAILURE() << saved.ToString();
  }
  return tiny;
}

// The server with the test bundle and `flags` as a bare child process (for
// tests that need its pid, VmRSS or stderr log), stderr to `log_path`,
// waited for up to `timeout`; *port is where it listens. Null, with the
// reason and its log, on failure.
inline std::unique_ptr<ChildProcess> StartServerProcess(const std::vector<std::string>& flags,
                                                        const std::string& log_path,
                                                        std::chrono::milliseconds timeout,
                                                        int* port, std::string* error) {
  std::vector<std::string> args = {"--bundle", TestBundlePath()};
  args.insert(args.end(), flags.begin(), flags.end());
  return StartServerBinary(args, log_path, timeout, port, error);
}

class ServerProcess final {
 public:
  // Starts the server with `flags` (e.g. "--workers 2") on port 0 and waits
  // up to 60 s for it to say where it listens. Null on failure, with the
  // reason (and the server's log) in *error.
  static std::unique_ptr<ServerProcess> Start(const std::vector<std::string>& flags,
                                              std::string* error) {
    auto server = std::unique_ptr<ServerProcess>(new ServerProcess());
    server->process_ = StartServerProcess(flags, UniqueTempPath("circumplex-server") + ".log",
                                          std::chrono::seconds(60), &server->port_, error);
    if (server->process_ == nullptr) return nullptr;
    return server;
  }

  ~ServerProcess() { Stop(); }

  int port() const { return port_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  std::string Log() const { return process_->Stderr(); }
  // SIGTERM, then wait; returns the exit status (0 on a clean shutdown, -1
  // when a signal ended it).
  int Stop() {
    if (process_ == nullptr) return -1;
    const int code = process_->Kill(SIGTERM);
    return process_->killed_by_signal() ? -1 : code;
  }

 private:
  ServerProcess() = default;

  std::unique_ptr<ChildProcess> process_;
  int port_ = 0;
};

// A test suite sharing one ServerProcess: started before its first test
// with Suite::ServerFlags(), stopped after its last; each test fails at
// once (with the reason) when it did not start. CRTP:
//   class CliAnalyze : public testing::SharedServerTest<CliAnalyze> {
//    public:
//     static std::vector<std::string> ServerFlags() { return {"--workers", "2"}; }
//   };
template <typename Suite>
class SharedServerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string error;
    server_ = ServerProcess::Start(Suite::ServerFlags(), &error).release();
    if (server_ == nullptr) start_error_ = new std::string(error);
  }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }
  void SetUp() override { ASSERT_NE(server_, nullptr) << *start_error_; }
  // The `circumplex` command line for `args`, pointed at the suite's server.
  static std::string Client(const std::string& args) {
    return ClientTool() + " " + args + " --server " + server_->address();
  }

  static ServerProcess* server_;
  static std::string* start_error_;
};
template <typename Suite>
ServerProcess* SharedServerTest<Suite>::server_ = nullptr;
template <typename Suite>
std::string* SharedServerTest<Suite>::start_error_ = nullptr;

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_CLIENT_SERVER_PROCESS_H_
