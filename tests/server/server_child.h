// The built circumplex-server as a child process, for tests that need the
// real binary (signals, exit codes, flags): started on 127.0.0.1 port 0 with
// the caller's flags and environment (no bundle of its own), the gRPC port
// (and the metrics port, with --metrics-port) read from its stdout, its
// stderr kept in a file. Also: HTTP GET over a raw socket (for /metrics) and
// openssl-made certificates. Processes, files, temp dirs and the tools'
// paths: tests/support/child_process.h.
#ifndef CIRCUMPLEX_TESTS_SERVER_SERVER_CHILD_H_
#define CIRCUMPLEX_TESTS_SERVER_SERVER_CHILD_H_

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/child_process.h"
#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex::testing {

class ServerChild final {
 public:
  // Null (with the reason in *error) when the binary does not say where it
  // listens within 60 s (or, with --metrics-port, its metrics port 10 s on).
  static std::unique_ptr<ServerChild> Start(const std::vector<std::string>& flags,
                                            const std::vector<std::string>& env,
                                            std::string* error) {
    std::unique_ptr<ServerChild> child(new ServerChild());
    child->process_ = StartServerBinary(flags, UniqueTempPath("server_child") + ".log",
                                        std::chrono::seconds(60), &child->port_, error, env);
    if (child->process_ == nullptr) return nullptr;
    for (const std::string& f : flags) {
      if (f == "--metrics-port") {
        const std::string metrics = child->process_->ReadLine(std::chrono::seconds(10));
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

  pid_t pid() const { return process_->pid(); }
  int port() const { return port_; }
  int metrics_port() const { return metrics_port_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  std::string Log() const { return process_->Stderr(); }
  void Signal(int sig) const { process_->Signal(sig); }
  // Waits up to `limit` for the process to exit; its exit code, 128 + signal
  // when killed, or -1 when it is still running.
  int WaitExit(std::chrono::milliseconds limit) { return process_->WaitExit(limit); }

 private:
  ServerChild() = default;

  std::unique_ptr<ChildProcess> process_;  // SIGKILLed when still running at the end
  int port_ = 0;
  int metrics_port_ = 0;
};

// GET http://127.0.0.1:port/path over a plain socket; the body, or "" with
// *status_line set to what went wrong.
inline std::string HttpGet(int port, const std::string& path, std::string* status_line) {
  const int fd = ConnectLoopback(port);
  if (fd < 0) {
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
  const auto r = RunCommand("(cd '" + dir +
                            "' && openssl req -x509 -newkey rsa:2048 -nodes -days 2 "
                            "-subj '/CN=" +
                            ca + "' -keyout " + ca + ".key -out " + ca + ".crt)");
  return r.exit_code == 0 ? "" : r.out;
}

inline std::string MakeLeaf(const std::string& dir, const std::string& ca, const std::string& name,
                            bool server) {
  const std::string ext = name + ".ext";
  WriteWholeFile(dir + "/" + ext, server ? "subjectAltName=IP:127.0.0.1,DNS:localhost\n"
                                           "extendedKeyUsage=serverAuth\n"
                                         : "extendedKeyUsage=clientAuth\n");
  const auto r =
      RunCommand("(cd '" + dir + "' && openssl req -newkey rsa:2048 -nodes -subj '/CN=" + name +
                 "' -keyout " + name + ".key -out " + name + ".csr && openssl x509 -req -in " +
                 name + ".csr -CA " + ca + ".crt -CAkey " + ca +
                 ".key -CAcreateserial -days 2 -extfile " + ext + " -out " + name + ".crt)");
  return r.exit_code == 0 ? "" : r.out;
}

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_SERVER_SERVER_CHILD_H_
