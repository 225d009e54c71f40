// Humanoid map: which joint of an arbitrary skeleton plays which body part,
// and how big the body is.
//
// Real files name joints differently (CMU "LeftWrist", Bandai-Namco
// "Hand_L", Mixamo "mixamorig:LeftHand", Unreal "hand_l", SMPL "L_Wrist",
// ...), add fingers, twist bones and a "joint_Root" above the hips, and use
// any rest pose (Bandai-Namco's bones all point along +X at rest), any up
// axis and any length unit. MapHumanoid combines case-insensitive name tokens
// with the hierarchy (a hand's elbow is its nearest elbow-like ancestor, the
// pelvis is the common ancestor of both hips, ...); an override table fixes
// what names cannot. MeasureBody reads the up axis, length unit and body
// height from the skeleton and its frames, so features can be unit-free.
#ifndef CIRCUMPLEX_ENGINE_MOTION_HUMANOID_H_
#define CIRCUMPLEX_ENGINE_MOTION_HUMANOID_H_

#include <array>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/common/span.h"
#include "engine/common/status.h"
#include "engine/motion/body_part.h"
#include "engine/motion/clip.h"
#include "engine/motion/skeleton.h"

namespace circumplex {

struct HumanoidMap {
  // Joint index per body part; -1 only for a missing optional part.
  std::array<int, kNumBodyParts> joint;
  int operator[](BodyPart p) const { return joint[static_cast<int>(p)]; }
};

// Finds every body part, starting from the skeleton's humanoid overrides.
// The error names each required part it could not find (and an override
// naming a joint the skeleton lacks).
Result<HumanoidMap> MapHumanoid(const Skeleton& skeleton);

struct BodyMetrics {
  int up_axis = 1;       // 0 = X, 1 = Y, 2 = Z in the file's frame
  double up_sign = 1.0;  // +1 or -1
  double metres_per_unit = 0.01;
  std::string unit_name;      // "m", "cm", "mm", "inch", "cmu" (CMU's 0.0564 m)
  double height_units = 0.0;  // standing body height, file units
  double height_m = 0.0;      // the same in metres
  // Floor level as up_sign * coordinate[up_axis], file units: the level the
  // lowest foot joint (ankle or toe) comes down to, not the sole.
  double floor_height_units = 0.0;

  // Height of a world point above the floor, file units.
  double HeightAboveFloor(const Eigen::Vector3d& p) const {
    return up_sign * p[up_axis] - floor_height_units;
  }
};

// Up axis: the axis the pelvis-to-head vector points along on average over
// the frames (rest poses lie, frames do not). Height: the standing height,
// from bone-chain lengths (pose-invariant: ankle to hip, hip to head) plus
// anthropometric allowances for the foot and the head above its joint
// (Winter: ankle 0.039 H above the sole, head top 0.130 H above the head
// joint). Unit: the candidate (m, cm, mm, inch, cmu) that puts that height
// nearest 1.7 m. Floor: the 2nd percentile over frames of the lowest foot
// joint. `world_positions` is ComputeWorldPositions output for the clip.
// Errors for a clip with no frames, positions or a map that do not fit the
// clip, head on pelvis, or zero-length legs.
Result<BodyMetrics> MeasureBody(const Clip& clip, const HumanoidMap& map,
                                Span<const Eigen::Vector3d> world_positions);

// The same body from the clip alone, by forward kinematics one frame at a
// time: the whole clip's world positions are never held (what it keeps is
// six doubles a frame and every joint at up to 256 sampled frames), for
// the price of its own pass of forward kinematics. The same arithmetic in
// the same order, so the same metrics to the bit. Errors as above.
Result<BodyMetrics> MeasureBody(const Clip& clip, const HumanoidMap& map);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MOTION_HUMANOID_H_
