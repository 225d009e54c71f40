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

// Input, target and achieved points with the arrow; the input's timeline
// (and the output's) when their reports are given.
plot::CircumplexPlot StylizePlot(const pb::StylizeSummary& summary,
                                 const pb::AnalyzeEmotionResponse* input_report,
                                 const pb::AnalyzeEmotionResponse* output_report,
                                 const std::string& title);

}  // namespace circumplex::cli

#endif  // CIRCUMPLEX_CLIENT_CLI_PLOTS_H_
