// ComputeWindowFeatures: the basic features' per-frame series, summarised
// over sliding windows into the 121 derived columns.
#include "engine/features/features.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "engine/features/basic_features.h"
#include "engine/features/body_track.h"
#include "engine/features/feature_layout.h"
#include "engine/features/shape_geometry.h"
#include "engine/features/window_stats.h"

namespace circumplex {
namespace {

using features_internal::FirstColumn;
using features_internal::FrameSeries;
using features_internal::kStatSeries;
using features_internal::Series;
using features_internal::SeriesFeature;
using features_internal::WindowLayout;

// Analysed clips must be at the analysis rate to within this fraction: the
// window length and the derivatives assume it.
constexpr double kRateTolerance = 0.01;

Status CheckOptions(int num_frames, double frame_rate_hz, const FeatureOptions& options) {
  if (num_frames < kMinFeatureFrames) {
    return InvalidArgumentError("features need at least " + std::to_string(kMinFeatureFrames) +
                                " frames, the clip has " + std::to_string(num_frames));
  }
  if (std::abs(frame_rate_hz - kAnalysisRateHz) > kRateTolerance * kAnalysisRateHz) {
    return InvalidArgumentError("features need a clip at " + std::to_string(kAnalysisRateHz) +
                                " Hz (resample it first), got " + std::to_string(frame_rate_hz) +
                                " Hz");
  }
  if (options.window_frames < 2) {
    return InvalidArgumentError("window must be at least 2 frames, got " +
                                std::to_string(options.window_frames));
  }
  if (options.window_stride < 1) {
    return InvalidArgumentError("window stride must be at least 1 frame, got " +
                                std::to_string(options.window_stride));
  }
  return Status::Ok();
}

// Writes one basic feature's statistics into its columns.
void WriteStats(const double* x, const WindowLayout& layout, int basic, Eigen::MatrixXd* values) {
  const unsigned stats = features_internal::BasicFeature(basic).stats;
  int column = FirstColumn(basic);
  auto next = [&](unsigned bit) -> double* {
    return (stats & bit) != 0 ? values->col(column++).data() : nullptr;
  };
  // Taken in column order: max, min, std, mean.
  double* max_out = next(features_internal::kStatMax);
  double* min_out = next(features_internal::kStatMin);
  double* std_out = next(features_internal::kStatStd);
  double* mean_out = next(features_internal::kStatMean);
  features_internal::WindowStats(x, layout, max_out, min_out, std_out, mean_out);
}

}  // namespace

Result<WindowFeatures> ComputeWindowFeatures(const Clip& clip_30hz, const HumanoidMap& map,
                                             const BodyMetrics& body,
                                             const FeatureOptions& options) {
  CIRCUMPLEX_RETURN_IF_ERROR(
      CheckOptions(clip_30hz.num_frames(), clip_30hz.frame_rate_hz(), options));
  CIRCUMPLEX_ASSIGN_OR_RETURN(BodyTrack track, BuildBodyTrack(clip_30hz, map, body));
  return ComputeWindowFeatures(std::move(track), options);
}

std::vector<int> WindowCenterFrames(int num_frames, const FeatureOptions& options) {
  std::vector<int> centers;
  if (num_frames < 1 || options.window_frames < 2 || options.window_stride < 1) return centers;
  const WindowLayout layout =
      features_internal::MakeWindowLayout(num_frames, options.window_frames, options.window_stride);
  centers.resize(layout.count);
  for (int k = 0; k < layout.count; ++k) centers[k] = layout.center(k);
  return centers;
}

Result<WindowFeatures> ComputeWindowFeatures(BodyTrack track, const FeatureOptions& options,
                                             const std::function<void()>& release) {
  CIRCUMPLEX_RETURN_IF_ERROR(CheckOptions(track.num_frames, 1.0 / track.frame_time_s, options));
  FrameSeries series = features_internal::ComputeFrameSeries(track);
  const WindowLayout layout = features_internal::MakeWindowLayout(
      track.num_frames, options.window_frames, options.window_stride);
  const double frame_time_s = track.frame_time_s;
  // 37: total volume, the box around every body part over every frame of
  // the window, aligned with the centre frame's heading, file units^3: the
  // last thing the track gives, so it goes before the matrix comes.
  std::vector<double> swept(layout.count);
  features_internal::WindowSweptVolumes(track, layout, swept.data());
  track = BodyTrack();
  if (release) release();

  // The matrix first, before any smaller allocation can split the memory
  // just released. Column-major, so each feature's column over windows is
  // contiguous.
  WindowFeatures out;
  out.values.setZero(layout.count, kNumDerivedFeatures);
  std::copy(swept.begin(), swept.end(), out.values.col(FirstColumn(37)).data());
  swept = std::vector<double>();
  out.center_frames.resize(layout.count);
  for (int k = 0; k < layout.count; ++k) out.center_frames[k] = layout.center(k);

  for (const SeriesFeature& sf : kStatSeries) {
    WriteStats(series[sf.series], layout, sf.basic, &out.values);
  }
  // 30: hands level, the mean of each share over the window (unitless).
  const int hands = FirstColumn(30);
  features_internal::WindowStats(series[features_internal::kHandsUp], layout, nullptr, nullptr,
                                 nullptr, out.values.col(hands).data());
  features_internal::WindowStats(series[features_internal::kHandsMiddle], layout, nullptr, nullptr,
                                 nullptr, out.values.col(hands + 1).data());
  features_internal::WindowStats(series[features_internal::kHandsDown], layout, nullptr, nullptr,
                                 nullptr, out.values.col(hands + 2).data());

  // 15: deceleration peaks per second: peaks whose frame lies in the
  // window, over the window's duration (frames x frame time), 1 / s.
  double* peaks = out.values.col(FirstColumn(15)).data();
  features_internal::WindowSums(series[features_internal::kDecelerationPeak], layout, 0,
                                layout.length, peaks);
  const double inv_window_s = 1.0 / (layout.length * frame_time_s);
  for (int k = 0; k < layout.count; ++k) peaks[k] *= inv_window_s;

  // 35: total horizontal distance the pelvis travels within the window (the
  // length - 1 steps between its frames), file units.
  features_internal::WindowSums(series[features_internal::kPelvisStep], layout, 1,
                                layout.length - 1, out.values.col(FirstColumn(35)).data());
  return out;
}

}  // namespace circumplex
