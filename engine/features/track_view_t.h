// Internal: the scalar-generic building blocks of the feature formulas.
//
// Every per-frame formula is a template on the scalar type T so that one
// definition serves the sliding double path (ComputeWindowFeatures, T =
// double) and the differentiable window evaluator (window_evaluator.h, T =
// double or ceres::Jet). Nothing here includes Ceres: a Jet is recognised by
// its value member `a`, and sqrt/abs are found by argument-dependent lookup.
//
// Jet-safety rules followed by every formula:
//   - sqrt and norms go through SafeSqrt/SafeNorm, which return an exact 0
//     with zero derivative at 0 (the distance of coincident points), where
//     a Jet's sqrt would divide by zero and give NaN derivatives;
//   - max, min and every selection (box extremes, hull vertices) compare
//     value parts only, so a result carries the derivative of the element
//     selected;
//   - piecewise-constant quantities (hands level, deceleration peaks) are
//     computed on values and have zero derivative.
#ifndef CIRCUMPLEX_ENGINE_FEATURES_TRACK_VIEW_T_H_
#define CIRCUMPLEX_ENGINE_FEATURES_TRACK_VIEW_T_H_

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <type_traits>
#include <utility>

#include "engine/features/body_track.h"
#include "engine/motion/humanoid.h"

namespace circumplex::features_internal {

template <typename T>
using Vec3T = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Vec2T = Eigen::Matrix<T, 2, 1>;

// The value part of a scalar: itself for double, the value member of a
// ceres::Jet (recursively, for nested Jets).
inline double ScalarValue(double x) { return x; }
template <typename T>
double ScalarValue(const T& x) {
  return ScalarValue(x.a);
}

// sqrt(x) for x >= 0 that is exactly 0, with zero derivative, at x == 0.
// NaN stays NaN (only an exact zero is special-cased).
template <typename T>
T SafeSqrt(const T& x) {
  using std::sqrt;
  if (ScalarValue(x) == 0.0) return T(0.0);
  return sqrt(x);
}

// Whether T is a ceres::Jet<double, N>-like dual number: a double value
// member `a` and a derivative vector `v`.
template <typename T, typename = void>
struct IsDoubleJet : std::false_type {};
template <typename T>
struct IsDoubleJet<T, std::void_t<decltype(std::declval<T>().a), decltype(std::declval<T>().v)>>
    : std::is_same<std::decay_t<decltype(std::declval<T>().a)>, double> {};

// Raw loops over a Jet's derivative vector v (length T::DIMENSION): GCC
// does not inline Eigen's assignment loops for these small vectors at the
// call sites below, plain loops of compile-time length are inlined and
// vectorised. out.v += w * x.v:
template <typename T>
inline void AddScaledDerivative(double w, const T& x, T* out) {
  double* o = out->v.data();
  const double* a = x.v.data();
  for (int k = 0; k < T::DIMENSION; ++k) o[k] += w * a[k];
}
// out.v = sum_i w[i] * x[i].v over `count` (2..4) terms.
template <typename T>
inline void SetWeightedDerivative(int count, const double* w, const T* const* x, T* out) {
  double* o = out->v.data();
  const double* a = x[0]->v.data();
  const double* b = x[1]->v.data();
  if (count == 2) {
    for (int k = 0; k < T::DIMENSION; ++k) o[k] = w[0] * a[k] + w[1] * b[k];
    return;
  }
  const double* c = x[2]->v.data();
  if (count == 3) {
    for (int k = 0; k < T::DIMENSION; ++k) o[k] = w[0] * a[k] + w[1] * b[k] + w[2] * c[k];
    return;
  }
  const double* d = x[3]->v.data();
  for (int k = 0; k < T::DIMENSION; ++k) {
    o[k] = w[0] * a[k] + w[1] * b[k] + w[2] * c[k] + w[3] * d[k];
  }
}

// Euclidean norm; for T = double the same bits as Eigen's norm(). For a
// Jet it is built from its chain rule, |d|' = (d / |d|) . d', which costs a
// third of the Jet products of sqrt(d . d) (the value is the same bits);
// 0 with zero derivative at d = 0.
template <typename Derived>
typename Derived::Scalar SafeNorm(const Eigen::MatrixBase<Derived>& v) {
  using T = typename Derived::Scalar;
  if constexpr (IsDoubleJet<T>::value) {
    const auto& d = v.eval();  // a reference when v is already a vector
    double squared = 0.0;
    for (int i = 0; i < d.size(); ++i) squared += d[i].a * d[i].a;
    T out(0.0);
    if (squared == 0.0) return out;
    out.a = std::sqrt(squared);
    const double inv = 1.0 / out.a;
    for (int i = 0; i < d.size(); ++i) AddScaledDerivative(d[i].a * inv, d[i], &out);
    return out;
  } else {
    return SafeSqrt(v.squaredNorm());
  }
}

// A finite-difference stencil: sum_i weight[i] * p(frame[i]), divided by a
// scale (divisor * dt^order, see basic_series_t.h).
struct Stencil {
  int count = 0;
  int frame[4] = {0, 0, 0, 0};
  double weight[4] = {0, 0, 0, 0};
  double divisor = 1.0;
};

// The two views every per-frame formula reads through (a template on
// View, with View::Scalar the arithmetic type): positions at(frame, part),
// differences Diff(frame, a, b) = at(frame, a) - at(frame, b), stencils
// Derivative(part, stencil, scale), num_frames, has(part) (false for a
// missing optional part), side_axes[frame] (unit, horizontal, not
// differentiated), Distance(frame, a, b) = |Diff(frame, a, b)|, and for
// constant parts (varies(part) false) their difference in double,
// ValueDiff(frame, a, b). The frames are treated as a whole clip:
// derivatives use one-sided differences at its first and last frames.

// Per-frame values of the frames [first_frame, ...) of a clip, read by
// the clip's frame number (a span's track holds only some frames).
template <typename V>
struct FramesFrom {
  const V* values = nullptr;  // values[frame - first_frame]
  int first_frame = 0;

