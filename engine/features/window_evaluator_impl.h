// Internal: the templates behind window_evaluator.h (include that instead).
//
// One call groups the requested columns by the series they summarise, then
// for each series chooses the cheapest exact path:
//   - no differentiated input (T = double, or the series reads no
//     differentiated part and no differentiated frame time): values in
//     double, statistics in double, results as T with zero derivative;
//   - mean or std requested: the series in T at every window frame;
//   - only max and/or min: the series in double to find the frame, then in
//     T at that frame alone (the derivative of the element selected).
// The per-frame formulas are basic_series_t.h's; statistics are direct
// loops over the window (max, min, mean, population std about the mean).
#ifndef CIRCUMPLEX_ENGINE_FEATURES_WINDOW_EVALUATOR_IMPL_H_
#define CIRCUMPLEX_ENGINE_FEATURES_WINDOW_EVALUATOR_IMPL_H_

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "engine/features/basic_features.h"
#include "engine/features/basic_series_t.h"
#include "engine/features/shape_geometry.h"
#include "engine/features/track_view_t.h"
#include "engine/features/window_evaluator.h"

namespace circumplex {
namespace features_internal {

// Statistic slots; one-value columns use slot 0.
enum StatSlot : int { kSlotMax, kSlotMin, kSlotStd, kSlotMean, kNumStatSlots };
// Key of the swept volume, which has no per-frame series.
constexpr int kSweptVolumeKey = kNumSeries;
constexpr int kNumSeriesKeys = kNumSeries + 1;

// A derived column is statistic `slot` of series `key` (Series, or
// kSweptVolumeKey). Hands-level shares use kSlotMean; one-value columns
// (15, 35, 37) slot 0.
struct ColumnPlan {
  int key;
  int slot;
};
// column in [0, kNumDerivedFeatures).
const ColumnPlan& PlanOfColumn(int column);
// Bit p set: the series (or swept volume) reads BodyPart p; and whether it
// depends on the frame time.
uint32_t KeyBodyParts(int key);
bool KeyUsesFrameTime(int key);

// nullptr when the input is valid, else what is wrong (a static string).
const char* WindowTrackProblem(int num_frames, size_t num_positions, size_t num_side_axes,
                               int window_begin, int window_end, double frame_time_s,
                               Span<const int> columns);

// Index of the first maximum (or minimum) of x[0 .. n-1] by value.
template <typename S>
int ArgExtreme(const S* x, int n, bool maximum) {
  int best = 0;
  for (int i = 1; i < n; ++i) {
    const bool better = maximum ? ScalarValue(x[best]) < ScalarValue(x[i])
                                : ScalarValue(x[i]) < ScalarValue(x[best]);
    if (better) best = i;
  }
  return best;
}

// The statistics whose bits (1 << StatSlot) are in `stats`, of x[0 .. n-1].
template <typename S>
void DirectStats(const S* x, int n, unsigned stats, S* result) {
  if (stats & (1u << kSlotMax)) result[kSlotMax] = x[ArgExtreme(x, n, true)];
  if (stats & (1u << kSlotMin)) result[kSlotMin] = x[ArgExtreme(x, n, false)];
  if ((stats & ((1u << kSlotStd) | (1u << kSlotMean))) == 0) return;
  const double inv_n = 1.0 / n;
  S sum(0.0);
  for (int i = 0; i < n; ++i) sum += x[i];
  const S mean = sum * inv_n;
  if (stats & (1u << kSlotMean)) result[kSlotMean] = mean;
  if (stats & (1u << kSlotStd)) {
    S acc(0.0);
    for (int i = 0; i < n; ++i) {
      const S d = x[i] - mean;
      acc += d * d;
    }
    result[kSlotStd] = SafeSqrt(acc * inv_n);
  }
}

// Scratch of the evaluations of one thread, reused from call to call: a
// stylization evaluates windows tens of thousands of times (the rules'
// solves), and fresh buffers each time cost more in malloc, free and first
// touches than the arithmetic of a short window. One evaluation per thread
// and scalar type uses them at a time (evaluations never nest).
template <typename T>
struct EvaluationBuffers {
  std::vector<Eigen::Vector3d> value_positions;
  std::vector<double> xd;
  std::vector<T> xt;
  std::vector<std::array<double, 3>> box;
  std::vector<int> next;  // EvaluateWindowFeatures' request lists
};
template <typename T>
EvaluationBuffers<T>& ThreadEvaluationBuffers() {
  thread_local EvaluationBuffers<T> buffers;
  return buffers;
}

// One call's state: the views in T and in values, the window, scratch.
template <typename T>
class WindowEvaluation {
 public:
  static constexpr bool kIsDouble = std::is_same_v<T, double>;

