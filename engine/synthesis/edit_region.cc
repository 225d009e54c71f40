#include "engine/synthesis/edit_region.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace circumplex {
namespace {

constexpr const char* kRegionNames[kNumBodyRegions] = {"upper", "lower", "arms", "head", "root"};

// Joints at or below `top` (-1: none), parents coming before children.
std::vector<bool> Subtree(const Skeleton& skeleton, int top) {
  std::vector<bool> in(skeleton.num_joints(), false);
  if (top < 0) return in;
  for (int j = top; j < skeleton.num_joints(); ++j) {
    in[j] = j == top || (skeleton.parent(j) >= 0 && in[skeleton.parent(j)]);
  }
  return in;
}

double Smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

// The frame's time weight, exactly 0 outside the range.
double FrameWeight(const EditRegion& region, const Clip& clip, int frame) {
  return region.TimeWeight(frame * clip.frame_time_s(), clip.duration_s());
}

}  // namespace

const char* BodyRegionName(BodyRegion region) { return kRegionNames[static_cast<int>(region)]; }

bool ParseBodyRegion(std::string_view name, BodyRegion* region) {
  for (int i = 0; i < kNumBodyRegions; ++i) {
    if (name == kRegionNames[i]) {
      *region = static_cast<BodyRegion>(i);
      return true;
    }
  }
  return false;
}

Status EditRegion::Validate(const OptionNamer& name) const {
  const auto field = [&name](std::string_view f) { return NameOption(name, "region", f); };
  for (const auto& [f, v] : {std::pair<const char*, double>{"start_s", start_s},
                             {"end_s", end_s},
                             {"blend_in_s", blend_in_s},
                             {"blend_out_s", blend_out_s}}) {
    if (!std::isfinite(v) || v < 0) {
      return InvalidArgumentError(field(f) + " must be finite and >= 0, got " + MessageNumber(v));
    }
  }
  if (end_s != 0.0 && end_s <= start_s) {
    return InvalidArgumentError(field("end_s") + " must be after start_s (" +
                                MessageNumber(start_s) + " s) or 0 (the clip's end), got " +
                                MessageNumber(end_s));
  }
  if (end_s != 0.0 && blend_in_s + blend_out_s > end_s - start_s + 1e-9) {
    return InvalidArgumentError(
        field("blend_in_s") + " + blend_out_s (" + MessageNumber(blend_in_s + blend_out_s) +
        " s) must fit in the range of " + MessageNumber(end_s - start_s) + " s");
  }
  if (parts >> kNumBodyRegions) {
    return InvalidArgumentError(field("body_parts") + " holds an unknown part");
  }
  return Status::Ok();
}

double EditRegion::TimeWeight(double t_s, double duration_s) const {
  const double end = end_s == 0.0 ? duration_s : std::min(end_s, duration_s);
  // A small tolerance keeps a frame that lands on a bound by rounding.
  constexpr double kEps = 1e-9;
  if (t_s < start_s - kEps || t_s > end + kEps) return 0.0;
  double w = 1.0;
  if (blend_in_s > 0) w = std::min(w, Smoothstep((t_s - start_s) / blend_in_s));
  if (blend_out_s > 0) w = std::min(w, Smoothstep((end - t_s) / blend_out_s));
  return w;
}

