// The derived features of ONE window, on a generic scalar, for the
// stylizer's automatic differentiation (ALGORITHM.md section 7, step 4).
//
// The stylizer solves, per keyframe, small bounded least-squares problems in
// rule coefficients c that displace the control joints (pelvis, head,
// hands) over the keyframe's window; residuals are desired features minus
// the features of the displaced window. Ceres differentiates them with
// ceres::Jet, so EvaluateWindowFeatures is a template on the scalar T
// (double or ceres::Jet<double, N>) and runs the same per-frame formulas as
// ComputeWindowFeatures (basic_series_t.h), with direct (non-sliding)
// statistics over the one window. For T = double it returns
// ComputeWindowFeatures' raw values for that window (to rounding, 1e-9).
//
// Only the requested columns are computed, and of the per-frame series
// only those they need; max and min of a series whose mean and std are not
// requested evaluate T only at the frame selected on values. Selections
// (max, min, box extremes, hull vertices) are made on value parts, so a
// result carries the derivative of the element selected; sqrt and norms are
// guarded so coincident points give zero derivatives, never NaN; the hands
// level shares (30) and deceleration peak counts (15) are piecewise
// constant, so their derivative with respect to positions is zero.
//
// Data: a WindowTrack holds one window plus context frames of a BodyTrack
// in doubles, built once per keyframe; a WindowTrackT<T> is a cheap view of
// it in which the displaced parts (the stylizer's control joints) carry T
// positions. Only those parts are Jets: a 65-frame window with every part as
// Jet<double, 8> would be 250 KB to build and read per evaluation, with two
// hands it is 28 KB, and every series that reads no displaced part is
// computed in double.
//
// Tempo: WindowTrackT's frame time is a T, so a time warp by a factor c4 can
// be differentiated by set_frame_time_s(dt / c4) (velocities scale with
// 1 / dt, accelerations 1 / dt^2, jerk 1 / dt^3, the per-second rates 15
// and 36 with 1 / dt). The window keeps its frames; which frames the 1 s
// span of area per second (36) covers follows the value of the frame time.
//
// Constant columns: a column whose ColumnDependencies() meet neither the
// displaced parts nor a differentiated frame time has zero derivative and a
// value that does not change during a rule's solve; the stylizer can
// evaluate it once in double and leave it out of the Jet evaluations.
//
// Typical use (per clip, then per keyframe and rule):
//   BodyTrack track = BuildBodyTrack(clip_30hz, map, body);       // once
//   const int context = WindowContextFrames(columns, track.frame_time_s);
//   WindowTrack base = MakeWindowTrack(track, begin, end, context);
//   // in the cost functor's operator()<T>:
//   WindowTrackT<T> w(base);
//   w.Displace(BodyPart::kLeftHand);
//   for (int f = 0; f < w.num_frames(); ++f) w.displaced(f, BodyPart::kLeftHand) += ...c...;
//   EvaluateWindowFeatures(w, columns, features);
#ifndef CIRCUMPLEX_ENGINE_FEATURES_WINDOW_EVALUATOR_H_
#define CIRCUMPLEX_ENGINE_FEATURES_WINDOW_EVALUATOR_H_

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/common/span.h"
#include "engine/common/status.h"
#include "engine/features/body_track.h"
#include "engine/features/features.h"
#include "engine/motion/humanoid.h"

namespace circumplex {

// Positions of the body parts over a run of frames of a BodyTrack (the
// window plus context frames either side), in doubles. The held frames are
// treated as a whole clip: velocities, accelerations and jerk use central
// differences inside and one-sided ones at the first and last held frame,
// exactly as ComputeWindowFeatures does at a clip's ends. Holding
// WindowContextFrames() frames either side of the window (or up to the
// clip's ends) therefore reproduces ComputeWindowFeatures' window.
struct WindowTrack {
  int num_frames = 0;    // frames held, >= kMinFeatureFrames
  int first_frame = 0;   // the source track's frame of held frame 0 (information only)
  int window_begin = 0;  // the window is held frames [window_begin, window_end)
  int window_end = 0;
  double frame_time_s = 0.0;  // seconds per frame, > 0
  // False for a missing optional part (toes); its positions are ignored.
  std::array<bool, kNumBodyParts> present{};
  // positions[frame * kNumBodyParts + part], body heights (BodyTrack's frame).
  std::vector<Eigen::Vector3d> positions;
  // Per held frame: BodyTrack::side_axes (the pelvis heading's sideways
  // axis, unit, horizontal). Box axes are not differentiated.
  std::vector<Eigen::Vector2d> side_axes;

