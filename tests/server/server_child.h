// The built circumplex-server as a child process, for tests that need the
// real binary (signals, exit codes, flags): started on 127.0.0.1 port 0 with
// the caller's flags and environment, the gRPC port (and the metrics port,
// with --metrics-port) read from its stdout, its stderr kept in a file.
// Also: HTTP GET over a raw socket (for /metrics), the `circumplex` client
// binary, and openssl-made certificates.
#ifndef CIRCUMPLEX_TESTS_SERVER_SERVER_CHILD_H_
#define CIRCUMPLEX_TESTS_SERVER_SERVER_CHILD_H_

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex::testing {

inline std::string ServerBinaryPath() { return BinaryDir() + "/server/circumplex-server"; }
inline std::string ClientBinaryPath() { return BinaryDir() + "/client/circumplex"; }

inline bool PathExists(const std::string& path) { return access(path.c_str(), F_OK) == 0; }

inline std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void WriteWholeFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

// A fresh directory under the test temp dir.
inline std::string MakeTempDir(const std::string& stem) {
  static int counter = 0;
  const std::string dir = ::testing::TempDir() + "/" + stem + "_" + std::to_string(getpid()) +
                          "_" + std::to_string(counter++);
  RunCommand("rm -rf '" + dir + "' && mkdir -p '" + dir + "'");
  return dir;
}

class ServerChild final {
 public:
  // Null (with the reason in *error) when the binary does not say where it
  // listens within 60 s.
  static std::unique_ptr<ServerChild> Start(const std::vector<std::string>& flags,
                                            const std::vector<std::string>& env,
                                            std::string* error) {
    std::unique_ptr<ServerChild> child(new ServerChild());
    static int counter = 0;
    child->log_path_ = ::testing::TempDir() + "/server_child_" + std::to_string(getpid()) + "_" +
                       std::to_string(counter++) + ".log";
    int out[2];
    if (pipe(out) != 0) {
      *error = "pipe failed";
      return nullptr;
    }
    std::vector<std::string> args = {ServerBinaryPath(), "--listen", "127.0.0.1:0"};
    args.insert(args.end(), flags.begin(), flags.end());
    const pid_t pid = fork();
    if (pid == 0) {
      dup2(out[1], STDOUT_FILENO);
      const int log = open(child->log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (log >= 0) dup2(log, STDERR_FILENO);
      close(out[0]);
      close(out[1]);
      for (const std::string& e : env) putenv(strdup(e.c_str()));
      std::vector<char*> argv;
      for (std::string& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(out[1]);
    child->pid_ = pid;
    child->stdout_fd_ = out[0];
    const std::string line = child->ReadLine(std::chrono::seconds(60));
    if (std::sscanf(line.c_str(), "listening on 127.0.0.1:%d", &child->port_) != 1) {
      *error = "circumplex-server did not start: stdout '" + line + "', log:\n" + child->Log();
      return nullptr;
    }
    for (const std::string& f : flags) {
      if (f == "--metrics-port") {
        const std::string metrics = child->ReadLine(std::chrono::seconds(10));
        char host[64];
        if (std::sscanf(metrics.c_str(), "metrics on %63[^:]:%d", host, &child->metrics_port_) !=
            2) {
          *error = "no metrics line: '" + metrics + "'";
          return nullptr;
        }
      }
    }
    return child;
  }

  ~ServerChild() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (stdout_fd_ >= 0) close(stdout_fd_);
  }

  pid_t pid() const { return pid_; }
  int port() const { return port_; }
  int metrics_port() const { return metrics_port_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  std::string Log() const { return ReadWholeFile(log_path_); }
  void Signal(int sig) const { kill(pid_, sig); }

  // Waits up to `limit` for the process to exit; its exit code, 128 + signal
  // when killed, or -1 when it is still running.
  int WaitExit(std::chrono::milliseconds limit) {
    const auto give_up = std::chrono::steady_clock::now() + limit;
    while (pid_ > 0) {
      int status = 0;
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      if (std::chrono::steady_clock::now() > give_up) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -1;
  }

 private:
  ServerChild() = default;

  std::string ReadLine(std::chrono::milliseconds limit) {
    std::string line;
    const auto give_up = std::chrono::steady_clock::now() + limit;
    for (;;) {
      const int left = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                            give_up - std::chrono::steady_clock::now())
                                            .count());
      pollfd p{stdout_fd_, POLLIN, 0};
      if (left <= 0 || poll(&p, 1, left) <= 0) return line;
      char c;
      if (read(stdout_fd_, &c, 1) != 1 || c == '\n') return line;
      line += c;
    }
  }

  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  int port_ = 0;
  int metrics_port_ = 0;
  std::string log_path_;
};

// GET http://127.0.0.1:port/path over a plain socket; the body, or "" with
// *status_line set to what went wrong.
inline std::string HttpGet(int port, const std::string& path, std::string* status_line) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<uint16_t>(port));
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    close(fd);
    *status_line = "connect failed";
    return "";
  }
  const std::string request =
      "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
  if (send(fd, request.data(), request.size(), 0) != static_cast<ssize_t>(request.size())) {
    close(fd);
    *status_line = "send failed";
    return "";
  }
  std::string response;
  char buf[4096];
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 10'000) <= 0) break;
    const ssize_t n = recv(fd, buf, sizeof(buf), 0);
    if (n <= 0) break;
    response.append(buf, static_cast<size_t>(n));
  }
  close(fd);
  *status_line = response.substr(0, response.find("\r\n"));
  const size_t body = response.find("\r\n\r\n");
  return body == std::string::npos ? "" : response.substr(body + 4);
}

// The value of the first exposition sample whose line starts with `prefix`
// (metric name and labels, e.g. `circumplex_requests_total{method="X",`),
// or -1 when none does.
inline double MetricValue(const std::string& exposition, const std::string& prefix) {
  std::istringstream in(exposition);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(prefix, 0) != 0) continue;
    const size_t space = line.rfind(' ');
    return std::stod(line.substr(space + 1));
  }
  return -1;
}

// A CA, and certificates it signs, made with the openssl CLI in `dir`:
//   <ca>.crt/.key; <name>.crt/.key for a leaf (server: SAN 127.0.0.1 and
//   localhost). Empty string on success, else openssl's output.
inline std::string MakeCa(const std::string& dir, const std::string& ca) {
  // In a subshell, so RunCommand's 2>&1 takes every command's output.
  const auto r = RunCommand("(cd '" + dir + "' && openssl req -x509 -newkey rsa:2048 -nodes -days 2 "
                            "-subj '/CN=" + ca + "' -keyout " + ca + ".key -out " + ca + ".crt)");
  return r.exit_code == 0 ? "" : r.out;
}

inline std::string MakeLeaf(const std::string& dir, const std::string& ca, const std::string& name,
                            bool server) {
  const std::string ext = name + ".ext";
  WriteWholeFile(dir + "/" + ext, server ? "subjectAltName=IP:127.0.0.1,DNS:localhost\n"
                                           "extendedKeyUsage=serverAuth\n"
                                         : "extendedKeyUsage=clientAuth\n");
  const auto r = RunCommand(
      "(cd '" + dir + "' && openssl req -newkey rsa:2048 -nodes -subj '/CN=" + name + "' -keyout " +
      name + ".key -out " + name + ".csr && openssl x509 -req -in " + name + ".csr -CA " + ca +
      ".crt -CAkey " + ca + ".key -CAcreateserial -days 2 -extfile " + ext + " -out " + name +
      ".crt)");
  return r.exit_code == 0 ? "" : r.out;
}

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_SERVER_SERVER_CHILD_H_
