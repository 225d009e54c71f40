#include "engine/synthesis/keyframe_interpolation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "engine/motion/forward_kinematics.h"
#include "engine/synthesis/compact_deltas.h"
#include "engine/synthesis/joint_limits.h"
#include "engine/synthesis/two_bone_ik.h"

namespace circumplex {
namespace {

bool IsIdentityRotation(const Eigen::Quaterniond& q) {
  return q.x() == 0.0 && q.y() == 0.0 && q.z() == 0.0 && std::abs(q.w()) == 1.0;
}

// The IK's default reach range for a limb in a pose (ik.h: IkOptions
// max_limb_extension 0.999, min_limb_extension 0.15), widened to hold the
// pose's own extension.
void ReachRange(Span<const Eigen::Vector3d> world, const LimbJoints& limb, double* min_reach,
                double* max_reach) {
  const IkOptions defaults;
  const double a = UpperSegmentLength(world, limb);
  const double b = LowerSegmentLength(world, limb);
  const double current = (world[limb.end] - world[limb.root]).norm();
  *min_reach = std::min(std::max(std::abs(a - b), defaults.min_limb_extension * (a + b)), current);
  *max_reach = std::max(defaults.max_limb_extension * (a + b), current);
}

}  // namespace

KeyframeDelta KeyframeDelta::Identity(const Skeleton& skeleton, double time_s) {
  KeyframeDelta d;
  d.time_s = time_s;
  d.rotation.assign(skeleton.num_joints(), Eigen::Quaterniond::Identity());
  d.translation.assign(skeleton.num_translated_joints(), Eigen::Vector3d::Zero());
  return d;
}

bool KeyframeDelta::IsIdentity() const {
  for (const Eigen::Quaterniond& q : rotation) {
    if (!IsIdentityRotation(q)) return false;
  }
  for (const Eigen::Vector3d& t : translation) {
    if (!t.isZero(0.0)) return false;
  }
  return true;
}

KeyframeDelta DeltaFromPoses(const Clip& input, int frame,
                             Span<const Eigen::Quaterniond> edited_rotations,
                             Span<const Eigen::Vector3d> edited_translations, double time_s) {
  const Skeleton& skeleton = input.skeleton();
  KeyframeDelta d = KeyframeDelta::Identity(skeleton, time_s);
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    const Eigen::Quaterniond& q_in = input.local_rotation(frame, j);
    const Eigen::Quaterniond& q_out = edited_rotations[j];
    if (q_out.coeffs() == q_in.coeffs()) continue;  // keep an exact identity
    d.rotation[j] = (q_in.conjugate() * q_out).normalized();
  }
  const size_t slots = static_cast<size_t>(skeleton.num_translated_joints());
  const Eigen::Vector3d* in = input.translations().data() + static_cast<size_t>(frame) * slots;
  for (size_t s = 0; s < slots; ++s) d.translation[s] = edited_translations[s] - in[s];
  return d;
}

Result<Clip> ApplyKeyframeDeltas(const Clip& clip, Span<const KeyframeDelta> keyframes,
                                 DeltaInterpolation interpolation) {
  Clip out = clip.Copy();
  CIRCUMPLEX_RETURN_IF_ERROR(ApplyKeyframeDeltasInPlace(keyframes, interpolation, &out));
  return out;
}

