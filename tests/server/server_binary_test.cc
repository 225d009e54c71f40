// The real circumplex-server binary as a subprocess: port 0, the port read
// from its "listening on" line, calls through the stubs, JSON logs, env-var
// flags, a clean exit on SIGTERM, and a non-zero exit on a missing bundle.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/server/server_test_util.h"

namespace circumplex::testing {
namespace {

std::string ServerBinary() { return BinaryDir() + "/server/circumplex-server"; }

struct Child {
  pid_t pid = -1;
  int stdout_fd = -1;
  std::string stderr_path;
};

// Starts the binary with `args` and extra environment entries.
Child Spawn(const std::vector<std::string>& args, const std::vector<std::string>& env) {
  Child child;
  child.stderr_path =
      ::testing::TempDir() + "/server_binary_test_" + std::to_string(::getpid()) + "_" +
      std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()) + ".log";
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) return child;
  child.pid = fork();
  if (child.pid == 0) {
    dup2(pipe_fds[1], STDOUT_FILENO);
    const int err = open(child.stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(err, STDERR_FILENO);
    close(err);
    close(pipe_fds[0]);
    close(pipe_fds[1]);
    for (const std::string& e : env) putenv(const_cast<char*>(e.c_str()));
    std::vector<char*> argv;
    std::string binary = ServerBinary();
    argv.push_back(binary.data());
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  close(pipe_fds[1]);
  child.stdout_fd = pipe_fds[0];
  return child;
}

// Reads stdout until a full line arrives (or EOF).
std::string ReadLine(int fd) {
  std::string line;
  char c;
  while (read(fd, &c, 1) == 1) {
    if (c == '\n') break;
    line += c;
  }
  return line;
}

int WaitExit(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

TEST(ServerBinary, ServesOnPortZeroLogsJsonAndExitsCleanly) {
  CIRCUMPLEX_REQUIRE_DATA();
  const std::string bundle = ::testing::TempDir() + "/server_binary_test.bundle";
  ASSERT_TRUE(SaveBundle(*TestModel(), bundle).ok());
  Child child = Spawn({"--listen", "127.0.0.1:0", "--bundle", bundle, "--log-format", "json",
                       "--shutdown-grace-ms", "300"},
                      {"CIRCUMPLEX_WORKERS=1", "CIRCUMPLEX_QUEUE_LENGTH=3"});
  ASSERT_GT(child.pid, 0);
  const std::string line = ReadLine(child.stdout_fd);
  int port = 0;
  ASSERT_EQ(std::sscanf(line.c_str(), "listening on 127.0.0.1:%d", &port), 1) << line;
  ASSERT_GT(port, 0);

  auto stub = MakeStub(port);
  grpc::ClientContext context;
  pb::GetModelInfoResponse info;
  ASSERT_TRUE(stub->GetModelInfo(&context, pb::GetModelInfoRequest(), &info).ok());
  EXPECT_EQ(info.limits().workers(), 1);  // from the environment
  EXPECT_EQ(info.limits().queue_length(), 3);
  const RawBvh raw = LoadRaw(BandaiClip("dataset-1_bow_active_001.bvh"));
  const AnalyzeOutcome good = Analyze(*stub, AnalyzeRequestsFor(raw, 32, "bow"));
  EXPECT_TRUE(good.status.ok()) << good.status.error_message();
  auto bad = AnalyzeRequestsFor(raw, 32);
  bad[1].mutable_frames()->set_first_frame(5);
  EXPECT_EQ(Analyze(*stub, bad).status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);

  ASSERT_EQ(kill(child.pid, SIGTERM), 0);
  EXPECT_EQ(WaitExit(child.pid), 0);
  close(child.stdout_fd);

  // Every stderr line is a JSON object; one startup line, one per request.
  std::ifstream log(child.stderr_path);
  std::string entry;
  int startups = 0, requests = 0, bad_requests = 0;
  while (std::getline(log, entry)) {
    const auto j = nlohmann::json::parse(entry, nullptr, /*allow_exceptions=*/false);
    ASSERT_FALSE(j.is_discarded()) << entry;
    if (j["event"] == "startup") {
      ++startups;
      EXPECT_EQ(j["workers"], 1);
      EXPECT_EQ(j["bundle"], bundle);
    }
    if (j["event"] == "request") {
      ++requests;
      EXPECT_TRUE(j.contains("id") && j.contains("peer") && j.contains("duration_ms")) << entry;
      if (j["method"] == "AnalyzeEmotion" && j["status"] == "OK") {
        EXPECT_EQ(j["frames_in"], 128);
        EXPECT_EQ(j["clip"], "bow");
      }
      if (j["status"] == "INVALID_ARGUMENT") {
        ++bad_requests;
        EXPECT_NE(j["message"].get<std::string>().find("first_frame is 5"), std::string::npos);
        EXPECT_EQ(j["reason"], "BAD_STREAM") << entry;  // what an alert can group by
      }
    }
  }
  EXPECT_EQ(startups, 1);
  EXPECT_EQ(requests, 3);
  EXPECT_EQ(bad_requests, 1);
}

TEST(ServerBinary, MissingBundleExitsNonZeroWithTheReason) {
  Child child = Spawn({"--listen", "127.0.0.1:0", "--bundle", "/nonexistent/x.bundle"}, {});
  ASSERT_GT(child.pid, 0);
  EXPECT_EQ(ReadLine(child.stdout_fd), "");  // never listened
  EXPECT_EQ(WaitExit(child.pid), 1);
  close(child.stdout_fd);
  std::ifstream log(child.stderr_path);
  std::stringstream text;
  text << log.rdbuf();
  EXPECT_NE(text.str().find("x.bundle"), std::string::npos) << text.str();
}

TEST(ServerBinary, BadFlagValueExitsNonZero) {
  Child child = Spawn({"--log-format", "xml"}, {});
  ASSERT_GT(child.pid, 0);
  EXPECT_NE(WaitExit(child.pid), 0);
  close(child.stdout_fd);
}

}  // namespace
}  // namespace circumplex::testing
