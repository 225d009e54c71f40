// Child processes for the deployment tests: the servers, nginx and the
// clients the tests kill. Unlike tests/client/server_process.h (one server,
// stopped politely), these tests need the pid (SIGKILL mid-call, VmRSS from
// /proc), any program, and each child's stderr in a file they can count
// lines in.
#ifndef CIRCUMPLEX_TESTS_DEPLOY_CHILD_PROCESS_H_
#define CIRCUMPLEX_TESTS_DEPLOY_CHILD_PROCESS_H_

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
#include <thread>
#include <vector>

#include "tests/client/server_process.h"
#include "tests/support/test_data.h"

namespace circumplex::testing {

inline std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// How many lines of `text` contain every one of `needles`.
inline int CountLines(const std::string& text, const std::vector<std::string>& needles) {
  std::istringstream in(text);
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    bool all = true;
    for (const std::string& needle : needles) all = all && line.find(needle) != std::string::npos;
    n += all ? 1 : 0;
  }
  return n;
}

class ChildProcess final {
 public:
  // Starts argv[0] with stdout to a pipe (read by WaitForLine) and stderr
  // to `stderr_path`. Null (with *error) when fork fails.
  static std::unique_ptr<ChildProcess> Start(std::vector<std::string> argv,
                                             const std::string& stderr_path, std::string* error) {
    int out[2];
    if (pipe(out) != 0) {
      *error = "pipe failed";
      return nullptr;
    }
    const pid_t pid = fork();
    if (pid < 0) {
      *error = "fork failed";
      return nullptr;
    }
    if (pid == 0) {
      dup2(out[1], STDOUT_FILENO);
      const int log = open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (log >= 0) dup2(log, STDERR_FILENO);
      close(out[0]);
      std::vector<char*> args;
      for (std::string& a : argv) args.push_back(a.data());
      args.push_back(nullptr);
      execv(args[0], args.data());
      _exit(127);
    }
    close(out[1]);
    auto child = std::unique_ptr<ChildProcess>(new ChildProcess());
    child->pid_ = pid;
    child->stdout_fd_ = out[0];
    child->stderr_path_ = stderr_path;
    return child;
  }

  ~ChildProcess() {
    if (pid_ > 0) Kill(SIGKILL);
    if (stdout_fd_ >= 0) close(stdout_fd_);
  }

  pid_t pid() const { return pid_; }
  std::string Stderr() const { return ReadWholeFile(stderr_path_); }

  // Reads stdout until a whole line containing `prefix` arrives (returned)
  // or `timeout` passes / the child closes stdout (empty).
  std::string WaitForLine(const std::string& prefix, std::chrono::milliseconds timeout) {
    const auto give_up = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      for (size_t eol; (eol = stdout_.find('\n')) != std::string::npos;) {
        const std::string line = stdout_.substr(0, eol);
        stdout_.erase(0, eol + 1);
        if (line.find(prefix) != std::string::npos) return line;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          give_up - std::chrono::steady_clock::now());
      pollfd p{stdout_fd_, POLLIN, 0};
      if (left.count() <= 0 || poll(&p, 1, static_cast<int>(left.count())) <= 0) return "";
      char buf[512];
      const ssize_t n = read(stdout_fd_, buf, sizeof(buf));
      if (n <= 0) return "";
      stdout_.append(buf, static_cast<size_t>(n));
    }
  }

  // True while the process has not exited (reaps it when it has).
  bool Running() {
    if (pid_ <= 0) return false;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      Reaped(status);
      return false;
    }
    return true;
  }

  // Sends `signal` and waits for the exit. Returns the exit code, or
  // 128 + the signal number that ended it.
  int Kill(int signal) {
    if (pid_ > 0) {
      kill(pid_, signal);
      int status = 0;
      waitpid(pid_, &status, 0);
      Reaped(status);
    }
    return exit_code_;
  }

  // VmRSS from /proc/PID/status, KiB (-1 when unreadable).
  long ResidentKiB() const {
    std::ifstream in("/proc/" + std::to_string(pid_) + "/status");
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
    }
    return -1;
  }

 private:
  ChildProcess() = default;
  void Reaped(int status) {
    exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    pid_ = -1;
  }

  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  int exit_code_ = -1;
  std::string stdout_;
  std::string stderr_path_;
};

// A circumplex-server on 127.0.0.1 port 0 with the test bundle and `flags`;
// *port is where it listens. Null, with the reason and its log, on failure.
inline std::unique_ptr<ChildProcess> StartServer(const std::vector<std::string>& flags,
                                                 const std::string& log_path, int* port,
                                                 std::string* error) {
  std::vector<std::string> argv = {ServerTool(), "--listen", "127.0.0.1:0", "--bundle",
                                   TestBundlePath()};
  argv.insert(argv.end(), flags.begin(), flags.end());
  auto server = ChildProcess::Start(argv, log_path, error);
  if (server == nullptr) return nullptr;
  const std::string line = server->WaitForLine("listening on ", std::chrono::seconds(120));
  const size_t colon = line.rfind(':');
  if (colon == std::string::npos) {
    *error = "circumplex-server did not start; log:\n" + server->Stderr();
    return nullptr;
  }
  *port = std::atoi(line.c_str() + colon + 1);
  return server;
}

// Waits until something accepts TCP connections on 127.0.0.1:port.
inline bool WaitForPort(int port, std::chrono::milliseconds timeout) {
  const auto give_up = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < give_up) {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = htons(static_cast<uint16_t>(port));
    const bool ok = connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0;
    close(fd);
    if (ok) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_DEPLOY_CHILD_PROCESS_H_