namespace {

// ApplyKeyframeDeltasInPlace over `num_keys` changes, keyframe k's
// at(k): every keyframe in order, then up to four neighbouring ones at a
// time (a reference stays valid while three other keyframes are asked).
template <typename At>
Status ApplyDeltasInPlace(size_t num_keys, At& at, DeltaInterpolation interpolation, Clip* edited) {
  if (edited == nullptr) return InvalidArgumentError("keyframe interpolation: no clip");
  Clip& out = *edited;
  const Clip& clip = *edited;
  if (num_keys == 0) return InvalidArgumentError("keyframe interpolation: no keyframes");
  const int n = clip.num_joints();
  const int slots = clip.skeleton().num_translated_joints();
  for (size_t k = 0; k < num_keys; ++k) {
    const KeyframeDelta& d = at(k);
    if (static_cast<int>(d.rotation.size()) != n ||
        static_cast<int>(d.translation.size()) != slots) {
      return InvalidArgumentError(
          "keyframe " + std::to_string(k) + " has " + std::to_string(d.rotation.size()) +
          " rotations and " + std::to_string(d.translation.size()) +
          " translations, the skeleton " + std::to_string(n) + " and " + std::to_string(slots));
    }
    if (!std::isfinite(d.time_s) || (k > 0 && !(d.time_s > at(k - 1).time_s))) {
      return InvalidArgumentError("keyframe times must be finite and increasing (keyframe " +
                                  std::to_string(k) + ")");
    }
    for (const Eigen::Quaterniond& q : d.rotation) {
      if (!q.coeffs().allFinite()) return InvalidArgumentError("keyframe rotation not finite");
    }
    for (const Eigen::Vector3d& t : d.translation) {
      if (!t.allFinite()) return InvalidArgumentError("keyframe translation not finite");
    }
  }

  // Joints and slots that some keyframe changes; the others are copied.
  std::vector<char> joint_changed(n, 0), slot_changed(slots, 0);
  for (size_t k = 0; k < num_keys; ++k) {
    const KeyframeDelta& d = at(k);
    for (int j = 0; j < n; ++j) joint_changed[j] |= IsIdentityRotation(d.rotation[j]) ? 0 : 1;
    for (int s = 0; s < slots; ++s) slot_changed[s] |= d.translation[s].isZero(0.0) ? 0 : 1;
  }
  std::vector<int> joints, changed_slots;
  for (int j = 0; j < n; ++j) {
    if (joint_changed[j]) joints.push_back(j);
  }
  for (int s = 0; s < slots; ++s) {
    if (slot_changed[s]) changed_slots.push_back(s);
  }

  if (joints.empty() && changed_slots.empty()) return Status::Ok();
  // Rotation vectors of the changes (cubic only), [joint index * keys + k].
  std::vector<Eigen::Vector3d> logs;
  if (interpolation == DeltaInterpolation::kCubic) {
    logs.resize(joints.size() * num_keys);
    for (size_t k = 0; k < num_keys; ++k) {
      const KeyframeDelta& d = at(k);
      for (size_t i = 0; i < joints.size(); ++i) {
        logs[i * num_keys + k] = RotationVector(d.rotation[joints[i]]);
      }
    }
  }
  const double dt = clip.frame_time_s();
  size_t k = 0;  // at(k).time_s <= t < at(k + 1).time_s
  for (int f = 0; f < clip.num_frames(); ++f) {
    const double t = f * dt;
    while (k + 1 < num_keys && at(k + 1).time_s <= t) ++k;
    const KeyframeDelta& a = at(k);
    const bool hold = t <= a.time_s || k + 1 == num_keys;
    const KeyframeDelta& b = hold ? a : at(k + 1);
    const double span = hold ? 1.0 : b.time_s - a.time_s;
    const double alpha = hold ? 0.0 : (t - a.time_s) / span;
    if (interpolation == DeltaInterpolation::kSlerp || hold) {
      for (int j : joints) {
        const Eigen::Quaterniond delta =
            hold ? a.rotation[j] : a.rotation[j].slerp(alpha, b.rotation[j]);
        Eigen::Quaterniond& q = out.mutable_local_rotation(f, j);
        q = (q * delta).normalized();
      }
      for (int s : changed_slots) {
        out.mutable_translation(f, s) +=
            (1.0 - alpha) * a.translation[s] + alpha * b.translation[s];
      }
      continue;
    }
    // Cubic Hermite basis with Catmull-Rom tangents (one-sided at the ends).
    const double a2 = alpha * alpha, a3 = a2 * alpha;
    const double h00 = 2 * a3 - 3 * a2 + 1, h10 = a3 - 2 * a2 + alpha;
    const double h01 = -2 * a3 + 3 * a2, h11 = a3 - a2;
    const size_t prev = k > 0 ? k - 1 : k, next = k + 2 < num_keys ? k + 2 : k + 1;
    const KeyframeDelta& d_prev = at(prev);
    const KeyframeDelta& d_next = at(next);
    const double t_prev = d_prev.time_s, t_next = d_next.time_s;
    auto spline = [&](const Eigen::Vector3d& p_prev, const Eigen::Vector3d& p0,
                      const Eigen::Vector3d& p1, const Eigen::Vector3d& p_next) {
      const Eigen::Vector3d m0 = (p1 - p_prev) / (b.time_s - t_prev);
      const Eigen::Vector3d m1 = (p_next - p0) / (t_next - a.time_s);
      return Eigen::Vector3d(h00 * p0 + h10 * span * m0 + h01 * p1 + h11 * span * m1);
    };
    for (size_t i = 0; i < joints.size(); ++i) {
      const Eigen::Vector3d* r = logs.data() + i * num_keys;
      const Eigen::Vector3d v = spline(r[prev], r[k], r[k + 1], r[next]);
      const double angle = v.norm();
      if (!(angle > 0.0)) continue;
      Eigen::Quaterniond& q = out.mutable_local_rotation(f, joints[i]);
      q = (q * Eigen::Quaterniond(Eigen::AngleAxisd(angle, v / angle))).normalized();
    }
    for (int s : changed_slots) {
      out.mutable_translation(f, s) +=
          spline(d_prev.translation[s], a.translation[s], b.translation[s], d_next.translation[s]);
    }
  }
  return Status::Ok();
}

// Keyframe changes held compactly, expanded four at a time as
// ApplyDeltasInPlace reads them: a keyframe, the next and, for the cubic,
// one either side of them (never two of them in one slot).
class ExpandedKeyframes {
 public:
  explicit ExpandedKeyframes(const CompactKeyframeDeltas& keyframes) : keyframes_(keyframes) {}
  const KeyframeDelta& operator()(size_t k) {
    Slot& slot = slots_[k % slots_.size()];
    if (slot.keyframe != k) {
      keyframes_.ExpandKeyframe(static_cast<int>(k), &slot.delta);
      slot.keyframe = k;
    }
    return slot.delta;
  }

