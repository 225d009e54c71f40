// client/plot/svg_plot: geometry, word layout and the SVG document.
#include "client/plot/svg_plot.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <regex>
#include <string>
#include <vector>

#include "engine/model/emotion_space.h"

namespace circumplex::plot {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Angle of a canvas point seen from the centre, degrees in [0, 360), with
// arousal up (canvas y down).
double CanvasAngleDeg(const PlotGeometry& g, double x, double y) {
  double deg = std::atan2(g.CenterPx() - y, x - g.CenterPx()) * 180.0 / kPi;
  return deg < 0 ? deg + 360.0 : deg;
}

size_t Count(const std::string& s, const std::string& what) {
  size_t n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(SvgPlotValidity, AnyInputDrawsInsideTheDisk) {
  const PlotGeometry g;
  const CanvasPoint far = ToCanvas(g, {3.0, 0.0});
  EXPECT_NEAR(far.x_px, g.CenterPx() + g.radius_px, 1e-9);
  EXPECT_NEAR(far.y_px, g.CenterPx(), 1e-9);
  const CanvasPoint nan = ToCanvas(g, {std::numeric_limits<double>::quiet_NaN(), 0.5});
  EXPECT_EQ(nan.x_px, g.CenterPx());
  EXPECT_EQ(nan.y_px, g.CenterPx());

  CircumplexPlot p;
  p.title = "<clip> & \"friends\"";
  p.clip = AffectPoint{std::numeric_limits<double>::infinity(), 0.0};
  p.timeline = {{0.1, 0.1}, {std::numeric_limits<double>::quiet_NaN(), 0.0}, {5, 5}};
  const std::string svg = RenderCircumplexSvg(p);
  EXPECT_NE(svg.find("&lt;clip&gt; &amp; &quot;friends&quot;"), std::string::npos);
  EXPECT_EQ(svg.find("<clip>"), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
}

TEST(SvgPlotValidity, WriteFailsWithThePathInTheMessage) {
  const Status s = WriteSvgFile("/nonexistent-dir/plot.svg", "<svg/>");
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("/nonexistent-dir/plot.svg"), std::string::npos) << s.message();
}

TEST(SvgPlot, AxesPointTheWayRussellDrawsThem) {
  const PlotGeometry g;
  const CanvasPoint pleasant = ToCanvas(g, {1.0, 0.0});
  const CanvasPoint intense = ToCanvas(g, {0.0, 1.0});
  EXPECT_NEAR(pleasant.x_px, g.CenterPx() + g.radius_px, 1e-9);  // right
  EXPECT_NEAR(intense.y_px, g.CenterPx() - g.radius_px, 1e-9);   // up
  const std::string svg = RenderCircumplexSvg({});
  for (const char* label : {"valence", "arousal", "pleasant", "unpleasant", "intense", "mild"}) {
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  }
}

TEST(SvgPlot, EveryWordSitsAtItsAngleAndNoLabelsOverlap) {
  const PlotGeometry g;
  const std::vector<WordLabel> labels = LayoutWordLabels(g);
  ASSERT_EQ(labels.size(), EmotionWords().size());
  for (size_t i = 0; i < labels.size(); ++i) {
    const WordLabel& w = labels[i];
    SCOPED_TRACE(w.name);
    EXPECT_EQ(w.name, EmotionWords()[i].name);
    // The dot is on the unit circle at the word's exact angle.
    EXPECT_NEAR(std::hypot(w.dot.x_px - g.CenterPx(), w.dot.y_px - g.CenterPx()), g.radius_px,
                1e-6);
    EXPECT_LT(AngularDistanceDeg(CanvasAngleDeg(g, w.dot.x_px, w.dot.y_px), w.angle_deg), 1e-6);
    // The label stays near it (the tightest cluster spreads over ~30 degrees).
    EXPECT_LT(AngularDistanceDeg(w.label_angle_deg, w.angle_deg), 20.0);
    const double box_angle = CanvasAngleDeg(g, (w.box.left_px + w.box.right_px) / 2,
                                            (w.box.top_px + w.box.bottom_px) / 2);
    EXPECT_LT(AngularDistanceDeg(box_angle, w.angle_deg), 25.0);
    // On the canvas, and off the disk: the box's nearest point to the centre
    // lies outside the circle.
    EXPECT_GE(w.box.left_px, 0);
    EXPECT_GE(w.box.top_px, 0);
    EXPECT_LE(w.box.right_px, g.size_px);
    EXPECT_LE(w.box.bottom_px, g.size_px);
    const double nx = std::clamp(g.CenterPx(), w.box.left_px, w.box.right_px);
    const double ny = std::clamp(g.CenterPx(), w.box.top_px, w.box.bottom_px);
    EXPECT_GT(std::hypot(nx - g.CenterPx(), ny - g.CenterPx()), g.radius_px);
    for (size_t j = i + 1; j < labels.size(); ++j) {
      EXPECT_FALSE(w.box.Overlaps(labels[j].box)) << w.name << " overlaps " << labels[j].name;
    }
  }
  // Reading round the rim, labels keep the words' order.
  for (size_t i = 0; i < labels.size(); ++i) {
    const WordLabel& a = labels[i];
    const WordLabel& b = labels[(i + 1) % labels.size()];
    const double step = std::fmod(b.label_angle_deg - a.label_angle_deg + 360.0, 360.0);
    EXPECT_GT(step, 0.0) << a.name << " / " << b.name;
    EXPECT_LT(step, 180.0) << a.name << " / " << b.name;
  }
}

TEST(SvgPlot, DocumentPlacesWordsAndPointsWhereTheyBelong) {
  const PlotGeometry g;
  CircumplexPlot p;
  p.title = "131_01.bvh";
  p.clip = AffectPoint{0.3, -0.4};
  p.timeline = {{0.1, -0.2}, {0.3, -0.4}, {0.5, -0.3}, {0.4, -0.5}};
  const std::string svg = RenderCircumplexSvg(p, g);
  // Balanced elements (a cheap well-formedness check; the screenshot test
  // has Chromium parse it for real).
  EXPECT_EQ(Count(svg, "<g"), Count(svg, "</g>"));
  EXPECT_EQ(Count(svg, "<text"), Count(svg, "</text>"));
  EXPECT_EQ(Count(svg, "<svg"), 1u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);

  // Each word's dot, read back from the document, is at its angle.
  const std::regex word_re(
      "data-word=\"([a-z ]+)\" data-angle-deg=\"([0-9.]+)\"><circle cx=\"([0-9.]+)\" "
      "cy=\"([0-9.]+)\"");
  int words = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), word_re);
       it != std::sregex_iterator(); ++it, ++words) {
    const EmotionWord* w = FindWord((*it)[1].str());
    ASSERT_NE(w, nullptr) << (*it)[1];
    const double angle = CanvasAngleDeg(g, std::stod((*it)[3]), std::stod((*it)[4]));
    EXPECT_LT(AngularDistanceDeg(angle, w->angle_deg), 0.05) << w->name;
    EXPECT_NE(svg.find(">" + std::string(w->name) + "</text>"), std::string::npos) << w->name;
  }
  EXPECT_EQ(words, static_cast<int>(EmotionWords().size()));

  const CanvasPoint c = ToCanvas(g, *p.clip);
  char expected[128];
  std::snprintf(expected, sizeof(expected), "class=\"clip\" cx=\"%.2f\" cy=\"%.2f\"", c.x_px,
                c.y_px);
  EXPECT_NE(svg.find(expected), std::string::npos) << expected;
  EXPECT_NE(svg.find("clip (+0.30, \u22120.40)"), std::string::npos);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, std::regex("class=\"timeline\" points=\"([^\"]*)\"")));
  EXPECT_EQ(Count(m[1].str(), ","), p.timeline.size());
  // No stylize points: no arrows, no target.
  EXPECT_EQ(svg.find("class=\"arrow-achieved\""), std::string::npos);
  EXPECT_EQ(svg.find("class=\"target\""), std::string::npos);
}

