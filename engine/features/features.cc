// ComputeWindowFeatures: the basic features' per-frame series, summarised
// over sliding windows into the 121 derived columns.
#include "engine/features/features.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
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
using features_internal::MeanCarry;
using features_internal::Series;
using features_internal::SeriesFeature;
using features_internal::SeriesSpan;
using features_internal::WindowLayout;
using features_internal::WindowRange;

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

Status CheckSpan(int span_windows) {
  if (span_windows < 1) {
    return InvalidArgumentError("a span must hold at least 1 window, got " +
                                std::to_string(span_windows));
  }
  return Status::Ok();
}

// A span's track must be of the clip and hold the frames asked for.
Status CheckSpanTrack(const BodyTrack& track, int num_frames, WindowRange frames) {
  const int held = track.held_frames();
  if (track.num_frames != num_frames ||
      track.positions.size() != static_cast<size_t>(held) * kNumBodyParts ||
      track.first_frame > frames.first || track.first_frame + held < frames.first + frames.count) {
    return InvalidArgumentError("span track: frames " + std::to_string(track.first_frame) + " to " +
                                std::to_string(track.first_frame + held - 1) + " of " +
                                std::to_string(track.num_frames) + " held, frames " +
                                std::to_string(frames.first) + " to " +
                                std::to_string(frames.first + frames.count - 1) + " of " +
                                std::to_string(num_frames) + " needed");
  }
  return Status::Ok();
}

// Writes one basic feature's statistics over `range`'s windows into its
// columns (rows 0 .. range.count - 1 of `values`).
void WriteStats(const SeriesSpan& x, const WindowLayout& layout, WindowRange range,
                MeanCarry* carry, int basic, Eigen::MatrixXd* values) {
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
  features_internal::WindowStats(x, layout, range, carry, max_out, min_out, std_out, mean_out);
}

// What the window rows are made of: the per-frame series (the whole
// clip's, or the frames one span reads), each series' value at frame 0,
// the layout, and what carries from span to span.
struct RowSource {
  FrameSeries series;
  std::array<double, features_internal::kNumSeries> at_frame0{};
  WindowLayout layout;
  double frame_time_s = 0.0;
  // One per statistics call of FillRows: kStatSeries, then the three
  // hands-level shares.
  std::vector<MeanCarry> carries;

  SeriesSpan Span(Series s) const {
    return SeriesSpan{series[s], series.first_frame, series.num_frames, at_frame0[s]};
  }
};

constexpr int kNumStatCalls = static_cast<int>(std::size(kStatSeries)) + 3;

// A source without series yet (FillSeries makes them), for a clip of
// `num_frames` frames at `frame_time_s`.
RowSource MakeRowSource(int num_frames, double frame_time_s, const FeatureOptions& options) {
  RowSource src;
  src.layout =
      features_internal::MakeWindowLayout(num_frames, options.window_frames, options.window_stride);
  src.frame_time_s = frame_time_s;
  src.carries.resize(kNumStatCalls);
  return src;
}

// The series over `frames` of the track into src.
void FillSeries(const BodyTrack& track, WindowRange frames, RowSource* src) {
  src->series = FrameSeries();  // the previous span's go first
  src->series = features_internal::ComputeFrameSeries(track, frames.first, frames.count);
  if (frames.first == 0 && frames.count > 0) {
    for (int s = 0; s < features_internal::kNumSeries; ++s) {
      src->at_frame0[s] = src->series[static_cast<Series>(s)][0];
    }
  }
}

