// From edited keyframes to every frame (ALGORITHM.md section 7, step 6).
//
// The IK edits only keyframes (every 5th 30 Hz frame). Copying those poses
// and interpolating between them would smooth away everything that happens
// between keyframes (a hand's flick, a heel strike). Instead the *change*
// at each keyframe is interpolated and applied to every original frame:
//
//   q_j(t) = q_input_j(t) * D_j(t),   x_s(t) = x_input_s(t) + d_s(t)
//
// where D_j(t) runs through the keyframes' changes D_jk by slerp or by a
// C1 spline (DeltaInterpolation, below) and d_s(t) likewise through d_sk,
// D_jk = q_input_j(t_k)^-1 q_edited_j(t_k) being joint j's local rotation
// change in its own frame (the IK's convention, ik.h), and d_sk the change
// of translated joint s's local translation (file units, parent frame). A
// change in the joint's own frame follows the joint as it moves, so a
// forward lean stays a forward lean while the body turns between
// keyframes. Before the first and after the last keyframe the change is
// held. Keyframe times are seconds from the first frame, so the keyframes
// (from the 30 Hz analysis clip) apply to a clip at any rate.
//
// Between keyframes a planted foot would drift slightly, since the leg's
// interpolated change only pins it exactly at the keyframes. LockFeet then
// puts each foot in ground contact back where the input had it, frame by
// frame, with the closed-form leg IK (two_bone_ik.h), so the edit adds no
// foot sliding at all.
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_KEYFRAME_INTERPOLATION_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_KEYFRAME_INTERPOLATION_H_

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "engine/common/span.h"
#include "engine/common/status.h"
#include "engine/motion/clip.h"
#include "engine/synthesis/foot_contacts.h"
#include "engine/synthesis/ik.h"

namespace circumplex {

struct KeyframeDelta {
  double time_s = 0.0;  // from the clip's first frame
  // One per joint: q_edited = q_input * rotation[j].
  std::vector<Eigen::Quaterniond> rotation;
  // One per translated joint (Skeleton::translation_slot order): the
  // change of its local translation, file units.
  std::vector<Eigen::Vector3d> translation;

  // The identity change for a skeleton.
  static KeyframeDelta Identity(const Skeleton& skeleton, double time_s);
  bool IsIdentity() const;
};

// The change a keyframe's edited pose makes to the input's pose at that
// frame (same skeleton).
KeyframeDelta DeltaFromPoses(const Clip& input, int frame,
                             Span<const Eigen::Quaterniond> edited_rotations,
                             Span<const Eigen::Vector3d> edited_translations, double time_s);

// How the change moves between keyframes.
enum class DeltaInterpolation {
  // slerp(D_k, D_k+1, a) and lerp(d_k, d_k+1, a): the change is continuous
  // but its rate jumps at every keyframe, which shows up as an
  // acceleration spike every keyframe_stride frames.
  kSlerp,
  // A Catmull-Rom (C1) spline through the keyframes' changes, on rotation
  // vectors Log(D_k) (the changes are small rotations, far from the
  // vectors' wrap at pi) and on translations: the rate of change is
  // continuous too, so the edit adds no acceleration spikes. Between two
  // keyframes with the same change it is that change, like slerp.
  kCubic,
};

// `clip` with the interpolated changes applied to every frame. Errors:
// no keyframes, sizes that do not fit the skeleton, times not increasing
// or not finite, non-finite changes.
Result<Clip> ApplyKeyframeDeltas(const Clip& clip, Span<const KeyframeDelta> keyframes,
                                 DeltaInterpolation interpolation = DeltaInterpolation::kCubic);
// The same changes made to *clip itself, frame by frame (each output frame
// reads only the same input frame): the edit of a clip its caller no longer
// needs, without a second clip alive. Errors as above, before any change.
Status ApplyKeyframeDeltasInPlace(Span<const KeyframeDelta> keyframes,
                                  DeltaInterpolation interpolation, Clip* clip);
class CompactKeyframeDeltas;  // compact_deltas.h
// The same from changes held compactly, to the bit.
Status ApplyKeyframeDeltasInPlace(const CompactKeyframeDeltas& keyframes,
                                  DeltaInterpolation interpolation, Clip* clip);

// For every frame of `edited` on which `contacts` (detected on `input`,
// same skeleton, rate and frame count) marks a foot planted, turns that
// leg's hip, knee and ankle so the ankle and toe return to the input's
// world positions and the foot keeps its input orientation. The rig gives
// the legs (IkRig::limb(2), limb(3)); reach limits as the IK's defaults.
Status LockFeet(const Clip& input, const FootContacts& contacts, const IkRig& rig, Clip* edited);

// What LockFeet reads of the input: on every frame, each leg's ankle and toe
// world positions and the ankle's world rotation (rig limbs 2 and 3, left
// then right). Taken before the input is edited in place, they let LockFeet
// hold the feet of an edit that overwrote its input.
struct FootPins {
  int num_frames = 0;
  // [frame * 2 + side]; tip is zero for a leg without a toe.
  std::vector<Eigen::Vector3d> end, tip;
  std::vector<Eigen::Quaterniond> end_rotation;
};
// With `planted`, only the frames on which it plants a foot are measured
// (the others stay zero, and identity rotations): all that LockFeet with
// those contacts reads.
// Errors: a rig that does not fit the clip's skeleton, contacts of another
// length.
Result<FootPins> MeasureFootPins(const Clip& input, const IkRig& rig,
                                 const FootContacts* planted = nullptr);
// LockFeet with the input's feet as `pins` measured them (the same result,
// bit for bit, as LockFeet on that input).
Status LockFeet(const FootPins& pins, const FootContacts& contacts, const IkRig& rig, Clip* edited);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_KEYFRAME_INTERPOLATION_H_
