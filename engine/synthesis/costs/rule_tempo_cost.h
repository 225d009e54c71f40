// RuleTempoCost: the residuals of the tempo rule g4 (rules.h) over every
// keyframe at once. Parameter: c4, the frame-rate factor (c4 > 1 plays
// faster); the clip has one (see SolveTempoRule).
//
//   r_i = desired_i - (f_i(1) c4^k_i - min_i) / range_i
//
// f_i(1) is tempo column i of a keyframe's window after the spatial rules,
// and k_i its order in time: playing the frames at dt / c4 scales every
// velocity by c4, acceleration by c4^2 and jerk by c4^3, so their max, std
// and mean scale alike (k = 1, 2, 3), and the per-second rates (deceleration
// peaks, area per second) by c4 (k = 1). For the kinematic columns this is
// exactly what the window evaluator computes with frame_time_s = dt / c4;
// for the two rates it leaves out what only changes in steps (which frames
// a 1 s span holds, which decelerations pass the peak threshold), so the
// cost is smooth. rules_test.cc checks both against the evaluator. Because
// f(1) is evaluated once per keyframe, a residual evaluation is a power per
// column instead of a window's features, which is what makes one global
// solve over hundreds of keyframes cheap.
// Memory: the cost is a sum of squares of terms in c4^k, so it is held as
// three sums per order k (TempoSums) instead of one residual per keyframe
// and column: a 20,000-frame clip has 4,000 keyframes and 32 tempo
// columns, and Ceres kept about 100 bytes for each of those residuals (the
// residuals, the Jacobian and the dense QR's copies), 0.7x the decoded
// clip at Stylize's peak. Per order, with a_i = desired_i + min_i /
// range_i and g_i = f_i(1) / range_i,
//   sum_i r_i^2 = G (c4^k)^2 - 2 A c4^k + Q   (G = sum g^2, A = sum a g,
//                                              Q = sum a^2)
//               = (sqrt(G) c4^k - A / sqrt(G))^2 + (Q - A^2 / G),
// one residual per order plus a constant one: the same cost, gradient and
// Gauss-Newton Hessian (sum_i g_i^2 k^2 c4^(2k-2)) as the residuals one by
// one, so the solve takes the same steps up to rounding, and the cost
// Ceres reports (rule_initial_cost, rule_final_cost) is the same sum.
// Automatic derivatives (a one-dimensional Jet).
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_RULE_TEMPO_COST_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_RULE_TEMPO_COST_H_

#include <ceres/autodiff_cost_function.h>
#include <ceres/jet.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace circumplex {

// The tempo residuals of every keyframe, summed by time order.
class TempoSums {
 public:
  static constexpr int kMaxOrder = 3;

  // One residual r = desired - (base_value c4^order - min) * inv_range:
  // base_value f_i(1) (raw), order 1, 2 or 3 (others are ignored), desired
  // the normalised target, min and inv_range = 1 / (max - min) > 0 the
  // column's Model::normalization.
  void Add(double base_value, int order, double desired, double min, double inv_range) {
    if (order < 1 || order > kMaxOrder) return;
    const double a = desired + min * inv_range;
    const double g = base_value * inv_range;
    Order& o = orders_[order - 1];
    o.gg += g * g;
    o.ag += a * g;
    o.aa += a * a;
    ++count_;
  }

  int count() const { return count_; }

  // sum_i r_i^2 at c4 (the residuals' own sum, for tests).
  double SquaredSum(double c4) const {
    double sum = 0.0, power = 1.0;
    for (const Order& o : orders_) {
      power *= c4;
      sum += o.gg * power * power - 2.0 * o.ag * power + o.aa;
    }
    return sum;
  }

 private:
  friend class RuleTempoCost;
  struct Order {
    double gg = 0.0, ag = 0.0, aa = 0.0;
  };
  std::array<Order, kMaxOrder> orders_{};
  int count_ = 0;
};

class RuleTempoCost final {
 public:
  // One residual per order, the constant rest, and the prior.
  static constexpr int kNumResiduals = TempoSums::kMaxOrder + 2;

  // prior_sqrt_weight: sqrt of the (c4 - 1)^2 prior's weight (the last
  // residual).
  RuleTempoCost(const TempoSums& sums, double prior_sqrt_weight)
      : prior_sqrt_weight_(prior_sqrt_weight) {
    double rest = 0.0;
    for (int k = 0; k < TempoSums::kMaxOrder; ++k) {
      const TempoSums::Order& o = sums.orders_[k];
      if (o.gg > 0.0) {
        const double root = std::sqrt(o.gg);
        scale_[k] = root;
        offset_[k] = o.ag / root;
        rest += std::max(o.aa - o.ag * o.ag / o.gg, 0.0);  // >= 0 but for rounding
      } else {
        rest += o.aa;
      }
    }
    rest_ = std::sqrt(rest);
  }

  static ceres::CostFunction* Create(const TempoSums& sums, double prior_sqrt_weight) {
    return new ceres::AutoDiffCostFunction<RuleTempoCost, kNumResiduals, 1>(
        new RuleTempoCost(sums, prior_sqrt_weight));
  }

  template <typename T>
  bool operator()(const T* const c4, T* residuals) const {
    const T c = c4[0];
    T power = c;
    for (int k = 0; k < TempoSums::kMaxOrder; ++k) {
      residuals[k] = scale_[k] * power - offset_[k];
      power *= c;
    }
    residuals[TempoSums::kMaxOrder] = T(rest_);
    residuals[TempoSums::kMaxOrder + 1] = prior_sqrt_weight_ * (c - 1.0);
    return true;
  }

 private:
  std::array<double, TempoSums::kMaxOrder> scale_{};   // sqrt(G)
  std::array<double, TempoSums::kMaxOrder> offset_{};  // A / sqrt(G)
  double rest_ = 0.0;                                  // sqrt(sum of Q - A^2 / G)
  const double prior_sqrt_weight_;
};

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_RULE_TEMPO_COST_H_
