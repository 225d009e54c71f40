// The preview page (client/preview) as headless Chromium shows it, for the
// tests of both commands that write it (offline_preview_test.cc,
// cli_stylize_preview_test.cc): one Chromium run gives the DOM after load,
// the console messages and a screenshot; helpers read the state the page
// writes into its DOM (client/preview/README.md) and the clips' timelines
// to compare the cursors with.
#ifndef CIRCUMPLEX_TESTS_CLIENT_PREVIEW_PAGE_VIEW_H_
#define CIRCUMPLEX_TESTS_CLIENT_PREVIEW_PAGE_VIEW_H_

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "tests/client/png_image.h"
#include "tests/support/run_command.h"

namespace circumplex::testing {

// Chromium's path, or "" when none is installed.
inline std::string FindChromium() {
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    const auto r = RunCommand(std::string("command -v ") + name);
    if (r.exit_code == 0 && !r.out.empty()) return r.out.substr(0, r.out.find('\n'));
  }
  return "";
}

// The whole file ("" when it cannot be read).
inline std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The attributes of the element with id `id` in `html` (double-quoted, as
// Chromium serialises them).
inline std::map<std::string, std::string> Attributes(const std::string& html,
                                                     const std::string& id) {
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

// An attribute as a number; NaN when it is not there.
inline double Number(const std::map<std::string, std::string>& attrs, const std::string& name) {
  const auto it = attrs.find(name);
  return it == attrs.end() ? NAN : std::strtod(it->second.c_str(), nullptr);
}

// (frames - 1) x frame time: a clip's length as three's BVHLoader plays it.
inline double BvhDuration(const std::string& path) {
  std::istringstream in(ReadWholeFile(path));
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

// Linear between window centres, the end windows outside them (as the
// page's pointAt).
inline TimelinePoint PointAt(const std::vector<TimelinePoint>& tl, double t) {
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

// Opens `page` at `fragment` in a 1200 x 700 window with SwiftShader WebGL;
// its profile, DOM dump and log go into `work_dir`, the screenshot to
// `png_path`.
inline PageView OpenPreviewPage(const std::string& chromium, const std::string& page,
                                const std::string& fragment, const std::string& png_path,
                                const std::string& work_dir) {
  const std::string profile = work_dir + "/chromium-profile";
  const std::string dom_path = work_dir + "/dom.html";
  const std::string log_path = work_dir + "/chromium.log";
  std::remove(png_path.c_str());
  RunCommand("timeout 120 " + chromium +
             " --headless=new --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader"
             " --disable-quic --no-first-run --disable-background-networking"
             " --disable-component-update --disable-sync --enable-logging=stderr --v=0"
             " --user-data-dir=" +
             profile + " --window-size=1200,700 --dump-dom --screenshot=" + png_path + " 'file://" +
             page + "#" + fragment + "' >" + dom_path + " 2>" + log_path);
  PageView v;
  v.dom = ReadWholeFile(dom_path);
  std::istringstream log(ReadWholeFile(log_path));
  for (std::string line; std::getline(log, line);) {
    if (line.find(":CONSOLE") != std::string::npos) v.console += line + "\n";
  }
  v.png_error = DecodePng(ReadWholeFile(png_path), &v.png);
  return v;
}

inline bool NearColour(const Rgb& a, const Rgb& b, int tol) {
  return std::abs(a.r - b.r) <= tol && std::abs(a.g - b.g) <= tol && std::abs(a.b - b.b) <= tol;
}

// Pixels near colour `c` in columns [x0, x1), 40 px clear of the top and
// bottom edges.
inline int CountColour(const PngImage& img, const Rgb& c, int x0, int x1) {
  int n = 0;
  for (int y = 40; y < img.height - 40; ++y) {
    for (int x = x0; x < x1; ++x) n += NearColour(img.At(x, y), c, 40);
  }
  return n;
}

// The skeletons' colours (preview.js COLORS).
inline constexpr Rgb kInputBlue{0x1f, 0x77, 0xb4};
inline constexpr Rgb kOutputGreen{0x2c, 0xa0, 0x2c};

// One written page as a file: nothing to fetch (no external script, style
// sheet or image), three.js and its licence in it, the data filled in, both
// clips' BVH texts there.
inline void ExpectSelfContainedPage(const std::string& page) {
  EXPECT_NE(page.find("three 0.187.0 (MIT)"), std::string::npos);
  EXPECT_NE(page.find("Permission is hereby granted, free of charge"), std::string::npos);
  EXPECT_EQ(page.find("<script src"), std::string::npos);
  EXPECT_EQ(page.find("<link"), std::string::npos);
  EXPECT_EQ(page.find("<img"), std::string::npos);
  EXPECT_EQ(page.find("@CIRCUMPLEX_PREVIEW_DATA@"), std::string::npos);
  EXPECT_NE(page.find("\"role\":\"input\""), std::string::npos);
  EXPECT_NE(page.find("\"role\":\"output\""), std::string::npos);
  size_t texts = 0;
  for (size_t at = page.find("\"bvh\":\""); at != std::string::npos;
       at = page.find("\"bvh\":\"", at + 1)) {
    ++texts;
  }
  EXPECT_EQ(texts, 2u) << "both clips' BVH texts";
}

// What a test knows of one of the page's clips: its length and timeline.
struct ClipTruth {
  const char* role;  // "input" or "output"
  double duration_s;
  std::vector<TimelinePoint> timeline;
};

// One view of a loaded page with the playhead at `playhead` (normalised
// sync): ready, no error and nothing logged to the console; both skeletons'
// bones counted; each clip's cursor at the same fraction of its own length,
// on its timeline there and drawn there; and in the screenshot `png_path`,
// the input's blue skeleton on the left of the stage and the output's green
// one on its right (the disk panel, which has both colours too, starts past
// 70% of the width). Returns each cursor's [valence, arousal].
inline std::array<std::array<double, 2>, 2> ExpectBothClipsPlaying(
    const PageView& view, double playhead, const std::array<ClipTruth, 2>& clips,
    const std::string& png_path) {
  std::array<std::array<double, 2>, 2> cursors{};
  EXPECT_EQ(view.console, "") << "the page logged to the console";
  const auto status = Attributes(view.dom, "status");
  EXPECT_EQ(status.count("data-state") ? status.at("data-state") : "", "ready")
      << view.dom.substr(std::min(view.dom.size(), view.dom.find("id=\"status\"")), 400);
  EXPECT_EQ(Number(status, "data-errors"), 0);
  EXPECT_NEAR(Number(status, "data-t"), playhead, 1e-3);
  EXPECT_GT(Number(status, "data-bones-input"), 10);
  EXPECT_GT(Number(status, "data-bones-output"), 10);
  const double longest = std::max(clips[0].duration_s, clips[1].duration_s);
  for (int c = 0; c < 2; ++c) {
    SCOPED_TRACE(clips[c].role);
    if (clips[c].timeline.empty()) {
      ADD_FAILURE() << "no timeline to compare the cursor with";
      continue;
    }
    const auto a = Attributes(view.dom, std::string("cursor-") + clips[c].role);
    const double t = Number(a, "data-time");
    EXPECT_NEAR(t, playhead / longest * clips[c].duration_s, 2e-3);
    const TimelinePoint want = PointAt(clips[c].timeline, t);
    EXPECT_NEAR(Number(a, "data-valence"), want.valence, 2e-3);
    EXPECT_NEAR(Number(a, "data-arousal"), want.arousal, 2e-3);
    // Drawn there on the disk (SVG y down).
    EXPECT_NEAR(Number(a, "cx"), want.valence, 2e-3);
    EXPECT_NEAR(Number(a, "cy"), -want.arousal, 2e-3);
    cursors[c] = {Number(a, "data-valence"), Number(a, "data-arousal")};
  }
  EXPECT_EQ(view.png_error, "") << png_path;
  if (view.png_error.empty()) {
    EXPECT_EQ(view.png.width, 1200);
    EXPECT_GT(CountColour(view.png, kInputBlue, 0, 420), 100) << png_path;
    EXPECT_GT(CountColour(view.png, kOutputGreen, 440, 840), 100) << png_path;
  }
  return cursors;
}

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_CLIENT_PREVIEW_PAGE_VIEW_H_
