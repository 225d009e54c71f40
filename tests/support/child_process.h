// Child processes for the tests that run the built binaries (the
// circumplex-server, the `circumplex` client, nginx...): started with
// fork/execv, stdout to a pipe the test reads lines from, stderr to a file
// it can show or count lines in; waited for with a timeout, signalled,
// killed (SIGKILL when the test lets go of one still running).
//
// Also what those tests share around them: the built tools' paths, whole
// files, unique temporary paths, loopback ports (a free one, waiting for
// one to accept), line counts of captured output, and the one way a
// circumplex-server child is started on port 0 and its port read from the
// "listening on HOST:PORT" line it prints once serving.
//
// The layers over this: tests/server/server_child.h (a server without the
// test bundle, its metrics port, HTTP, certificates) and
// tests/client/server_process.h (the server with the test bundle, stopped
// politely; a suite fixture sharing one).
#ifndef CIRCUMPLEX_TESTS_SUPPORT_CHILD_PROCESS_H_
#define CIRCUMPLEX_TESTS_SUPPORT_CHILD_PROCESS_H_

#include <sys/types.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

namespace circumplex::testing {

// The built gRPC server and client (circumplex-offline: OfflineTool() in
// tests/support/run_command.h).
std::string ServerTool();
std::string ClientTool();

// True when `path` exists and is readable.
bool FileExists(const std::string& path);
std::string ReadWholeFile(const std::string& path);  // "" when unreadable
void WriteWholeFile(const std::string& path, const std::string& bytes);

// TempDir()/STEM_PID_N, N counting up in this process: a path no other test
// (nor an earlier call) uses. Nothing is created.
std::string UniqueTempPath(const std::string& stem);
// A fresh, empty directory at UniqueTempPath(stem).
std::string MakeTempDir(const std::string& stem);

// How many lines of `text` contain every one of `needles`.
int CountLines(const std::string& text, const std::vector<std::string>& needles);
// How many '\n' `text` holds ("one line of output" is 1).
int CountNewlines(const std::string& text);

// A loopback port with nothing listening: bound, then released (the kernel
// does not hand it out again at once).
int UnusedPort();
// A socket connected to 127.0.0.1:port, or -1.
int ConnectLoopback(int port);
// Waits until something accepts TCP connections on 127.0.0.1:port.
bool WaitForPort(int port, std::chrono::milliseconds timeout);

class ChildProcess final {
 public:
  // Starts argv[0] (a path: execv, no PATH search) with `env` entries
  // ("NAME=value") added to this process's environment, stdout to a pipe
  // (ReadLine, WaitForLine) and stderr to `stderr_path`. Null (with
  // *error) when pipe or fork fails; a program that cannot be run exits 127.
  static std::unique_ptr<ChildProcess> Start(std::vector<std::string> argv,
                                             const std::string& stderr_path, std::string* error,
                                             const std::vector<std::string>& env = {});
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  // SIGKILLs and reaps the child if it still runs.
  ~ChildProcess();

  pid_t pid() const { return pid_; }
  const std::string& stderr_path() const { return stderr_path_; }
  std::string Stderr() const { return ReadWholeFile(stderr_path_); }

  // The next line of stdout (without its '\n'). When `timeout` passes or
  // the child closes stdout first: what arrived of the line (often "").
  std::string ReadLine(std::chrono::milliseconds timeout);
  // Reads stdout until a whole line containing `needle` arrives (returned;
  // the lines before it are dropped) or `timeout` passes / the child closes
  // stdout ("").
  std::string WaitForLine(const std::string& needle, std::chrono::milliseconds timeout);

  // True while the process has not exited (reaps it when it has).
  bool Running();
  // Sends `signal`; does not wait.
  void Signal(int signal) const;
  // Waits up to `timeout` for the exit: its exit code, 128 + the signal
  // number that ended it, or -1 when it still runs (or was reaped before).
  int WaitExit(std::chrono::milliseconds timeout);
  // Sends `signal` and waits for the exit however long it takes: the exit
  // code, or 128 + the signal number that ended it (the last exit code when
  // already reaped).
  int Kill(int signal);
  // Whether a signal ended the reaped child (its code is then 128 + it).
  bool killed_by_signal() const { return killed_by_signal_; }

  // VmRSS from /proc/PID/status, KiB (-1 when unreadable).
  long ResidentKiB() const;

 private:
  ChildProcess() = default;
  // Fills `line` with the next whole line of stdout by `deadline`; false on
  // timeout or end of stdout (`line` then holds the rest, consumed).
  bool NextLine(std::chrono::steady_clock::time_point deadline, std::string* line);
  void Reaped(int status);

  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  int exit_code_ = -1;
  bool killed_by_signal_ = false;
  std::string stdout_;  // read, not yet returned
  std::string stderr_path_;
};

// The port of a "listening on HOST:PORT" line (what circumplex-server
// prints on stdout once serving), or 0 when `line` is not one.
int ListeningPort(const std::string& line);

// ServerTool() --listen 127.0.0.1:0 ARGS... (env added as for
// ChildProcess::Start, stderr to `log_path`), waited for up to `timeout` to
// say where it listens: *port. Null on failure, with the reason, what it
// printed and its log in *error.
std::unique_ptr<ChildProcess> StartServerBinary(const std::vector<std::string>& args,
                                                const std::string& log_path,
                                                std::chrono::milliseconds timeout, int* port,
                                                std::string* error,
                                                const std::vector<std::string>& env = {});

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_SUPPORT_CHILD_PROCESS_H_
