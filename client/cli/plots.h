// Replies -> the circumplex picture (client/plot/svg_plot.h) for --plot.
#ifndef CIRCUMPLEX_CLIENT_CLI_PLOTS_H_
#define CIRCUMPLEX_CLIENT_CLI_PLOTS_H_

#include <string>

#include "circumplex/v1/stylizer.pb.h"
#include "client/plot/svg_plot.h"

namespace circumplex::cli {

namespace pb = ::circumplex::v1;

// The clip's point and its timeline.
plot::CircumplexPlot AnalysisPlot(const pb::AnalyzeEmotionResponse& report,
                                  const std::string& title);

// Input, target and achieved points with the arrow; the output's timeline
// and, for a curve, the keys asked for, both from the summary (the server's
// analysis of the output, the same that gave the achieved point, so the
// output needs no second AnalyzeEmotion); the input's timeline when its
// report is given.
plot::CircumplexPlot StylizePlot(const pb::StylizeSummary& summary,
                                 const pb::AnalyzeEmotionResponse* input_report,
                                 const std::string& title);

// A curve key's label: its time in seconds to a tenth, "0s", "2.5s".
std::string CurveKeyTimeLabel(double time_s);

}  // namespace circumplex::cli

#endif  // CIRCUMPLEX_CLIENT_CLI_PLOTS_H_
