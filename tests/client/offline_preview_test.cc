// circumplex-offline preview: the page it writes for the CMU sample and its
// sad edit (made here with `stylize --to sad`), opened in headless Chromium
// (SwiftShader WebGL) as a person opens it. One Chromium run per playhead
// gives both the DOM after load and a screenshot; the test checks that the
// page loads with no console message and no error, that both skeletons are
// drawn (bone counts in the DOM, their colours in the picture), that two
// playhead times give different pictures, and that the cursors on the disk
// move with the scrubber to the clips' timeline points (from `analyze
// --json`) at each clip's time under the normalised sync. Screenshots are
// kept at <build>/tests/preview_*.png. Skips, saying why, without Chromium
// or with a circumplex-offline built without the page. Chromium and the
// page's DOM state: tests/client/preview_page_view.h.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/client/offline_test_util.h"
#include "tests/client/preview_page_view.h"
#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::Attributes;
using testing::BvhDuration;
using testing::CountColour;
using testing::FindChromium;
using testing::NearColour;
using testing::Number;
using testing::OfflineTool;
using testing::PageView;
using testing::PngImage;
using testing::PointAt;
using testing::RunCommand;
using testing::TimelinePoint;

constexpr char kWithoutPage[] = "built without the preview page";

// `analyze --json`'s timeline of one clip.
std::vector<TimelinePoint> AnalyzedTimeline(const std::string& path) {
  const auto r = testing::RunStdout(OfflineTool() + " analyze --json " + path);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  std::vector<TimelinePoint> out;
  const auto j = nlohmann::json::parse(r.out, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return out;
  for (const auto& w : j["clips"][0]["timeline"]) {
    out.push_back({w["time_s"], w["point"]["valence"], w["point"]["arousal"]});
  }
  return out;
}

class PreviewTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = ::testing::TempDir() + "/offline_preview_" + std::to_string(getpid());
    RunCommand("rm -rf " + dir_ + " && mkdir -p " + dir_);
    input_ = testing::SampleClip();
    output_ = dir_ + "/sad.bvh";
    page_ = dir_ + "/page.html";
    const auto s = RunCommand(OfflineTool() + " stylize " + input_ + " --to sad -o " + output_);
    stylize_ok_ = s.exit_code == 0;
    stylize_out_ = s.out;
    preview_ = RunCommand(OfflineTool() + " preview " + input_ + " " + output_ + " -o " + page_);
  }

  void SetUp() override {
    REQUIRE_BUNDLE();
    ASSERT_TRUE(stylize_ok_) << stylize_out_;
    if (preview_.out.find(kWithoutPage) != std::string::npos) {
      GTEST_SKIP() << "circumplex-offline has no preview page: " << preview_.out;
    }
    ASSERT_EQ(preview_.exit_code, 0) << preview_.out;
  }

  // Opens the page at `fragment` in a 1200 x 700 window.
  static PageView Open(const std::string& chromium, const std::string& fragment,
                       const std::string& png_path) {
    return testing::OpenPreviewPage(chromium, page_, fragment, png_path, dir_);
  }

  static std::string dir_, input_, output_, page_, stylize_out_;
  static bool stylize_ok_;
  static testing::CommandResult preview_;
};
std::string PreviewTest::dir_, PreviewTest::input_, PreviewTest::output_, PreviewTest::page_,
    PreviewTest::stylize_out_;
bool PreviewTest::stylize_ok_ = false;
testing::CommandResult PreviewTest::preview_;

TEST_F(PreviewTest, OneFileWithThreeAndItsLicence) {
  const std::string page = testing::ReadWholeFile(page_);
  EXPECT_NE(preview_.out.find("wrote " + page_), std::string::npos) << preview_.out;
  testing::ExpectSelfContainedPage(page);
  EXPECT_NE(page.find("ROOT Hips"), std::string::npos);
}

