// The circumplex as people know it, drawn as a standalone SVG file.
//
// The picture is Russell's disk: valence left (unpleasant) to right
// (pleasant), arousal bottom (mild) to top (intense), both axes labelled,
// the quadrants named faintly inside, and the engine's 28 emotion words
// (EmotionWords(), emotion_space.h) each marked by a dot on the unit circle at
// its exact angle. Several words share almost the same angle (calm, relaxed,
// satisfied, at ease and content span 7 degrees), so their labels cannot all
// sit at their dots: LayoutWordLabels spreads the labels along the rim until
// no two boxes overlap and joins each label to its dot with a short leader
// line, so every word still reads at its own angle. On top come the clip's
// timeline (a path through the per-window points), its point, and, for a
// stylised clip, the target and the achieved point with an arrow from the
// input to what was achieved (and a dashed one to what was asked); for an
// edit towards an emotion curve, also the curve asked for, a dashed path
// through diamond key markers labelled with their times, beside the
// output's own timeline.
//
// Pure C++ with no gRPC and no fonts: text widths are estimated from the
// character count (DejaVu Sans/Arial proportions), which is all the label
// layout needs. Points outside the disk (or non-finite) are clamped with
// ClampToDisk, so any input draws. Coordinates are pixels of a square canvas
// with y down; ToCanvas maps an AffectPoint there and is public so tests can
// check where things landed.
#ifndef CIRCUMPLEX_CLIENT_PLOT_SVG_PLOT_H_
#define CIRCUMPLEX_CLIENT_PLOT_SVG_PLOT_H_

#include <optional>
#include <string>
#include <vector>

#include "engine/common/status.h"
#include "engine/model/emotion_space.h"

namespace circumplex::plot {

struct PlotGeometry {
  double size_px = 800.0;    // the canvas is size_px x size_px
  double radius_px = 265.0;  // the unit circle
  double font_px = 13.0;     // emotion words
  double CenterPx() const { return size_px / 2.0; }
};

struct CanvasPoint {
  double x_px = 0.0;  // from the left edge
  double y_px = 0.0;  // from the top edge (down)
};

// Canvas position of an affect point (clamped into the disk first).
CanvasPoint ToCanvas(const PlotGeometry& g, const AffectPoint& p);

// Axis-aligned text box in canvas pixels.
struct LabelBox {
  double left_px = 0, top_px = 0, right_px = 0, bottom_px = 0;
  bool Overlaps(const LabelBox& o, double pad_px = 0.0) const;
};

struct WordLabel {
  std::string name;
  double angle_deg = 0.0;        // the word's own angle (Russell 1980)
  double label_angle_deg = 0.0;  // where its label ended up on the rim
  CanvasPoint dot;               // on the unit circle at angle_deg
  CanvasPoint text;              // text-anchor="middle" point (baseline)
  LabelBox box;
};

// Places every word of EmotionWords() around the disk: labels start at their
// word's angle just outside the circle and are pushed apart along the rim
// until no two boxes overlap. Deterministic.
std::vector<WordLabel> LayoutWordLabels(const PlotGeometry& g);

// Estimated width of `text` at `font_px` (sans-serif), pixels.
double EstimateTextWidthPx(const std::string& text, double font_px);

// One key of an asked emotion curve as drawn: where it is, and what to
// write beside its marker (its time, e.g. "2.5s"; empty: nothing).
struct CurveKeyMark {
  AffectPoint point;
  std::string label;
};

struct CircumplexPlot {
  std::string title;     // first line, e.g. the file name (escaped on output)
  std::string subtitle;  // second line, e.g. the numbers
  // The clip's emotion through time (per-window points), drawn as a path.
  std::vector<AffectPoint> timeline;
  // The clip's point: the analysed clip, or the stylised clip's input.
  std::optional<AffectPoint> clip;
  std::string clip_label = "clip";
  // Stylize only: asked for, and got (the output re-analysed).
  std::optional<AffectPoint> target;
  std::string target_label = "target";  // "curve mean" for a curve's target
  std::optional<AffectPoint> achieved;
  // Stylize towards a curve: its keys in time order (a path when there are
  // two or more, a marker for each).
  std::vector<CurveKeyMark> asked_curve;
  // The output's own timeline, when known (stylize).
  std::vector<AffectPoint> achieved_timeline;
  // Words drawn bold (e.g. the --to word and the nearest word).
  std::vector<std::string> highlight_words;
};

// The whole picture as an SVG 1.1 document.
std::string RenderCircumplexSvg(const CircumplexPlot& plot, const PlotGeometry& g = {});

// Writes `svg` to `path` (a temporary file, then rename).
Status WriteSvgFile(const std::string& path, const std::string& svg);

}  // namespace circumplex::plot

#endif  // CIRCUMPLEX_CLIENT_PLOT_SVG_PLOT_H_
