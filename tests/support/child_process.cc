#include "tests/support/child_process.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "tests/support/test_data.h"

namespace circumplex::testing {
namespace {

sockaddr_in Loopback(int port) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<uint16_t>(port));
  return addr;
}

int MillisecondsLeft(std::chrono::steady_clock::time_point deadline) {
  return static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(
                              deadline - std::chrono::steady_clock::now())
                              .count());
}

}  // namespace

std::string ServerTool() { return BinaryDir() + "/server/circumplex-server"; }
std::string ClientTool() { return BinaryDir() + "/client/circumplex"; }

bool FileExists(const std::string& path) { return access(path.c_str(), R_OK) == 0; }

std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteWholeFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

std::string UniqueTempPath(const std::string& stem) {
  static int counter = 0;
  return ::testing::TempDir() + "/" + stem + "_" + std::to_string(getpid()) + "_" +
         std::to_string(counter++);
}

std::string MakeTempDir(const std::string& stem) {
  const std::string dir = UniqueTempPath(stem);
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
  std::filesystem::create_directories(dir, ignored);
  return dir;
}

int CountLines(const std::string& text, const std::vector<std::string>& needles) {
  std::istringstream in(text);
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    bool all = true;
    for (const std::string& needle : needles) all = all && line.find(needle) != std::string::npos;
    n += all ? 1 : 0;
  }
  return n;
}

int CountNewlines(const std::string& text) {
  int n = 0;
  for (const char c : text) n += c == '\n';
  return n;
}

int UnusedPort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr = Loopback(0);
  bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
  socklen_t len = sizeof(addr);
  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  close(fd);
  return ntohs(addr.sin_port);
}

int ConnectLoopback(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  const sockaddr_in addr = Loopback(port);
  if (connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

bool WaitForPort(int port, std::chrono::milliseconds timeout) {
  const auto give_up = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < give_up) {
    const int fd = ConnectLoopback(port);
    if (fd >= 0) {
      close(fd);
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

std::unique_ptr<ChildProcess> ChildProcess::Start(std::vector<std::string> argv,
                                                  const std::string& stderr_path,
                                                  std::string* error,
                                                  const std::vector<std::string>& env) {
  int out[2];
  if (pipe(out) != 0) {
    *error = "pipe failed";
    return nullptr;
  }
  const pid_t pid = fork();
  if (pid < 0) {
    close(out[0]);
    close(out[1]);
    *error = "fork failed";
    return nullptr;
  }
  if (pid == 0) {
    dup2(out[1], STDOUT_FILENO);
    const int log = open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (log >= 0) dup2(log, STDERR_FILENO);
    close(out[0]);
    close(out[1]);
    for (const std::string& e : env) putenv(strdup(e.c_str()));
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

ChildProcess::~ChildProcess() {
  if (pid_ > 0) Kill(SIGKILL);
  if (stdout_fd_ >= 0) close(stdout_fd_);
}

bool ChildProcess::NextLine(std::chrono::steady_clock::time_point deadline, std::string* line) {
  for (;;) {
    const size_t eol = stdout_.find('\n');
    if (eol != std::string::npos) {
      *line = stdout_.substr(0, eol);
      stdout_.erase(0, eol + 1);
      return true;
    }
    const int left = MillisecondsLeft(deadline);
    pollfd p{stdout_fd_, POLLIN, 0};
    ssize_t n = 0;
    char buf[512];
    if (left > 0 && poll(&p, 1, left) > 0) n = read(stdout_fd_, buf, sizeof(buf));
    if (n <= 0) {
      *line = std::move(stdout_);
      stdout_.clear();
      return false;
    }
    stdout_.append(buf, static_cast<size_t>(n));
  }
}

std::string ChildProcess::ReadLine(std::chrono::milliseconds timeout) {
  std::string line;
  NextLine(std::chrono::steady_clock::now() + timeout, &line);
  return line;
}

std::string ChildProcess::WaitForLine(const std::string& needle,
                                      std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (std::string line; NextLine(deadline, &line);) {
    if (line.find(needle) != std::string::npos) return line;
  }
  return "";
}

bool ChildProcess::Running() {
  if (pid_ <= 0) return false;
  int status = 0;
  if (waitpid(pid_, &status, WNOHANG) == pid_) {
    Reaped(status);
    return false;
  }
  return true;
}

void ChildProcess::Signal(int signal) const {
  if (pid_ > 0) kill(pid_, signal);
}

int ChildProcess::WaitExit(std::chrono::milliseconds timeout) {
  const auto give_up = std::chrono::steady_clock::now() + timeout;
  while (pid_ > 0) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      Reaped(status);
      return exit_code_;
    }
    if (std::chrono::steady_clock::now() > give_up) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return -1;
}

int ChildProcess::Kill(int signal) {
  if (pid_ > 0) {
    kill(pid_, signal);
    int status = 0;
    waitpid(pid_, &status, 0);
    Reaped(status);
  }
  return exit_code_;
}

long ChildProcess::ResidentKiB() const {
  std::ifstream in("/proc/" + std::to_string(pid_) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  }
  return -1;
}

void ChildProcess::Reaped(int status) {
  killed_by_signal_ = !WIFEXITED(status);
  exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  pid_ = -1;
}

int ListeningPort(const std::string& line) {
  if (line.find("listening on ") == std::string::npos) return 0;
  const size_t colon = line.rfind(':');
  if (colon == std::string::npos) return 0;
  const int port = std::atoi(line.c_str() + colon + 1);
  return port > 0 ? port : 0;
}

std::unique_ptr<ChildProcess> StartServerBinary(const std::vector<std::string>& args,
                                                const std::string& log_path,
                                                std::chrono::milliseconds timeout, int* port,
                                                std::string* error,
                                                const std::vector<std::string>& env) {
  std::vector<std::string> argv = {ServerTool(), "--listen", "127.0.0.1:0"};
  argv.insert(argv.end(), args.begin(), args.end());
  auto server = ChildProcess::Start(argv, log_path, error, env);
  if (server == nullptr) return nullptr;
  // Its first line on stdout, once serving.
  const std::string line = server->ReadLine(timeout);
  *port = ListeningPort(line);
  if (*port == 0) {
    *error = "circumplex-server did not start (" + ServerTool() + "): stdout '" + line +
             "', log:\n" + server->Stderr();
    return nullptr;
  }
  return server;
}

}  // namespace circumplex::testing