std::vector<double> JointWeights(const Skeleton& skeleton, const HumanoidMap& map,
                                 const EditRegion& region) {
  const int n = skeleton.num_joints();
  if (region.parts == 0) return std::vector<double>(n, 1.0);
  const std::vector<bool> left_leg = Subtree(skeleton, map[BodyPart::kLeftHip]);
  const std::vector<bool> right_leg = Subtree(skeleton, map[BodyPart::kRightHip]);
  const std::vector<bool> left_arm = Subtree(skeleton, map[BodyPart::kLeftShoulder]);
  const std::vector<bool> right_arm = Subtree(skeleton, map[BodyPart::kRightShoulder]);
  const std::vector<bool> head = Subtree(skeleton, map[BodyPart::kNeck]);
  // The joints between the root and each hip (a pelvis, CMU's LHipJoint)
  // belong to the legs too.
  std::vector<bool> hip_path(n, false);
  for (const BodyPart hip : {BodyPart::kLeftHip, BodyPart::kRightHip}) {
    for (int j = map[hip] >= 0 ? skeleton.parent(map[hip]) : -1; j > 0; j = skeleton.parent(j)) {
      hip_path[j] = true;
    }
  }
  std::vector<double> w(n, 0.0);
  for (int j = 0; j < n; ++j) {
    const bool is_root = j == 0;
    const bool is_lower = !is_root && (left_leg[j] || right_leg[j] || hip_path[j]);
    bool edited = false;
    if (region.Has(BodyRegion::kRoot)) edited |= is_root;
    if (region.Has(BodyRegion::kLower)) edited |= is_lower;
    if (region.Has(BodyRegion::kUpper)) edited |= !is_root && !is_lower;
    if (region.Has(BodyRegion::kArms)) edited |= left_arm[j] || right_arm[j];
    if (region.Has(BodyRegion::kHead)) edited |= head[j];
    w[j] = edited ? 1.0 : 0.0;
  }
  return w;
}

Result<Clip> BlendEdit(const Clip& input, const Clip& edited, const HumanoidMap& map,
                       const EditRegion& region) {
  if (edited.num_frames() != input.num_frames() || edited.num_joints() != input.num_joints()) {
    return InternalError(
        "a partial edit needs the input's timing: " + std::to_string(edited.num_frames()) +
        " edited frames for " + std::to_string(input.num_frames()) + " input frames");
  }
  const Skeleton& skeleton = input.skeleton();
  const std::vector<double> joint_weight = JointWeights(skeleton, map, region);
  Clip out = input.Copy();
  for (int f = 0; f < input.num_frames(); ++f) {
    const double wt = FrameWeight(region, input, f);
    if (wt == 0.0) continue;
    for (int j = 0; j < input.num_joints(); ++j) {
      const double w = wt * joint_weight[j];
      if (w == 0.0) continue;
      out.mutable_local_rotation(f, j) =
          w == 1.0 ? edited.local_rotation(f, j)
                   : input.local_rotation(f, j).slerp(w, edited.local_rotation(f, j));
      const int slot = skeleton.translation_slot(j);
      if (slot >= 0) {
        out.mutable_translation(f, slot) =
            (1.0 - w) * input.local_translation(f, j) + w * edited.local_translation(f, j);
      }
    }
  }
  return out;
}

void KeepUneditedValues(const RawBvh& input, const HumanoidMap& map, const EditRegion& region,
                        RawBvh* output) {
  if (region.IsWhole() || output->num_frames != input.num_frames) return;
  const Skeleton& skeleton = input.skeleton;
  const size_t row = static_cast<size_t>(skeleton.num_channels());
  if (output->values.size() != input.values.size() || row == 0) return;
  const std::vector<double> joint_weight = JointWeights(skeleton, map, region);
  const double duration = input.num_frames > 1 ? (input.num_frames - 1) * input.frame_time_s : 0.0;
  for (int f = 0; f < input.num_frames; ++f) {
    const size_t base = static_cast<size_t>(f) * row;
    const bool frame_kept = region.TimeWeight(f * input.frame_time_s, duration) == 0.0;
    size_t c = 0;
    for (int j = 0; j < skeleton.num_joints(); ++j) {
      const size_t n = skeleton.joint(j).channels.size();
      if (frame_kept || joint_weight[j] == 0.0) {
        std::copy_n(input.values.begin() + base + c, n, output->values.begin() + base + c);
      }
      c += n;
    }
  }
}

Result<RawBvh> EditedRawBvh(const Clip& edited, const RawBvh& input_raw, const EditRegion& region) {
  RawBvh out = ClipToRawBvh(edited, &input_raw);
  if (!region.IsWhole()) {
    CIRCUMPLEX_ASSIGN_OR_RETURN(const HumanoidMap map, MapHumanoid(input_raw.skeleton));
    KeepUneditedValues(input_raw, map, region, &out);
  }
  return out;
}

}  // namespace circumplex
