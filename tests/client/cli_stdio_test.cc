// `circumplex` with "-" for its paths against a real circumplex-server
// (port 0, loopback): a real clip piped through `stylize - -o -` comes out
// on stdout as a clean BVH (the summary on stderr), byte for byte what the
// same command writes to a file; `analyze -` reads stdin; stdin errors name
// "<stdin>"; --json with -o - is a usage error.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/client/server_process.h"
#include "tests/client/stdout_bvh.h"
#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::RunCommand;

class CliStdio : public testing::SharedServerTest<CliStdio> {
 public:
  static std::vector<std::string> ServerFlags() { return {"--workers", "2"}; }

 protected:
  // `args` against the suite's server with stdin from `in`, stdout into
  // `out` and stderr into `err` (files); the exit code.
  static int RunRedirected(const std::string& args, const std::string& in, const std::string& out,
                           const std::string& err) {
    // The braces keep RunCommand's own "2>&1" off the client's stderr.
    return RunCommand("{ " + Client(args) + " < " + in + " > " + out + " 2> " + err + "; }")
        .exit_code;
  }
};

// Stdin to stdout with a real Bandai-Namco clip: --keep-tempo keeps the
// frame count, so the output must have the input's joints and frames (and
// "tired" is an edit the engine makes of this walk rather than rejecting).
TEST_F(CliStdio, StylizePipesARealClipFromStdinToStdout) {
  CIRCUMPLEX_REQUIRE_DATA();
  const std::string clip = testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_walk_happy_001.bvh";
  ASSERT_TRUE(testing::FileExists(clip)) << clip;
  const std::string out = testing::UniqueTempPath("stdio_tired") + ".bvh";
  const std::string err = out + ".err";
  const int code =
      RunRedirected("stylize - --to tired --keep-tempo --passes 1 -o -", clip, out, err);
  const std::string stderr_text = testing::ReadWholeFile(err);
  ASSERT_EQ(code, 0) << stderr_text;

  // stdout is the BVH alone: it starts with the hierarchy and parses.
  const std::string bvh = testing::ReadWholeFile(out);
  const int input_frames = testing::ExpectStdoutIsEditedCopyOf(bvh, clip);

  // The summary went to stderr and names stdin and stdout.
  EXPECT_NE(stderr_text.find("<stdin> -> tired"), std::string::npos) << stderr_text;
  EXPECT_NE(stderr_text.find("  wrote      <stdout> (" + std::to_string(input_frames) + " frames)"),
            std::string::npos)
      << stderr_text;

  // The same command with file paths writes the same bytes.
  const std::string file_out = testing::UniqueTempPath("stdio_tired_file") + ".bvh";
  const auto by_file = RunCommand(Client(
      "stylize " + clip + " --to tired --keep-tempo --passes 1 --no-progress -o " + file_out));
  ASSERT_EQ(by_file.exit_code, 0) << by_file.out;
  EXPECT_TRUE(testing::ReadWholeFile(file_out) == bvh) << "stdout differs from the file written";
}

TEST_F(CliStdio, AnalyzeReadsStdin) {
  const std::string out = testing::UniqueTempPath("stdio_analyze") + ".json";
  const std::string err = out + ".err";
  ASSERT_EQ(RunRedirected("analyze --json -", testing::SampleClip(), out, err), 0)
      << testing::ReadWholeFile(err);
  auto piped = nlohmann::json::parse(testing::ReadWholeFile(out));
  EXPECT_EQ(piped["clip_id"], "<stdin>");
  EXPECT_EQ(piped["source_frames"], 994);

  // Everything but the name equals the analysis of the file.
  const auto by_file = RunCommand(Client("analyze --json " + testing::SampleClip()));
  ASSERT_EQ(by_file.exit_code, 0) << by_file.out;
  auto file = nlohmann::json::parse(by_file.out);
  EXPECT_EQ(file["clip_id"], "131_01.bvh");
  piped.erase("clip_id");
  file.erase("clip_id");
  EXPECT_EQ(piped, file);
}

TEST_F(CliStdio, StdinErrorsNameStdin) {
  const std::string bad = testing::UniqueTempPath("stdio_bad") + ".bvh";
  testing::WriteWholeFile(bad, "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n");
  const auto parse = RunCommand(Client("analyze - < " + bad));
  EXPECT_EQ(parse.exit_code, 1) << parse.out;
  EXPECT_EQ(testing::CountNewlines(parse.out), 1) << parse.out;
  EXPECT_EQ(parse.out.rfind("error: <stdin>:4:", 0), 0u) << parse.out;

  const auto empty = RunCommand(Client("stylize - --to sad -o - < /dev/null"));
  EXPECT_EQ(empty.exit_code, 1) << empty.out;
  EXPECT_EQ(empty.out.rfind("error: <stdin>:", 0), 0u) << empty.out;
}

TEST_F(CliStdio, JsonWithBvhOnStdoutIsAUsageError) {
  const std::string out = testing::UniqueTempPath("stdio_json") + ".out";
  const std::string err = out + ".err";
  EXPECT_EQ(RunRedirected("stylize --json - --to sad -o -", testing::SampleClip(), out, err), 2);
  EXPECT_EQ(testing::ReadWholeFile(out), "") << "nothing may reach stdout";
  const std::string message = testing::ReadWholeFile(err);
  EXPECT_NE(message.find("--json: cannot go with -o -"), std::string::npos) << message;
}

}  // namespace
}  // namespace circumplex
