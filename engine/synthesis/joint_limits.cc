#include "engine/synthesis/joint_limits.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/synthesis/joint_roles.h"

namespace circumplex {
namespace {

JointLimit SymmetricLimit(double half_range_rad) {
  JointLimit limit;
  limit.enabled = true;
  limit.lower_rad = Eigen::Vector3d::Constant(-half_range_rad);
  limit.upper_rad = Eigen::Vector3d::Constant(half_range_rad);
  return limit;
}

bool SameSkeleton(const Skeleton& a, const Skeleton& b) {
  if (a.num_joints() != b.num_joints()) return false;
  for (int j = 0; j < a.num_joints(); ++j) {
    if (a.parent(j) != b.parent(j) || a.name(j) != b.name(j)) return false;
  }
  return true;
}

}  // namespace

Status JointLimits::ValidateFor(const Skeleton& skeleton) const {
  if (joints.empty()) return Status::Ok();
  if (static_cast<int>(joints.size()) != skeleton.num_joints()) {
    return InvalidArgumentError("joint limits are for " + std::to_string(joints.size()) +
                                " joints, the skeleton has " +
                                std::to_string(skeleton.num_joints()));
  }
  for (size_t j = 0; j < joints.size(); ++j) {
    const JointLimit& l = joints[j];
    if (!l.enabled) continue;
    if (!l.lower_rad.allFinite() || !l.upper_rad.allFinite() ||
        (l.lower_rad.array() > l.upper_rad.array()).any()) {
      return InvalidArgumentError("joint limit of " + skeleton.name(static_cast<int>(j)) +
                                  " is not a finite box with lower <= upper");
    }
  }
  return Status::Ok();
}

Status LearnJointLimitsOptions::Validate() const {
  if (!(margin_rad >= 0.0 && margin_rad <= M_PI)) {
    return InvalidArgumentError("margin_rad must lie in [0, pi], got " +
                                std::to_string(margin_rad));
  }
  if (!(max_angle_rad > 0.0 && max_angle_rad <= M_PI)) {
    return InvalidArgumentError("max_angle_rad must lie in (0, pi], got " +
                                std::to_string(max_angle_rad));
  }
  if (frame_stride < 1) {
    return InvalidArgumentError("frame_stride must be >= 1, got " + std::to_string(frame_stride));
  }
  return Status::Ok();
}

Eigen::Vector3d RotationVector(const Eigen::Quaterniond& q) {
  Eigen::Quaterniond u = q.normalized();
  if (u.w() < 0.0) u.coeffs() = -u.coeffs();
  const double sin_half = u.vec().norm();
  // Below this the series angle ~ 2 sin(angle/2) is exact to double precision.
  if (sin_half < 1e-12) return 2.0 * u.vec();
  return u.vec() * (2.0 * std::atan2(sin_half, u.w()) / sin_half);
}

double LimitExcessRad(const JointLimit& limit, const Eigen::Quaterniond& local_rotation) {
  if (!limit.enabled) return 0.0;
  const Eigen::Vector3d r = RotationVector(local_rotation);
  const Eigen::Vector3d excess =
      (r - limit.upper_rad).cwiseMax(0.0) + (r - limit.lower_rad).cwiseMin(0.0);
  return excess.norm();
}

JointLimits DefaultJointLimits(const Skeleton& skeleton, const HumanoidMap& map) {
  JointLimits out;
  out.joints.assign(skeleton.num_joints(), JointLimit{});
  if (!ValidateHumanoidMap(skeleton, map).ok()) return out;  // unlimited
  const std::vector<JointRole> roles = ClassifyJoints(skeleton, map);
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    switch (roles[j]) {
      case JointRole::kElbow:
      case JointRole::kKnee: out.joints[j] = SymmetricLimit(2.8); break;
      case JointRole::kSpine:
      case JointRole::kNeck: out.joints[j] = SymmetricLimit(1.2); break;
      case JointRole::kClavicle:
      case JointRole::kHipBranch: out.joints[j] = SymmetricLimit(0.8); break;
      default: break;  // ball joints, ends and the pelvis: unlimited
    }
  }
  return out;
}

Result<JointLimits> LearnJointLimits(Span<const Clip* const> clips, const JointLimits& fallback,
                                     const LearnJointLimitsOptions& options) {
  CIRCUMPLEX_RETURN_IF_ERROR(options.Validate());
  if (clips.empty()) return InvalidArgumentError("no clips to learn joint limits from");
  for (size_t c = 0; c < clips.size(); ++c) {
    if (clips[c] == nullptr) return InvalidArgumentError("clip " + std::to_string(c) + " is null");
    if (clips[c]->num_frames() <= 0) {
      return InvalidArgumentError("clip " + std::to_string(c) + " has no frames");
    }
    if (!SameSkeleton(clips[c]->skeleton(), clips[0]->skeleton())) {
      return InvalidArgumentError("clip " + std::to_string(c) +
                                  " has a different skeleton from clip 0 (joint names or parents)");
    }
  }
  const Skeleton& skeleton = clips[0]->skeleton();
  const int n = skeleton.num_joints();
  if (!fallback.joints.empty()) CIRCUMPLEX_RETURN_IF_ERROR(fallback.ValidateFor(skeleton));

  std::vector<Eigen::Vector3d> lo(n, Eigen::Vector3d::Constant(M_PI));
  std::vector<Eigen::Vector3d> hi(n, Eigen::Vector3d::Constant(-M_PI));
  std::vector<bool> wraps(n, false);
  for (const Clip* clip : clips) {
    for (int f = 0; f < clip->num_frames(); f += options.frame_stride) {
      for (int j = 0; j < n; ++j) {
        const Eigen::Vector3d r = RotationVector(clip->local_rotation(f, j));
        if (r.norm() > options.max_angle_rad) wraps[j] = true;
        lo[j] = lo[j].cwiseMin(r);
        hi[j] = hi[j].cwiseMax(r);
      }
    }
  }
  JointLimits out;
  out.joints.resize(n);
  for (int j = 0; j < n; ++j) {
    if (wraps[j]) {
      out.joints[j] = fallback.joints.empty() ? JointLimit{} : fallback.joints[j];
      continue;
    }
    out.joints[j].enabled = true;
    out.joints[j].lower_rad = (lo[j].array() - options.margin_rad).max(-M_PI);
    out.joints[j].upper_rad = (hi[j].array() + options.margin_rad).min(M_PI);
  }
  return out;
}

}  // namespace circumplex
