// Foot contacts: on which frames each foot is planted, and how much planted
// feet slide.
//
// The IK pins a foot where it was while it is in contact, so editing a
// keyframe adds no foot sliding (the paper's stated weakness). A foot is in
// contact when one of its joints (the ankle, or the toe when mapped) is both
// low and slow:
//   - low: within height_threshold_body body heights of that joint's planted
//     level. The ankle sits ~0.04 body heights above the sole and the toe
//     joint lower, so each joint has its own level: the planted_percentile of
//     its height over the clip, clamped between the floor
//     (BodyMetrics::floor_height_units) and max_planted_height_body above it,
//     so a foot that never comes down does not define a level of its own;
//   - slow: horizontal speed (central differences, perpendicular to the up
//     axis) below speed_threshold_body_per_s body heights per second.
// Either joint suffices: the ankle is still at heel strike, the toe at
// push-off. Noise at the thresholds is handled by hysteresis (a contact ends
// only when a threshold is exceeded by release_factor), then gaps shorter
// than max_gap_s are filled and contacts shorter than min_contact_s dropped
// (except at the clip's ends, where a stance may run on beyond the clip).
//
// Defaults suit 30-120 Hz mocap of walking and dancing: 0.03 body heights is
// ~5 cm, 0.25 body heights/s ~0.4 m/s (a planted foot moves < 0.1 m/s, a
// swinging one 2-4 m/s).
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_FOOT_CONTACTS_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_FOOT_CONTACTS_H_

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "engine/common/span.h"
#include "engine/common/status.h"
#include "engine/motion/humanoid.h"

namespace circumplex {

struct FootContactOptions {
  double height_threshold_body = 0.03;       // above the joint's planted level
  double speed_threshold_body_per_s = 0.25;  // horizontal speed
  double release_factor = 1.5;               // hysteresis, >= 1
  double planted_percentile = 0.05;          // in [0, 1]
  double max_planted_height_body = 0.08;     // planted levels above the floor
  double min_contact_s = 0.1;
  double max_gap_s = 0.07;

  Status Validate() const;
};

struct FootContacts {
  // Per frame: 1 when the foot is planted, else 0.
  std::vector<uint8_t> left;
  std::vector<uint8_t> right;

  int num_frames() const { return static_cast<int>(left.size()); }
  int CountLeft() const;
  int CountRight() const;
};

// world_positions: frames x num_joints, frame-major (ComputeWorldPositions),
// file units; body: MeasureBody of the same clip; frame_time_s > 0.
Result<FootContacts> DetectFootContacts(Span<const Eigen::Vector3d> world_positions, int num_joints,
                                        const HumanoidMap& map, const BodyMetrics& body,
                                        double frame_time_s,
                                        const FootContactOptions& options = {});

struct FootSliding {
  // Mean horizontal speed of planted feet over contact frames, in file
  // units/s and in body heights/s (0 when there is no contact). On each
  // contact frame a foot's speed is the slower of its ankle and toe, the
  // joint it pivots on, so rolling from heel to toe is not counted as a slide.
  double mean_speed_units_per_s = 0.0;
  double mean_speed_body_per_s = 0.0;
  double left_speed_units_per_s = 0.0;
  double right_speed_units_per_s = 0.0;
  int contact_frames = 0;  // left and right together
};

// Sliding of `world_positions` during the given contacts (typically those
// detected on the input clip, so input and output are measured alike).
Result<FootSliding> MeasureFootSliding(Span<const Eigen::Vector3d> world_positions, int num_joints,
                                       const HumanoidMap& map, const BodyMetrics& body,
                                       double frame_time_s, const FootContacts& contacts);

// Post-processing of contacts for holding the feet of an edited clip
// (stylize's LockFeet step); generic, so here rather than in the editor.

// Marks the frames next to every planted frame planted too: a foot's speed
// on a contact's first and last frames is a central difference reaching the
// frames beside them.
void DilateContacts(std::vector<uint8_t>* planted);

// Marks planted (in *contacts) the frames where `output_world` carries a
// foot joint (ankle or toe) below the floor and below where `input_world`
// had it on that frame, by more than 0.002 body heights (~3 mm), so that
// holding the foot at its input position there, as on a contact, keeps it
// out of the floor. Both are frames x `joints` world positions
// (ComputeWorldPositions) of clips with the same frames as *contacts; body:
// MeasureBody of the input.
void MarkFootFloorViolations(Span<const Eigen::Vector3d> input_world,
                             Span<const Eigen::Vector3d> output_world, int joints,
                             const HumanoidMap& map, const BodyMetrics& body,
                             FootContacts* contacts);

// What MarkFootFloorViolations reads of `input_world`: on each frame, how
// low each foot joint of an output may go before its foot is held there
// (one value per position, in its layout). An edit that
// overwrites its input takes these, not the input's positions, first.
std::vector<double> FootFloorBounds(Span<const Eigen::Vector3d> input_world,
                                    const BodyMetrics& body);
// MarkFootFloorViolations with the input as FootFloorBounds gave it.
void MarkFootFloorViolations(Span<const double> floor_bounds,
                             Span<const Eigen::Vector3d> output_world, int joints,
                             const HumanoidMap& map, const BodyMetrics& body,
                             FootContacts* contacts);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_FOOT_CONTACTS_H_
