#include "client/plot/svg_plot.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace circumplex::plot {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Colours (the usual categorical palette, so the legend reads at a glance).
constexpr char kClipColor[] = "#1f77b4";
constexpr char kTargetColor[] = "#d62728";
constexpr char kAchievedColor[] = "#2ca02c";
// The asked curve: apart from the target's red, whose dashed arrow it
// would otherwise be taken for.
constexpr char kCurveColor[] = "#9467bd";
constexpr char kInk[] = "#222222";
constexpr char kFaintInk[] = "#777777";
constexpr char kFont[] = "DejaVu Sans, Arial, Helvetica, sans-serif";

// Gap between the circle and the nearest point of a word's label box, px.
constexpr double kLabelGapPx = 12.0;
// Labels closer than this count as overlapping, px.
constexpr double kLabelPadPx = 2.0;
// How far one relaxation round pushes two overlapping labels apart, degrees;
// small so the labels settle where they first stop overlapping.
constexpr double kPushStepDeg = 0.1;
constexpr int kMaxLayoutRounds = 5000;
// Markers' radii, px.
constexpr double kPointRadiusPx = 7.0;
constexpr double kTargetRadiusPx = 9.0;
constexpr double kAchievedRadiusPx = 10.0;
constexpr double kPointFontPx = 12.0;
// A curve key's diamond: half its diagonal, px; and its label's font.
constexpr double kKeyRadiusPx = 6.0;
constexpr double kKeyFontPx = 11.0;

std::string Num(double v, int decimals = 1) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

// "+0.52" / "−0.31" (a real minus sign reads better than a hyphen).
std::string Signed(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.2f", std::fabs(v));
  return std::string(v < 0 ? "\u2212" : "+") + buf;
}

std::string EscapeXml(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default:
        // Control characters are not allowed in XML 1.0 text.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n') {
          out += ' ';
        } else {
          out += c;
        }
    }
  }
  return out;
}

CanvasPoint AtAngle(const PlotGeometry& g, double angle_deg, double radius_px) {
  const double rad = angle_deg * kPi / 180.0;
  return {g.CenterPx() + radius_px * std::cos(rad), g.CenterPx() - radius_px * std::sin(rad)};
}

// The label box of a word whose label sits at `angle_deg`: the box lies
// outside the circle, touching the circle of radius R + gap at its point
// nearest the centre (roughly), so labels never cover the disk.
void PlaceLabel(const PlotGeometry& g, WordLabel* w) {
  const double width = EstimateTextWidthPx(w->name, g.font_px);
  const double height = g.font_px * 1.1;
  const double rad = w->label_angle_deg * kPi / 180.0;
  const double ux = std::cos(rad), uy = -std::sin(rad);
  const CanvasPoint anchor = AtAngle(g, w->label_angle_deg, g.radius_px + kLabelGapPx);
  const double cx = anchor.x_px + ux * width / 2.0;
  const double cy = anchor.y_px + uy * height / 2.0;
  w->box = {cx - width / 2.0, cy - height / 2.0, cx + width / 2.0, cy + height / 2.0};
  // Baseline a little below the box centre (about a third of the font size).
  w->text = {cx, cy + 0.35 * g.font_px};
}

// Signed smallest difference b - a, degrees in (-180, 180].
double AngleDelta(double a_deg, double b_deg) {
  double d = std::fmod(b_deg - a_deg, 360.0);
  if (d <= -180.0) d += 360.0;
  if (d > 180.0) d -= 360.0;
  return d;
}

std::string Polyline(const PlotGeometry& g, const std::vector<AffectPoint>& points) {
  std::string pts;
  for (const AffectPoint& p : points) {
    const CanvasPoint c = ToCanvas(g, p);
    if (!pts.empty()) pts += ' ';
    pts += Num(c.x_px) + "," + Num(c.y_px);
  }
  return pts;
}

std::string Text(const CanvasPoint& at, const std::string& text, double font_px,
                 const std::string& extra = "") {
  return "<text x=\"" + Num(at.x_px) + "\" y=\"" + Num(at.y_px) + "\" font-size=\"" + Num(font_px) +
         "\"" + (extra.empty() ? "" : " " + extra) + ">" + EscapeXml(text) + "</text>\n";
}

