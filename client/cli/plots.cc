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

plot::CircumplexPlot StylizePlot(const pb::StylizeSummary& summary,
                                 const pb::AnalyzeEmotionResponse* input_report,
                                 const pb::AnalyzeEmotionResponse* output_report,
                                 const std::string& title) {
  plot::CircumplexPlot p;
  p.title = title;
  p.subtitle = "input " + Point(summary.input(), summary.input_word()) + "  \u2192  target " +
               Point(summary.target(), summary.target_word()) + "  \u2192  achieved " +
               Point(summary.achieved(), summary.achieved_word());
  p.clip = FromProto(summary.input());
  p.clip_label = "input";
  p.target = FromProto(summary.target());
  p.achieved = FromProto(summary.achieved());
  if (input_report != nullptr) p.timeline = Timeline(*input_report);
  if (output_report != nullptr) p.achieved_timeline = Timeline(*output_report);
  p.highlight_words = {summary.target_word()};
  return p;
}

}  // namespace circumplex::cli