 private:
  struct Slot {
    size_t keyframe = std::numeric_limits<size_t>::max();
    KeyframeDelta delta;
  };
  const CompactKeyframeDeltas& keyframes_;
  std::array<Slot, 4> slots_;
};

}  // namespace

Status ApplyKeyframeDeltasInPlace(Span<const KeyframeDelta> keyframes,
                                  DeltaInterpolation interpolation, Clip* edited) {
  const auto at = [&keyframes](size_t k) -> const KeyframeDelta& { return keyframes[k]; };
  return ApplyDeltasInPlace(keyframes.size(), at, interpolation, edited);
}

Status ApplyKeyframeDeltasInPlace(const CompactKeyframeDeltas& keyframes,
                                  DeltaInterpolation interpolation, Clip* edited) {
  ExpandedKeyframes at(keyframes);
  return ApplyDeltasInPlace(static_cast<size_t>(keyframes.size()), at, interpolation, edited);
}

Result<FootPins> MeasureFootPins(const Clip& input, const IkRig& rig, const FootContacts* planted) {
  const int frames = input.num_frames();
  if (!rig.Fits(input.skeleton()) ||
      (planted != nullptr &&
       (planted->num_frames() != frames || static_cast<int>(planted->right.size()) != frames))) {
    return InvalidArgumentError(
        "LockFeet: the clips, contacts and rig must share frames and skeleton");
  }
  const int n = input.num_joints();
  FootPins pins;
  pins.num_frames = frames;
  pins.end.assign(2 * static_cast<size_t>(frames), Eigen::Vector3d::Zero());
  pins.tip.assign(2 * static_cast<size_t>(frames), Eigen::Vector3d::Zero());
  pins.end_rotation.assign(2 * static_cast<size_t>(frames), Eigen::Quaterniond::Identity());
  std::vector<Eigen::Vector3d> pos(n);
  std::vector<Eigen::Quaterniond> rot(n);
  for (int f = 0; f < frames; ++f) {
    if (planted != nullptr && planted->left[f] == 0 && planted->right[f] == 0) continue;
    ComputeFramePose(input, f, Span<Eigen::Vector3d>(pos), Span<Eigen::Quaterniond>(rot));
    for (int side = 0; side < 2; ++side) {
      const LimbJoints& leg = rig.limb(2 + side);
      const size_t i = static_cast<size_t>(f) * 2 + side;
      pins.end[i] = pos[leg.end];
      if (leg.tip >= 0) pins.tip[i] = pos[leg.tip];
      pins.end_rotation[i] = rot[leg.end];
    }
  }
  return pins;
}

