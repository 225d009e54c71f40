// Clip: a skeleton plus its frames, stored flat and frame-major.
//
// Rotations: one local quaternion per joint per frame, at
// local_rotations()[frame * num_joints + joint]. Translations: only joints
// whose BVH channels include positions have per-frame translations, at
// translations()[frame * num_translated_joints + slot]; every other joint's
// local translation is its skeleton offset. A BVH position channel replaces
// the matching component of the offset (the convention of CMU and
// Bandai-Namco files, whose 6-channel joints repeat their offset there).
//
// Lengths stay in the file's unit; BodyMetrics (humanoid.h) converts. Time is
// in seconds. Clips are move-only because they can be large; Copy() is
// explicit for the editing code that needs a second one.
#ifndef CIRCUMPLEX_ENGINE_MOTION_CLIP_H_
#define CIRCUMPLEX_ENGINE_MOTION_CLIP_H_

#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "engine/common/status.h"
#include "engine/motion/skeleton.h"

namespace circumplex {

class Clip final {
 public:
  // Checks sizes (rotations: frames x joints; translations: frames x
  // translated joints), a finite positive frame time, finite values, and
  // normalises the quaternions.
  static Result<Clip> Create(Skeleton skeleton, double frame_time_s, int num_frames,
                             std::vector<Eigen::Quaterniond> local_rotations,
                             std::vector<Eigen::Vector3d> translations);

  Clip(Clip&&) = default;
  Clip& operator=(Clip&&) = default;
  Clip Copy() const { return Clip(*this); }

  const Skeleton& skeleton() const { return skeleton_; }
  int num_frames() const { return num_frames_; }
  int num_joints() const { return skeleton_.num_joints(); }
  double frame_time_s() const { return frame_time_s_; }
  double frame_rate_hz() const { return 1.0 / frame_time_s_; }
  // Time from the first frame to the last: (num_frames - 1) * frame_time_s.
  double duration_s() const { return num_frames_ > 1 ? (num_frames_ - 1) * frame_time_s_ : 0.0; }

  const Eigen::Quaterniond& local_rotation(int frame, int joint) const {
    return local_rotations_[static_cast<size_t>(frame) * num_joints() + joint];
  }
  Eigen::Quaterniond& mutable_local_rotation(int frame, int joint) {
    return local_rotations_[static_cast<size_t>(frame) * num_joints() + joint];
  }
  // Local translation of a joint (file units): its per-frame translation when
  // it has position channels, else its offset.
  const Eigen::Vector3d& local_translation(int frame, int joint) const {
    const int slot = skeleton_.translation_slot(joint);
    if (slot < 0) return skeleton_.offset(joint);
    return translations_[static_cast<size_t>(frame) * skeleton_.num_translated_joints() + slot];
  }
  // Writable translation of a joint that has position channels (slot >= 0).
  Eigen::Vector3d& mutable_translation(int frame, int slot) {
    return translations_[static_cast<size_t>(frame) * skeleton_.num_translated_joints() + slot];
  }

  // The skeleton's humanoid overrides (Skeleton::humanoid_overrides).
  void set_humanoid_overrides(HumanoidOverrides overrides) {
    skeleton_.set_humanoid_overrides(std::move(overrides));
  }

  const std::vector<Eigen::Quaterniond>& local_rotations() const { return local_rotations_; }
  const std::vector<Eigen::Vector3d>& translations() const { return translations_; }

  // Frames the buffers hold without reallocating: num_frames(), or more
  // for a copy made with room (CopyWithRoom).
  int frame_capacity() const;
  // A copy whose buffers have room for `frames` frames (at least its own):
  // a clip that grows in place later (slowed by ApplyTimeWarpInPlace) never
  // holds a second buffer for it. Room never written is never resident.
  Clip CopyWithRoom(int frames) const;
  // Frame `frame`'s rotations (num_joints) and translations
  // (num_translated_joints), writable: NormalizeFrame must follow a write.
  Eigen::Quaterniond* mutable_frame_rotations(int frame) {
    return local_rotations_.data() + static_cast<size_t>(frame) * num_joints();
  }
  Eigen::Vector3d* mutable_frame_translations(int frame) {
    return translations_.data() + static_cast<size_t>(frame) * skeleton_.num_translated_joints();
  }
  // Sets the frame count within frame_capacity(), never reallocating (an
  // error past it). Frames added hold identity rotations and zero
  // translations until written.
  Status ResizeWithinCapacity(int num_frames);
  // Checks a frame's rotations and translations finite and normalises the
  // rotations, the arithmetic Create applies to every frame.
  Status NormalizeFrame(int frame);

 private:
  Clip(const Clip&) = default;
  Clip(Skeleton skeleton) : skeleton_(std::move(skeleton)) {}

  Skeleton skeleton_;
  double frame_time_s_ = 1.0 / 30.0;
  int num_frames_ = 0;
  std::vector<Eigen::Quaterniond> local_rotations_;
  std::vector<Eigen::Vector3d> translations_;
};

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MOTION_CLIP_H_