  explicit WindowEvaluation(const WindowTrackT<T>& w) : w_(w) {
    const WindowTrack& base = w.base();
    n_ = base.num_frames;
    view_.base = base.positions.data();
    view_.slot = w.slots().data();
    view_.overrides = w.displaced_positions().data();
    view_.num_frames = n_;
    view_.present = base.present.data();
    view_.side_axes = base.side_axes.data();
    // Values as one plain double array (the base's own when nothing is
    // displaced): every selection and every constant series reads it
    // without per-part branches.
    values_.num_frames = n_;
    values_.present = view_.present;
    values_.side_axes = view_.side_axes;
    values_.positions = base.positions.data();
    const auto& displaced = w.displaced_positions();
    if (!displaced.empty()) {
      value_positions_.assign(base.positions.begin(), base.positions.end());
      for (int p = 0; p < kNumBodyParts; ++p) {
        const int slot = w.slots()[p];
        if (slot < 0) continue;
        displaced_parts_ |= 1u << p;
        for (int f = 0; f < n_; ++f) {
          const Vec3T<T>& x = displaced[static_cast<size_t>(slot) * n_ + f];
          value_positions_[static_cast<size_t>(f) * kNumBodyParts + p] = {
              ScalarValue(x.x()), ScalarValue(x.y()), ScalarValue(x.z())};
        }
      }
      values_.positions = value_positions_.data();
    }
    if constexpr (kIsDouble) {
      displaced_parts_ = 0;  // no derivatives to carry
    } else {
      time_differentiated_ = w.frame_time_differentiated();
    }
    dt_ = ScalarValue(w.frame_time_s());
    begin_ = base.window_begin;
    end_ = base.window_end;
    length_ = end_ - begin_;
    xd_.resize(length_);
    if constexpr (!kIsDouble) xt_.resize(length_);
    box_.clear();
  }

  // Fills result[slot] for every slot bit in `stats` of series key `key`.
  void Evaluate(int key, unsigned stats, T* result) {
    if (key == kSweptVolumeKey) {
      result[0] = SweptVolume();
      return;
    }
    const Series s = static_cast<Series>(key);
    switch (s) {
      case kHandsUp:
      case kHandsMiddle:
      case kHandsDown: result[kSlotMean] = T(HandsShareMean(s)); return;
      case kDecelerationPeak: result[0] = PeaksPerSecond(); return;
      case kPelvisStep: result[0] = PelvisDistance(); return;
      case kAreaPerSecond: AreaStats(stats, result); return;
      default: break;
    }
    if (VolumeParts(s).count > 0) {
      const PartSet set = VolumeParts(s);
      EnsureBoxCoordinates();
      Stats(
          key, stats,
          [&](int f) {
            double volume;
            SelectBox(f, set, &volume);
            return volume;
          },
          [&](int f) {
            double volume;
            return SelectedBoxVolume(view_, f, SelectBox(f, set, &volume));
          },
          result);
      return;
    }
    const PointFormula formula = PointFormulaOf(s);
    Stats(
        key, stats, [&](int f) { return PointSeriesAt(values_, formula, f, dt_); },
        [&](int f) {
          return time_differentiated_
                     ? PointSeriesAt(view_, formula, f, w_.frame_time_s(), MixedJerk<T>{this})
                     : PointSeriesAt(view_, formula, f, dt_, MixedJerk<double>{this});
        },
        result);
  }

 private:
  // Jerk (26) in T with the terms of parts that carry no derivative (not
  // displaced, frame time D = double) computed in double.
  template <typename D>
  struct MixedJerk {
    const WindowEvaluation* e;
    T operator()(const MixedViewT<T>& t, int f, const D& dt) const {
      return MeanJerk<T>([&](BodyPart part) -> T {
        if (std::is_same_v<D, double> && !t.varies(part)) {
          return T(SafeNorm(JerkAt(e->values_, part, f, e->dt_)));
        }
        return SafeNorm(JerkAt(t, part, f, dt));
      });
    }
  };

