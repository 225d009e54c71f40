#include "engine/synthesis/two_bone_ik.h"

#include <algorithm>
#include <cmath>

namespace circumplex {
namespace {

// Below this angle (radians) a rotation is skipped, so an unchanged limb
// keeps its rotations exactly.
constexpr double kNegligibleAngleRad = 1e-14;

// Smallest rotation taking direction `from` onto direction `to` (identity
// when either is zero or they already agree); atan2 keeps small angles exact.
Eigen::Quaterniond RotationBetween(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  const Eigen::Vector3d axis = from.cross(to);
  const double sin_scaled = axis.norm();
  const double angle = std::atan2(sin_scaled, from.dot(to));
  if (!(angle > kNegligibleAngleRad)) return Eigen::Quaterniond::Identity();
  if (sin_scaled < 1e-12 * from.norm() * to.norm()) {
    // Opposite directions: any axis perpendicular to `from` will do.
    Eigen::Vector3d perpendicular = from.unitOrthogonal();
    return Eigen::Quaterniond(Eigen::AngleAxisd(angle, perpendicular));
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis / sin_scaled));
}

// Interior angle (radians) of a triangle with sides a, b at their corner,
// opposite side d.
double InteriorAngle(double a, double b, double d) {
  return std::acos(std::clamp((a * a + b * b - d * d) / (2.0 * a * b), -1.0, 1.0));
}

Eigen::Quaterniond ParentRotation(const Skeleton& skeleton, int joint,
                                  Span<const Eigen::Quaterniond> world_rotations) {
  const int parent = skeleton.parent(joint);
  return parent >= 0 ? world_rotations[parent] : Eigen::Quaterniond::Identity();
}

}  // namespace

double UpperSegmentLength(Span<const Eigen::Vector3d> world_positions, const LimbJoints& limb) {
  return (world_positions[limb.middle] - world_positions[limb.root]).norm();
}

double LowerSegmentLength(Span<const Eigen::Vector3d> world_positions, const LimbJoints& limb) {
  return (world_positions[limb.end] - world_positions[limb.middle]).norm();
}

void SolveTwoBoneIk(const Skeleton& skeleton, const LimbJoints& limb, const LimbGoal& goal,
                    Span<const Eigen::Vector3d> world_positions,
                    Span<const Eigen::Quaterniond> world_rotations,
                    Span<Eigen::Quaterniond> local_rotations) {
  const Eigen::Vector3d& hip = world_positions[limb.root];
  const Eigen::Vector3d& knee = world_positions[limb.middle];
  const Eigen::Vector3d& ankle = world_positions[limb.end];
  const double a = (knee - hip).norm();
  const double b = (ankle - knee).norm();
  if (!(a > 0.0) || !(b > 0.0)) return;  // a zero-length segment cannot bend

  // 1-2. Bend at the middle joint to the reachable distance.
  const double d_goal = (goal.end - hip).norm();
  const double d = std::clamp(d_goal, goal.min_reach_units, goal.max_reach_units);
  const double bend = InteriorAngle(a, b, d) - InteriorAngle(a, b, (ankle - hip).norm());
  Eigen::Quaterniond bend_world = Eigen::Quaterniond::Identity();
  if (std::abs(bend) > kNegligibleAngleRad) {
    const Eigen::Vector3d u = hip - knee;
    const Eigen::Vector3d v = ankle - knee;
    Eigen::Vector3d normal = u.cross(v);
    if (normal.norm() < 1e-9 * a * b) {
      // Straight (or folded) limb: no bend plane. Bend so the middle joint
      // moves towards the tip's side (a knee goes where the toes point):
      // with this normal a shrinking angle turns the lower segment away
      // from the tip, and the swing then carries the middle joint towards it.
      const Eigen::Vector3d hint =
          limb.tip >= 0 ? Eigen::Vector3d(world_positions[limb.tip] - ankle) : u.unitOrthogonal();
      normal = hint.cross(u);
      if (normal.norm() < 1e-12) normal = u.unitOrthogonal();
    }
    bend_world = Eigen::AngleAxisd(bend, normal.normalized());
  }
  const Eigen::Vector3d bent_ankle = knee + bend_world * (ankle - knee);

  // 3. Swing at the root joint onto the goal direction.
  const Eigen::Quaterniond swing_world = RotationBetween(bent_ankle - hip, goal.end - hip);

  // New local rotations. A world rotation X applied at joint j changes its
  // local rotation to parent^-1 * X * world_j.
  const Eigen::Quaterniond root_parent = ParentRotation(skeleton, limb.root, world_rotations);
  const Eigen::Quaterniond middle_parent = ParentRotation(skeleton, limb.middle, world_rotations);
  const Eigen::Quaterniond end_parent = ParentRotation(skeleton, limb.end, world_rotations);
  const bool swung = !swing_world.coeffs().isApprox(Eigen::Quaterniond::Identity().coeffs(), 0.0);
  const bool bent = std::abs(bend) > kNegligibleAngleRad;
  if (swung) {
    local_rotations[limb.root] =
        (root_parent.conjugate() * swing_world * world_rotations[limb.root]).normalized();
  }
  if (bent) {
    // The middle joint's parent turned by the swing too; the swing cancels.
    local_rotations[limb.middle] =
        (middle_parent.conjugate() * bend_world * world_rotations[limb.middle]).normalized();
  }

  // 4. The end joint: its local rotation, or a world rotation with the tip
  // aligned.
  if (!goal.end_world_rotation) return;
  Eigen::Quaterniond end_world = *goal.end_world_rotation;
  if (goal.tip && limb.tip >= 0) {
    // Tip in the end joint's frame, fixed by the joints between them.
    const Eigen::Vector3d tip_local =
        world_rotations[limb.end].conjugate() * (world_positions[limb.tip] - ankle);
    const Eigen::Vector3d end_now = hip + swing_world * (bent_ankle - hip);
    end_world = RotationBetween(end_world * tip_local, *goal.tip - end_now) * end_world;
  }
  const Eigen::Quaterniond new_end_parent = swing_world * bend_world * end_parent;
  const Eigen::Quaterniond new_local = (new_end_parent.conjugate() * end_world).normalized();
  // Unchanged up to rounding: keep the input bits (an identity edit stays
  // exact).
  if (swung || bent || std::abs(new_local.dot(local_rotations[limb.end])) < 1.0 - 1e-15) {
    local_rotations[limb.end] = new_local;
  }
}

}  // namespace circumplex
