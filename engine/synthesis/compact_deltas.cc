#include "engine/synthesis/compact_deltas.h"

#include <algorithm>
#include <cstring>
#include <string>

namespace circumplex {
namespace {

// Bit for bit, so that -0 and NaN payloads are kept, never taken for the
// identity Expand writes back.
bool IsExactIdentity(const Eigen::Quaterniond& q) {
  const Eigen::Quaterniond identity = Eigen::Quaterniond::Identity();
  return std::memcmp(q.coeffs().data(), identity.coeffs().data(), 4 * sizeof(double)) == 0;
}

bool IsExactZero(const Eigen::Vector3d& t) {
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  return std::memcmp(t.data(), zero.data(), 3 * sizeof(double)) == 0;
}

}  // namespace

void CompactKeyframeDeltas::Reserve(int keyframes, int joints, int slots) {
  const size_t k = static_cast<size_t>(std::max(keyframes, 0));
  times_.reserve(k);
  rotation_begin_.reserve(k + 1);
  translation_begin_.reserve(k + 1);
  rotation_joints_.reserve(k * std::max(joints, 0));
  rotations_.reserve(k * std::max(joints, 0));
  translation_slots_.reserve(k * std::max(slots, 0));
  translations_.reserve(k * std::max(slots, 0));
}

Status CompactKeyframeDeltas::Append(const KeyframeDelta& d) {
  if (times_.empty()) {
    joints_ = static_cast<int>(d.rotation.size());
    slots_ = static_cast<int>(d.translation.size());
    rotation_begin_.assign(1, 0);
    translation_begin_.assign(1, 0);
  } else if (static_cast<int>(d.rotation.size()) != joints_ ||
             static_cast<int>(d.translation.size()) != slots_) {
    return InvalidArgumentError("keyframe " + std::to_string(times_.size()) + " has " +
                                std::to_string(d.rotation.size()) + " rotations and " +
                                std::to_string(d.translation.size()) + " translations, the first " +
                                std::to_string(joints_) + " and " + std::to_string(slots_));
  }
  times_.push_back(d.time_s);
  for (size_t j = 0; j < d.rotation.size(); ++j) {
    if (IsExactIdentity(d.rotation[j])) continue;
    rotation_joints_.push_back(static_cast<int>(j));
    rotations_.push_back(d.rotation[j]);
  }
  rotation_begin_.push_back(static_cast<int>(rotations_.size()));
  for (size_t s = 0; s < d.translation.size(); ++s) {
    if (IsExactZero(d.translation[s])) continue;
    translation_slots_.push_back(static_cast<int>(s));
    translations_.push_back(d.translation[s]);
  }
  translation_begin_.push_back(static_cast<int>(translations_.size()));
  return Status::Ok();
}

Result<CompactKeyframeDeltas> CompactKeyframeDeltas::From(Span<const KeyframeDelta> deltas) {
  CompactKeyframeDeltas out;
  for (const KeyframeDelta& d : deltas) CIRCUMPLEX_RETURN_IF_ERROR(out.Append(d));
  return out;
}

void CompactKeyframeDeltas::ExpandKeyframe(int k, KeyframeDelta* out) const {
  out->time_s = times_[k];
  out->rotation.assign(joints_, Eigen::Quaterniond::Identity());
  for (int i = rotation_begin_[k]; i < rotation_begin_[k + 1]; ++i) {
    out->rotation[rotation_joints_[i]] = rotations_[i];
  }
  out->translation.assign(slots_, Eigen::Vector3d::Zero());
  for (int i = translation_begin_[k]; i < translation_begin_[k + 1]; ++i) {
    out->translation[translation_slots_[i]] = translations_[i];
  }
}

std::vector<KeyframeDelta> CompactKeyframeDeltas::Expand() const {
  std::vector<KeyframeDelta> out(times_.size());
  for (size_t k = 0; k < times_.size(); ++k) ExpandKeyframe(static_cast<int>(k), &out[k]);
  return out;
}

}  // namespace circumplex
