#include "engine/model/pose_descriptor.h"

#include <cmath>
#include <string>

namespace circumplex {
namespace {

// Heading-frame axes: x forward, y left, z up.
const Eigen::Vector3d kUp(0, 0, 1);
const Eigen::Vector3d kLeft(0, 1, 0);

const std::array<PoseBoneInfo, kNumPoseBones>& BoneTable() {
  static const std::array<PoseBoneInfo, kNumPoseBones> table = {{
      {"spine", BodyPart::kPelvis, BodyPart::kChest, kUp},
      {"neck", BodyPart::kChest, BodyPart::kHead, kUp},
      {"shoulder_line", BodyPart::kRightShoulder, BodyPart::kLeftShoulder, kLeft},
      {"left_upper_arm", BodyPart::kLeftShoulder, BodyPart::kLeftElbow, kLeft},
      {"left_forearm", BodyPart::kLeftElbow, BodyPart::kLeftHand, kLeft},
      {"right_upper_arm", BodyPart::kRightShoulder, BodyPart::kRightElbow, -kLeft},
      {"right_forearm", BodyPart::kRightElbow, BodyPart::kRightHand, -kLeft},
      {"left_thigh", BodyPart::kLeftHip, BodyPart::kLeftKnee, -kUp},
      {"left_shin", BodyPart::kLeftKnee, BodyPart::kLeftFoot, -kUp},
      {"right_thigh", BodyPart::kRightHip, BodyPart::kRightKnee, -kUp},
      {"right_shin", BodyPart::kRightKnee, BodyPart::kRightFoot, -kUp},
  }};
  return table;
}

// Below this squared length (in body heights^2) a direction is undefined.
constexpr double kMinSquaredLength = 1e-16;

Status CheckBody(const BodyMetrics& body) {
  if (body.up_axis < 0 || body.up_axis > 2) {
    return InvalidArgumentError("pose descriptor: up axis " + std::to_string(body.up_axis) +
                                " is not 0, 1 or 2");
  }
  if (body.up_sign != 1.0 && body.up_sign != -1.0) {
    return InvalidArgumentError("pose descriptor: up sign must be +1 or -1");
  }
  if (!std::isfinite(body.height_units) || body.height_units <= 0.0 ||
      !std::isfinite(body.floor_height_units)) {
    return InvalidArgumentError("pose descriptor: body height must be positive and finite");
  }
  return Status::Ok();
}

// Rows: the world vectors of the heading axes (forward, left, up), so
// R * world_vector gives heading-frame coordinates.
Eigen::Matrix3d HeadingFromWorld(Span<const Eigen::Vector3d> p, const HumanoidMap& map,
                                 const Eigen::Vector3d& up, double min_sq) {
  const auto horizontal = [&up](const Eigen::Vector3d& v) { return v - v.dot(up) * up; };
  Eigen::Vector3d left = horizontal(p[map[BodyPart::kLeftHip]] - p[map[BodyPart::kRightHip]]);
  if (left.squaredNorm() < min_sq) {
    left = horizontal(p[map[BodyPart::kLeftShoulder]] - p[map[BodyPart::kRightShoulder]]);
  }
  if (left.squaredNorm() < min_sq) {
    // Both lines vertical: any fixed horizontal axis keeps the result
    // deterministic; the first world axis that is not the up axis.
    const bool up_is_x = std::fabs(up.x()) > 0.5;
    left = horizontal(up_is_x ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX());
  }
  left.normalize();
  const Eigen::Vector3d forward = left.cross(up);
  Eigen::Matrix3d r;
  r.row(0) = forward.transpose();
  r.row(1) = left.transpose();
  r.row(2) = up.transpose();
  return r;
}

}  // namespace

const PoseBoneInfo& GetPoseBoneInfo(PoseBone bone) { return BoneTable()[static_cast<int>(bone)]; }

Result<PoseDescriptor> ComputePoseDescriptor(Span<const Eigen::Vector3d> world_positions,
                                             const HumanoidMap& map, const BodyMetrics& body) {
  CIRCUMPLEX_RETURN_IF_ERROR(CheckBody(body));
  for (int part = 0; part < kNumBodyParts; ++part) {
    const BodyPart bp = static_cast<BodyPart>(part);
    if (IsOptionalBodyPart(bp)) continue;
    const int j = map.joint[part];
    if (j < 0 || static_cast<size_t>(j) >= world_positions.size()) {
      return InvalidArgumentError(std::string("pose descriptor: joint of ") + BodyPartName(bp) +
                                  " is outside the " + std::to_string(world_positions.size()) +
                                  " positions given");
    }
    if (!world_positions[j].allFinite()) {
      return InvalidArgumentError(std::string("pose descriptor: position of ") + BodyPartName(bp) +
                                  " is not finite");
    }
  }

  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  up[body.up_axis] = body.up_sign;
  const double min_sq = kMinSquaredLength * body.height_units * body.height_units;
  const Eigen::Matrix3d heading_from_world = HeadingFromWorld(world_positions, map, up, min_sq);

  PoseDescriptor out;
  out.height = body.HeightAboveFloor(world_positions[map[BodyPart::kPelvis]]) / body.height_units;
  for (int b = 0; b < kNumPoseBones; ++b) {
    const PoseBoneInfo& info = BoneTable()[b];
    const Eigen::Vector3d v =
        heading_from_world * (world_positions[map[info.to]] - world_positions[map[info.from]]);
    if (v.squaredNorm() < min_sq) continue;  // zero-length bone: identity
    out.bones[b] = Eigen::Quaterniond::FromTwoVectors(info.tpose_dir, v).normalized();
  }
  return out;
}

Result<std::vector<PoseDescriptor>> ComputePoseDescriptors(
    Span<const Eigen::Vector3d> world_positions, int num_joints, const HumanoidMap& map,
    const BodyMetrics& body, int frame_stride) {
  if (num_joints <= 0 || frame_stride <= 0) {
    return InvalidArgumentError("pose descriptors: joint count and frame stride must be positive");
  }
  if (world_positions.size() % static_cast<size_t>(num_joints) != 0) {
    return InvalidArgumentError("pose descriptors: " + std::to_string(world_positions.size()) +
                                " positions is not a whole number of " +
                                std::to_string(num_joints) + "-joint frames");
  }
  const size_t num_frames = world_positions.size() / num_joints;
  std::vector<PoseDescriptor> out;
  out.reserve((num_frames + frame_stride - 1) / frame_stride);
  for (size_t f = 0; f < num_frames; f += frame_stride) {
    auto pose =
        ComputePoseDescriptor(world_positions.subspan(f * num_joints, num_joints), map, body);
    if (!pose.ok()) return pose.status().WithContext("frame " + std::to_string(f));
    out.push_back(std::move(pose).value());
  }
  return out;
}

Status ValidatePoseDescriptor(const PoseDescriptor& pose) {
  if (!std::isfinite(pose.height)) return InvalidArgumentError("pose: height is not finite");
  for (int b = 0; b < kNumPoseBones; ++b) {
    const Eigen::Quaterniond& q = pose.bones[b];
    if (!q.coeffs().allFinite() || std::fabs(q.norm() - 1.0) > 1e-6) {
      return InvalidArgumentError(std::string("pose: bone ") + BoneTable()[b].name +
                                  " is not a unit quaternion");
    }
  }
  return Status::Ok();
}

}  // namespace circumplex
