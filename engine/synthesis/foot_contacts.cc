#include "engine/synthesis/foot_contacts.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace circumplex {
namespace {

struct FootJoints {
  int ankle = -1;
  int toe = -1;  // -1 when the skeleton has none
};

Status CheckInputs(Span<const Eigen::Vector3d> world_positions, int num_joints,
                   const HumanoidMap& map, const BodyMetrics& body, double frame_time_s) {
  if (num_joints <= 0) return InvalidArgumentError("num_joints must be > 0");
  if (world_positions.size() % static_cast<size_t>(num_joints) != 0) {
    return InvalidArgumentError("world positions (" + std::to_string(world_positions.size()) +
                                ") are not a whole number of frames of " +
                                std::to_string(num_joints) + " joints");
  }
  if (!(frame_time_s > 0.0) || !std::isfinite(frame_time_s)) {
    return InvalidArgumentError("frame_time_s must be finite and > 0");
  }
  if (!(body.height_units > 0.0) || !std::isfinite(body.height_units) ||
      !std::isfinite(body.floor_height_units) || body.up_axis < 0 || body.up_axis > 2 ||
      std::abs(body.up_sign) != 1.0) {
    return InvalidArgumentError(
        "body metrics need a positive height, a finite floor and an up axis");
  }
  const BodyPart parts[] = {BodyPart::kLeftFoot, BodyPart::kRightFoot, BodyPart::kLeftToe,
                            BodyPart::kRightToe};
  for (BodyPart p : parts) {
    const int j = map[p];
    if (j >= num_joints || j < -1 || (j == -1 && !IsOptionalBodyPart(p))) {
      return InvalidArgumentError(std::string("humanoid map: ") + BodyPartName(p) +
                                  " has joint index " + std::to_string(j) + " for " +
                                  std::to_string(num_joints) + " joints");
    }
  }
  return Status::Ok();
}

// Horizontal speed (file units/s) of one joint at every frame: central
// differences inside, one-sided at the ends, 0 for a single frame.
std::vector<double> HorizontalSpeed(Span<const Eigen::Vector3d> positions, int num_joints,
                                    int joint, int up_axis, double frame_time_s) {
  const int frames = static_cast<int>(positions.size() / num_joints);
  std::vector<double> speed(frames, 0.0);
  if (frames < 2) return speed;
  auto at = [&](int f) { return positions[static_cast<size_t>(f) * num_joints + joint]; };
  for (int f = 0; f < frames; ++f) {
    const int a = std::max(0, f - 1);
    const int b = std::min(frames - 1, f + 1);
    Eigen::Vector3d v = (at(b) - at(a)) / ((b - a) * frame_time_s);
    v[up_axis] = 0.0;
    speed[f] = v.norm();
  }
  return speed;
}

// Sets runs of `value` no longer than max_len to !value; with
// interior_only, only runs with the other value on both sides.
void FilterRuns(std::vector<uint8_t>* flags, uint8_t value, int max_len, bool interior_only) {
  const int n = static_cast<int>(flags->size());
  int i = 0;
  while (i < n) {
    if ((*flags)[i] != value) {
      ++i;
      continue;
    }
    int end = i;
    while (end < n && (*flags)[end] == value) ++end;
    const bool interior = i > 0 && end < n;
    if (end - i <= max_len && (interior || !interior_only)) {
      std::fill(flags->begin() + i, flags->begin() + end, static_cast<uint8_t>(!value));
    }
    i = end;
  }
}

// How far below both the floor and the input's own foot height an edited
// foot joint may go before it is held, in body heights (~3 mm).
constexpr double kFloorSlackBody = 0.002;

std::vector<uint8_t> DetectFoot(Span<const Eigen::Vector3d> positions, int num_joints,
                                const FootJoints& foot, const BodyMetrics& body,
                                double frame_time_s, const FootContactOptions& options) {
  const int frames = static_cast<int>(positions.size() / num_joints);
  const double height_units = body.height_units;
  struct Track {
    std::vector<double> height;  // above the joint's planted level, file units
    std::vector<double> speed;
  };
  std::vector<Track> tracks;
  for (int joint : {foot.ankle, foot.toe}) {
    if (joint < 0) continue;
    Track t;
    t.height.resize(frames);
    for (int f = 0; f < frames; ++f) {
      t.height[f] = body.HeightAboveFloor(positions[static_cast<size_t>(f) * num_joints + joint]);
    }
    std::vector<double> sorted = t.height;
    const size_t k = static_cast<size_t>(options.planted_percentile * (frames - 1));
    std::nth_element(sorted.begin(), sorted.begin() + k, sorted.end());
    const double level = std::clamp(sorted[k], 0.0, options.max_planted_height_body * height_units);
    for (double& h : t.height) h -= level;
    t.speed = HorizontalSpeed(positions, num_joints, joint, body.up_axis, frame_time_s);
    tracks.push_back(std::move(t));
  }
  std::vector<uint8_t> contact(frames, 0);
  bool in_contact = false;
  for (int f = 0; f < frames; ++f) {
    const double factor = in_contact ? options.release_factor : 1.0;
    const double max_height = factor * options.height_threshold_body * height_units;
    const double max_speed = factor * options.speed_threshold_body_per_s * height_units;
    bool planted = false;
    for (const Track& t : tracks) planted |= t.height[f] < max_height && t.speed[f] < max_speed;
    in_contact = planted;
    contact[f] = planted ? 1 : 0;
  }
  // A few frames of noise inside a stance are still the same stance; a
  // blip of "contact" mid-swing is not a step.
  const int max_gap = static_cast<int>(std::floor(options.max_gap_s / frame_time_s + 1e-9));
  const int min_contact = static_cast<int>(std::ceil(options.min_contact_s / frame_time_s - 1e-9));
  if (max_gap > 0) FilterRuns(&contact, 0, max_gap, /*interior_only=*/true);
  // Contacts touching the clip's ends are kept whatever their length: the
  // stance may continue beyond the clip (a one-frame standing pose is one).
  if (min_contact > 1) FilterRuns(&contact, 1, min_contact - 1, /*interior_only=*/true);
  return contact;
}

}  // namespace

