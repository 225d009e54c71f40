// LimbReachCost: keeps a limb's goal within reach of the limb's root joint.
//
// The IK places arms and legs analytically (two_bone_ik.h) once the torso is
// solved, so a goal for a hand or a foot enters the torso problem only as a
// reach condition: the distance from the shoulder (or hip) to the goal must
// lie within the limb's range [min, max], from nearly folded to nearly
// straight. Inside the range the residual is exactly zero, so a reachable
// hand goal leaves the torso where it is; outside it the spine, clavicle,
// pelvis and body offset are pulled until the limb can reach. The root's
// position comes from a KinematicChain (whose header derives its Jacobian).
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_LIMB_REACH_COST_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_LIMB_REACH_COST_H_

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <utility>

#include "engine/synthesis/costs/kinematic_chain.h"

namespace circumplex {

class LimbReachCost final : public ceres::CostFunction {
 public:
  // chain: root to the limb's root joint. goal: where the limb's end joint
  // should go. 0 <= min_units <= max_units: the reach range (file units).
  // sqrt_weight_per_unit: sqrt(weight) / body scale. Returns nullptr for an
  // invalid chain, one without parameters, or a bad range.
  static LimbReachCost* Create(KinematicChain chain, const Eigen::Vector3d& goal, double min_units,
                               double max_units, double sqrt_weight_per_unit) {
    if (!chain.Valid() || chain.num_parameter_blocks() == 0 || !(min_units >= 0.0) ||
        !(min_units <= max_units)) {
      return nullptr;
    }
    return new LimbReachCost(std::move(chain), goal, min_units, max_units, sqrt_weight_per_unit);
  }

  // With p the limb root's world position and d = |p - goal|,
  //   r = s (d - max)   if d > max,
  //       s (d - min)   if d < min,
  //       0             otherwise,          s = sqrt(w) / body_scale,
  // a one-sided quadratic cost. Outside the range
  //   dr/dparams = s u^T dp/dparams,   u = (p - goal) / d,
  // with dp/dparams from the chain; at d = 0 (only possible below min) the
  // direction is undefined and the gradient is taken as zero.
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Vector3d p = chain_.Position(parameters);
    const Eigen::Vector3d diff = p - goal_;
    const double d = diff.norm();
    double excess = 0.0;
    if (d > max_units_) excess = d - max_units_;
    if (d < min_units_) excess = d - min_units_;
    residuals[0] = sqrt_weight_per_unit_ * excess;
    if (jacobians == nullptr) return true;
    const Eigen::RowVector3d u = excess != 0.0 && d > 0.0 ? Eigen::RowVector3d(diff.transpose() / d)
                                                          : Eigen::RowVector3d::Zero();
    chain_.ForEachJacobian(parameters, p, [&](int block, const Eigen::Matrix3d& dp) {
      if (jacobians[block] == nullptr) return;
      Eigen::Map<Eigen::RowVector3d> j(jacobians[block]);
      j = sqrt_weight_per_unit_ * (u * dp);
    });
    return true;
  }

 private:
  LimbReachCost(KinematicChain chain, const Eigen::Vector3d& goal, double min_units,
                double max_units, double sqrt_weight_per_unit)
      : chain_(std::move(chain)),
        goal_(goal),
        min_units_(min_units),
        max_units_(max_units),
        sqrt_weight_per_unit_(sqrt_weight_per_unit) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->assign(chain_.num_parameter_blocks(), 3);
  }

  const KinematicChain chain_;
  const Eigen::Vector3d goal_;
  const double min_units_;
  const double max_units_;
  const double sqrt_weight_per_unit_;
};

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_LIMB_REACH_COST_H_
