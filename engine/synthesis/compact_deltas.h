// Keyframe changes held compactly: the IK's, from the keyframe it solves to
// the output they remake (stylize.cc's passes and first-pass recipe).
//
// Most of a keyframe's changes are exact identities: about a third of the
// joints keep their rotation (DeltaFromPoses keeps an exact identity), and
// on a skeleton whose every joint has position channels, every translation
// but the root's stays (x - x, an exact +0). Only the others are kept, in
// a few flat arrays: under half the size of the KeyframeDelta vectors,
// and in blocks large enough that the allocator returns them to the kernel
// once they go, where thousands of small vectors leave holes in the heap.
// Expand gives the KeyframeDelta vectors back, bit for bit, and
// ApplyKeyframeDeltasInPlace (keyframe_interpolation.h) reads them so, a few
// keyframes at a time.
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_COMPACT_DELTAS_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_COMPACT_DELTAS_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "engine/common/span.h"
#include "engine/common/status.h"
#include "engine/synthesis/keyframe_interpolation.h"

namespace circumplex {

class CompactKeyframeDeltas final {
 public:
  CompactKeyframeDeltas() = default;
  // Room for `keyframes` keyframes of `joints` rotations and `slots`
  // translations, at most (never written, never resident).
  void Reserve(int keyframes, int joints, int slots);
  // The next keyframe's change. Errors on a change of other sizes than the
  // first one's.
  Status Append(const KeyframeDelta& delta);
  // Append of each of `deltas`.
  static Result<CompactKeyframeDeltas> From(Span<const KeyframeDelta> deltas);

  int size() const { return static_cast<int>(times_.size()); }
  bool empty() const { return times_.empty(); }
  // Keyframe k's change (0 <= k < size()) into *out, whose vectors it
  // reuses, to the bit.
  void ExpandKeyframe(int k, KeyframeDelta* out) const;
  // Every keyframe's.
  std::vector<KeyframeDelta> Expand() const;

 private:
  int joints_ = 0, slots_ = 0;
  std::vector<double> times_;
  // Keyframe k's kept rotations are [rotation_begin_[k], rotation_begin_[k +
  // 1]) of rotation_joints_ and rotations_; its translations likewise.
  std::vector<int> rotation_begin_, rotation_joints_;
  std::vector<Eigen::Quaterniond> rotations_;
  std::vector<int> translation_begin_, translation_slots_;
  std::vector<Eigen::Vector3d> translations_;
};

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_COMPACT_DELTAS_H_