// The rows of `range`'s windows, every column but 37 (the swept volume),
// into `values` (range.count x kNumDerivedFeatures, zeroed). Ranges taken
// in window order give the whole clip's values to the bit.
void FillRows(RowSource* src, WindowRange range, Eigen::MatrixXd* values) {
  const WindowLayout& layout = src->layout;
  MeanCarry* carry = src->carries.data();
  for (const SeriesFeature& sf : kStatSeries) {
    WriteStats(src->Span(sf.series), layout, range, carry++, sf.basic, values);
  }
  // 30: hands level, the mean of each share over the window (unitless).
  const int hands = FirstColumn(30);
  const Series shares[] = {features_internal::kHandsUp, features_internal::kHandsMiddle,
                           features_internal::kHandsDown};  // in column order
  for (int i = 0; i < 3; ++i) {
    features_internal::WindowStats(src->Span(shares[i]), layout, range, carry++, nullptr, nullptr,
                                   nullptr, values->col(hands + i).data());
  }

  // 15: deceleration peaks per second: peaks whose frame lies in the
  // window, over the window's duration (frames x frame time), 1 / s.
  double* peaks = values->col(FirstColumn(15)).data();
  features_internal::WindowSums(src->Span(features_internal::kDecelerationPeak), layout, range, 0,
                                layout.length, peaks);
  const double inv_window_s = 1.0 / (layout.length * src->frame_time_s);
  for (int k = 0; k < range.count; ++k) peaks[k] *= inv_window_s;

  // 35: total horizontal distance the pelvis travels within the window (the
  // length - 1 steps between its frames), file units.
  features_internal::WindowSums(src->Span(features_internal::kPelvisStep), layout, range, 1,
                                layout.length - 1, values->col(FirstColumn(35)).data());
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
  RowSource src = MakeRowSource(track.num_frames, track.frame_time_s, options);
  FillSeries(track, WindowRange{0, track.num_frames}, &src);
  const WindowLayout& layout = src.layout;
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
  FillRows(&src, WindowRange{0, layout.count}, &out.values);
  return out;
}

Status ComputeWindowFeatureSpans(BodyTrack track, const FeatureOptions& options, int span_windows,
                                 const WindowRowsSink& sink, const std::function<void()>& release) {
  CIRCUMPLEX_RETURN_IF_ERROR(CheckOptions(track.num_frames, 1.0 / track.frame_time_s, options));
  CIRCUMPLEX_RETURN_IF_ERROR(CheckSpan(span_windows));
  if (release) release();
  // Every span reads the whole track, which stays.
  return ComputeWindowFeatureSpans(
      track.num_frames, track.frame_time_s, options, span_windows,
      [&track](int, int) -> Result<const BodyTrack*> { return &track; }, sink);
}

Status ComputeWindowFeatureSpans(int num_frames, double frame_time_s, const FeatureOptions& options,
                                 int span_windows, const SpanTrackSource& track_of,
                                 const WindowRowsSink& sink) {
  CIRCUMPLEX_RETURN_IF_ERROR(CheckOptions(num_frames, 1.0 / frame_time_s, options));
  CIRCUMPLEX_RETURN_IF_ERROR(CheckSpan(span_windows));
  // The per-frame series (a third of the decoded clip for the whole clip)
  // and the swept volumes' (37, as above) per-frame coordinates are made a
  // span at a time: each span's cover the frames its windows read
  // (FramesRead), so its rows are the whole clip's, and are made from a
  // track holding the frames those read (FrameSeriesReads, a superset of
  // what the swept volumes read).
  RowSource src = MakeRowSource(num_frames, frame_time_s, options);
  const WindowLayout& layout = src.layout;

  Eigen::MatrixXd rows;
  for (int first = 0; first < layout.count; first += span_windows) {
    const WindowRange range{first, std::min(span_windows, layout.count - first)};
    const WindowRange frames = features_internal::FramesRead(layout, range);
    const WindowRange reads =
        features_internal::FrameSeriesReads(num_frames, frame_time_s, frames.first, frames.count);
    CIRCUMPLEX_ASSIGN_OR_RETURN(const BodyTrack* track, track_of(reads.first, reads.count));
    CIRCUMPLEX_RETURN_IF_ERROR(CheckSpanTrack(*track, num_frames, reads));
    FillSeries(*track, frames, &src);
    rows.setZero(range.count, kNumDerivedFeatures);
    features_internal::WindowSweptVolumes(*track, layout, range, rows.col(FirstColumn(37)).data());
    FillRows(&src, range, &rows);
    CIRCUMPLEX_RETURN_IF_ERROR(sink(first, rows));
  }
  return Status::Ok();
}

}  // namespace circumplex