// A line from `from` to `to` ending `shorten_px` before `to` (so an arrow
// head stops at a marker's edge instead of covering it). Empty when the two
// points are too close for an arrow to mean anything.
std::string Arrow(const CanvasPoint& from, const CanvasPoint& to, double shorten_px,
                  const std::string& cls, const std::string& attrs) {
  const double dx = to.x_px - from.x_px, dy = to.y_px - from.y_px;
  const double len = std::hypot(dx, dy);
  if (len < shorten_px + 6.0) return "";
  const double k = (len - shorten_px) / len;
  return "<line class=\"" + cls + "\" x1=\"" + Num(from.x_px) + "\" y1=\"" + Num(from.y_px) +
         "\" x2=\"" + Num(from.x_px + dx * k) + "\" y2=\"" + Num(from.y_px + dy * k) + "\" " +
         attrs + "/>\n";
}

// The coordinates as drawn (clamped), so the label matches the marker.
std::string PointLabel(const AffectPoint& raw) {
  const AffectPoint p = ClampToDisk(raw);
  return "(" + Signed(p.valence) + ", " + Signed(p.arousal) + ")";
}

// Where a marker's label goes: the first of eight spots round the marker
// (right, left, then above and below) whose box stays on the canvas and
// clear of every obstacle; failing that, the spot with the least overlap.
LabelBox PlacePointLabel(const PlotGeometry& g, const CanvasPoint& at, double marker_radius_px,
                         double width_px, double height_px,
                         const std::vector<LabelBox>& obstacles) {
  const double x = at.x_px, y = at.y_px, d = marker_radius_px + 4.0;
  const double lefts[] = {x + d,
                          x - d - width_px,
                          x + 2,
                          x + 2,
                          x - 2 - width_px,
                          x - 2 - width_px,
                          x - width_px / 2,
                          x - width_px / 2};
  const double tops[] = {y - height_px / 2, y - height_px / 2,
                         y - d - height_px, y + d,
                         y - d - height_px, y + d,
                         y - d - height_px, y + d};
  LabelBox best;
  double best_overlap = -1.0;
  for (int i = 0; i < 8; ++i) {
    const LabelBox box{lefts[i], tops[i], lefts[i] + width_px, tops[i] + height_px};
    double overlap = 0.0;
    for (const LabelBox& o : obstacles) {
      const double w = std::min(box.right_px, o.right_px) - std::max(box.left_px, o.left_px);
      const double h = std::min(box.bottom_px, o.bottom_px) - std::max(box.top_px, o.top_px);
      if (w > 0 && h > 0) overlap += w * h;
    }
    // Off the canvas counts as overlap with the whole of what is off.
    const double off = std::max(0.0, -box.left_px) + std::max(0.0, box.right_px - g.size_px) +
                       std::max(0.0, -box.top_px) + std::max(0.0, box.bottom_px - g.size_px);
    overlap += off * height_px * 10;
    if (overlap == 0.0) return box;
    if (best_overlap < 0 || overlap < best_overlap) {
      best = box;
      best_overlap = overlap;
    }
  }
  return best;
}

}  // namespace

CanvasPoint ToCanvas(const PlotGeometry& g, const AffectPoint& p) {
  const AffectPoint q = ClampToDisk(p);
  return {g.CenterPx() + q.valence * g.radius_px, g.CenterPx() - q.arousal * g.radius_px};
}

bool LabelBox::Overlaps(const LabelBox& o, double pad_px) const {
  return left_px < o.right_px + pad_px && o.left_px < right_px + pad_px &&
         top_px < o.bottom_px + pad_px && o.top_px < bottom_px + pad_px;
}

double EstimateTextWidthPx(const std::string& text, double font_px) {
  // Advance widths in em, rounded up from DejaVu Sans (the widest of the
  // fonts named in the SVG), so estimates err towards more room.
  double em = 0.0;
  for (const char c : text) {
    if (std::strchr("iljtfr.,:;' |!", c) != nullptr) {
      em += 0.36;
    } else if (std::strchr("mwMW", c) != nullptr) {
      em += 0.92;
    } else if (c >= 'A' && c <= 'Z') {
      em += 0.72;
    } else if (static_cast<unsigned char>(c) >= 0x80) {
      em += 0.2;  // a UTF-8 byte; a character is 2-3 of them
    } else {
      em += 0.62;
    }
  }
  return em * font_px;
}

