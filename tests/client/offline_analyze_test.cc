// circumplex-offline analyze, run as a user runs it: several files with a
// bad one among them (each error lands after the previous file's text, a
// last line counts the failures, exit code 1), and the bundle it names.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/client/offline_test_util.h"
#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::OfflineTool;
using testing::RunCommand;

using testing::BundlePath;
using testing::RunStderr;
using testing::RunStdout;
using testing::SampleClip;

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

int IndexOf(const std::vector<std::string>& lines, const std::string& line) {
  for (size_t i = 0; i < lines.size(); ++i) {
    if (lines[i] == line) return static_cast<int>(i);
  }
  return -1;
}

TEST(OfflineAnalyze, ErrorLandsBetweenFilesAndFailuresAreCounted) {
  REQUIRE_BUNDLE();
  const std::string first = SampleClip();
  const std::string bad = ::testing::TempDir() + "/analyze_bad.bvh";
  std::ofstream(bad) << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n";
  const std::string third = ::testing::TempDir() + "/analyze_third.bvh";
  std::filesystem::copy_file(first, third, std::filesystem::copy_options::overwrite_existing);

  // stdout and stderr share one pipe here, as in `cmd 2>&1 | less`.
  const auto r = RunCommand(OfflineTool() + " analyze --model " + BundlePath() + " " + first + " " +
                            bad + " " + third);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  const std::vector<std::string> lines = Lines(r.out);
  const int first_at = IndexOf(lines, first);
  const int third_at = IndexOf(lines, third);
  int error_at = -1;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].rfind("error: " + bad + ":4:", 0) == 0) error_at = static_cast<int>(i);
  }
  ASSERT_GE(first_at, 0) << r.out;
  ASSERT_GT(error_at, first_at) << r.out;
  ASSERT_GT(third_at, error_at) << r.out;
  // The line before the error is the first file's last timeline row.
  EXPECT_NE(lines[error_at - 1].find_first_of("0123456789"), std::string::npos) << r.out;
  EXPECT_EQ(lines[error_at - 1].find(':'), std::string::npos) << lines[error_at - 1];
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.back(), "error: 1 of 3 files failed") << r.out;
  EXPECT_EQ(IndexOf(lines, "using bundle " + BundlePath() + " (from --model)"), 0) << r.out;
}

TEST(OfflineAnalyze, AllGoodFilesExitZeroWithoutACount) {
  REQUIRE_BUNDLE();
  const auto r =
      RunCommand(OfflineTool() + " analyze --model " + BundlePath() + " " + SampleClip());
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out.find("error"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  emotion    valence "), std::string::npos) << r.out;
}

TEST(OfflineAnalyze, JsonNamesTheBundleAndCountsFailuresOnStderr) {
  REQUIRE_BUNDLE();
  const std::string missing = ::testing::TempDir() + "/analyze_missing.bvh";
  const std::string base = OfflineTool() + " analyze --json --model " + BundlePath() + " " +
                           SampleClip() + " " + missing;
  const auto r = RunStdout(base);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["bundle"], BundlePath());
  ASSERT_EQ(j["clips"].size(), 1u);
  EXPECT_EQ(j["clips"][0]["file"], SampleClip());

  const auto errors = RunStderr(base);
  EXPECT_NE(errors.out.find("error: cannot open " + missing), std::string::npos) << errors.out;
  EXPECT_NE(errors.out.find("error: 1 of 2 files failed\n"), std::string::npos) << errors.out;
  EXPECT_EQ(errors.out.find("using bundle"), std::string::npos) << errors.out;  // JSON has it
}

}  // namespace
}  // namespace circumplex