  Eigen::Vector3d& at(int frame, BodyPart part) {
    return positions[static_cast<size_t>(frame) * kNumBodyParts + static_cast<int>(part)];
  }
  const Eigen::Vector3d& at(int frame, BodyPart part) const {
    return positions[static_cast<size_t>(frame) * kNumBodyParts + static_cast<int>(part)];
  }
  int window_frames() const { return window_end - window_begin; }
};

// A WindowTrack (which must outlive it) with some parts displaced: their
// positions are T values, the others stay the base's doubles; and the frame
// time as a T. Cheap to build per evaluation: it stores only the displaced
// parts' positions.
template <typename T>
class WindowTrackT {
 public:
  using Vector3 = Eigen::Matrix<T, 3, 1>;

  // No part displaced; the base's frame time, not differentiated.
  explicit WindowTrackT(const WindowTrack& base) : base_(&base), frame_time_s_(base.frame_time_s) {
    slots_.fill(-1);
  }

  const WindowTrack& base() const { return *base_; }
  int num_frames() const { return base_->num_frames; }

  // Makes `part` displaced, its positions starting at the base's with zero
  // derivatives (idempotent); write them through displaced().
  void Displace(BodyPart part) {
    int& slot = slots_[static_cast<int>(part)];
    if (slot >= 0) return;
    slot = num_displaced_++;
    const int n = base_->num_frames;
    displaced_.resize(static_cast<size_t>(num_displaced_) * n);
    for (int f = 0; f < n; ++f) {
      displaced_[static_cast<size_t>(slot) * n + f] = base_->at(f, part).template cast<T>();
    }
  }
  bool is_displaced(BodyPart part) const { return slots_[static_cast<int>(part)] >= 0; }
  // The displaced part's position at held frame `frame`, body heights.
  Vector3& displaced(int frame, BodyPart part) {
    return displaced_[static_cast<size_t>(slots_[static_cast<int>(part)]) * base_->num_frames +
                      frame];
  }
  const Vector3& displaced(int frame, BodyPart part) const {
    return displaced_[static_cast<size_t>(slots_[static_cast<int>(part)]) * base_->num_frames +
                      frame];
  }
  // Any part's position: the displaced value, or the base's.
  Vector3 at(int frame, BodyPart part) const {
    return is_displaced(part) ? displaced(frame, part) : base_->at(frame, part).template cast<T>();
  }

  // The frame time as a T (tempo), seconds; marks it differentiated.
  void set_frame_time_s(const T& frame_time_s) {
    frame_time_s_ = frame_time_s;
    frame_time_differentiated_ = true;
  }
  const T& frame_time_s() const { return frame_time_s_; }
  bool frame_time_differentiated() const { return frame_time_differentiated_; }

  // For the evaluator: per part, -1 or the part's block in
  // displaced_positions() ([slot * num_frames + frame]).
  const std::array<int, kNumBodyParts>& slots() const { return slots_; }
  const std::vector<Vector3>& displaced_positions() const { return displaced_; }