std::vector<WordLabel> LayoutWordLabels(const PlotGeometry& g) {
  std::vector<WordLabel> labels;
  for (const EmotionWord& word : EmotionWords()) {
    WordLabel w;
    w.name = word.name;
    w.angle_deg = word.angle_deg;
    w.label_angle_deg = word.angle_deg;
    w.dot = AtAngle(g, word.angle_deg, g.radius_px);
    labels.push_back(w);
  }
  for (WordLabel& w : labels) PlaceLabel(g, &w);
  // Relaxation: every overlapping pair moves apart along the rim, each label
  // away from the other, until no pair overlaps. The words come sorted by
  // angle, so ties in angle are broken by that order.
  for (int round = 0; round < kMaxLayoutRounds; ++round) {
    bool any = false;
    for (size_t i = 0; i < labels.size(); ++i) {
      for (size_t j = i + 1; j < labels.size(); ++j) {
        if (!labels[i].box.Overlaps(labels[j].box, kLabelPadPx)) continue;
        any = true;
        const double d = AngleDelta(labels[i].label_angle_deg, labels[j].label_angle_deg);
        const double sign = d >= 0.0 ? 1.0 : -1.0;
        labels[i].label_angle_deg -= sign * kPushStepDeg;
        labels[j].label_angle_deg += sign * kPushStepDeg;
      }
    }
    if (!any) break;
    for (WordLabel& w : labels) PlaceLabel(g, &w);
  }
  for (WordLabel& w : labels) {
    w.label_angle_deg = std::fmod(w.label_angle_deg + 360.0, 360.0);
  }
  return labels;
}

