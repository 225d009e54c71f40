// Which model bundle circumplex-offline uses without --model: the
// CIRCUMPLEX_BUNDLE environment variable, else models/default.bundle of the
// checkout it was built from, else the install's share folder; an explicit
// --model wins; every command that loads one names it (stderr for text,
// "bundle" in JSON). ChooseBundle (client/offline/model_flags.h) is also
// tested directly, for the case no build of this checkout can reach: no
// bundle anywhere.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "client/offline/model_flags.h"
#include "tests/client/offline_test_util.h"
#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using offline::BundleCandidate;
using offline::BundleChoice;
using offline::ChooseBundle;
using testing::OfflineTool;
using testing::RunCommand;

using testing::BundlePath;
using testing::RunStderr;
using testing::RunStdout;
using testing::SampleClip;

// The tool with CIRCUMPLEX_BUNDLE unset, whatever the test's environment.
std::string Tool() { return "env -u CIRCUMPLEX_BUNDLE " + OfflineTool(); }
std::string ToolWithEnv(const std::string& bundle) {
  return "env CIRCUMPLEX_BUNDLE=" + bundle + " " + OfflineTool();
}

// The sample's first two seconds: stylize takes a fraction of a second.
std::string ShortClip() {
  const std::string path = ::testing::TempDir() + "/bundle_default_short.bvh";
  const std::string text = testing::ReadFileOrDie(SampleClip());
  const size_t frames = text.find("Frames:");
  const size_t time = text.find("Frame Time:", frames);
  size_t end = text.find('\n', time) + 1;
  for (int f = 0; f < 240; ++f) end = text.find('\n', end) + 1;
  std::ofstream(path) << text.substr(0, frames) << "Frames: 240\n" << text.substr(time, end - time);
  return path;
}

TEST(OfflineBundleChoice, OrderIsFlagThenEnvironmentThenDefaults) {
  const std::string dir = ::testing::TempDir() + "/bundle_choice";
  std::filesystem::create_directories(dir);
  const std::string present = dir + "/present.bundle";
  std::ofstream(present) << "x";
  const std::vector<BundleCandidate> candidates = {{dir + "/absent.bundle", "the source checkout"},
                                                   {present, "the install"}};

  auto flag = ChooseBundle("given.bundle", "--model", "env.bundle", candidates);
  ASSERT_TRUE(flag.ok()) << flag.status().ToString();
  EXPECT_EQ(flag->path, "given.bundle");
  EXPECT_EQ(flag->origin, "--model");

  auto env = ChooseBundle("", "--model", "env.bundle", candidates);
  ASSERT_TRUE(env.ok()) << env.status().ToString();
  EXPECT_EQ(env->path, "env.bundle");
  EXPECT_EQ(env->origin, "CIRCUMPLEX_BUNDLE");

  // An empty variable counts as unset; the first existing candidate wins.
  for (const char* unset : {static_cast<const char*>(nullptr), ""}) {
    auto fallback = ChooseBundle("", "--model", unset, candidates);
    ASSERT_TRUE(fallback.ok()) << fallback.status().ToString();
    EXPECT_EQ(fallback->path, present);
    EXPECT_EQ(fallback->origin, "the install");
  }
}

TEST(OfflineBundleChoice, NoneFoundNamesEveryPlaceLookedAt) {
  const std::string dir = ::testing::TempDir() + "/bundle_choice_none";
  const std::vector<BundleCandidate> candidates = {{dir + "/a.bundle", "the source checkout"},
                                                   {dir + "/b.bundle", "the install"}};
  auto none = ChooseBundle("", "--model", nullptr, candidates);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(none.status().message(),
            "no model bundle: --model not given, CIRCUMPLEX_BUNDLE not set, no " + dir +
                "/a.bundle (the source checkout), no " + dir +
                "/b.bundle (the install); give --model BUNDLE or set CIRCUMPLEX_BUNDLE");
}

// The compiled-in places (only the binary is built with them), as its help
// lists them.
TEST(OfflineBundleChoice, HelpNamesTheCheckoutThenTheInstall) {
  const auto help = RunCommand(OfflineTool() + " analyze --help");
  EXPECT_NE(help.out.find("default: $CIRCUMPLEX_BUNDLE, else " + BundlePath() + ", else /"),
            std::string::npos)
      << help.out;
  EXPECT_NE(help.out.find("/share/circumplex/default.bundle"), std::string::npos) << help.out;
}

