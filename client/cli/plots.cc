#include "client/cli/plots.h"

#include <cmath>
#include <cstdio>

namespace circumplex::cli {
namespace {

AffectPoint FromProto(const pb::AffectPoint& p) { return {p.valence(), p.arousal()}; }

std::vector<AffectPoint> Timeline(const pb::AnalyzeEmotionResponse& report) {
  std::vector<AffectPoint> points;
  points.reserve(report.timeline_size());
  for (const pb::WindowEmotion& w : report.timeline()) points.push_back(FromProto(w.point()));
  return points;
}

std::vector<AffectPoint> AchievedTimeline(const pb::StylizeSummary& summary) {
  std::vector<AffectPoint> points;
  points.reserve(summary.achieved_timeline_size());
  for (const pb::WindowEmotion& w : summary.achieved_timeline()) {
    points.push_back(FromProto(w.point()));
  }
  return points;
}

// The summary gives the asked keys as points; a key without one (not sent
// by this server) has nowhere to be drawn and is left out.
std::vector<plot::CurveKeyMark> AskedCurve(const pb::StylizeSummary& summary) {
  std::vector<plot::CurveKeyMark> keys;
  for (const pb::EmotionCurveKey& k : summary.asked_curve()) {
    if (k.has_point()) keys.push_back({FromProto(k.point()), CurveKeyTimeLabel(k.time_s())});
  }
  return keys;
}

std::string Point(const pb::AffectPoint& p, const std::string& word) {
  char buf[128];
  std::snprintf(buf, sizeof(buf), "(%+.2f, %+.2f) %s", p.valence(), p.arousal(), word.c_str());
  return buf;
}

}  // namespace

plot::CircumplexPlot AnalysisPlot(const pb::AnalyzeEmotionResponse& report,
                                  const std::string& title) {
  plot::CircumplexPlot p;
  p.title = title;
  char sub[256];
  std::snprintf(sub, sizeof(sub),
                "valence %+.2f, arousal %+.2f \u00b7 %s \u00b7 nearest word '%s' \u00b7 "
                "%d windows over %.1f s",
                report.point().valence(), report.point().arousal(), report.quadrant_name().c_str(),
                report.nearest_word().c_str(), report.timeline_size(), report.duration_s());
  p.subtitle = sub;
  if (report.has_confidence()) {
    std::snprintf(sub, sizeof(sub), " \u00b7 confidence %.2f%s", report.confidence(),
                  report.novelty() > 1.5 ? " (unlike the training data)" : "");
    p.subtitle += sub;
  }
  p.clip = FromProto(report.point());
  p.timeline = Timeline(report);
  p.highlight_words = {report.nearest_word()};
  return p;
}

std::string CurveKeyTimeLabel(double time_s) {
  if (!std::isfinite(time_s)) return "";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.1f", time_s);
  std::string text = buf;
  if (text.size() > 2 && text.compare(text.size() - 2, 2, ".0") == 0) text.resize(text.size() - 2);
  if (text == "-0") text = "0";
  return text + "s";
}

plot::CircumplexPlot StylizePlot(const pb::StylizeSummary& summary,
                                 const pb::AnalyzeEmotionResponse* input_report,
                                 const std::string& title) {
  plot::CircumplexPlot p;
  p.title = title;
  p.asked_curve = AskedCurve(summary);
  // With a curve, the summary's target is the curve's mean over time.
  const bool curve = summary.asked_curve_size() > 0;
  p.target_label = curve ? "curve mean" : "target";
  p.subtitle = "input " + Point(summary.input(), summary.input_word()) + "  \u2192  " +
               p.target_label + " " + Point(summary.target(), summary.target_word()) +
               "  \u2192  achieved " + Point(summary.achieved(), summary.achieved_word());
  p.clip = FromProto(summary.input());
  p.clip_label = "input";
  p.target = FromProto(summary.target());
  p.achieved = FromProto(summary.achieved());
  if (input_report != nullptr) p.timeline = Timeline(*input_report);
  p.achieved_timeline = AchievedTimeline(summary);
  p.highlight_words = {summary.target_word()};
  return p;
}

}  // namespace circumplex::cli
