// KinematicChain: the world position of one joint as a function of the IK's
// parameters, with its analytic Jacobian. Shared by the position costs
// (EndEffectorCost, LimbReachCost); not a cost functor itself.
//
// The chain is the path from the skeleton root down to one joint. Each link
// has a local translation and an input local rotation; a free link's rotation
// is corrected to R_input * Exp(delta) with delta a rotation vector (radians),
// and at one link (the IK's translation joint) a world offset (file units) is
// added to the position, moving everything below it rigidly. Parameter
// blocks, in order: the offset (3) when there is an offset link, then one
// delta (3) per free link, root first.
//
// Jacobian. Let W_j be the world rotation of free joint j after its
// correction, W_j = W_parent * R_input_j * Exp(delta_j), p_j its world
// position and v = W_j^T (p_e - p_j) the end point in j's frame (fixed by the
// joints below j). Perturbing delta_j by eps,
//   Exp(delta_j + eps) ~= Exp(delta_j) Exp(J_r(delta_j) eps),
// with J_r the right Jacobian of SO(3), so
//   p_e' = p_j + W_j (I + [J_r eps]x) v = p_e - W_j [v]x J_r eps,
//   dp_e/ddelta_j = -W_j [v]x J_r = -[p_e - p_j]x W_j J_r(delta_j),
// using W [v]x = [W v]x W. At delta_j = 0, J_r = I and the columns are the
// familiar (W_j e_k) x (p_e - p_j). For a joint above the offset link the
// lever is p_e - o - p_j: the world offset o does not turn with it. For the
// offset, dp_e/do = I.
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_KINEMATIC_CHAIN_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_KINEMATIC_CHAIN_H_

#include <Eigen/Core>
#include <cmath>
#include <utility>
#include <vector>

namespace circumplex {

// One joint on the path from the root to the end joint.
struct ChainLink {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();   // local, parent frame, file units
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // input local rotation
  bool free = false;                                       // has a delta parameter block
};

class KinematicChain final {
 public:
  // links: root first, end joint last (its own rotation cannot move its
  // position, so its `rotation` and `free` are ignored). offset_link: index
  // of the link receiving the offset, or -1. Valid() is false when links is
  // empty or offset_link is out of range.
  KinematicChain(std::vector<ChainLink> links, int offset_link)
      : links_(std::move(links)), offset_link_(offset_link) {
    if (!Valid()) return;
    links_.back().free = false;
    for (const ChainLink& link : links_) num_free_ += link.free ? 1 : 0;
  }

  bool Valid() const {
    return !links_.empty() && offset_link_ >= -1 && offset_link_ < static_cast<int>(links_.size());
  }
  bool has_offset() const { return offset_link_ >= 0; }
  int num_free_links() const { return num_free_; }
  int num_parameter_blocks() const { return (has_offset() ? 1 : 0) + num_free_; }

  // World position of the end joint.
  Eigen::Vector3d Position(double const* const* parameters) const {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    Eigen::Matrix3d w = Eigen::Matrix3d::Identity();
    int block = has_offset() ? 1 : 0;
    const int n = static_cast<int>(links_.size());
    for (int i = 0; i < n; ++i) {
      const ChainLink& link = links_[i];
      p += w * link.translation;
      if (i == offset_link_) p += Eigen::Map<const Eigen::Vector3d>(parameters[0]);
      if (i + 1 == n) break;
      w = w * link.rotation;
      if (link.free) w = w * ExpSo3(Eigen::Map<const Eigen::Vector3d>(parameters[block++]));
    }
    return p;
  }

  // Calls fn(block, dp_e/dparameter_block) (a 3x3 matrix) for every
  // parameter block; `end` must be Position(parameters). A second FK pass
  // instead of stored link frames, so nothing allocates.
  template <typename Fn>
  void ForEachJacobian(double const* const* parameters, const Eigen::Vector3d& end, Fn&& fn) const {
    if (has_offset()) fn(0, Eigen::Matrix3d::Identity().eval());
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    Eigen::Matrix3d w = Eigen::Matrix3d::Identity();
    int block = has_offset() ? 1 : 0;
    const int n = static_cast<int>(links_.size());
    for (int i = 0; i + 1 < n; ++i) {
      const ChainLink& link = links_[i];
      p += w * link.translation;
      if (i == offset_link_) p += Eigen::Map<const Eigen::Vector3d>(parameters[0]);
      w = w * link.rotation;
      if (!link.free) continue;
      const Eigen::Map<const Eigen::Vector3d> delta(parameters[block]);
      w = w * ExpSo3(delta);
      Eigen::Vector3d lever = end - p;
      if (i < offset_link_) lever -= Eigen::Map<const Eigen::Vector3d>(parameters[0]);
      fn(block, (-Skew(lever) * w * RightJacobianSo3(delta)).eval());
      ++block;
    }
  }

  // Exp: the rotation matrix of a rotation vector phi (axis * angle, rad),
  // Rodrigues' formula with its Taylor series near zero.
  template <typename Derived>
  static Eigen::Matrix3d ExpSo3(const Eigen::MatrixBase<Derived>& phi) {
    const double theta2 = phi.squaredNorm();
    const Eigen::Matrix3d k = Skew(phi);
    if (theta2 < 1e-16) return Eigen::Matrix3d::Identity() + k + 0.5 * k * k;
    const double theta = std::sqrt(theta2);
    return Eigen::Matrix3d::Identity() + (std::sin(theta) / theta) * k +
           ((1.0 - std::cos(theta)) / theta2) * k * k;
  }

  // J_r(phi) = I - (1 - cos t)/t^2 [phi]x + (t - sin t)/t^3 [phi]x^2, t = |phi|.
  template <typename Derived>
  static Eigen::Matrix3d RightJacobianSo3(const Eigen::MatrixBase<Derived>& phi) {
    const double theta2 = phi.squaredNorm();
    const Eigen::Matrix3d k = Skew(phi);
    if (theta2 < 1e-16) return Eigen::Matrix3d::Identity() - 0.5 * k + (1.0 / 6.0) * k * k;
    const double theta = std::sqrt(theta2);
    return Eigen::Matrix3d::Identity() - ((1.0 - std::cos(theta)) / theta2) * k +
           ((theta - std::sin(theta)) / (theta2 * theta)) * k * k;
  }

  // [v]x, the matrix of v x (.).
  template <typename Derived>
  static Eigen::Matrix3d Skew(const Eigen::MatrixBase<Derived>& v) {
    Eigen::Matrix3d m;
    m << 0.0, -v[2], v[1], v[2], 0.0, -v[0], -v[1], v[0], 0.0;
    return m;
  }

 private:
  std::vector<ChainLink> links_;
  int offset_link_ = -1;
  int num_free_ = 0;
};

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_KINEMATIC_CHAIN_H_