TEST(SvgPlot, StylizeDrawsTargetAchievedAndAnArrowTowardsAchieved) {
  const PlotGeometry g;
  CircumplexPlot p;
  p.clip = AffectPoint{-0.5, -0.3};
  p.clip_label = "input";
  p.target = PointAtAngle(FindWord("happy")->angle_deg);
  p.achieved = AffectPoint{0.4, 0.1};
  p.highlight_words = {"Happy"};
  const std::string svg = RenderCircumplexSvg(p, g);
  EXPECT_NE(svg.find("class=\"target\""), std::string::npos);
  EXPECT_NE(svg.find("class=\"achieved\""), std::string::npos);
  EXPECT_NE(svg.find("font-weight=\"bold\">happy</text>"), std::string::npos);

  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      svg, m,
      std::regex("class=\"arrow-achieved\" x1=\"([0-9.]+)\" y1=\"([0-9.]+)\" x2=\"([0-9.]+)\" "
                 "y2=\"([0-9.]+)\"[^>]*marker-end")));
  const CanvasPoint from = ToCanvas(g, *p.clip), to = ToCanvas(g, *p.achieved);
  EXPECT_NEAR(std::stod(m[1]), from.x_px, 0.06);
  EXPECT_NEAR(std::stod(m[2]), from.y_px, 0.06);
  // The head stops just short of the achieved marker, on the line to it.
  const double ex = std::stod(m[3]), ey = std::stod(m[4]);
  const double left = std::hypot(to.x_px - ex, to.y_px - ey);
  EXPECT_GT(left, 8.0);
  EXPECT_LT(left, 15.0);
  const double cross =
      (ex - from.x_px) * (to.y_px - from.y_px) - (ey - from.y_px) * (to.x_px - from.x_px);
  EXPECT_LT(std::fabs(cross) / std::hypot(to.x_px - from.x_px, to.y_px - from.y_px), 0.2);
  EXPECT_NE(svg.find("class=\"arrow-target\""), std::string::npos);

  // Input and achieved on the same spot: no arrow (it would mean nothing).
  p.achieved = p.clip;
  p.target.reset();
  EXPECT_EQ(RenderCircumplexSvg(p, g).find("class=\"arrow-achieved\""), std::string::npos);
}

