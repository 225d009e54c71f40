// circumplex-offline evaluate's cross-dataset mode, run as a user runs it:
// `--bundle B --dev DIR` prints the compact cross-dataset section and, with
// --json, a "cross_dataset" object whose figures agree with each other;
// --sweep replaces the sweep files; bad flag combinations end with a
// one-line reason; `--manifest M --model B` names the bundle whose training
// options it used. The model's figures themselves are not asserted (the
// model is retrained and replaced).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::OfflineTool;
using testing::RunCommand;

std::string BundlePath() { return testing::SourceDir() + "/models/default.bundle"; }
std::string DevDir() { return testing::DataDir() + "/bandai-namco-2-dev/bvh"; }

#define REQUIRE_DEV_SET()                                                              \
  do {                                                                                 \
    if (!std::filesystem::is_directory(DevDir()))                                      \
      GTEST_SKIP() << "no dev set at " << DevDir() << " (set CIRCUMPLEX_DATA_DIR)";    \
    if (!std::filesystem::exists(BundlePath())) GTEST_SKIP() << "no " << BundlePath(); \
  } while (0)

std::string BundleOnDev() {
  return OfflineTool() + " evaluate --threads 2 --bundle " + BundlePath() + " --dev " + DevDir();
}

TEST(OfflineEvaluate, BundleOnDevPrintsTheCrossDatasetSection) {
  REQUIRE_DEV_SET();
  const auto r = RunCommand(BundleOnDev());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const std::string& want :
       {"cross-dataset (" + DevDir() + "): 63 clips analysed, 0 skipped, 0 unnamed",
        std::string("\n  arousal   "), std::string("/18 ("), std::string("active > exhausted "),
        std::string("youthful > elderly "), std::string("\n  valence   "),
        std::string("normal > exhausted "), std::string("\n  spearman  arousal vs mean root speed"),
        std::string("/63 strictly increasing at speeds 0.8 0.9 1 1.1 1.25"),
        std::string("\n  noise     1 mm: displacement median "),
        std::string("\n  trim      1 frame: displacement median "), std::string("\n  snapping  "),
        std::string("\n  style     active ")}) {
    EXPECT_NE(r.out.find(want), std::string::npos) << "missing '" << want << "' in\n" << r.out;
  }
}

TEST(OfflineEvaluate, BundleOnDevJsonFiguresAgree) {
  REQUIRE_DEV_SET();
  const auto r = RunCommand(BundleOnDev() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["bundle"], BundlePath());
  const auto& c = j["cross_dataset"];
  EXPECT_EQ(c["dev"], DevDir());
  EXPECT_EQ(c["clips"], 63);
  EXPECT_EQ(c["per_clip"].size(), 63u);
  EXPECT_TRUE(c["skipped"].empty());

  ASSERT_EQ(c["checks"].size(), 4u);
  int arousal_correct = 0, valence_correct = 0;
  for (const auto& check : c["checks"]) {
    EXPECT_EQ(check["pairs"], 9);
    ASSERT_EQ(check["details"].size(), 9u);
    int correct = 0;
    for (const auto& p : check["details"]) {
      EXPECT_EQ(p["correct"].get<bool>(),
                p["higher_value"].get<double>() > p["lower_value"].get<double>());
      correct += p["correct"].get<bool>();
    }
    EXPECT_EQ(check["correct"], correct);
    (check["axis"] == "arousal" ? arousal_correct : valence_correct) += correct;
  }
  EXPECT_EQ(c["arousal"]["pairs"], 18);
  EXPECT_EQ(c["arousal"]["correct"], arousal_correct);
  EXPECT_DOUBLE_EQ(c["arousal"]["accuracy"].get<double>(), arousal_correct / 18.0);
  EXPECT_EQ(c["valence"]["pairs"], 18);
  EXPECT_EQ(c["valence"]["correct"], valence_correct);
  EXPECT_EQ(c["styles"].size(), 7u);
  EXPECT_TRUE(c["root_speed_spearman"].is_number());

  const auto& t = c["tempo_sweep"];
  EXPECT_EQ(t["speeds"].size(), 5u);
  EXPECT_EQ(t["clips"], 63);
  EXPECT_EQ(t["strictly_increasing"].get<int>() + static_cast<int>(t["failing"].size()), 63);
  ASSERT_EQ(t["per_clip"].size(), 63u);
  EXPECT_EQ(t["per_clip"][0]["arousal"].size(), 5u);

  for (const char* perturbation : {"noise", "trim"}) {
    const auto& p = c[perturbation];
    EXPECT_EQ(p["clips"], 63) << perturbation;
    EXPECT_LE(p["median_displacement"].get<double>(), p["max_displacement"].get<double>());
    EXPECT_EQ(p["displacements"].size(), 63u);
  }
  EXPECT_EQ(c["noise"]["std_mm"], 1.0);
  const auto& s = c["snapping"];
  EXPECT_GT(s["windows"].get<int>(), 63);
  EXPECT_DOUBLE_EQ(s["fraction"].get<double>(),
                   s["snapped"].get<double>() / s["windows"].get<double>());
}

