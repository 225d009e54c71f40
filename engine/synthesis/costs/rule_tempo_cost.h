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
// Automatic derivatives (a one-dimensional Jet).
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_RULE_TEMPO_COST_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_RULE_TEMPO_COST_H_

#include <ceres/autodiff_cost_function.h>
#include <ceres/jet.h>

#include <cmath>
#include <utility>
#include <vector>

namespace circumplex {

struct TempoResidual {
  double base_value = 0.0;  // f_i(1), raw
  int order = 1;            // k_i: 1, 2 or 3
  double desired = 0.0;     // normalised target
  double min = 0.0;         // Model::normalization min
  double inv_range = 0.0;   // 1 / (max - min), > 0
};

class RuleTempoCost final {
 public:
  // prior_sqrt_weight: sqrt of the (c4 - 1)^2 prior's weight (one extra
  // residual).
  RuleTempoCost(std::vector<TempoResidual> residuals, double prior_sqrt_weight)
      : residuals_(std::move(residuals)), prior_sqrt_weight_(prior_sqrt_weight) {}

  static ceres::CostFunction* Create(std::vector<TempoResidual> residuals,
                                     double prior_sqrt_weight) {
    const int m = static_cast<int>(residuals.size());
    return new ceres::AutoDiffCostFunction<RuleTempoCost, ceres::DYNAMIC, 1>(
        new RuleTempoCost(std::move(residuals), prior_sqrt_weight), m + 1);
  }

  template <typename T>
  bool operator()(const T* const c4, T* residuals) const {
    const T c = c4[0];
    const T powers[4] = {T(1.0), c, c * c, c * c * c};
    const int m = static_cast<int>(residuals_.size());
    for (int i = 0; i < m; ++i) {
      const TempoResidual& r = residuals_[i];
      residuals[i] = r.desired - (r.base_value * powers[r.order] - r.min) * r.inv_range;
    }
    residuals[m] = prior_sqrt_weight_ * (c - 1.0);
    return true;
  }

  int num_feature_residuals() const { return static_cast<int>(residuals_.size()); }

 private:
  const std::vector<TempoResidual> residuals_;
  const double prior_sqrt_weight_;
};

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_RULE_TEMPO_COST_H_