namespace {

// The document's opening: the XML declaration, the <svg> element sized to
// the canvas, the title, the arrow heads the arrows refer to by id, and a
// white background (so the picture reads the same on any viewer's backdrop).
void WriteDocumentStart(std::ostream& s, const CircumplexPlot& plot, const PlotGeometry& g) {
  const double size = g.size_px;
  s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" << Num(size, 0)
    << "\" height=\"" << Num(size, 0) << "\" viewBox=\"0 0 " << Num(size, 0) << " " << Num(size, 0)
    << "\" font-family=\"" << kFont << "\">\n";
  s << "<title>" << EscapeXml(plot.title.empty() ? "circumplex" : plot.title) << "</title>\n";
  s << "<defs>\n";
  for (const auto& [id, color] :
       {std::pair{"arrow-achieved", kAchievedColor}, std::pair{"arrow-target", kTargetColor}}) {
    s << "<marker id=\"" << id << "\" markerWidth=\"12\" markerHeight=\"12\" refX=\"11\" "
      << "refY=\"6\" orient=\"auto\" markerUnits=\"userSpaceOnUse\">"
      << "<path d=\"M0,0 L12,6 L0,12 z\" fill=\"" << color << "\"/></marker>\n";
  }
  s << "</defs>\n";
  s << "<rect class=\"background\" x=\"0\" y=\"0\" width=\"" << Num(size, 0) << "\" height=\""
    << Num(size, 0) << "\" fill=\"#ffffff\"/>\n";
}

// Quadrant tints, faint: Q1 red, Q2 yellow, Q3 green, Q4 blue (the colours
// people associate with anger, joy, calm and sadness), each with its name
// and meaning written inside at mid-angle.
void WriteQuadrants(std::ostream& s, const PlotGeometry& g) {
  const double c = g.CenterPx(), r = g.radius_px;
  struct Quad {
    double start_deg;
    const char* fill;
    const char* name;
    const char* line1;
    const char* line2;
  };
  const Quad quads[] = {{0, "#f4c542", "Q2", "intense", "pleasant"},
                        {90, "#e8554e", "Q1", "intense", "unpleasant"},
                        {180, "#4e79c8", "Q4", "mild", "unpleasant"},
                        {270, "#59b36a", "Q3", "mild", "pleasant"}};
  for (const Quad& q : quads) {
    const CanvasPoint a = AtAngle(g, q.start_deg, r), b = AtAngle(g, q.start_deg + 90, r);
    s << "<path class=\"quadrant\" d=\"M" << Num(c) << "," << Num(c) << " L" << Num(a.x_px) << ","
      << Num(a.y_px) << " A" << Num(r) << "," << Num(r) << " 0 0 0 " << Num(b.x_px) << ","
      << Num(b.y_px) << " Z\" fill=\"" << q.fill << "\" fill-opacity=\"0.10\"/>\n";
    const CanvasPoint label = AtAngle(g, q.start_deg + 45, 0.78 * r);
    s << Text({label.x_px, label.y_px - 4}, std::string(q.name) + " " + q.line1, 12,
              "text-anchor=\"middle\" fill=\"#999999\"")
      << Text({label.x_px, label.y_px + 11}, q.line2, 12,
              "text-anchor=\"middle\" fill=\"#999999\"");
  }
}

// The disk, the half-radius ring and the neutral ring with its name.
void WriteRings(std::ostream& s, const PlotGeometry& g) {
  const double c = g.CenterPx(), r = g.radius_px;
  s << "<circle class=\"disk\" cx=\"" << Num(c) << "\" cy=\"" << Num(c) << "\" r=\"" << Num(r)
    << "\" fill=\"none\" stroke=\"" << kInk << "\" stroke-width=\"1.5\"/>\n";
  s << "<circle cx=\"" << Num(c) << "\" cy=\"" << Num(c) << "\" r=\"" << Num(0.5 * r)
    << "\" fill=\"none\" stroke=\"#bbbbbb\" stroke-dasharray=\"4 4\"/>\n";
  s << "<circle class=\"neutral\" cx=\"" << Num(c) << "\" cy=\"" << Num(c) << "\" r=\""
    << Num(kNeutralRadius * r) << "\" fill=\"#ffffff\" fill-opacity=\"0.6\" stroke=\"#bbbbbb\" "
    << "stroke-dasharray=\"2 3\"/>\n";
  s << Text({c, c + kNeutralRadius * r - 5}, "neutral", 10,
            "text-anchor=\"middle\" fill=\"#999999\"");
}

// The two axes with ticks at +-0.5 and +-1, their names, and the meaning of
// each end.
void WriteAxes(std::ostream& s, const PlotGeometry& g) {
  const double c = g.CenterPx(), r = g.radius_px;
  s << "<g class=\"axes\" stroke=\"" << kInk << "\" stroke-width=\"1\">\n"
    << "<line x1=\"" << Num(c - r) << "\" y1=\"" << Num(c) << "\" x2=\"" << Num(c + r) << "\" y2=\""
    << Num(c) << "\"/>\n"
    << "<line x1=\"" << Num(c) << "\" y1=\"" << Num(c - r) << "\" x2=\"" << Num(c) << "\" y2=\""
    << Num(c + r) << "\"/>\n";
  for (const double t : {-1.0, -0.5, 0.5, 1.0}) {
    s << "<line x1=\"" << Num(c + t * r) << "\" y1=\"" << Num(c - 4) << "\" x2=\"" << Num(c + t * r)
      << "\" y2=\"" << Num(c + 4) << "\"/>\n"
      << "<line x1=\"" << Num(c - 4) << "\" y1=\"" << Num(c - t * r) << "\" x2=\"" << Num(c + 4)
      << "\" y2=\"" << Num(c - t * r) << "\"/>\n";
  }
  s << "</g>\n";
  const std::string axis_style = "fill=\"" + std::string(kInk) + "\" font-weight=\"bold\"";
  s << Text({c + r - 6, c - 8}, "valence \u2192", 14,
            "class=\"axis-label\" text-anchor=\"end\" " + axis_style)
    << Text({c + r - 6, c + 18}, "pleasant +1", 11, "text-anchor=\"end\" fill=\"#555555\"")
    << Text({c - r + 6, c + 18}, "\u22121 unpleasant", 11, "text-anchor=\"start\" fill=\"#555555\"")
    << Text({c + 8, c - r + 18}, "arousal \u2191", 14,
            "class=\"axis-label\" text-anchor=\"start\" " + axis_style)
    << Text({c - 8, c - r + 18}, "intense +1", 11, "text-anchor=\"end\" fill=\"#555555\"")
    << Text({c - 8, c + r - 8}, "mild \u22121", 11, "text-anchor=\"end\" fill=\"#555555\"");
}

// The boxes of the two axis names as WriteAxes places them, for the point
// labels to keep clear of.
std::vector<LabelBox> AxisNameBoxes(const PlotGeometry& g) {
  const double c = g.CenterPx(), r = g.radius_px;
  return {{c + r - 6 - EstimateTextWidthPx("valence ->", 14), c - 22, c + r - 6, c - 4},
          {c + 8, c - r + 4, c + 8 + EstimateTextWidthPx("arousal ->", 14), c - r + 22}};
}

// The emotion words: for each, a dot at its exact angle, a leader line to
// where its label ended up on the rim, and the label. Words named in
// plot.highlight_words are drawn bold in the target colour.
void WriteWords(std::ostream& s, const CircumplexPlot& plot, const PlotGeometry& g,
                const std::vector<WordLabel>& words) {
  const double r = g.radius_px;
  std::vector<std::string> highlight;
  for (const std::string& h : plot.highlight_words) {
    if (const EmotionWord* w = FindWord(h)) highlight.push_back(w->name);
  }
  s << "<g class=\"words\">\n";
  for (const WordLabel& w : words) {
    const bool bold = std::find(highlight.begin(), highlight.end(), w.name) != highlight.end();
    const CanvasPoint from = AtAngle(g, w.angle_deg, r + 2);
    const CanvasPoint to = AtAngle(g, w.label_angle_deg, r + kLabelGapPx - 1);
    s << "<g class=\"word\" data-word=\"" << EscapeXml(w.name) << "\" data-angle-deg=\""
      << Num(w.angle_deg) << "\">"
      << "<circle cx=\"" << Num(w.dot.x_px, 2) << "\" cy=\"" << Num(w.dot.y_px, 2)
      << "\" r=\"3\" fill=\"" << kInk << "\"/>"
      << "<line x1=\"" << Num(from.x_px) << "\" y1=\"" << Num(from.y_px) << "\" x2=\""
      << Num(to.x_px) << "\" y2=\"" << Num(to.y_px) << "\" stroke=\"" << kFaintInk
      << "\" stroke-width=\"0.8\"/>"
      << "<text x=\"" << Num(w.text.x_px) << "\" y=\"" << Num(w.text.y_px) << "\" font-size=\""
      << Num(g.font_px) << "\" text-anchor=\"middle\" fill=\"" << (bold ? kTargetColor : kInk)
      << "\"" << (bold ? " font-weight=\"bold\"" : "") << ">" << EscapeXml(w.name)
      << "</text></g>\n";
  }
  s << "</g>\n";
}

// The clip's timeline (with its start marked) and the output's, each drawn
// only when it has two points or more; they go under everything after them.
void WriteTimelines(std::ostream& s, const CircumplexPlot& plot, const PlotGeometry& g) {
  if (plot.timeline.size() >= 2) {
    s << "<polyline class=\"timeline\" points=\"" << Polyline(g, plot.timeline)
      << "\" fill=\"none\" stroke=\"" << kClipColor
      << "\" stroke-opacity=\"0.55\" stroke-width=\"1.6\" stroke-linejoin=\"round\"/>\n";
    const CanvasPoint start = ToCanvas(g, plot.timeline.front());
    s << "<circle class=\"timeline-start\" cx=\"" << Num(start.x_px) << "\" cy=\""
      << Num(start.y_px) << "\" r=\"3.5\" fill=\"#ffffff\" stroke=\"" << kClipColor
      << "\" stroke-width=\"1.5\"/>\n";
  }
  if (plot.achieved_timeline.size() >= 2) {
    s << "<polyline class=\"achieved-timeline\" points=\"" << Polyline(g, plot.achieved_timeline)
      << "\" fill=\"none\" stroke=\"" << kAchievedColor
      << "\" stroke-opacity=\"0.5\" stroke-width=\"1.6\" stroke-linejoin=\"round\"/>\n";
  }
}

// The asked curve: a dashed path through its keys (two or more), then a
// diamond at each key, in time order; under the arrows and markers.
void WriteAskedCurve(std::ostream& s, const CircumplexPlot& plot, const PlotGeometry& g) {
  if (plot.asked_curve.empty()) return;
  std::vector<AffectPoint> keys;
  keys.reserve(plot.asked_curve.size());
  for (const CurveKeyMark& k : plot.asked_curve) keys.push_back(k.point);
  if (keys.size() >= 2) {
    s << "<polyline class=\"asked-curve\" points=\"" << Polyline(g, keys)
      << "\" fill=\"none\" stroke=\"" << kCurveColor
      << "\" stroke-width=\"2\" stroke-dasharray=\"8 5\" stroke-linejoin=\"round\"/>\n";
  }
  s << "<g class=\"asked-curve-keys\">\n";
  for (const AffectPoint& p : keys) {
    const CanvasPoint c = ToCanvas(g, p);
    const double r = kKeyRadiusPx;
    s << "<path class=\"asked-key\" d=\"M" << Num(c.x_px) << "," << Num(c.y_px - r) << " L"
      << Num(c.x_px + r) << "," << Num(c.y_px) << " L" << Num(c.x_px) << "," << Num(c.y_px + r)
      << " L" << Num(c.x_px - r) << "," << Num(c.y_px) << " Z\" fill=\"#ffffff\" stroke=\""
      << kCurveColor << "\" stroke-width=\"2\"/>\n";
  }
  s << "</g>\n";
}

// Arrows from the input: to the target dashed (what was asked), to the
// achieved point solid (what was got).
void WriteArrows(std::ostream& s, const CircumplexPlot& plot, const PlotGeometry& g) {
  if (plot.clip && plot.target) {
    s << Arrow(ToCanvas(g, *plot.clip), ToCanvas(g, *plot.target), kTargetRadiusPx + 1,
               "arrow-target",
               "stroke=\"" + std::string(kTargetColor) +
                   "\" stroke-width=\"1.5\" stroke-dasharray=\"6 4\" "
                   "marker-end=\"url(#arrow-target)\"");
  }
  if (plot.clip && plot.achieved) {
    s << Arrow(ToCanvas(g, *plot.clip), ToCanvas(g, *plot.achieved), kAchievedRadiusPx + 2,
               "arrow-achieved",
               "stroke=\"" + std::string(kAchievedColor) +
                   "\" stroke-width=\"3\" marker-end=\"url(#arrow-achieved)\"");
  }
}

// A point drawn on the disk, with the label that is to go next to it.
struct Marker {
  CanvasPoint at;
  double radius_px;
  std::string text;  // empty: no label
  const char* color;
  double font_px = kPointFontPx;
  const char* label_class = "point-label";
};

// The target, clip and achieved markers, in that order; returns them (in
// the same order, after the asked curve's keys, which WriteAskedCurve drew)
// for WritePointLabels.
std::vector<Marker> WriteMarkers(std::ostream& s, const CircumplexPlot& plot,
                                 const PlotGeometry& g) {
  std::vector<Marker> markers;
  for (const CurveKeyMark& k : plot.asked_curve) {
    markers.push_back(
        {ToCanvas(g, k.point), kKeyRadiusPx, k.label, kCurveColor, kKeyFontPx, "asked-key-label"});
  }
  if (plot.target) {
    const CanvasPoint t = ToCanvas(g, *plot.target);
    s << "<g class=\"target\"><circle cx=\"" << Num(t.x_px, 2) << "\" cy=\"" << Num(t.y_px, 2)
      << "\" r=\"" << Num(kTargetRadiusPx) << "\" fill=\"#ffffff\" stroke=\"" << kTargetColor
      << "\" stroke-width=\"2.5\"/><circle cx=\"" << Num(t.x_px, 2) << "\" cy=\"" << Num(t.y_px, 2)
      << "\" r=\"3\" fill=\"" << kTargetColor << "\"/></g>\n";
    markers.push_back(
        {t, kTargetRadiusPx, plot.target_label + " " + PointLabel(*plot.target), kTargetColor});
  }
  if (plot.clip) {
    const CanvasPoint p = ToCanvas(g, *plot.clip);
    s << "<circle class=\"clip\" cx=\"" << Num(p.x_px, 2) << "\" cy=\"" << Num(p.y_px, 2)
      << "\" r=\"" << Num(kPointRadiusPx) << "\" fill=\"" << kClipColor
      << "\" stroke=\"#ffffff\" stroke-width=\"1.5\"/>\n";
    markers.push_back(
        {p, kPointRadiusPx, plot.clip_label + " " + PointLabel(*plot.clip), kClipColor});
  }
  if (plot.achieved) {
    // A ring, drawn last: when the edit barely moved the clip, the input's
    // dot still shows inside it.
    const CanvasPoint a = ToCanvas(g, *plot.achieved);
    s << "<circle class=\"achieved\" cx=\"" << Num(a.x_px, 2) << "\" cy=\"" << Num(a.y_px, 2)
      << "\" r=\"" << Num(kAchievedRadiusPx) << "\" fill=\"none\" stroke=\"" << kAchievedColor
      << "\" stroke-width=\"3.5\"/>\n";
    markers.push_back(
        {a, kAchievedRadiusPx + 2, "achieved " + PointLabel(*plot.achieved), kAchievedColor});
  }
  return markers;
}

// Each marker's label, placed where it covers no marker, none of
// `fixed_boxes` (axis names, words) and no label placed before it. Drawn
// after all the markers so a label's halo never hides one.
void WritePointLabels(std::ostream& s, const std::vector<Marker>& markers,
                      const std::vector<LabelBox>& fixed_boxes, const PlotGeometry& g) {
  std::vector<LabelBox> obstacles = fixed_boxes;
  for (const Marker& m : markers) {
    obstacles.push_back({m.at.x_px - m.radius_px, m.at.y_px - m.radius_px, m.at.x_px + m.radius_px,
                         m.at.y_px + m.radius_px});
  }
  // The clip's label first (it is the subject), then achieved, then target;
  // the curve keys' time labels last, in the room that is left.
  for (auto it = markers.rbegin(); it != markers.rend(); ++it) {
    if (it->text.empty()) continue;
    const LabelBox box =
        PlacePointLabel(g, it->at, it->radius_px, EstimateTextWidthPx(it->text, it->font_px) * 1.08,
                        it->font_px * 1.2, obstacles);
    obstacles.push_back(box);
    s << Text({box.left_px, box.bottom_px - 0.28 * it->font_px}, it->text, it->font_px,
              std::string("class=\"") + it->label_class + "\" fill=\"" + it->color +
                  "\" font-weight=\"bold\" stroke=\"#ffffff\" stroke-width=\"3\" "
                  "paint-order=\"stroke\"");
  }
}

// The title (a default when the plot has none) and the subtitle, top left.
void WriteTitles(std::ostream& s, const CircumplexPlot& plot) {
  s << Text({16, 28}, plot.title.empty() ? "Russell's circumplex" : plot.title, 17,
            "class=\"title\" font-weight=\"bold\" fill=\"" + std::string(kInk) + "\"");
  if (!plot.subtitle.empty()) {
    s << Text({16, 48}, plot.subtitle, 12, "class=\"subtitle\" fill=\"#444444\"");
  }
}

// One legend row: what kind of mark it explains, and its text.
struct LegendEntry {
  std::string kind, text;
};

// A legend row for each thing the plot draws, always in the same order.
std::vector<LegendEntry> LegendEntries(const CircumplexPlot& plot) {
  std::vector<LegendEntry> legend;
  if (plot.clip) legend.push_back({"clip", plot.clip_label + " point"});
  if (plot.timeline.size() >= 2) legend.push_back({"timeline", plot.clip_label + " timeline"});
  if (plot.target) legend.push_back({"target", plot.target_label});
  if (!plot.asked_curve.empty()) legend.push_back({"asked-curve", "asked curve"});
  if (plot.achieved) legend.push_back({"achieved", "achieved (re-analysed)"});
  if (plot.achieved_timeline.size() >= 2)
    legend.push_back({"achieved-timeline", "achieved timeline"});
  return legend;
}

// The legend, bottom left, its last row 14 px above the bottom edge: per
// row a small copy of the mark (a marker or a line) and its text.
void WriteLegend(std::ostream& s, const CircumplexPlot& plot, const PlotGeometry& g) {
  const std::vector<LegendEntry> legend = LegendEntries(plot);
  const double row_px = 18, x0 = 16;
  double y = g.size_px - 14 - row_px * (legend.size() - 1);
  s << "<g class=\"legend\">\n";
  for (const LegendEntry& e : legend) {
    if (e.kind == "clip") {
      s << "<circle cx=\"" << Num(x0 + 8) << "\" cy=\"" << Num(y - 4) << "\" r=\"6\" fill=\""
        << kClipColor << "\"/>";
    } else if (e.kind == "achieved") {
      s << "<circle cx=\"" << Num(x0 + 8) << "\" cy=\"" << Num(y - 4)
        << "\" r=\"6\" fill=\"none\" stroke=\"" << kAchievedColor << "\" stroke-width=\"3\"/>";
    } else if (e.kind == "target") {
      s << "<circle cx=\"" << Num(x0 + 8) << "\" cy=\"" << Num(y - 4)
        << "\" r=\"6\" fill=\"#ffffff\" stroke=\"" << kTargetColor << "\" stroke-width=\"2\"/>";
    } else if (e.kind == "asked-curve") {
      s << "<line x1=\"" << Num(x0) << "\" y1=\"" << Num(y - 4) << "\" x2=\"" << Num(x0 + 16)
        << "\" y2=\"" << Num(y - 4) << "\" stroke=\"" << kCurveColor
        << "\" stroke-width=\"2\" stroke-dasharray=\"5 3\"/>";
    } else {
      s << "<line x1=\"" << Num(x0) << "\" y1=\"" << Num(y - 4) << "\" x2=\"" << Num(x0 + 16)
        << "\" y2=\"" << Num(y - 4) << "\" stroke=\""
        << (e.kind == "timeline" ? kClipColor : kAchievedColor) << "\" stroke-width=\"2\"/>";
    }
    s << Text({x0 + 24, y}, e.text, 12, "fill=\"" + std::string(kInk) + "\"");
    y += row_px;
  }
  s << "</g>\n";
}

}  // namespace

