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
// or with a circumplex-offline built without the page.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/client/offline_test_util.h"
#include "tests/client/png_image.h"
#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::OfflineTool;
using testing::PngImage;
using testing::Rgb;
using testing::RunCommand;

constexpr char kWithoutPage[] = "built without the preview page";

std::string FindChromium() {
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    const auto r = RunCommand(std::string("command -v ") + name);
    if (r.exit_code == 0 && !r.out.empty()) return r.out.substr(0, r.out.find('\n'));
  }
  return "";
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The attributes of the element with id `id` in `html` (double-quoted, as
// Chromium serialises them).
std::map<std::string, std::string> Attributes(const std::string& html, const std::string& id) {
  std::map<std::string, std::string> out;
  const size_t at = html.find("id=\"" + id + "\"");
  if (at == std::string::npos) return out;
  const size_t begin = html.rfind('<', at);
  const std::string tag = html.substr(begin, html.find('>', at) - begin);
  const std::regex attr(R"re(([\w-]+)="([^"]*)")re");
  for (std::sregex_iterator it(tag.begin(), tag.end(), attr), end; it != end; ++it) {
    out[(*it)[1]] = (*it)[2];
  }
  return out;
}

double Number(const std::map<std::string, std::string>& attrs, const std::string& name) {
  const auto it = attrs.find(name);
  return it == attrs.end() ? NAN : std::stod(it->second);
}

// (frames - 1) x frame time: a clip's length as three's BVHLoader plays it.
double BvhDuration(const std::string& path) {
  std::istringstream in(ReadAll(path));
  double frames = 0, frame_time = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("Frames:", 0) == 0) frames = std::stod(line.substr(7));
    if (line.rfind("Frame Time:", 0) == 0) frame_time = std::stod(line.substr(11));
  }
  return (frames - 1) * frame_time;
}

struct TimelinePoint {
  double t, valence, arousal;
};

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

// Linear between window centres, the end windows outside them.
TimelinePoint PointAt(const std::vector<TimelinePoint>& tl, double t) {
  if (t <= tl.front().t) return tl.front();
  if (t >= tl.back().t) return tl.back();
  size_t i = 1;
  while (tl[i].t < t) ++i;
  const TimelinePoint& a = tl[i - 1];
  const TimelinePoint& b = tl[i];
  const double u = (t - a.t) / (b.t - a.t);
  return {t, a.valence + u * (b.valence - a.valence), a.arousal + u * (b.arousal - a.arousal)};
}

struct PageView {
  std::string dom;
  std::string console;  // Chromium's CONSOLE lines: messages the page logged
  PngImage png;
  std::string png_error;
};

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
    const std::string profile = dir_ + "/chromium-profile";
    const std::string dom_path = dir_ + "/dom.html";
    const std::string log_path = dir_ + "/chromium.log";
    std::remove(png_path.c_str());
    RunCommand("timeout 120 " + chromium +
               " --headless=new --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader"
               " --disable-quic --no-first-run --disable-background-networking"
               " --disable-component-update --disable-sync --enable-logging=stderr --v=0"
               " --user-data-dir=" +
               profile + " --window-size=1200,700 --dump-dom --screenshot=" + png_path +
               " 'file://" + page_ + "#" + fragment + "' >" + dom_path + " 2>" + log_path);
    PageView v;
    v.dom = ReadAll(dom_path);
    std::istringstream log(ReadAll(log_path));
    for (std::string line; std::getline(log, line);) {
      if (line.find(":CONSOLE") != std::string::npos) v.console += line + "\n";
    }
    v.png_error = testing::DecodePng(ReadAll(png_path), &v.png);
    return v;
  }

  static std::string dir_, input_, output_, page_, stylize_out_;
  static bool stylize_ok_;
  static testing::CommandResult preview_;
};
std::string PreviewTest::dir_, PreviewTest::input_, PreviewTest::output_, PreviewTest::page_,
    PreviewTest::stylize_out_;
bool PreviewTest::stylize_ok_ = false;
testing::CommandResult PreviewTest::preview_;

bool Near(const Rgb& a, const Rgb& b, int tol) {
  return std::abs(a.r - b.r) <= tol && std::abs(a.g - b.g) <= tol && std::abs(a.b - b.b) <= tol;
}

int CountColour(const PngImage& img, const Rgb& c, int x0, int x1) {
  int n = 0;
  for (int y = 40; y < img.height - 40; ++y) {
    for (int x = x0; x < x1; ++x) n += Near(img.At(x, y), c, 40);
  }
  return n;
}

