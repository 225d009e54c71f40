// Fault: the client dies mid-stream (SIGKILL of a `circumplex stylize` of a
// long clip: no goodbye, the kernel just closes the connection). The server
// must notice (the call ends CANCELLED in its request log), free the worker
// and keep serving: with a single engine worker, the next calls would queue
// behind a job that never stops.
//
// The client runs on a pseudo-terminal so it draws its progress bar, which
// is driven by the server's Progress messages: the test kills it when the
// bar says the server is at a given point of the job, not after a guessed
// delay.
#include <gtest/gtest.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "tests/client/server_process.h"
#include "tests/support/child_process.h"
#include "tests/support/run_command.h"

namespace circumplex {
namespace {

using Clock = std::chrono::steady_clock;
using testing::ChildProcess;

// The sample clip with its motion repeated `times` over (a long clip,
// without needing the shared data): the same HIERARCHY, Frames: N * times.
std::string LongClip(int times) {
  const std::string text = testing::ReadWholeFile(testing::SampleClip());
  const size_t frames_at = text.find("Frames:");
  const size_t frames_eol = text.find('\n', frames_at);
  const size_t time_eol = text.find('\n', frames_eol + 1);  // "Frame Time: ..."
  EXPECT_NE(frames_at, std::string::npos);
  const int frames = std::atoi(text.c_str() + frames_at + 7);
  std::string motion = text.substr(time_eol + 1);
  if (!motion.empty() && motion.back() != '\n') motion += '\n';
  std::string out = text.substr(0, frames_at) + "Frames: " + std::to_string(frames * times) +
                    text.substr(frames_eol, time_eol + 1 - frames_eol);
  for (int i = 0; i < times; ++i) out += motion;
  const std::string path = ::testing::TempDir() + "/long_clip_x" + std::to_string(times) + ".bvh";
  std::ofstream(path) << out;
  return path;
}

// `circumplex ARGS...` on a pseudo-terminal (stdout and stderr).
class PtyClient {
 public:
  explicit PtyClient(const std::vector<std::string>& args) {
    std::vector<std::string> argv = {testing::ClientTool()};
    argv.insert(argv.end(), args.begin(), args.end());
    pid_ = forkpty(&master_, nullptr, nullptr, nullptr);
    if (pid_ == 0) {
      std::vector<char*> a;
      for (std::string& s : argv) a.push_back(s.data());
      a.push_back(nullptr);
      execv(a[0], a.data());
      _exit(127);
    }
  }
  ~PtyClient() {
    if (pid_ > 0) Kill();
    if (master_ >= 0) close(master_);
  }
  bool started() const { return pid_ > 0; }
  const std::string& output() const { return output_; }

  // Reads the terminal until the progress bar shows at least `percent`
  // ("[####....]  45%"); false when the client exits or `timeout` passes.
  bool WaitForProgress(int percent, std::chrono::seconds timeout) {
    const auto give_up = Clock::now() + timeout;
    while (Clock::now() < give_up) {
      pollfd p{master_, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      char buf[1024];
      const ssize_t n = read(master_, buf, sizeof(buf));
      if (n <= 0) return false;  // the client closed its terminal: it ended
      output_.append(buf, static_cast<size_t>(n));
      // The latest percentage drawn: the digits before the last '%'.
      const size_t pct = output_.rfind('%');
      if (pct == std::string::npos) continue;
      size_t digits = pct;
      while (digits > 0 && std::isdigit(static_cast<unsigned char>(output_[digits - 1]))) --digits;
      if (digits < pct && std::atoi(output_.c_str() + digits) >= percent) return true;
    }
    return false;
  }

  int Kill() {
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : WEXITSTATUS(status);
  }

 private:
  pid_t pid_ = -1;
  int master_ = -1;
  std::string output_;
};

int Cancelled(const ChildProcess& server) {
  return testing::CountLines(server.Stderr(), {"method=Stylize", "status=CANCELLED"});
}

TEST(ClientKilledMidStream, ServerEndsTheCallAndKeepsServing) {
  std::string error;
  int port = 0;
  const std::string log = ::testing::TempDir() + "/killed-client-server.log";
  auto server = testing::StartServerProcess({"--workers", "1"}, log, std::chrono::seconds(120),
                                            &port, &error);
  ASSERT_NE(server, nullptr) << error;
  const std::string address = "127.0.0.1:" + std::to_string(port);
  const std::string clip = LongClip(12);  // ~12k frames: seconds of engine work

  // Killed as soon as the engine reports its first progress, and when it is
  // halfway through the job.
  int kills = 0;
  for (const int percent : {0, 50}) {
    SCOPED_TRACE("client killed at " + std::to_string(percent) + "% progress");
    PtyClient client({"stylize", clip, "--to", "happy", "-o", ::testing::TempDir() + "/killed.bvh",
                      "--server", address});
    ASSERT_TRUE(client.started());
    ASSERT_TRUE(client.WaitForProgress(percent, std::chrono::seconds(120)))
        << "no progress bar at " << percent << "% before the client ended:\n"
        << client.output() << "\nserver log:\n"
        << server->Stderr();
    EXPECT_EQ(client.Kill(), 128 + SIGKILL);
    ++kills;

    // The server sees the connection go and ends the call (generous bound:
    // the engine polls its cancel flag every iteration).
    const auto give_up = Clock::now() + std::chrono::seconds(60);
    while (Cancelled(*server) < kills && Clock::now() < give_up) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    EXPECT_EQ(Cancelled(*server), kills) << server->Stderr();
    ASSERT_TRUE(server->Running()) << server->Stderr();

    // And serves the next caller on the (only) worker.
    const auto analyze = testing::RunCommand(testing::ClientTool() + " analyze " +
                                             testing::SampleClip() + " --server " + address);
    EXPECT_EQ(analyze.exit_code, 0) << analyze.out;
    EXPECT_NE(analyze.out.find("emotion    valence"), std::string::npos) << analyze.out;
  }
  const auto stylize = testing::RunCommand(
      testing::ClientTool() + " stylize " + testing::SampleClip() + " --to happy -o " +
      ::testing::TempDir() + "/after-kill.bvh --server " + address);
  EXPECT_EQ(stylize.exit_code, 0) << stylize.out;
  const auto health = testing::RunCommand(testing::ClientTool() + " health --server " + address);
  EXPECT_EQ(health.exit_code, 0) << health.out;
  EXPECT_EQ(testing::CountLines(server->Stderr(), {"method=Stylize", "status=OK"}), 1);
  EXPECT_EQ(server->Kill(SIGTERM), 0) << server->Stderr();
}

}  // namespace
}  // namespace circumplex
