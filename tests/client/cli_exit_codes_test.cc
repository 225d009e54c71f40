// The exit codes of `circumplex` (client/common/exit_codes.h), as scripts
// rely on them: 0 ok, 1 bad input or a call that failed for good, 2 usage,
// 75 (EX_TEMPFAIL) try again later. The built binary is run for each kind
// of outcome a test can cause (a real server on a loopback port for the
// successful and refused calls); the codes no test server can be made to
// send (RESOURCE_EXHAUSTED on demand, INTERNAL, ...) go through
// ReportRpcError, the function every command reports a failed call with.
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "client/cli/commands.h"
#include "client/cli/connection.h"
#include "tests/client/server_process.h"
#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::ClientTool;
using testing::RunCommand;
using testing::SampleClip;

constexpr int kUsage = 2;
constexpr int kTempFail = 75;

// Each code, and the exit code and the words of the one line it must give.
struct CodeCase {
  grpc::StatusCode code;
  int exit_code;
  const char* says;
};

TEST(CliExitCodes, EachRpcCodeIsRetryableOrPermanent) {
  const std::vector<CodeCase> cases = {
      {grpc::StatusCode::UNAVAILABLE, kTempFail, "cannot reach the circumplex server"},
      {grpc::StatusCode::RESOURCE_EXHAUSTED, kTempFail,
       "the server is busy: Stylize: RESOURCE_EXHAUSTED: queue full (try again later)"},
      {grpc::StatusCode::DEADLINE_EXCEEDED, kTempFail, "no answer within the 2.5 s deadline"},
      {grpc::StatusCode::INTERNAL, 1, "Stylize failed (INTERNAL: queue full)"},
      {grpc::StatusCode::UNKNOWN, 1, "Stylize failed (UNKNOWN: "},
      {grpc::StatusCode::DATA_LOSS, 1, "Stylize failed (DATA_LOSS: "},
      {grpc::StatusCode::UNIMPLEMENTED, 1, "Stylize failed (UNIMPLEMENTED: "},
      {grpc::StatusCode::OUT_OF_RANGE, 1, "the server refused Stylize: OUT_OF_RANGE: "},
      {grpc::StatusCode::INVALID_ARGUMENT, 1, "the server refused Stylize: INVALID_ARGUMENT: "},
      {grpc::StatusCode::FAILED_PRECONDITION, 1, "FAILED_PRECONDITION"},
      {grpc::StatusCode::UNAUTHENTICATED, 1, "--token-file"},
      {grpc::StatusCode::PERMISSION_DENIED, 1, "PERMISSION_DENIED"},
      {grpc::StatusCode::CANCELLED, 1, "CANCELLED"},
      {grpc::StatusCode::NOT_FOUND, 1, "NOT_FOUND"},
      {grpc::StatusCode::ABORTED, 1, "ABORTED"},
  };
  cli::ConnectionFlags flags;
  flags.server = "127.0.0.1:1";
  for (const CodeCase& c : cases) {
    SCOPED_TRACE(cli::GrpcCodeName(c.code));
    ::testing::internal::CaptureStderr();
    const int exit_code =
        cli::ReportRpcError("Stylize", grpc::Status(c.code, "queue full"), nullptr, flags, 2.5);
    const std::string line = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(exit_code, c.exit_code) << line;
    EXPECT_EQ(cli::RpcExitCode(c.code), c.exit_code);
    EXPECT_EQ(line.rfind("error: ", 0), 0u) << line;
    EXPECT_NE(line.find(c.says), std::string::npos) << line;
    EXPECT_EQ(testing::CountNewlines(line), 1) << line;
  }
  EXPECT_EQ(cli::RpcExitCode(grpc::StatusCode::OK), 0);
}

