#include "engine/motion/skeleton.h"

#include <cmath>
#include <unordered_set>

namespace circumplex {

const char* ChannelTypeName(ChannelType type) {
  switch (type) {
    case ChannelType::kXposition: return "Xposition";
    case ChannelType::kYposition: return "Yposition";
    case ChannelType::kZposition: return "Zposition";
    case ChannelType::kXrotation: return "Xrotation";
    case ChannelType::kYrotation: return "Yrotation";
    case ChannelType::kZrotation: return "Zrotation";
  }
  return "?";
}

Result<Skeleton> Skeleton::Create(std::vector<JointDesc> joints) {
  if (joints.empty()) return InvalidArgumentError("skeleton has no joints");
  if (static_cast<int>(joints.size()) > kMaxJoints) {
    return OutOfRangeError("skeleton has " + std::to_string(joints.size()) +
                           " joints, more than the limit of " + std::to_string(kMaxJoints))
        .WithReason(ErrorReason::kSkeletonTooLarge);
  }
  Skeleton s;
  std::unordered_set<std::string> names;
  for (size_t j = 0; j < joints.size(); ++j) {
    const JointDesc& d = joints[j];
    const std::string where = "joint " + std::to_string(j) + " '" + d.name + "'";
    if (d.name.empty()) return InvalidArgumentError("joint " + std::to_string(j) + " has no name");
    if (!names.insert(d.name).second) {
      return InvalidArgumentError("duplicate joint name '" + d.name + "'");
    }
    if (j == 0 && d.parent != -1)
      return InvalidArgumentError(where + ": the first joint must be the root");
    if (j > 0 && (d.parent < 0 || d.parent >= static_cast<int>(j))) {
      return InvalidArgumentError(where + ": parent index " + std::to_string(d.parent) +
                                  " must refer to an earlier joint (one root only)");
    }
    if (!d.offset.allFinite() || (d.end_site && !d.end_site->allFinite())) {
      return InvalidArgumentError(where + ": offset is not finite");
    }
    if (d.channels.size() > 6) {
      return InvalidArgumentError(where + ": " + std::to_string(d.channels.size()) +
                                  " channels, at most 6 allowed");
    }
    bool seen[6] = {false, false, false, false, false, false};
    EulerOrder order;
    order.count = 0;
    bool has_position = false;
    for (ChannelType c : d.channels) {
      const int k = static_cast<int>(c);
      if (k < 0 || k > 5) return InvalidArgumentError(where + ": unknown channel type");
      if (seen[k]) {
        return InvalidArgumentError(where + ": channel " + ChannelTypeName(c) + " repeated");
      }
      seen[k] = true;
      if (IsPositionChannel(c)) {
        has_position = true;
      } else {
        order.axes[order.count++] = ChannelAxis(c);
      }
    }
    s.euler_orders_.push_back(order);
    s.translation_slot_.push_back(has_position ? s.num_translated_++ : -1);
    s.num_channels_ += static_cast<int>(d.channels.size());
  }
  s.joints_ = std::move(joints);
  return s;
}

int Skeleton::FindJoint(std::string_view name) const {
  for (int j = 0; j < num_joints(); ++j) {
    if (joints_[j].name == name) return j;
  }
  return -1;
}

}  // namespace circumplex