// The canvas points of the first polyline of class `cls` ("" when none).
std::vector<CanvasPoint> PolylinePoints(const std::string& svg, const std::string& cls) {
  std::vector<CanvasPoint> out;
  std::smatch m;
  if (!std::regex_search(svg, m, std::regex("class=\"" + cls + "\" points=\"([^\"]*)\""))) {
    return out;
  }
  const std::string points = m[1].str();
  const std::regex pair("([0-9.]+),([0-9.]+)");
  for (auto it = std::sregex_iterator(points.begin(), points.end(), pair);
       it != std::sregex_iterator(); ++it) {
    out.push_back({std::stod((*it)[1]), std::stod((*it)[2])});
  }
  return out;
}

TEST(SvgPlot, AnAskedCurveIsADashedPathThroughItsKeysWithTheirTimes) {
  const PlotGeometry g;
  CircumplexPlot p;
  p.clip = AffectPoint{-0.5, -0.3};
  p.clip_label = "input";
  p.target = AffectPoint{0.1, 0.2};
  p.target_label = "curve mean";
  p.achieved = AffectPoint{0.0, 0.1};
  p.achieved_timeline = {{-0.4, -0.2}, {0.0, 0.1}, {0.3, 0.4}};
  p.asked_curve = {{{-0.2, -0.6}, "0s"}, {{0.7, 0.5}, "2.5s"}, {{-0.6, -0.5}, "5.3s"}};
  const std::string svg = RenderCircumplexSvg(p, g);
  EXPECT_EQ(Count(svg, "<g"), Count(svg, "</g>"));
  EXPECT_EQ(Count(svg, "<text"), Count(svg, "</text>"));

  const std::vector<CanvasPoint> path = PolylinePoints(svg, "asked-curve");
  ASSERT_EQ(path.size(), p.asked_curve.size());
  for (size_t i = 0; i < path.size(); ++i) {
    const CanvasPoint want = ToCanvas(g, p.asked_curve[i].point);
    EXPECT_NEAR(path[i].x_px, want.x_px, 0.051) << "key " << i;
    EXPECT_NEAR(path[i].y_px, want.y_px, 0.051) << "key " << i;
  }
  // Dashed, in a colour of its own (not the target's red), a diamond per key
  // and its time beside it.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, std::regex("class=\"asked-curve\"[^>]*>")));
  EXPECT_NE(m[0].str().find("stroke-dasharray"), std::string::npos) << m[0];
  EXPECT_EQ(m[0].str().find("#d62728"), std::string::npos) << m[0];
  EXPECT_EQ(Count(svg, "class=\"asked-key\""), 3u);
  for (const char* label : {">0s</text>", ">2.5s</text>", ">5.3s</text>"}) {
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  }
  EXPECT_EQ(Count(svg, "class=\"asked-key-label\""), 3u);
  // The legend names it, and the target as the curve's mean; the achieved
  // timeline is drawn beside it.
  EXPECT_NE(svg.find(">asked curve</text>"), std::string::npos);
  EXPECT_NE(svg.find(">curve mean</text>"), std::string::npos);
  EXPECT_NE(svg.find("curve mean (+0.10, +0.20)"), std::string::npos);
  EXPECT_EQ(PolylinePoints(svg, "achieved-timeline").size(), 3u);

  // One key: its marker, no path; no label: nothing written beside it.
  p.asked_curve = {{{0.7, 0.5}, ""}};
  const std::string one = RenderCircumplexSvg(p, g);
  EXPECT_EQ(one.find("class=\"asked-curve\""), std::string::npos);
  EXPECT_EQ(Count(one, "class=\"asked-key\""), 1u);
  EXPECT_EQ(one.find("asked-key-label"), std::string::npos);

  // No curve: nothing of it, and the target is plain "target".
  p.asked_curve.clear();
  p.target_label = "target";
  const std::string none = RenderCircumplexSvg(p, g);
  EXPECT_EQ(none.find("asked-curve"), std::string::npos);
  EXPECT_EQ(none.find("asked-key"), std::string::npos);
  EXPECT_EQ(none.find(">asked curve</text>"), std::string::npos);
  EXPECT_NE(none.find(">target</text>"), std::string::npos);
}

TEST(SvgPlot, WritesTheFile) {
  const std::string path = ::testing::TempDir() + "/plot_test.svg";
  const std::string svg = RenderCircumplexSvg({});
  ASSERT_TRUE(WriteSvgFile(path, svg).ok());
  std::ifstream in(path);
  const std::string back((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(back, svg);
}

}  // namespace
}  // namespace circumplex::plot