  // Box coordinates (BoxCoordinate of the raw position, axes of the frame)
  // of every part at every window frame, in values, shared by the six
  // volume series: box_[(frame - begin) * kNumBodyParts + part][axis].
  void EnsureBoxCoordinates() {
    if (!box_.empty()) return;
    box_.resize(static_cast<size_t>(length_) * kNumBodyParts);
    for (int i = 0; i < length_; ++i) {
      const Eigen::Vector2d& u = values_.side_axes[begin_ + i];
      for (int p = 0; p < kNumBodyParts; ++p) {
        const Eigen::Vector3d& x = values_.at(begin_ + i, static_cast<BodyPart>(p));
        // BoxCoordinate's three axes, written out.
        box_[i * kNumBodyParts + p] = {u.x() * x.x() + u.y() * x.y(),
                                       -u.y() * x.x() + u.x() * x.y(), x.z()};
      }
    }
  }

  // The extreme parts of a frame's box and its volume in values
  // (differences of raw coordinates: equal to FrameBoxVolumeT's,
  // relative to the pelvis, up to rounding).
  BoxSelection SelectBox(int f, PartSet set, double* volume) const {
    const std::array<double, 3>* c = &box_[static_cast<size_t>(f - begin_) * kNumBodyParts];
    BoxSelection s;
    constexpr double kInf = std::numeric_limits<double>::infinity();
    double lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
    for (int i = 0; i < set.count; ++i) {
      const int p = static_cast<int>(set.parts[i]);
      if (!values_.present[p]) continue;
      for (int a = 0; a < 3; ++a) {
        const double x = c[p][a];
        if (x < lo[a]) {
          lo[a] = x;
          s.lo[a] = p;
        }
        if (x > hi[a]) {
          hi[a] = x;
          s.hi[a] = p;
        }
      }
    }
    *volume = s.lo[0] < 0 ? 0.0 : (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
    return s;
  }

  // Does series key `key` need T arithmetic (some input carries derivatives)?
  bool NeedsT(int key) const {
    if constexpr (kIsDouble) {
      return false;
    } else {
      return (KeyBodyParts(key) & displaced_parts_) != 0 ||
             (time_differentiated_ && KeyUsesFrameTime(key));
    }
  }

  // Window statistics of a series given per frame in values (value_at) and
  // in T (t_at), by the cheapest exact path (see the file comment).
  template <typename ValueAt, typename TAt>
  void Stats(int key, unsigned stats, ValueAt value_at, TAt t_at, T* result) {
    const bool needs_t = NeedsT(key);
    if constexpr (!kIsDouble) {
      if (needs_t && (stats & ((1u << kSlotStd) | (1u << kSlotMean))) != 0) {
        for (int i = 0; i < length_; ++i) xt_[i] = t_at(begin_ + i);
        DirectStats(xt_.data(), length_, stats, result);
        return;
      }
    }
    for (int i = 0; i < length_; ++i) xd_[i] = value_at(begin_ + i);
    if (!needs_t) {
      double r[kNumStatSlots];
      DirectStats(xd_.data(), length_, stats, r);
      for (int slot = 0; slot < kNumStatSlots; ++slot) {
        if (stats & (1u << slot)) result[slot] = T(r[slot]);
      }
      return;
    }
    if (stats & (1u << kSlotMax)) {
      result[kSlotMax] = t_at(begin_ + ArgExtreme(xd_.data(), length_, true));
    }
    if (stats & (1u << kSlotMin)) {
      result[kSlotMin] = t_at(begin_ + ArgExtreme(xd_.data(), length_, false));
    }
  }

  // 36: per-start hull areas over the starts the window's frames use, then
  // per frame area * 1 / (span x frame time).
  void AreaStats(unsigned stats, T* result) {
    const int span = AreaSpanFrames(n_, dt_);
    const int first = AreaSpanStart(begin_, span, n_);
    const int last = AreaSpanStart(end_ - 1, span, n_);
    std::vector<Eigen::Vector2d> path(n_);
    for (int f = 0; f < n_; ++f) path[f] = values_.at(f, BodyPart::kPelvis).template head<2>();
    const bool needs_t = NeedsT(kAreaPerSecond);
    std::vector<double> areas(last - first + 1);
    std::vector<T> areas_t(needs_t ? areas.size() : 0);
    ForEachSpanHull(path.data(), first, last, span, [&](int s, const int* hull, int k) {
      areas[s - first] =
          HullArea<double>(k, [&](int i) -> const Eigen::Vector2d& { return path[hull[i]]; });
      if (needs_t) {
        areas_t[s - first] = HullArea<T>(k, [&](int i) {
          const Vec3T<T> p = view_.at(hull[i], BodyPart::kPelvis);
          return Vec2T<T>(p.x(), p.y());
        });
      }
    });
    const double inv_span_s = 1.0 / (span * dt_);
    Stats(
        kAreaPerSecond, stats,
        [&](int f) { return areas[AreaSpanStart(f, span, n_) - first] * inv_span_s; },
        [&](int f) -> T {
          const T& area = areas_t[AreaSpanStart(f, span, n_) - first];
          if (time_differentiated_) {
            return area * (1.0 / (static_cast<double>(span) * w_.frame_time_s()));
          }
          return area * inv_span_s;
        },
        result);
  }

  // 30: the window mean of one hands-level share (values only).
  double HandsShareMean(Series s) {
    for (int i = 0; i < length_; ++i) {
      double up, down;
      HandsLevelAt(values_, begin_ + i, &up, &down);
      xd_[i] = s == kHandsUp ? up : s == kHandsDown ? down : 1.0 - up - down;
    }
    double r[kNumStatSlots];
    DirectStats(xd_.data(), length_, 1u << kSlotMean, r);
    return r[kSlotMean];
  }

  // 15: peaks whose frame lies in the window, over the window's duration
  // (frames x frame time), 1 / s. The count is piecewise constant, so it
  // is found on values; only the duration may carry a derivative.
  T PeaksPerSecond() {
    // A peak at f reads the speed's rate at f - 1 .. f + 1, each a central
    // difference of the speed at f - 2 .. f + 2; on a sub-range with two
    // frames' margin (or the held frames' own ends) the rates the window's
    // frames read are the same as over all held frames.
    const int lo = std::max(0, begin_ - 2), hi = std::min(n_, end_ + 2);
    const int m = hi - lo;
    std::vector<double> body_speed(m), rate(m), peak(m);
    for (int i = 0; i < m; ++i) {
      body_speed[i] = BodySpeed<double>(
          [&](BodyPart part) { return SafeNorm(VelocityAt(values_, part, lo + i, dt_)); });
    }
    DecelerationPeaks(body_speed.data(), m, dt_, rate.data(), peak.data());
    double count = 0.0;
    for (int f = begin_; f < end_; ++f) count += peak[f - lo];
    if (time_differentiated_) {
      return count * (1.0 / (static_cast<double>(length_) * w_.frame_time_s()));
    }
    return T(count * (1.0 / (length_ * dt_)));
  }

  // 35: the horizontal pelvis path length within the window (the length - 1
  // steps between its frames), file units.
  T PelvisDistance() {
    if (!NeedsT(kPelvisStep)) {
      double sum = 0.0;
      for (int f = begin_ + 1; f < end_; ++f) sum += PelvisStepAt(values_, f);
      return T(sum);
    }
    T sum(0.0);
    for (int f = begin_ + 1; f < end_; ++f) sum += PelvisStepAt(view_, f);
    return sum;
  }

  // 37: the box around every present part over every window frame, with
  // the centre frame's heading, file units^3. Extremes are chosen on
  // values; the extents are then evaluated in T from the selected points.
  T SweptVolume() {
    const Eigen::Vector2d& u = values_.side_axes[begin_ + length_ / 2];
    constexpr double kInf = std::numeric_limits<double>::infinity();
    double lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
    // Frame and part of each extreme.
    int lo_f[3] = {-1, -1, -1}, hi_f[3] = {-1, -1, -1};
    BodyPart lo_p[3] = {}, hi_p[3] = {};
    for (int f = begin_; f < end_; ++f) {
      for (int p = 0; p < kNumBodyParts; ++p) {
        if (!values_.present[p]) continue;
        const BodyPart part = static_cast<BodyPart>(p);
        const Eigen::Vector3d& x = values_.at(f, part);
        const double c[3] = {u.x() * x.x() + u.y() * x.y(), u.x() * x.y() - u.y() * x.x(), x.z()};
        for (int a = 0; a < 3; ++a) {
          if (c[a] < lo[a]) {
            lo[a] = c[a];
            lo_f[a] = f;
            lo_p[a] = part;
          }
          if (c[a] > hi[a]) {
            hi[a] = c[a];
            hi_f[a] = f;
            hi_p[a] = part;
          }
        }
      }
    }
    if (lo_f[0] < 0) return T(0.0);
    if (!NeedsT(kSweptVolumeKey)) {
      return T((hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]));
    }
    T extent[3];
    for (int a = 0; a < 3; ++a) {
      const Vec3T<T> d = view_.at(hi_f[a], hi_p[a]) - view_.at(lo_f[a], lo_p[a]);
      extent[a] = BoxCoordinate(a, u, d);
    }
    return extent[0] * extent[1] * extent[2];
  }

