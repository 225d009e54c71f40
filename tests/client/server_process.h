// A real circumplex-server for client tests: the built binary, started as a
// child process on 127.0.0.1 port 0, its port read from the "listening on
// host:port" line it prints once serving, stopped with SIGTERM. Its log
// (stderr) goes to a file so a failing test can show it.
//
// The bundle: CIRCUMPLEX_TEST_BUNDLE when set, else the committed
// models/default.bundle, else a tiny hand-built model saved to a temporary
// file (tests/engine/model/tiny_model.h), so the tests never need training.
#ifndef CIRCUMPLEX_TESTS_CLIENT_SERVER_PROCESS_H_
#define CIRCUMPLEX_TESTS_CLIENT_SERVER_PROCESS_H_

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "engine/model/bundle.h"
#include "tests/engine/model/tiny_model.h"
#include "tests/support/test_data.h"

namespace circumplex::testing {

inline std::string ServerTool() { return BinaryDir() + "/server/circumplex-server"; }
inline std::string ClientTool() { return BinaryDir() + "/client/circumplex"; }
inline std::string SampleClip() { return SourceDir() + "/samples/131_01.bvh"; }

inline bool FileExists(const std::string& path) { return access(path.c_str(), R_OK) == 0; }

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

class ServerProcess final {
 public:
  // Starts the server with `flags` (e.g. "--workers 2") on port 0 and waits
  // up to 60 s for it to say where it listens. Null on failure, with the
  // reason (and the server's log) in *error.
  static std::unique_ptr<ServerProcess> Start(const std::vector<std::string>& flags,
                                              std::string* error) {
    auto server = std::unique_ptr<ServerProcess>(new ServerProcess());
    server->log_path_ = ::testing::TempDir() + "/circumplex-server-" +
                        std::to_string(getpid()) + "-" + std::to_string(Counter()++) + ".log";
    int out[2];
    if (pipe(out) != 0) {
      *error = "pipe failed";
      return nullptr;
    }
    std::vector<std::string> args = {ServerTool(), "--listen", "127.0.0.1:0", "--bundle",
                                      TestBundlePath()};
    args.insert(args.end(), flags.begin(), flags.end());
    const pid_t pid = fork();
    if (pid == 0) {
      dup2(out[1], STDOUT_FILENO);
      const int log = open(server->log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (log >= 0) dup2(log, STDERR_FILENO);
      close(out[0]);
      std::vector<char*> argv;
      for (std::string& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(out[1]);
    server->pid_ = pid;
    server->stdout_fd_ = out[0];
    std::string seen;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (seen.find('\n') == std::string::npos) {
      pollfd p{out[0], POLLIN, 0};
      const int left_ms = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                               give_up - std::chrono::steady_clock::now())
                                               .count());
      if (left_ms <= 0 || poll(&p, 1, left_ms) <= 0) break;
      char buf[256];
      const ssize_t n = read(out[0], buf, sizeof(buf));
      if (n <= 0) break;
      seen.append(buf, static_cast<size_t>(n));
    }
    const std::string prefix = "listening on ";
    const size_t at = seen.find(prefix);
    const size_t colon = seen.rfind(':', seen.find('\n'));
    if (at == std::string::npos || colon == std::string::npos) {
      *error = "circumplex-server did not start (" + ServerTool() + "): stdout '" + seen +
               "', log:\n" + server->Log();
      return nullptr;
    }
    server->port_ = std::atoi(seen.c_str() + colon + 1);
    return server;
  }

  ~ServerProcess() { Stop(); }

  int port() const { return port_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  std::string Log() const {
    std::ifstream in(log_path_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  // SIGTERM, then wait; returns the exit status (0 on a clean shutdown).
  int Stop() {
    if (pid_ <= 0) return exit_status_;
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
    exit_status_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    pid_ = -1;
    if (stdout_fd_ >= 0) close(stdout_fd_);
    stdout_fd_ = -1;
    return exit_status_;
  }

 private:
  ServerProcess() = default;
  static int& Counter() {
    static int n = 0;
    return n;
  }

  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  int port_ = 0;
  int exit_status_ = -1;
  std::string log_path_;
};

// A port with nothing listening: bound, then released (the kernel does not
// hand it out again at once).
inline int UnusedPort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
  socklen_t len = sizeof(addr);
  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  close(fd);
  return ntohs(addr.sin_port);
}

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_CLIENT_SERVER_PROCESS_H_