Status LockFeet(const Clip& input, const FootContacts& contacts, const IkRig& rig, Clip* edited) {
  // The planted frames only, as LockFeet reads no other.
  CIRCUMPLEX_ASSIGN_OR_RETURN(const FootPins pins, MeasureFootPins(input, rig, &contacts));
  return LockFeet(pins, contacts, rig, edited);
}

Status LockFeet(const FootPins& pins, const FootContacts& contacts, const IkRig& rig,
                Clip* edited) {
  if (edited == nullptr) return InvalidArgumentError("LockFeet: no clip");
  const int frames = pins.num_frames;
  const int n = edited->num_joints();
  const size_t held = 2 * static_cast<size_t>(frames);
  if (edited->num_frames() != frames || pins.end.size() != held || pins.tip.size() != held ||
      pins.end_rotation.size() != held || contacts.num_frames() != frames ||
      static_cast<int>(contacts.right.size()) != frames || !rig.Fits(edited->skeleton())) {
    return InvalidArgumentError(
        "LockFeet: the clips, contacts and rig must share frames and skeleton");
  }
  std::vector<Eigen::Vector3d> out_pos(n);
  std::vector<Eigen::Quaterniond> out_rot(n);
  std::vector<Eigen::Quaterniond> local(n);
  for (int f = 0; f < frames; ++f) {
    const bool planted[2] = {contacts.left[f] != 0, contacts.right[f] != 0};
    if (!planted[0] && !planted[1]) continue;
    ComputeFramePose(*edited, f, Span<Eigen::Vector3d>(out_pos), Span<Eigen::Quaterniond>(out_rot));
    for (int j = 0; j < n; ++j) local[j] = edited->local_rotation(f, j);
    bool changed = false;
    for (int side = 0; side < 2; ++side) {
      if (!planted[side]) continue;
      const LimbJoints& leg = rig.limb(2 + side);
      const size_t i = static_cast<size_t>(f) * 2 + side;
      const bool at_pin =
          out_pos[leg.end] == pins.end[i] && (leg.tip < 0 || out_pos[leg.tip] == pins.tip[i]);
      if (at_pin) continue;
      LimbGoal goal;
      goal.end = pins.end[i];
      if (leg.tip >= 0) goal.tip = pins.tip[i];
      goal.end_world_rotation = pins.end_rotation[i];
      ReachRange(Span<const Eigen::Vector3d>(out_pos), leg, &goal.min_reach_units,
                 &goal.max_reach_units);
      SolveTwoBoneIk(edited->skeleton(), leg, goal, Span<const Eigen::Vector3d>(out_pos),
                     Span<const Eigen::Quaterniond>(out_rot), Span<Eigen::Quaterniond>(local));
      changed = true;
    }
    if (!changed) continue;
    for (int j = 0; j < n; ++j) edited->mutable_local_rotation(f, j) = local[j];
  }
  return Status::Ok();
}

}  // namespace circumplex