TEST_F(PreviewTest, OneFileWithThreeAndItsLicence) {
  const std::string page = ReadAll(page_);
  EXPECT_NE(preview_.out.find("wrote " + page_), std::string::npos) << preview_.out;
  EXPECT_NE(page.find("three 0.187.0 (MIT)"), std::string::npos);
  EXPECT_NE(page.find("Permission is hereby granted, free of charge"), std::string::npos);
  // Nothing to fetch: no external script, style sheet or image.
  EXPECT_EQ(page.find("<script src"), std::string::npos);
  EXPECT_EQ(page.find("<link"), std::string::npos);
  EXPECT_EQ(page.find("<img"), std::string::npos);
  EXPECT_EQ(page.find("@CIRCUMPLEX_PREVIEW_DATA@"), std::string::npos);
  // Both clips' BVH texts are in it.
  EXPECT_NE(page.find("ROOT Hips"), std::string::npos);
  EXPECT_NE(page.find("\"role\":\"output\""), std::string::npos);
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
  const double durations[2] = {BvhDuration(input_), BvhDuration(output_)};
  const double longest = std::max(durations[0], durations[1]);
  ASSERT_GT(durations[0], 0);
  const std::vector<TimelinePoint> timelines[2] = {AnalyzedTimeline(input_),
                                                   AnalyzedTimeline(output_)};
  ASSERT_FALSE(timelines[0].empty());
  ASSERT_FALSE(timelines[1].empty());
  const char* roles[2] = {"input", "output"};
  double cursor[2][2][2];  // [view][clip][valence, arousal]
  for (int v = 0; v < 2; ++v) {
    SCOPED_TRACE("view at " + std::to_string(playhead[v]) + " s");
    EXPECT_EQ(views[v].console, "") << "the page logged to the console";
    const auto status = Attributes(views[v].dom, "status");
    EXPECT_EQ(status.count("data-state") ? status.at("data-state") : "", "ready")
        << views[v].dom.substr(views[v].dom.find("id=\"status\""), 400);
    EXPECT_EQ(Number(status, "data-errors"), 0);
    EXPECT_NEAR(Number(status, "data-t"), playhead[v], 1e-3);
    EXPECT_GT(Number(status, "data-bones-input"), 10);
    EXPECT_GT(Number(status, "data-bones-output"), 10);
    for (int c = 0; c < 2; ++c) {
      SCOPED_TRACE(roles[c]);
      const auto a = Attributes(views[v].dom, std::string("cursor-") + roles[c]);
      // Normalised sync: each clip at the same fraction of its length.
      const double t = Number(a, "data-time");
      EXPECT_NEAR(t, playhead[v] / longest * durations[c], 2e-3);
      const TimelinePoint want = PointAt(timelines[c], t);
      EXPECT_NEAR(Number(a, "data-valence"), want.valence, 2e-3);
      EXPECT_NEAR(Number(a, "data-arousal"), want.arousal, 2e-3);
      // Drawn there on the disk (SVG y down).
      EXPECT_NEAR(Number(a, "cx"), want.valence, 2e-3);
      EXPECT_NEAR(Number(a, "cy"), -want.arousal, 2e-3);
      cursor[v][c][0] = Number(a, "data-valence");
      cursor[v][c][1] = Number(a, "data-arousal");
    }
    // The picture: the input's blue skeleton on the left of the stage, the
    // output's green one on its right (the disk panel, which has both
    // colours too, starts past 70% of the width).
    ASSERT_EQ(views[v].png_error, "") << png[v];
    const PngImage& img = views[v].png;
    ASSERT_EQ(img.width, 1200);
    EXPECT_GT(CountColour(img, {0x1f, 0x77, 0xb4}, 0, 420), 100) << png[v];
    EXPECT_GT(CountColour(img, {0x2c, 0xa0, 0x2c}, 440, 840), 100) << png[v];
  }
  for (int c = 0; c < 2; ++c) {
    EXPECT_GT(std::hypot(cursor[1][c][0] - cursor[0][c][0], cursor[1][c][1] - cursor[0][c][1]),
              1e-3)
        << roles[c] << "'s cursor did not move";
  }
  // The two times give different pictures of the skeletons.
  const PngImage& a = views[0].png;
  const PngImage& b = views[1].png;
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  int differ = 0;
  for (int y = 40; y < a.height - 40; ++y) {
    for (int x = 0; x < 840; ++x) differ += !Near(a.At(x, y), b.At(x, y), 8);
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
