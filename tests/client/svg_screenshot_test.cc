// The circumplex plot as a browser shows it: headless Chromium renders the
// SVG to a PNG, and the test decodes the pixels and checks that the picture
// is there (not blank, not an XML error page) and that the markers landed in
// their colours where the geometry says. The PNG is kept at
// <build>/tests/svg_screenshot.png for people to look at.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <string>

#include "client/plot/svg_plot.h"
#include "engine/model/emotion_space.h"
#include "tests/client/png_image.h"
#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using plot::CanvasPoint;
using plot::CircumplexPlot;
using plot::PlotGeometry;
using testing::PngImage;
using testing::Rgb;

std::string FindChromium() {
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    const auto r = testing::RunCommand(std::string("command -v ") + name);
    if (r.exit_code == 0 && !r.out.empty()) return r.out.substr(0, r.out.find('\n'));
  }
  return "";
}

// Renders `svg_path` at 800 x 800 into `png_path`; returns the tool's output.
testing::CommandResult Screenshot(const std::string& chromium, const std::string& svg_path,
                                  const std::string& png_path) {
  // A profile of its own, so parallel runs never share Chromium's lock.
  const std::string profile =
      ::testing::TempDir() + "/chromium-profile-" + std::to_string(getpid());
  std::remove(png_path.c_str());
  return testing::RunCommand(
      "timeout 120 " + chromium +
      " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
      " --disable-background-networking --disable-component-update --disable-sync"
      " --user-data-dir=" +
      profile + " --screenshot=" + png_path + " --window-size=800,800 file://" + svg_path);
}

bool Near(const Rgb& a, const Rgb& b, int tol) {
  return std::abs(a.r - b.r) <= tol && std::abs(a.g - b.g) <= tol && std::abs(a.b - b.b) <= tol;
}

// Dark pixels (text, lines) in a box.
int DarkPixels(const PngImage& img, int x0, int y0, int x1, int y1) {
  int n = 0;
  for (int y = std::max(0, y0); y < std::min(img.height, y1); ++y) {
    for (int x = std::max(0, x0); x < std::min(img.width, x1); ++x) {
      const Rgb p = img.At(x, y);
      if (p.r + p.g + p.b < 3 * 110) ++n;
    }
  }
  return n;
}

TEST(SvgScreenshot, ChromiumShowsTheCircumplex) {
  const std::string chromium = FindChromium();
  if (chromium.empty()) {
    GTEST_SKIP() << "chromium not installed (scripts/setup-deps installs it)";
  }
  const PlotGeometry g;  // 800 x 800, as the window
  CircumplexPlot p;
  p.title = "131_01.bvh \u2192 happy";
  p.subtitle = "input (\u22120.40, \u22120.35) \u00b7 target happy \u00b7 achieved (+0.45, +0.20)";
  for (int i = 0; i <= 60; ++i) {
    const double t = i / 60.0;
    p.timeline.push_back({-0.4 + 0.2 * std::sin(6 * t), -0.35 + 0.15 * std::cos(9 * t)});
  }
  p.clip = AffectPoint{-0.40, -0.35};
  p.clip_label = "input";
  p.target = PointAtAngle(FindWord("happy")->angle_deg);
  p.achieved = AffectPoint{0.45, 0.20};
  p.highlight_words = {"happy"};
  const std::string svg_path = ::testing::TempDir() + "/circumplex_screenshot.svg";
  ASSERT_TRUE(plot::WriteSvgFile(svg_path, plot::RenderCircumplexSvg(p, g)).ok());

  const std::string png_path = testing::BinaryDir() + "/tests/svg_screenshot.png";
  const auto run = Screenshot(chromium, svg_path, png_path);
  std::ifstream in(png_path, std::ios::binary);
  ASSERT_TRUE(in) << "no screenshot at " << png_path << "; chromium said:\n" << run.out;
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  PngImage img;
  const std::string error = testing::DecodePng(bytes, &img);
  ASSERT_EQ(error, "") << png_path;
  ASSERT_EQ(img.width, 800);
  ASSERT_EQ(img.height, 800);

  // Not blank: plenty of non-white pixels and many colours.
  int non_white = 0;
  std::set<int> colours;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const Rgb c = img.At(x, y);
      if (c.r < 245 || c.g < 245 || c.b < 245) ++non_white;
      colours.insert((c.r >> 3) << 10 | (c.g >> 3) << 5 | (c.b >> 3));
    }
  }
  EXPECT_GT(non_white, 800 * 800 / 20) << "mostly blank";
  EXPECT_GT(colours.size(), 50u);

  // The markers, in their colours, where ToCanvas says (so the SVG parsed
  // and the y axis points up).
  const CanvasPoint input = plot::ToCanvas(g, *p.clip);
  const CanvasPoint achieved = plot::ToCanvas(g, *p.achieved);
  const CanvasPoint target = plot::ToCanvas(g, *p.target);
  EXPECT_TRUE(
      Near(img.At(std::lround(input.x_px), std::lround(input.y_px)), {0x1f, 0x77, 0xb4}, 40));
  // The achieved marker is a green ring of radius 10 px.
  EXPECT_TRUE(Near(img.At(std::lround(achieved.x_px + 10), std::lround(achieved.y_px)),
                   {0x2c, 0xa0, 0x2c}, 40));
  EXPECT_TRUE(Near(img.At(std::lround(achieved.x_px), std::lround(achieved.y_px - 10)),
                   {0x2c, 0xa0, 0x2c}, 40));
  EXPECT_TRUE(
      Near(img.At(std::lround(target.x_px), std::lround(target.y_px)), {0xd6, 0x27, 0x28}, 40));
  // The arrow's shaft, halfway from input to achieved, is green.
  EXPECT_TRUE(Near(img.At(std::lround((input.x_px + achieved.x_px) / 2),
                          std::lround((input.y_px + achieved.y_px) / 2)),
                   {0x2c, 0xa0, 0x2c}, 60));
  // The disk's rim is drawn (dark) at the bottom of the circle...
  EXPECT_GT(DarkPixels(img, 395, static_cast<int>(g.CenterPx() + g.radius_px) - 2, 405,
                       static_cast<int>(g.CenterPx() + g.radius_px) + 2),
            0);
  // ...and every word's label box has text in it.
  for (const plot::WordLabel& w : plot::LayoutWordLabels(g)) {
    EXPECT_GT(
        DarkPixels(img, static_cast<int>(w.box.left_px), static_cast<int>(w.box.top_px),
                   static_cast<int>(w.box.right_px) + 1, static_cast<int>(w.box.bottom_px) + 1),
        10)
        << w.name;
  }
  // The top-right corner is empty background.
  EXPECT_EQ(DarkPixels(img, 740, 60, 800, 100), 0);
}

}  // namespace
}  // namespace circumplex