  const WindowTrackT<T>& w_;
  EvaluationBuffers<T>& buffers_ = ThreadEvaluationBuffers<T>();
  int n_ = 0;
  MixedViewT<T> view_;
  TrackViewT<double> values_;
  // values_'s storage when parts are displaced.
  std::vector<Eigen::Vector3d>& value_positions_ = buffers_.value_positions;
  double dt_ = 0.0;
  bool time_differentiated_ = false;
  uint32_t displaced_parts_ = 0;
  int begin_ = 0, end_ = 0, length_ = 0;
  std::vector<double>& xd_ = buffers_.xd;
  std::vector<T>& xt_ = buffers_.xt;
  std::vector<std::array<double, 3>>& box_ = buffers_.box;  // see EnsureBoxCoordinates
};

}  // namespace features_internal

template <typename T>
Status CheckWindowTrack(const WindowTrackT<T>& w, Span<const int> columns) {
  CIRCUMPLEX_RETURN_IF_ERROR(CheckWindowTrack(w.base(), columns));
  const double dt = features_internal::ScalarValue(w.frame_time_s());
  if (!std::isfinite(dt) || !(dt > 0.0)) {
    return InvalidArgumentError("window track: frame time must be positive and finite");
  }
  return Status::Ok();
}

template <typename T>
void EvaluateWindowFeatures(const WindowTrackT<T>& w, Span<const int> columns, T* out) {
  namespace fi = features_internal;
  const int count = static_cast<int>(columns.size());
  const WindowTrack& base = w.base();
  if (fi::WindowTrackProblem(base.num_frames, base.positions.size(), base.side_axes.size(),
                             base.window_begin, base.window_end, fi::ScalarValue(w.frame_time_s()),
                             columns) != nullptr) {
    for (int i = 0; i < count; ++i) out[i] = T(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  // Requested stats per series key, and the requests of each key as a
  // linked list through `next`, so each series is computed once.
  unsigned stats[fi::kNumSeriesKeys] = {};
  int first[fi::kNumSeriesKeys];
  for (int& f : first) f = -1;
  std::vector<int>& next = fi::ThreadEvaluationBuffers<T>().next;
  next.resize(count);
  for (int i = count - 1; i >= 0; --i) {
    const fi::ColumnPlan& plan = fi::PlanOfColumn(columns[i]);
    stats[plan.key] |= 1u << plan.slot;
    next[i] = first[plan.key];
    first[plan.key] = i;
  }
  fi::WindowEvaluation<T> evaluation(w);
  T result[fi::kNumStatSlots];
  for (int key = 0; key < fi::kNumSeriesKeys; ++key) {
    if (stats[key] == 0) continue;
    evaluation.Evaluate(key, stats[key], result);
    for (int i = first[key]; i >= 0; i = next[i])
      out[i] = result[fi::PlanOfColumn(columns[i]).slot];
  }
}

template <typename T>
void WindowFeatureEvaluator::Evaluate(const WindowTrackT<T>& w, T* out) const {
  const int count = static_cast<int>(columns_.size());
  bool valid =
      &w.base() == base_ && (w.frame_time_differentiated() ? frame_time_differentiated_ : true);
  for (int p = 0; p < kNumBodyParts && valid; ++p) {
    if (w.slots()[p] >= 0 && (displaced_parts_ & (1u << p)) == 0) valid = false;
  }
  if (!valid) {
    for (int i = 0; i < count; ++i) out[i] = T(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  std::vector<T> varying(varying_.size());
  EvaluateWindowFeatures(w, Span<const int>(varying_), varying.data());
  for (int i = 0; i < count; ++i) out[i] = T(constants_[i]);
  for (size_t j = 0; j < varying_.size(); ++j) out[varying_slot_[j]] = varying[j];
}

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_FEATURES_WINDOW_EVALUATOR_IMPL_H_