Status FootContactOptions::Validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(height_threshold_body) || !positive(speed_threshold_body_per_s)) {
    return InvalidArgumentError("foot contact thresholds must be finite and > 0");
  }
  if (!(release_factor >= 1.0) || !std::isfinite(release_factor)) {
    return InvalidArgumentError("release_factor must be finite and >= 1");
  }
  if (!(planted_percentile >= 0.0 && planted_percentile <= 1.0)) {
    return InvalidArgumentError("planted_percentile must lie in [0, 1]");
  }
  if (!(max_planted_height_body >= 0.0) || !std::isfinite(max_planted_height_body)) {
    return InvalidArgumentError("max_planted_height_body must be finite and >= 0");
  }
  if (!(min_contact_s >= 0.0) || !std::isfinite(min_contact_s) || !(max_gap_s >= 0.0) ||
      !std::isfinite(max_gap_s)) {
    return InvalidArgumentError("min_contact_s and max_gap_s must be finite and >= 0");
  }
  return Status::Ok();
}

int FootContacts::CountLeft() const {
  return static_cast<int>(std::count(left.begin(), left.end(), 1));
}
int FootContacts::CountRight() const {
  return static_cast<int>(std::count(right.begin(), right.end(), 1));
}

Result<FootContacts> DetectFootContacts(Span<const Eigen::Vector3d> world_positions, int num_joints,
                                        const HumanoidMap& map, const BodyMetrics& body,
                                        double frame_time_s, const FootContactOptions& options) {
  CIRCUMPLEX_RETURN_IF_ERROR(options.Validate());
  CIRCUMPLEX_RETURN_IF_ERROR(CheckInputs(world_positions, num_joints, map, body, frame_time_s));
  for (const Eigen::Vector3d& p : world_positions) {
    if (!p.allFinite()) return InvalidArgumentError("world positions are not finite");
  }
  FootContacts out;
  if (world_positions.empty()) return out;
  out.left =
      DetectFoot(world_positions, num_joints, {map[BodyPart::kLeftFoot], map[BodyPart::kLeftToe]},
                 body, frame_time_s, options);
  out.right =
      DetectFoot(world_positions, num_joints, {map[BodyPart::kRightFoot], map[BodyPart::kRightToe]},
                 body, frame_time_s, options);
  return out;
}

