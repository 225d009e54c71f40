// PoseRegularizationCost: keeps an IK correction small.
//
// The IK parametrises each free joint's rotation as q = q_input * Exp(delta)
// and the body's translation as an offset, both zero at the input pose, so
// "stay near the input" is simply a weighted squared norm of the parameter.
// One functor serves both: a rotation delta (radians, weight per rad^2) and
// the translation offset (file units, with the body scale folded into the
// weight so the cost is unit-free).
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_POSE_REGULARIZATION_COST_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_POSE_REGULARIZATION_COST_H_

#include <ceres/autodiff_cost_function.h>

namespace circumplex {

class PoseRegularizationCost final {
 public:
  // sqrt_weight >= 0: the residual is sqrt_weight * x.
  static ceres::CostFunction* Create(double sqrt_weight) {
    return new ceres::AutoDiffCostFunction<PoseRegularizationCost, 3, 3>(
        new PoseRegularizationCost(sqrt_weight));
  }

  // With x the 3-vector parameter (a rotation vector delta or an offset),
  //   r = sqrt(w) * x,  cost = 1/2 |r|^2 = w/2 |x|^2,
  // whose minimum x = 0 is the input pose; dr/dx = sqrt(w) I.
  template <typename T>
  bool operator()(const T* const x, T* residuals) const {
    for (int k = 0; k < 3; ++k) residuals[k] = T(sqrt_weight_) * x[k];
    return true;
  }

 private:
  explicit PoseRegularizationCost(double sqrt_weight) : sqrt_weight_(sqrt_weight) {}

  const double sqrt_weight_;
};

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_POSE_REGULARIZATION_COST_H_
