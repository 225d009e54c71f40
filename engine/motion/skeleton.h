// Skeleton: the joint hierarchy of a clip, valid by construction.
//
// Joints are stored in depth-first file order with parent < child, so a
// single forward pass over the arrays visits every parent before its
// children (forward kinematics relies on this). Offsets are in the file's own
// length unit (BodyMetrics says how many metres that is); channel layouts are
// kept exactly as read so a clip can be written back with the same layout.
// Only Skeleton::Create builds one, and it checks every invariant; code that
// holds a Skeleton may trust it.
#ifndef CIRCUMPLEX_ENGINE_MOTION_SKELETON_H_
#define CIRCUMPLEX_ENGINE_MOTION_SKELETON_H_

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "engine/common/status.h"
#include "engine/motion/body_part.h"
#include "engine/motion/rotation.h"

namespace circumplex {

enum class ChannelType : uint8_t {
  kXposition,
  kYposition,
  kZposition,
  kXrotation,
  kYrotation,
  kZrotation,
};

// "Xposition" ... "Zrotation", as BVH spells them.
const char* ChannelTypeName(ChannelType type);
inline bool IsPositionChannel(ChannelType t) { return t <= ChannelType::kZposition; }
// Axis of a channel (X, Y or Z), whether position or rotation.
inline Axis ChannelAxis(ChannelType t) { return static_cast<Axis>(static_cast<int>(t) % 3); }

struct JointDesc {
  std::string name;
  int parent = -1;                                   // -1 for the root only
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // file units, in parent frame
  std::vector<ChannelType> channels;                 // in file order
  // Offset of the BVH "End Site" below this joint, if the file had one.
  std::optional<Eigen::Vector3d> end_site;
};

class Skeleton final {
 public:
  // Limits: at most this many joints (also a BVH reader limit).
  static constexpr int kMaxJoints = 1024;

  // Validates: at least one joint, <= kMaxJoints, exactly one root at index
  // 0, parent < child, unique non-empty names, finite offsets, at most 6
  // channels per joint with no axis repeated within positions or rotations.
  static Result<Skeleton> Create(std::vector<JointDesc> joints);

  Skeleton(Skeleton&&) = default;
  Skeleton& operator=(Skeleton&&) = default;
  Skeleton(const Skeleton&) = default;
  Skeleton& operator=(const Skeleton&) = default;

  int num_joints() const { return static_cast<int>(joints_.size()); }
  const JointDesc& joint(int j) const { return joints_[j]; }
  const std::vector<JointDesc>& joints() const { return joints_; }
  int parent(int j) const { return joints_[j].parent; }
  const std::string& name(int j) const { return joints_[j].name; }
  const Eigen::Vector3d& offset(int j) const { return joints_[j].offset; }

  // Index of the joint with this exact name, or -1.
  int FindJoint(std::string_view name) const;

  // Rotation axes of joint j in channel order (count 0..3).
  const EulerOrder& euler_order(int j) const { return euler_orders_[j]; }
  // True when joint j has at least one position channel.
  bool has_translation(int j) const { return translation_slot_[j] >= 0; }
  // Dense index among joints with translations, or -1.
  int translation_slot(int j) const { return translation_slot_[j]; }
  int num_translated_joints() const { return num_translated_; }
  // Total BVH channels over all joints (values per frame line).
  int num_channels() const { return num_channels_; }

  // Length of the bone from joint j's parent to j (file units); 0 for root.
  double bone_length(int j) const { return joints_[j].offset.norm(); }

  // Joints named by hand for the body parts automatic matching misses; they
  // describe the rig, so they travel with it into every clip made from it.
  // MapHumanoid applies them and reports a name the skeleton lacks.
  const HumanoidOverrides& humanoid_overrides() const { return humanoid_overrides_; }
  void set_humanoid_overrides(HumanoidOverrides overrides) {
    humanoid_overrides_ = std::move(overrides);
  }

 private:
  Skeleton() = default;

  std::vector<JointDesc> joints_;
  std::vector<EulerOrder> euler_orders_;
  std::vector<int> translation_slot_;
  int num_translated_ = 0;
  int num_channels_ = 0;
  HumanoidOverrides humanoid_overrides_;
};

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MOTION_SKELETON_H_