// CLI11's parse errors exit 2 (not its own 105..114) with CLI11's message;
// --help and --version exit 0.
TEST(CliExitCodes, UsageErrorsExitTwoWithCli11sMessage) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "A subcommand is required"},
      {"info --no-such-flag", "The following argument was not expected: --no-such-flag"},
      {"analyze", "file is required"},
      {"stylize " + SampleClip() + " --to sad", "--output is required"},
      {"analyze " + SampleClip() + " --window-stride abc", "Could not convert: --window-stride"},
      {"bench --rpc fly " + SampleClip(), "--rpc: fly not in {analyze,stylize,info}"},
      {"info --deadline -3", "--deadline: Value -3 not in range"},
      {"stylize " + SampleClip() + " --to sad -o " + ::testing::TempDir() +
           "/never.bvh --tempo-range 0.9",
       "--tempo-range"},
  };
  for (const auto& [args, message] : cases) {
    SCOPED_TRACE(args);
    const auto r = RunCommand(ClientTool() + " " + args);
    EXPECT_EQ(r.exit_code, kUsage) << r.out;
    EXPECT_EQ(r.out.rfind(message, 0), 0u) << r.out;
    EXPECT_NE(r.out.find("Run with --help for more information."), std::string::npos) << r.out;
  }
  const auto help = RunCommand(ClientTool() + " stylize --help");
  EXPECT_EQ(help.exit_code, 0) << help.out;
  EXPECT_NE(help.out.find("Usage: "), std::string::npos) << help.out;
  const auto version = RunCommand(ClientTool() + " --version");
  EXPECT_EQ(version.exit_code, 0) << version.out;
}

// Nothing listens on the port: every command says so and exits 75.
TEST(CliExitCodes, UnreachableServerIsRetryable) {
  const std::string down = " --server 127.0.0.1:" + std::to_string(testing::UnusedPort());
  for (const std::string& args :
       {"analyze " + SampleClip(), "stylize " + SampleClip() + " --to sad -o /tmp/never.bvh",
        std::string("info"), std::string("health")}) {
    SCOPED_TRACE(args);
    const auto r = RunCommand(ClientTool() + " " + args + down);
    EXPECT_EQ(r.exit_code, kTempFail) << r.out;
    EXPECT_EQ(r.out.rfind("error: cannot reach the circumplex server at 127.0.0.1:", 0), 0u)
        << r.out;
  }
}

class CliExitCodesServed : public testing::SharedServerTest<CliExitCodesServed> {
 public:
  static std::vector<std::string> ServerFlags() { return {"--workers", "1"}; }
};

TEST_F(CliExitCodesServed, OkIsZero) {
  CIRCUMPLEX_REQUIRE_DATA();
  const std::string clip = testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_run_sad_001.bvh";
  const auto r = RunCommand(Client("analyze " + clip));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("dataset-1_run_sad_001.bvh\n  source "), std::string::npos) << r.out;
  EXPECT_EQ(RunCommand(Client("health")).exit_code, 0);
}

// The same command would fail the same way again: 1.
TEST_F(CliExitCodesServed, BadInputAndRefusalsAreOne) {
  const auto missing = RunCommand(Client("analyze /nonexistent/clip.bvh"));
  EXPECT_EQ(missing.exit_code, 1) << missing.out;
  const std::string truncated = testing::UniqueTempPath("truncated") + ".bvh";
  const std::string sample = testing::ReadFileOrDie(SampleClip());
  testing::WriteWholeFile(truncated, sample.substr(0, sample.size() / 2));
  const auto cut = RunCommand(Client("analyze " + truncated));
  EXPECT_EQ(cut.exit_code, 1) << cut.out;
  EXPECT_EQ(cut.out.rfind("error: " + truncated + ":", 0), 0u) << cut.out;
  const auto refused = RunCommand(Client("stylize " + SampleClip() + " --to jolly -o /tmp/x.bvh"));
  EXPECT_EQ(refused.exit_code, 1) << refused.out;
  EXPECT_NE(refused.out.find("INVALID_ARGUMENT"), std::string::npos) << refused.out;
}

TEST_F(CliExitCodesServed, PassedDeadlineIsRetryable) {
  const auto r = RunCommand(Client("analyze " + SampleClip() + " --deadline 0.000001"));
  EXPECT_EQ(r.exit_code, kTempFail) << r.out;
  EXPECT_NE(r.out.find("DEADLINE_EXCEEDED"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace circumplex
