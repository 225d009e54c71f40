// circumplex-offline with "-" for its paths: `stylize - -o -` turns a real
// clip on stdin into a clean BVH on stdout (the report on stderr), byte for
// byte what the same command writes to a file; `analyze -` reads stdin;
// --json with -o - and a second "-" are usage errors (exit 2).
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "tests/client/offline_test_util.h"
#include "tests/client/stdout_bvh.h"
#include "tests/support/child_process.h"
#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::BundlePath;
using testing::OfflineTool;
using testing::RunCommand;

// `args` with stdin from `in`, stdout into `out`, stderr into `err`; the
// exit code. The braces keep RunCommand's own "2>&1" off stderr.
int RunRedirected(const std::string& args, const std::string& in, const std::string& out,
                  const std::string& err) {
  return RunCommand("{ " + OfflineTool() + " " + args + " < " + in + " > " + out + " 2> " + err +
                    "; }")
      .exit_code;
}

TEST(OfflineStdio, StylizePipesARealClipFromStdinToStdout) {
  REQUIRE_BUNDLE();
  CIRCUMPLEX_REQUIRE_DATA();
  const std::string clip = testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_run_sad_001.bvh";
  ASSERT_TRUE(testing::FileExists(clip)) << clip;
  const std::string flags = "stylize --model " + BundlePath() + " --to happy --keep-tempo ";
  const std::string out = testing::UniqueTempPath("offline_stdio") + ".bvh";
  const std::string err = out + ".err";
  ASSERT_EQ(RunRedirected(flags + "- -o -", clip, out, err), 0) << testing::ReadWholeFile(err);

  const std::string bvh = testing::ReadWholeFile(out);
  testing::ExpectStdoutIsEditedCopyOf(bvh, clip);

  const std::string report = testing::ReadWholeFile(err);
  EXPECT_NE(report.find("input      <stdin>\n"), std::string::npos) << report;
  EXPECT_NE(report.find("output     <stdout>\n"), std::string::npos) << report;

  const std::string file_out = testing::UniqueTempPath("offline_stdio_file") + ".bvh";
  const auto by_file = RunCommand(OfflineTool() + " " + flags + clip + " -o " + file_out);
  ASSERT_EQ(by_file.exit_code, 0) << by_file.out;
  EXPECT_TRUE(testing::ReadWholeFile(file_out) == bvh) << "stdout differs from the file written";
}

TEST(OfflineStdio, AnalyzeReadsStdinBesideFiles) {
  REQUIRE_BUNDLE();
  const std::string out = testing::UniqueTempPath("offline_stdio_analyze") + ".json";
  const std::string err = out + ".err";
  ASSERT_EQ(RunRedirected("analyze --json --model " + BundlePath() + " - " + testing::SampleClip(),
                          testing::SampleClip(), out, err),
            0)
      << testing::ReadWholeFile(err);
  const auto j = nlohmann::json::parse(testing::ReadWholeFile(out));
  ASSERT_EQ(j["clips"].size(), 2u) << j.dump(2);
  auto piped = j["clips"][0];
  auto file = j["clips"][1];
  EXPECT_EQ(piped["file"], "<stdin>");
  EXPECT_EQ(piped["clip_id"], "<stdin>");
  EXPECT_EQ(file["file"], testing::SampleClip());
  EXPECT_EQ(file["clip_id"], "131_01.bvh");
  for (const char* name : {"file", "clip_id"}) {
    piped.erase(name);
    file.erase(name);
  }
  EXPECT_EQ(piped, file);
  EXPECT_EQ(piped["source_frames"], 994);
}

TEST(OfflineStdio, StdinErrorsNameStdinAndClashesAreUsageErrors) {
  REQUIRE_BUNDLE();
  const std::string bad = testing::UniqueTempPath("offline_stdio_bad") + ".bvh";
  testing::WriteWholeFile(bad, "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n");
  const auto parse = RunCommand(OfflineTool() + " analyze --model " + BundlePath() + " - < " + bad);
  EXPECT_EQ(parse.exit_code, 1) << parse.out;
  EXPECT_NE(parse.out.find("error: <stdin>:4:"), std::string::npos) << parse.out;

  const std::string out = testing::UniqueTempPath("offline_stdio_json") + ".out";
  EXPECT_EQ(RunRedirected("stylize --json --model " + BundlePath() + " - --to sad -o -",
                          testing::SampleClip(), out, out + ".err"),
            2);
  EXPECT_EQ(testing::ReadWholeFile(out), "") << "nothing may reach stdout";
  EXPECT_NE(testing::ReadWholeFile(out + ".err").find("--json: cannot go with -o -"),
            std::string::npos);

  const auto twice = RunCommand(OfflineTool() + " analyze - - < " + testing::SampleClip());
  EXPECT_EQ(twice.exit_code, 2) << twice.out;
  EXPECT_NE(twice.out.find("'-' (stdin) can be given only once"), std::string::npos) << twice.out;
}

// circumplex-offline's codes: 0 ok, 1 bad input, 2 usage (not CLI11's
// 105..114), --help 0.
TEST(OfflineExitCodes, OkBadInputUsage) {
  REQUIRE_BUNDLE();
  const auto ok = RunCommand(OfflineTool() + " inspect " + testing::SampleClip());
  EXPECT_EQ(ok.exit_code, 0) << ok.out;
  const auto missing = RunCommand(OfflineTool() + " analyze /nonexistent/clip.bvh");
  EXPECT_EQ(missing.exit_code, 1) << missing.out;
  const auto word = RunCommand(OfflineTool() + " stylize " + testing::SampleClip() +
                               " --to jolly -o " + testing::UniqueTempPath("never") + ".bvh");
  EXPECT_EQ(word.exit_code, 1) << word.out;
  for (const char* usage : {"", " inspect", " inspect --no-such-flag x.bvh",
                            " analyze --window-stride abc x.bvh", " stylize x.bvh --to sad"}) {
    SCOPED_TRACE(usage);
    const auto r = RunCommand(OfflineTool() + usage);
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_NE(r.out.find("Run with --help for more information."), std::string::npos) << r.out;
  }
  EXPECT_EQ(RunCommand(OfflineTool() + " analyze --help").exit_code, 0);
}

}  // namespace
}  // namespace circumplex
