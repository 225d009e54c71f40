// EndEffectorCost: pulls one joint's world position to a target (the IK's
// pelvis and head goals).
//
// The position comes from a KinematicChain (kinematic_chain.h), whose header
// derives the Jacobian; it is analytic, not autodiff, because the IK solves
// one small problem per keyframe under a budget of a fraction of a
// millisecond and the closed form costs one cross product per link.
// costs_test.cc checks it against finite differences (ceres::GradientChecker).
// Parameter blocks are the chain's: the offset (when present), then one
// rotation delta per free link, root first.
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_END_EFFECTOR_COST_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_END_EFFECTOR_COST_H_

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <cstdint>
#include <utility>
#include <vector>

#include "engine/synthesis/costs/kinematic_chain.h"

namespace circumplex {

class EndEffectorCost final : public ceres::CostFunction {
 public:
  // sqrt_weight_per_unit: sqrt(weight) / body scale (file units), so the
  // residual is unit-free. Returns nullptr for an invalid chain or one
  // without parameters (nothing could move the effector).
  static EndEffectorCost* Create(KinematicChain chain, const Eigen::Vector3d& target,
                                 double sqrt_weight_per_unit) {
    if (!chain.Valid() || chain.num_parameter_blocks() == 0) return nullptr;
    return new EndEffectorCost(std::move(chain), target, sqrt_weight_per_unit);
  }

  // With p_e the effector's world position from the chain,
  //   r = s * (p_e - target),   s = sqrt(w) / body_scale,
  //   dr/dparams = s * dp_e/dparams   (KinematicChain::ForEachJacobian).
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Vector3d effector = chain_.Position(parameters);
    Eigen::Map<Eigen::Vector3d> r(residuals);
    r = sqrt_weight_per_unit_ * (effector - target_);
    if (jacobians == nullptr) return true;
    chain_.ForEachJacobian(parameters, effector, [&](int block, const Eigen::Matrix3d& dp) {
      if (jacobians[block] == nullptr) return;
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> j(jacobians[block]);
      j = sqrt_weight_per_unit_ * dp;
    });
    return true;
  }

  const KinematicChain& chain() const { return chain_; }

 private:
  EndEffectorCost(KinematicChain chain, const Eigen::Vector3d& target, double sqrt_weight_per_unit)
      : chain_(std::move(chain)), target_(target), sqrt_weight_per_unit_(sqrt_weight_per_unit) {
    set_num_residuals(3);
    mutable_parameter_block_sizes()->assign(chain_.num_parameter_blocks(), 3);
  }

  const KinematicChain chain_;
  const Eigen::Vector3d target_;
  const double sqrt_weight_per_unit_;
};

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_END_EFFECTOR_COST_H_