// Layers from the bottom up: each later one is drawn over the earlier ones.
std::string RenderCircumplexSvg(const CircumplexPlot& plot, const PlotGeometry& g) {
  std::ostringstream s;
  WriteDocumentStart(s, plot, g);
  WriteQuadrants(s, g);
  WriteRings(s, g);
  WriteAxes(s, g);
  const std::vector<WordLabel> words = LayoutWordLabels(g);
  WriteWords(s, plot, g, words);
  // What the point labels must keep clear of: the axis names, the words.
  std::vector<LabelBox> fixed_boxes = AxisNameBoxes(g);
  for (const WordLabel& w : words) fixed_boxes.push_back(w.box);
  WriteTimelines(s, plot, g);
  WriteAskedCurve(s, plot, g);
  WriteArrows(s, plot, g);
  const std::vector<Marker> markers = WriteMarkers(s, plot, g);
  WritePointLabels(s, markers, fixed_boxes, g);
  WriteTitles(s, plot);
  WriteLegend(s, plot, g);
  s << "</svg>\n";
  return s.str();
}

Status WriteSvgFile(const std::string& path, const std::string& svg) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      return Status(StatusCode::kNotFound, "cannot write " + path + ": " + std::strerror(errno));
    }
    out << svg;
    out.close();
    if (!out) {
      std::remove(tmp.c_str());
      return InternalError("cannot write " + path + ": " + std::strerror(errno));
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(tmp.c_str());
    return InternalError("cannot write " + path + ": " + reason);
  }
  return Status::Ok();
}

}  // namespace circumplex::plot