 private:
  const WindowTrack* base_;
  T frame_time_s_;
  bool frame_time_differentiated_ = false;
  std::array<int, kNumBodyParts> slots_;
  int num_displaced_ = 0;
  std::vector<Vector3> displaced_;
};

// What a derived column reads, for deciding which columns a rule can move.
struct FeatureDependencies {
  uint32_t body_parts = 0;          // bit p set: reads BodyPart p's positions
  bool frame_time = false;          // changes with the frame time (tempo)
  bool piecewise_constant = false;  // zero derivative w.r.t. positions (15, 30)
};
// column in [0, kNumDerivedFeatures); others give no dependencies.
FeatureDependencies ColumnDependencies(int column);

// 0, 1, ..., kNumDerivedFeatures - 1.
std::vector<int> AllFeatureColumns();

// Frames of context either side of a window that `columns` need so their
// values equal ComputeWindowFeatures': 0 for distances, volumes and levels,
// 1 for speeds and accelerations, 2 for jerk, 3 for deceleration peaks,
// and half the area span (15 at 30 Hz) for area per second. Columns out of
// range are ignored.
int WindowContextFrames(Span<const int> columns, double frame_time_s);

// Frames [window_begin - context_frames, window_end + context_frames) of
// `track`, cut to the track, with the window [window_begin, window_end) in
// track frames. A span's track (BodyTrack::first_frame) gives the whole
// track's window when it holds those frames. Errors: a window outside the
// track or empty, a negative context, a track whose arrays disagree with
// the frames it holds, frames to read that it does not hold, fewer than
// kMinFeatureFrames frames held.
Result<WindowTrack> MakeWindowTrack(const BodyTrack& track, int window_begin, int window_end,
                                    int context_frames);

// OK when EvaluateWindowFeatures(w, columns, ...) has valid input: at least
// kMinFeatureFrames held frames, arrays sized to them, a non-empty window
// inside them, a positive finite frame time, columns in range.
Status CheckWindowTrack(const WindowTrack& w, Span<const int> columns);
template <typename T>
Status CheckWindowTrack(const WindowTrackT<T>& w, Span<const int> columns);

// out[i] = raw value of derived column columns[i] (schema order index) over
// w's window, for T = double equal to ComputeWindowFeatures' within 1e-9
// when the base holds the context (see WindowTrack). Columns may repeat and
// come in any order. On input that CheckWindowTrack refuses, every out[i]
// is NaN (nothing is read out of bounds, nothing aborts). Allocates a few
// small scratch vectors per call.
template <typename T>
void EvaluateWindowFeatures(const WindowTrackT<T>& w, Span<const int> columns, T* out);
// The base window in double.
void EvaluateWindowFeatures(const WindowTrack& w, Span<const int> columns, double* out);

// Bit of a body part in a part mask (FeatureDependencies::body_parts).
constexpr uint32_t PartBit(BodyPart part) { return 1u << static_cast<int>(part); }

// One rule's solve on one keyframe: many evaluations of the same columns
// over the same base window, in which only the parts of `displaced_parts`
// (and the frame time, if `frame_time_differentiated`) change. Columns that
// read none of them are evaluated once, in double, by Create and copied out
// (zero derivative) by Evaluate; the others are evaluated each time. For a
// hands rule this skips, among others, area per second, whose convex hulls
// are the most expensive series of all.
class WindowFeatureEvaluator {
 public:
  // `base` must outlive the evaluator. Errors: CheckWindowTrack's.
  static Result<WindowFeatureEvaluator> Create(const WindowTrack& base, Span<const int> columns,
                                               uint32_t displaced_parts,
                                               bool frame_time_differentiated);

  // out[i] = column columns[i] over w. w must view the same base, displace
  // no part outside displaced_parts and differentiate the frame time only
  // if allowed; otherwise every out[i] is NaN.
  template <typename T>
  void Evaluate(const WindowTrackT<T>& w, T* out) const;

  const std::vector<int>& columns() const { return columns_; }
  // The columns evaluated on every call (the others are constants).
  const std::vector<int>& varying_columns() const { return varying_; }

 private:
  WindowFeatureEvaluator() = default;

  const WindowTrack* base_ = nullptr;
  uint32_t displaced_parts_ = 0;
  bool frame_time_differentiated_ = false;
  std::vector<int> columns_;
  std::vector<int> varying_;       // columns evaluated each call
  std::vector<int> varying_slot_;  // their index in columns_
  std::vector<double> constants_;  // per columns_ entry; NaN where varying
};

}  // namespace circumplex

#include "engine/features/window_evaluator_impl.h"

#endif  // CIRCUMPLEX_ENGINE_FEATURES_WINDOW_EVALUATOR_H_