  FramesFrom() = default;
  FramesFrom(const V* v, int first = 0) : values(v), first_frame(first) {}  // NOLINT: implicit
  const V& operator[](int frame) const { return values[frame - first_frame]; }
};

// Plain: every part's positions in one array of doubles (a BodyTrack, or a
// window's values); no part varies.
template <typename T>
struct TrackViewT {
  static_assert(std::is_same_v<T, double>, "the plain view holds values");
  using Scalar = T;
  // [(frame - first_frame) * kNumBodyParts + part], body heights
  const Vec3T<T>* positions = nullptr;
  int first_frame = 0;                    // the first frame held (BodyTrack::first_frame)
  int num_frames = 0;                     // the clip's
  const bool* present = nullptr;          // kNumBodyParts flags
  FramesFrom<Eigen::Vector2d> side_axes;  // per frame

  const Vec3T<T>& at(int frame, BodyPart part) const {
    return positions[static_cast<size_t>(frame - first_frame) * kNumBodyParts +
                     static_cast<int>(part)];
  }
  Vec3T<T> Diff(int frame, BodyPart a, BodyPart b) const { return at(frame, a) - at(frame, b); }
  static constexpr bool varies(BodyPart) { return false; }
  Vec3T<T> ValueDiff(int frame, BodyPart a, BodyPart b) const { return Diff(frame, a, b); }
  T Distance(int frame, BodyPart a, BodyPart b) const { return SafeNorm(Diff(frame, a, b)); }
  T BoxExtent(int frame, int axis, const Eigen::Vector2d& u, BodyPart hi, BodyPart lo) const {
    const Vec3T<T> d = Diff(frame, hi, lo);
    return axis == 0   ? u.x() * d.x() + u.y() * d.y()
           : axis == 1 ? -u.y() * d.x() + u.x() * d.y()
                       : d.z();
  }
  // The stencils' first weight is 1 and, for 2 and 4 terms, the last -1
  // (basic_series_t.h), so the sum is written with those as additions and
  // subtractions: the same bits as multiplying by them, fewer operations.
  Vec3T<T> Derivative(BodyPart part, const Stencil& s, double scale) const {
    const Vec3T<T>& p0 = at(s.frame[0], part);
    switch (s.count) {
      case 2: return (p0 - at(s.frame[1], part)) / scale;
      case 3: return (p0 + s.weight[1] * at(s.frame[1], part) + at(s.frame[2], part)) / scale;
      default:
        return (p0 + s.weight[1] * at(s.frame[1], part) + s.weight[2] * at(s.frame[2], part) -
                at(s.frame[3], part)) /
               scale;
    }
  }
  bool has(BodyPart part) const { return present[static_cast<int>(part)]; }
};

inline TrackViewT<double> ViewOf(const BodyTrack& track) {
  TrackViewT<double> v;
  v.positions = track.positions.data();
  v.first_frame = track.first_frame;
  v.num_frames = track.num_frames;
  v.present = track.present.data();
  v.side_axes = FramesFrom<Eigen::Vector2d>(track.side_axes.data(), track.first_frame);
  return v;
}

// Mixed: every part's positions as double values, and some parts (the
// displaced ones, slot >= 0) overridden by T positions. A Jet window then
// holds Jets only for the parts that carry derivatives, and a difference
// with a constant part costs a Jet-minus-double, not a Jet-minus-Jet (T
// and double mix in Eigen expressions through ScalarBinaryOpTraits, which
// ceres/jet.h defines for Jets).
template <typename T>
struct MixedViewT {
  using Scalar = T;
  const Eigen::Vector3d* base = nullptr;  // [frame * kNumBodyParts + part], body heights
  const int* slot = nullptr;              // per part: -1 for base, else the override's slot
  const Vec3T<T>* overrides = nullptr;    // [slot * num_frames + frame]
  int num_frames = 0;
  const bool* present = nullptr;
  const Eigen::Vector2d* side_axes = nullptr;