TEST_F(PreviewTest, ChromiumPlaysBothClipsAndTheScrubberMovesTheCursors) {
  const std::string chromium = FindChromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium not installed (scripts/setup-deps installs it)";
  const std::string png[2] = {testing::BinaryDir() + "/tests/preview_t1.png",
                              testing::BinaryDir() + "/tests/preview_t6.png"};
  // The playhead from the fragment, then from the scrubber.
  const double playhead[2] = {1.0, 6.0};
  const PageView views[2] = {Open(chromium, "t=1&paused", png[0]),
                             Open(chromium, "paused&scrub=6", png[1])};
  const std::array<testing::ClipTruth, 2> clips = {
      testing::ClipTruth{"input", BvhDuration(input_), AnalyzedTimeline(input_)},
      testing::ClipTruth{"output", BvhDuration(output_), AnalyzedTimeline(output_)}};
  ASSERT_GT(clips[0].duration_s, 0);
  std::array<std::array<double, 2>, 2> cursor[2];  // [view][clip][valence, arousal]
  for (int v = 0; v < 2; ++v) {
    SCOPED_TRACE("view at " + std::to_string(playhead[v]) + " s");
    cursor[v] = testing::ExpectBothClipsPlaying(views[v], playhead[v], clips, png[v]);
  }
  for (int c = 0; c < 2; ++c) {
    EXPECT_GT(std::hypot(cursor[1][c][0] - cursor[0][c][0], cursor[1][c][1] - cursor[0][c][1]),
              1e-3)
        << clips[c].role << "'s cursor did not move";
  }
  // The two times give different pictures of the skeletons.
  const PngImage& a = views[0].png;
  const PngImage& b = views[1].png;
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  int differ = 0;
  for (int y = 40; y < a.height - 40; ++y) {
    for (int x = 0; x < 840; ++x) differ += !NearColour(a.At(x, y), b.At(x, y), 8);
  }
  EXPECT_GT(differ, 500) << png[0] << " and " << png[1];
}

TEST_F(PreviewTest, RefusesClipsWithDifferentSkeletons) {
  // The sample with one joint renamed.
  const std::string other = dir_ + "/renamed.bvh";
  ASSERT_EQ(
      RunCommand("sed 's/JOINT LeftKnee/JOINT LeftKneeX/' " + input_ + " > " + other).exit_code, 0);
  const auto r = testing::RunStderr(OfflineTool() + " preview " + input_ + " " + other + " -o " +
                                    dir_ + "/bad.html");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("have different skeletons"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("'LeftKnee' in " + input_ + " but 'LeftKneeX' in " + other),
            std::string::npos)
      << r.out;
  EXPECT_FALSE(std::ifstream(dir_ + "/bad.html").good());
}

TEST_F(PreviewTest, ErrorsNameTheFile) {
  const std::string missing = dir_ + "/missing.bvh";
  auto r = testing::RunStderr(OfflineTool() + " preview " + input_ + " " + missing + " -o " + dir_ +
                              "/x.html");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("cannot open " + missing), std::string::npos) << r.out;
  const std::string broken = dir_ + "/broken.bvh";
  std::ofstream(broken) << "HIERARCHY\nROOT Hips\n{\n";
  r = testing::RunStderr(OfflineTool() + " preview " + broken + " " + output_ + " -o " + dir_ +
                         "/x.html");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find(broken), std::string::npos) << r.out;
  r = testing::RunStderr(OfflineTool() + " preview " + input_ + " " + output_ + " -o " + dir_ +
                         "/no/such/dir/x.html");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("cannot write " + dir_ + "/no/such/dir/x.html"), std::string::npos) << r.out;
}

TEST_F(PreviewTest, PageToStdoutClipFromStdin) {
  const auto r = testing::RunStdout(OfflineTool() + " preview - " + output_ + " -o - < " + input_);
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out.rfind("<!DOCTYPE html>", 0), 0u) << r.out.substr(0, 200);
  EXPECT_NE(r.out.find("\"file\":\"\\u003cstdin>\""), std::string::npos);
  const auto err =
      testing::RunStderr(OfflineTool() + " preview - " + output_ + " -o - < " + input_);
  EXPECT_NE(err.out.find("wrote <stdout>"), std::string::npos) << err.out;
  const auto twice = RunCommand(OfflineTool() + " preview - - -o - < " + input_);
  EXPECT_EQ(twice.exit_code, 2) << twice.out;
}

TEST(PreviewHelp, ShowsExitCodesAndAnExample) {
  const auto r = RunCommand(OfflineTool() + " preview --help");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("Exit codes: 0 ok; 1 bad input or a failure; 2 usage error"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("Example: circumplex-offline preview walk.bvh walk_sad.bvh -o"),
            std::string::npos)
      << r.out;
}

}  // namespace
}  // namespace circumplex
