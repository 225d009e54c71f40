// JointLimitCost: a soft box on a joint's rotation vector (joint_limits.h).
//
// The parameter is the IK's rotation delta of one joint; the penalised
// quantity is the rotation vector of the resulting local rotation
// q = q_input * Exp(delta). Inside the box the residual is exactly zero, so
// the limit never competes with the other terms until it is crossed; outside
// it grows linearly (a one-sided quadratic cost), which keeps the Jacobian
// bounded and the problem well scaled. The joint-limits header explains why a
// box on the rotation vector; the IK widens the box to contain q_input before
// calling Create.
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_JOINT_LIMIT_COST_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_JOINT_LIMIT_COST_H_

#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace circumplex {

class JointLimitCost final {
 public:
  // q_input: the joint's input local rotation; lower_rad <= upper_rad, the
  // box on the rotation vector (radians); sqrt_weight >= 0.
  static ceres::CostFunction* Create(const Eigen::Quaterniond& q_input,
                                     const Eigen::Vector3d& lower_rad,
                                     const Eigen::Vector3d& upper_rad, double sqrt_weight) {
    return new ceres::AutoDiffCostFunction<JointLimitCost, 3, 3>(
        new JointLimitCost(q_input, lower_rad, upper_rad, sqrt_weight));
  }

  // With delta the joint's rotation vector correction,
  //   q = q_input * Exp(delta),   r = Log(q) in R^3 (axis * angle, |r| <= pi),
  //   residual_k = sqrt(w) * (r_k - upper_k)   if r_k > upper_k,
  //                sqrt(w) * (r_k - lower_k)   if r_k < lower_k,
  //                0                           otherwise,
  // so cost = w/2 * (squared distance from r to the box). dr/ddelta comes
  // from autodiff through Ceres' AngleAxisToQuaternion (exact Taylor branch
  // at delta = 0), QuaternionProduct and QuaternionToAngleAxis (shortest
  // rotation, so Log is continuous for |r| < pi).
  template <typename T>
  bool operator()(const T* const delta, T* residuals) const {
    T dq[4];
    ceres::AngleAxisToQuaternion(delta, dq);
    const T q_in[4] = {T(q_input_wxyz_[0]), T(q_input_wxyz_[1]), T(q_input_wxyz_[2]),
                       T(q_input_wxyz_[3])};
    T q[4];
    ceres::QuaternionProduct(q_in, dq, q);
    T r[3];
    ceres::QuaternionToAngleAxis(q, r);
    for (int k = 0; k < 3; ++k) {
      if (r[k] > T(upper_rad_[k])) {
        residuals[k] = T(sqrt_weight_) * (r[k] - T(upper_rad_[k]));
      } else if (r[k] < T(lower_rad_[k])) {
        residuals[k] = T(sqrt_weight_) * (r[k] - T(lower_rad_[k]));
      } else {
        residuals[k] = T(0.0);
      }
    }
    return true;
  }

 private:
  JointLimitCost(const Eigen::Quaterniond& q_input, const Eigen::Vector3d& lower_rad,
                 const Eigen::Vector3d& upper_rad, double sqrt_weight)
      : q_input_wxyz_{q_input.w(), q_input.x(), q_input.y(), q_input.z()},
        lower_rad_(lower_rad),
        upper_rad_(upper_rad),
        sqrt_weight_(sqrt_weight) {}

  // Ceres' rotation.h uses [w, x, y, z] order, unlike Eigen's [x, y, z, w].
  const double q_input_wxyz_[4];
  const Eigen::Vector3d lower_rad_;
  const Eigen::Vector3d upper_rad_;
  const double sqrt_weight_;
};

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_JOINT_LIMIT_COST_H_