  bool varies(BodyPart part) const { return slot[static_cast<int>(part)] >= 0; }
  const Eigen::Vector3d& base_at(int frame, BodyPart part) const {
    return base[static_cast<size_t>(frame) * kNumBodyParts + static_cast<int>(part)];
  }
  const Vec3T<T>& override_at(int frame, BodyPart part) const {
    return overrides[static_cast<size_t>(slot[static_cast<int>(part)]) * num_frames + frame];
  }
  Vec3T<T> at(int frame, BodyPart part) const {
    if (varies(part)) return override_at(frame, part);
    return base_at(frame, part).template cast<T>();
  }
  Vec3T<T> Diff(int frame, BodyPart a, BodyPart b) const {
    if (varies(a)) {
      if (varies(b)) return override_at(frame, a) - override_at(frame, b);
      return override_at(frame, a) - base_at(frame, b);  // T minus double
    }
    if (varies(b)) return base_at(frame, a) - override_at(frame, b);
    return ValueDiff(frame, a, b).template cast<T>();
  }
  Eigen::Vector3d ValueDiff(int frame, BodyPart a, BodyPart b) const {
    return base_at(frame, a) - base_at(frame, b);
  }
  // |at(frame, a) - at(frame, b)|, for Jets straight from the chain rule
  // (no Jet temporaries): value sqrt(d . d) of the value difference d,
  // derivative (d / |d|) . (a' - b'); 0 with zero derivative at d = 0.
  T Distance(int frame, BodyPart a, BodyPart b) const {
    if constexpr (IsDoubleJet<T>::value) {
      const bool va = varies(a), vb = varies(b);
      if (!va && !vb) return T(SafeNorm(ValueDiff(frame, a, b)));
      const Vec3T<T>* pa = va ? &override_at(frame, a) : nullptr;
      const Vec3T<T>* pb = vb ? &override_at(frame, b) : nullptr;
      double d[3];
      double squared = 0.0;
      for (int c = 0; c < 3; ++c) {
        const double xa = va ? (*pa)[c].a : base_at(frame, a)[c];
        const double xb = vb ? (*pb)[c].a : base_at(frame, b)[c];
        d[c] = xa - xb;
        squared += d[c] * d[c];
      }
      T out(0.0);
      if (squared == 0.0) return out;
      out.a = std::sqrt(squared);
      const double inv = 1.0 / out.a;
      for (int c = 0; c < 3; ++c) {
        const double w = d[c] * inv;
        if (va) AddScaledDerivative(w, (*pa)[c], &out);
        if (vb) AddScaledDerivative(-w, (*pb)[c], &out);
      }
      return out;
    } else {
      return SafeNorm(Diff(frame, a, b));
    }
  }
  // A displaced part's stencil as one fused pass over each coordinate's
  // derivative vectors, then scaled (by the reciprocal when the scale is a
  // double); a constant part's in double.
  template <typename D>
  Vec3T<T> Derivative(BodyPart part, const Stencil& s, const D& scale) const {
    if (!varies(part)) {
      Eigen::Vector3d sum = s.weight[0] * base_at(s.frame[0], part);
      for (int i = 1; i < s.count; ++i) sum += s.weight[i] * base_at(s.frame[i], part);
      if constexpr (std::is_same_v<D, double>) {
        return (sum / scale).template cast<T>();
      } else {
        return Vec3T<T>(sum.x() / scale, sum.y() / scale, sum.z() / scale);
      }
    }
    Vec3T<T> out;
    if constexpr (IsDoubleJet<T>::value) {
      const double* w = s.weight;
      for (int c = 0; c < 3; ++c) {
        const T* first = &override_at(s.frame[0], part)[c];
        const T* x[4] = {first, first, first, first};
        for (int i = 1; i < s.count; ++i) x[i] = &override_at(s.frame[i], part)[c];
        T& o = out[c];
        o.a = w[0] * x[0]->a;
        for (int i = 1; i < s.count; ++i) o.a += w[i] * x[i]->a;
        SetWeightedDerivative(s.count, w, x, &o);
      }
    } else {
      out = s.weight[0] * override_at(s.frame[0], part);
      for (int i = 1; i < s.count; ++i) out += s.weight[i] * override_at(s.frame[i], part);
    }
    if constexpr (std::is_same_v<D, double> && IsDoubleJet<T>::value) {
      const double inv = 1.0 / scale;
      for (int c = 0; c < 3; ++c) {
        out[c].a /= scale;
        double* v = out[c].v.data();
        for (int k = 0; k < T::DIMENSION; ++k) v[k] *= inv;
      }
      return out;
    } else {
      return out / scale;
    }
  }
  // Coordinate `axis` of at(frame, hi) - at(frame, lo) in a box frame with
  // side axis u (see BoxCoordinate): linear, so for Jets a weighted sum of
  // the varying parts' derivative vectors.
  T BoxExtent(int frame, int axis, const Eigen::Vector2d& u, BodyPart hi, BodyPart lo) const {
    if constexpr (IsDoubleJet<T>::value) {
      const double w[3][2] = {{u.x(), u.y()}, {-u.y(), u.x()}, {0.0, 0.0}};
      T out(0.0);
      for (int end = 0; end < 2; ++end) {
        const BodyPart part = end == 0 ? hi : lo;
        const double sign = end == 0 ? 1.0 : -1.0;
        if (!varies(part)) {
          const Eigen::Vector3d& x = base_at(frame, part);
          out.a += sign * (axis == 2 ? x.z() : w[axis][0] * x.x() + w[axis][1] * x.y());
          continue;
        }
        const Vec3T<T>& x = override_at(frame, part);
        if (axis == 2) {
          out.a += sign * x.z().a;
          AddScaledDerivative(sign, x.z(), &out);
        } else {
          out.a += sign * (w[axis][0] * x.x().a + w[axis][1] * x.y().a);
          AddScaledDerivative(sign * w[axis][0], x.x(), &out);
          AddScaledDerivative(sign * w[axis][1], x.y(), &out);
        }
      }
      return out;
    } else {
      const Vec3T<T> d = Diff(frame, hi, lo);
      return axis == 0   ? u.x() * d.x() + u.y() * d.y()
             : axis == 1 ? -u.y() * d.x() + u.x() * d.y()
                         : d.z();
    }
  }
  bool has(BodyPart part) const { return present[static_cast<int>(part)]; }
};

}  // namespace circumplex::features_internal

#endif  // CIRCUMPLEX_ENGINE_FEATURES_TRACK_VIEW_T_H_