TEST(OfflineBundleDefault, AnalyzeUsesTheCheckoutsBundle) {
  REQUIRE_BUNDLE();
  const auto r = RunCommand(Tool() + " analyze " + SampleClip());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out.rfind("using bundle " + BundlePath() + " (from the source checkout)\n", 0), 0u)
      << r.out;
  EXPECT_NE(r.out.find("  emotion    valence "), std::string::npos) << r.out;

  const auto json = RunCommand(Tool() + " analyze --json " + SampleClip());
  ASSERT_EQ(json.exit_code, 0) << json.out;
  EXPECT_EQ(nlohmann::json::parse(json.out)["bundle"], BundlePath());
}

TEST(OfflineBundleDefault, EnvironmentVariableThenExplicitModelWins) {
  REQUIRE_BUNDLE();
  const std::string copy = ::testing::TempDir() + "/env_copy.bundle";
  std::filesystem::copy_file(BundlePath(), copy, std::filesystem::copy_options::overwrite_existing);
  const auto env = RunCommand(ToolWithEnv(copy) + " analyze " + SampleClip());
  ASSERT_EQ(env.exit_code, 0) << env.out;
  EXPECT_NE(env.out.find("using bundle " + copy + " (from CIRCUMPLEX_BUNDLE)\n"), std::string::npos)
      << env.out;
  const auto env_json = RunCommand(ToolWithEnv(copy) + " analyze --json " + SampleClip());
  ASSERT_EQ(env_json.exit_code, 0) << env_json.out;
  EXPECT_EQ(nlohmann::json::parse(env_json.out)["bundle"], copy);

  // --model beats the variable, even one naming no file.
  const std::string nowhere = ::testing::TempDir() + "/no-such.bundle";
  const auto flag =
      RunCommand(ToolWithEnv(nowhere) + " analyze --model " + BundlePath() + " " + SampleClip());
  ASSERT_EQ(flag.exit_code, 0) << flag.out;
  EXPECT_NE(flag.out.find("using bundle " + BundlePath() + " (from --model)\n"), std::string::npos)
      << flag.out;

  // A variable naming no file is an error naming it, not a silent fallback.
  const auto missing = RunCommand(ToolWithEnv(nowhere) + " analyze " + SampleClip());
  EXPECT_EQ(missing.exit_code, 1) << missing.out;
  EXPECT_NE(missing.out.find("error: "), std::string::npos) << missing.out;
  EXPECT_NE(missing.out.find(nowhere), std::string::npos) << missing.out;
}

TEST(OfflineBundleDefault, StylizeUsesAndNamesTheDefault) {
  REQUIRE_BUNDLE();
  const std::string clip = ShortClip();
  const std::string out = ::testing::TempDir() + "/bundle_default_out.bvh";
  const auto r = RunCommand(Tool() + " stylize " + clip + " --to happy -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out.rfind("using bundle " + BundlePath() + " (from the source checkout)\n", 0), 0u)
      << r.out;
  EXPECT_NE(r.out.find("\noutput     " + out), std::string::npos) << r.out;

  const auto json = RunCommand(Tool() + " stylize --json " + clip + " --to sad -o " + out);
  ASSERT_EQ(json.exit_code, 0) << json.out;
  EXPECT_EQ(nlohmann::json::parse(json.out)["bundle"], BundlePath());
}

TEST(OfflineBundleDefault, ModelInfoShowsTheDefault) {
  REQUIRE_BUNDLE();
  const auto r = RunCommand(Tool() + " model-info");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out.rfind("bundle          " + BundlePath() + " (", 0), 0u) << r.out;
  EXPECT_NE(r.out.find(" bytes, from the source checkout)\n"), std::string::npos) << r.out;

  const auto given = RunCommand(Tool() + " model-info " + BundlePath());
  ASSERT_EQ(given.exit_code, 0) << given.out;
  EXPECT_EQ(given.out.find("from the source checkout"), std::string::npos) << given.out;

  const auto json = RunStdout(Tool() + " model-info --json");
  ASSERT_EQ(json.exit_code, 0) << json.out;
  EXPECT_TRUE(nlohmann::json::parse(json.out).is_object());
  const auto json_stderr = RunStderr(Tool() + " model-info --json");
  EXPECT_EQ(json_stderr.out, "using bundle " + BundlePath() + " (from the source checkout)\n");
}

}  // namespace
}  // namespace circumplex
