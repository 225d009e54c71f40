// Laban Movement Analysis features (paper section 3.1, ALGORITHM.md section 2).
//
// 37 basic features are computed per frame (or per window where the table
// says "one value"), on the humanoid map, in body-height units (lengths are
// divided by BodyMetrics::height_units, so a 1.8 m person's hands 0.9 m apart
// read 0.5) with time in seconds. Their statistics over a sliding window of
// kWindowFrames frames at kAnalysisRateHz make the 121 derived features,
// listed by FeatureSchema() in a fixed, versioned order. Values here are raw
// (not normalised); normalisation into [0, 1] uses ranges learned in
// training and lives in the model.
//
// Column order: basic features 1..37 in table order, each with its stats in
// the order max, min, std, mean (the paper's Table 1 numbers its derived
// features differently; our order is the table's rows, which keeps a basic
// feature's columns adjacent). "std" is the population standard deviation.
//
// Frame of reference: only relative quantities are used, so the character's
// position and facing never leak in. Distances are between joints; heights
// are above the floor plane (BodyMetrics::HeightAboveFloor); bounding boxes
// are aligned with the up axis and the pelvis heading (the horizontal
// right-hip-to-left-hip direction), so a walk that turns keeps its box
// volume. "All joints" means every mapped body part (up to 18), never
// fingers or twist bones, so skeletons of different detail compare.
// Each basic feature's exact definition is documented in basic_features.cc
// (per-frame series) and features.cc (per-window values).
#ifndef CIRCUMPLEX_ENGINE_FEATURES_FEATURES_H_
#define CIRCUMPLEX_ENGINE_FEATURES_FEATURES_H_

#include <Eigen/Core>
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "engine/common/status.h"
#include "engine/features/body_track.h"
#include "engine/motion/clip.h"
#include "engine/motion/humanoid.h"

namespace circumplex {

constexpr double kAnalysisRateHz = 30.0;
constexpr int kWindowFrames = 35;
constexpr int kNumBasicFeatures = 37;
constexpr int kNumDerivedFeatures = 121;
// Bumped whenever a feature's definition or order changes; bundles record it.
constexpr int kFeatureSchemaVersion = 1;

// Fewest frames a clip may have: the jerk (third derivative) needs 4.
constexpr int kMinFeatureFrames = 4;

enum class LabanComponent { kBody, kEffort, kShape, kSpace };

struct FeatureInfo {
  const char* name;  // "foot_hip_distance_left.max", unique
  int basic;         // 1..37, the row of ALGORITHM.md's table
  // "max", "min", "std", "mean", "value" (one value per window), or for
  // hands level (30) "up", "middle", "down".
  const char* stat;
  LabanComponent component;
};

// The 121 derived features in column order.
const std::array<FeatureInfo, kNumDerivedFeatures>& FeatureSchema();
// Column of a feature by name, or -1.
int FindFeature(const std::string& name);

struct WindowFeatures {
  // Centre frame of each window (start + length / 2), as an index into the
  // analysed (30 Hz) clip.
  std::vector<int> center_frames;
  // num_windows x kNumDerivedFeatures, raw values.
  Eigen::MatrixXd values;
  int num_windows() const { return static_cast<int>(center_frames.size()); }
};

struct FeatureOptions {
  int window_frames = kWindowFrames;  // >= 2
  int window_stride = 1;              // frames between consecutive window starts, >= 1
};

// Computes the windowed features of a clip already sampled at
// kAnalysisRateHz (see ResampleClip; a clip whose rate differs by more than
// 1% is refused). Windows start at 0, stride, 2 * stride, ... while a whole
// window fits, so there are (frames - window) / stride + 1 of them (trailing
// frames past the last window are not covered when stride > 1). A clip
// shorter than one window gives a single window over all its frames; a clip
// of fewer than kMinFeatureFrames frames is an error (accelerations and jerk
// need them), as are a map naming joints the clip lacks and a body whose
// height is not positive.
Result<WindowFeatures> ComputeWindowFeatures(const Clip& clip_30hz, const HumanoidMap& map,
                                             const BodyMetrics& body,
                                             const FeatureOptions& options = {});

// The same from the clip's body track (BuildBodyTrack), which it consumes:
// the track is released as soon as the per-frame series and the swept
// volumes are taken from it, and then `release` (when set) is called, before
// the window matrix is allocated. A caller frees there what it held only to
// make the track (its world positions), so the matrix, the largest buffer,
// can take the memory the two leave instead of adding to the peak. Errors
// as above, but for the map and body, which the track has already been
// checked against.
Result<WindowFeatures> ComputeWindowFeatures(BodyTrack track, const FeatureOptions& options = {},
                                             const std::function<void()>& release = nullptr);

// One span's rows: the raw features of windows [first_window, first_window
// + rows.rows()), kNumDerivedFeatures columns. The rows are valid during
// the call only. An error stops the computation and is returned.
using WindowRowsSink = std::function<Status(int first_window, const Eigen::MatrixXd& rows)>;

// The same values as the track-consuming ComputeWindowFeatures, never
// holding more than `span_windows` rows: the windows are made and handed
// to `sink` a span at a time, in window order (the memory of a span rather
// than of the whole clip's matrix, which is about the decoded clip's size).
// Every row equals the whole computation's to the bit, whatever the span.
// The whole track is held throughout (the overload after this one holds a
// span's). `release` as above. Errors: as above, a span of fewer than 1 window, and
// the sink's.
Status ComputeWindowFeatureSpans(BodyTrack track, const FeatureOptions& options, int span_windows,
                                 const WindowRowsSink& sink,
                                 const std::function<void()>& release = nullptr);

// One span's track for the overload below: a track holding at least
// frames [first_frame, first_frame + num_frames) of the clip (a span's,
// BuildBodyTrackSpan, or the whole clip's), valid until the next call.
using SpanTrackSource = std::function<Result<const BodyTrack*>(int first_frame, int num_frames)>;

// The same rows for a clip of `num_frames` frames at `frame_time_s` whose
// track comes a span at a time from `track_of`, called once per span in
// window order with the frames that span's series and swept volumes read:
// a clip too long to hold its whole track (about half the decoded clip)
// then holds a span's. Every row equals the whole computation's to the
// bit, provided each track is the whole clip's at the frames it holds.
// Errors: as above, the source's, and a track that does not hold the
// frames asked for.
Status ComputeWindowFeatureSpans(int num_frames, double frame_time_s, const FeatureOptions& options,
                                 int span_windows, const SpanTrackSource& track_of,
                                 const WindowRowsSink& sink);

// The centre frames ComputeWindowFeatures gives a clip of `num_frames`
// frames at kAnalysisRateHz (WindowFeatures::center_frames), without
// computing any feature; empty for options it would refuse.
std::vector<int> WindowCenterFrames(int num_frames, const FeatureOptions& options = {});

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_FEATURES_FEATURES_H_
