// circumplex-offline analyze, run as a user runs it: several files with a
// bad one among them (each error lands after the previous file's text, a
// last line counts the failures, exit code 1), and the bundle it names.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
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

// --explain on two real walks, an energetic and a tired one: the text
// table and the JSON say the same, the features come largest contribution
// first, each with the word of its direction, and the analysis itself is
// unchanged by asking.
TEST(OfflineAnalyze, ExplainSaysWhichFeaturesPutTheClipWhereItIs) {
  REQUIRE_BUNDLE();
  CIRCUMPLEX_REQUIRE_DATA();
  const std::string dir = testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_";
  const std::string files = dir + "walk_active_001.bvh " + dir + "walk_tired_001.bvh";
  const std::string base = OfflineTool() + " analyze --model " + BundlePath() + " " + files;
  const auto plain = RunStdout(base + " --json");
  const auto json = RunStdout(base + " --json --explain");
  const auto text = RunStdout(base + " --explain");
  ASSERT_EQ(plain.exit_code, 0) << plain.out;
  ASSERT_EQ(json.exit_code, 0) << json.out;
  ASSERT_EQ(text.exit_code, 0) << text.out;
  const auto p = nlohmann::json::parse(plain.out);
  const auto j = nlohmann::json::parse(json.out);
  ASSERT_EQ(j["clips"].size(), 2u);
  const std::vector<std::string> lines = Lines(text.out);
  for (int c = 0; c < 2; ++c) {
    const auto& clip = j["clips"][c];
    EXPECT_FALSE(p["clips"][c].contains("explanation"));
    EXPECT_EQ(clip["point"], p["clips"][c]["point"]);  // asking changes nothing
    ASSERT_TRUE(clip.contains("explanation")) << clip.dump(2);
    const auto& e = clip["explanation"];
    const int read = e["features_read"].get<int>();
    ASSERT_GT(read, 0);
    ASSERT_EQ(e["features"].size(), static_cast<size_t>(std::min(read, 8)));
    // The text block of this clip: its header, then a row per feature.
    const int at = IndexOf(lines, clip["file"].get<std::string>());
    ASSERT_GE(at, 0) << text.out;
    int header = -1;
    for (size_t i = at; i < lines.size() && header < 0; ++i) {
      if (lines[i].rfind("  explain    " + std::to_string(e["features"].size()) + " of the " +
                             std::to_string(read) + " features the model reads",
                         0) == 0) {
        header = static_cast<int>(i);
      }
    }
    ASSERT_GE(header, 0) << text.out;
    char reference[96];
    std::snprintf(reference, sizeof(reference), "would be valence %+.3f, arousal %+.3f",
                  e["reference"]["valence"].get<double>(), e["reference"]["arousal"].get<double>());
    EXPECT_NE(lines[header + 3].find(reference), std::string::npos) << lines[header + 3];
    double previous = 1e9;
    for (size_t i = 0; i < e["features"].size(); ++i) {
      const auto& f = e["features"][i];
      const double dv = f["contribution"]["valence"].get<double>();
      const double da = f["contribution"]["arousal"].get<double>();
      const double length = std::hypot(dv, da);
      EXPECT_LE(length, previous) << f.dump();
      previous = length;
      ASSERT_TRUE(std::isfinite(length)) << f.dump();
      const std::string towards = f["towards"];
      EXPECT_EQ(towards == "none", length < 0.01) << f.dump();
      const double value = f["value"].get<double>(), mean = f["training_mean"].get<double>();
      EXPECT_GE(mean, 0.0);
      EXPECT_LE(mean, 1.0);
      char row[160];
      std::snprintf(row, sizeof(row), "    %-32s %7.3f %7.3f %+8.3f %+8.3f  %s",
                    f["feature"].get<std::string>().c_str(), value, mean, dv, da, towards.c_str());
      EXPECT_EQ(lines[header + 5 + i], row) << text.out;
    }
  }
  // One training mean for both: the same reference point.
  EXPECT_EQ(j["clips"][0]["explanation"]["reference"], j["clips"][1]["explanation"]["reference"]);
  // The energetic walk sits above the tired one, and the largest
  // contributions say why: they lift the first and lower the second.
  const auto arousal_of = [&j](int c) {
    double sum = 0.0;
    for (const auto& f : j["clips"][c]["explanation"]["features"]) {
      sum += f["contribution"]["arousal"].get<double>();
    }
    return sum;
  };
  EXPECT_GT(j["clips"][0]["point"]["arousal"].get<double>(),
            j["clips"][1]["point"]["arousal"].get<double>());
  EXPECT_GT(arousal_of(0), arousal_of(1));

  const auto help = RunStdout(OfflineTool() + " analyze --help");
  EXPECT_NE(help.out.find("--explain"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("training_mean"), std::string::npos) << help.out;
}

}  // namespace
}  // namespace circumplex