TEST(OfflineEvaluate, SweepPathsReplaceTheDevFiles) {
  REQUIRE_DEV_SET();
  const std::string one = DevDir() + "/dataset-2_wave-right-hand_normal_002.bvh";
  const auto r = RunCommand(BundleOnDev() + " --json --sweep " + one + " --sweep " + DevDir());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto c = nlohmann::json::parse(r.out)["cross_dataset"];
  EXPECT_EQ(c["clips"], 63) << "the dev checks still use --dev";
  EXPECT_EQ(c["tempo_sweep"]["clips"], 64);
  EXPECT_EQ(c["tempo_sweep"]["per_clip"][0]["file"], one);
  EXPECT_EQ(c["perturbation_files"].size(), 64u);
}

// --model lends its training options (it is not defaulted: without it the
// option flags are the options) and is named: stderr for text, "bundle" in
// JSON. Three Bandai-Namco motions train in well under a second.
TEST(OfflineEvaluate, ManifestWithModelNamesTheBundle) {
  CIRCUMPLEX_REQUIRE_DATA();
  if (!std::filesystem::exists(BundlePath())) GTEST_SKIP() << "no " << BundlePath();
  const std::string dir = testing::DataDir() + "/bandai-namco-1/";
  std::istringstream all(testing::ReadFileOrDie(dir + "emotions.csv"));
  std::string manifest_text, line;
  std::getline(all, line);
  manifest_text = line + "\n";
  while (std::getline(all, line)) {
    for (const char* motion : {",bow,", ",walk,", ",run,"}) {
      if (line.find(motion) != std::string::npos) manifest_text += dir + line + "\n";
    }
  }
  const std::string manifest = ::testing::TempDir() + "/evaluate_small.csv";
  std::ofstream(manifest) << manifest_text;
  const std::string base =
      OfflineTool() + " evaluate --threads 2 --manifest " + manifest + " --model " + BundlePath();

  const auto text = RunCommand(base);
  ASSERT_EQ(text.exit_code, 0) << text.out;
  EXPECT_EQ(text.out.rfind("using bundle " + BundlePath() +
                               " (from --model, for its training "
                               "options)\nmanifest " +
                               manifest + ": 32 clips, 3 groups",
                           0),
            0u)
      << text.out;

  const auto json = RunCommand(base + " --json");
  ASSERT_EQ(json.exit_code, 0) << json.out;
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j["bundle"], BundlePath());
  EXPECT_EQ(j["manifest"], manifest);
}

TEST(OfflineEvaluateValidity, BadFlagCombinationsSayWhy) {
  const std::string tool = OfflineTool() + " evaluate ";
  struct Case {
    std::string args;
    std::string message;
  };
  const Case cases[] = {
      {"--bundle " + BundlePath(), "--bundle needs --dev DIR"},
      {"--bundle " + BundlePath() + " --dev . --manifest m.csv", "drop --manifest and --model"},
      {"--dev .", "--manifest is required (or --bundle with --dev)"},
      {"--manifest m.csv --sweep x.bvh", "--sweep needs --dev DIR"},
      {"--bundle " + BundlePath() + " --dev /no/such/folder",
       "--dev /no/such/folder: not a folder"},
  };
  for (const Case& c : cases) {
    const auto r = RunCommand(tool + c.args);
    EXPECT_EQ(r.exit_code, 1) << c.args << "\n" << r.out;
    EXPECT_EQ(r.out.rfind("error: ", 0), 0u) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << "\n" << r.out;
  }
}

}  // namespace
}  // namespace circumplex