Result<FootSliding> MeasureFootSliding(Span<const Eigen::Vector3d> world_positions, int num_joints,
                                       const HumanoidMap& map, const BodyMetrics& body,
                                       double frame_time_s, const FootContacts& contacts) {
  CIRCUMPLEX_RETURN_IF_ERROR(CheckInputs(world_positions, num_joints, map, body, frame_time_s));
  const int frames = static_cast<int>(world_positions.size() / num_joints);
  if (contacts.num_frames() != frames || static_cast<int>(contacts.right.size()) != frames) {
    return InvalidArgumentError("contacts cover " + std::to_string(contacts.num_frames()) +
                                " frames, the positions " + std::to_string(frames));
  }
  FootSliding out;
  double total = 0.0;
  const FootJoints feet[2] = {{map[BodyPart::kLeftFoot], map[BodyPart::kLeftToe]},
                              {map[BodyPart::kRightFoot], map[BodyPart::kRightToe]}};
  const std::vector<uint8_t>* flags[2] = {&contacts.left, &contacts.right};
  double* side_speed[2] = {&out.left_speed_units_per_s, &out.right_speed_units_per_s};
  for (int side = 0; side < 2; ++side) {
    const std::vector<double> ankle =
        HorizontalSpeed(world_positions, num_joints, feet[side].ankle, body.up_axis, frame_time_s);
    std::vector<double> toe;
    if (feet[side].toe >= 0) {
      toe =
          HorizontalSpeed(world_positions, num_joints, feet[side].toe, body.up_axis, frame_time_s);
    }
    double sum = 0.0;
    int count = 0;
    for (int f = 0; f < frames; ++f) {
      if (!(*flags[side])[f]) continue;
      sum += toe.empty() ? ankle[f] : std::min(ankle[f], toe[f]);
      ++count;
    }
    *side_speed[side] = count > 0 ? sum / count : 0.0;
    total += sum;
    out.contact_frames += count;
  }
  if (out.contact_frames > 0) {
    out.mean_speed_units_per_s = total / out.contact_frames;
    out.mean_speed_body_per_s = out.mean_speed_units_per_s / body.height_units;
  }
  return out;
}

void DilateContacts(std::vector<uint8_t>* planted) {
  const std::vector<uint8_t> in = *planted;
  const int n = static_cast<int>(in.size());
  for (int f = 0; f < n; ++f) {
    if (in[f] != 0) continue;
    if ((f > 0 && in[f - 1] != 0) || (f + 1 < n && in[f + 1] != 0)) (*planted)[f] = 1;
  }
}

// The interpolated changes between keyframes (and a lowered pelvis on a
// swinging leg) can push a foot near the floor a few centimetres through
// it; the input's position was above it, or at its own level.
void MarkFootFloorViolations(Span<const Eigen::Vector3d> input_world,
                             Span<const Eigen::Vector3d> output_world, int joints,
                             const HumanoidMap& map, const BodyMetrics& body,
                             FootContacts* contacts) {
  const std::vector<double> bounds = FootFloorBounds(input_world, body);
  MarkFootFloorViolations(Span<const double>(bounds), output_world, joints, map, body, contacts);
}

std::vector<double> FootFloorBounds(Span<const Eigen::Vector3d> input_world,
                                    const BodyMetrics& body) {
  const double slack = kFloorSlackBody * body.height_units;
  std::vector<double> bounds(input_world.size());
  for (size_t i = 0; i < input_world.size(); ++i) {
    bounds[i] = std::min(body.HeightAboveFloor(input_world[i]), 0.0) - slack;
  }
  return bounds;
}

void MarkFootFloorViolations(Span<const double> floor_bounds,
                             Span<const Eigen::Vector3d> output_world, int joints,
                             const HumanoidMap& map, const BodyMetrics& body,
                             FootContacts* contacts) {
  const BodyPart left[2] = {BodyPart::kLeftFoot, BodyPart::kLeftToe};
  const BodyPart right[2] = {BodyPart::kRightFoot, BodyPart::kRightToe};
  auto violates = [&](int f, const BodyPart(&parts)[2]) {
    for (BodyPart part : parts) {
      const int j = map[part];
      if (j < 0) continue;
      const size_t i = static_cast<size_t>(f) * joints + j;
      if (body.HeightAboveFloor(output_world[i]) < floor_bounds[i]) return true;
    }
    return false;
  };
  for (int f = 0; f < contacts->num_frames(); ++f) {
    if (violates(f, left)) contacts->left[f] = 1;
    if (violates(f, right)) contacts->right[f] = 1;
  }
}

}  // namespace circumplex
