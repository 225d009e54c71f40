// EditRegion: where on the clip an edit applies, in time and on the body.
//
// A partial edit stylizes the whole clip as usual and then keeps the input
// wherever the region says so:
//   - in time, [start_s, end_s] of the input (seconds), ramped in over
//     blend_in_s after start_s and out over blend_out_s before end_s (a
//     smoothstep, so the edit's weight has no kink); outside the range the
//     input is kept;
//   - on the body, the union of BodyRegion parts; joints outside it keep
//     their input rotations (and the root its translation), so with the
//     legs and root outside the mask the feet stay exactly where the input
//     planted them.
// Where the weight is 0 (outside the time range, or a joint outside the
// mask) the output's channel values are the input's, bit for bit
// (KeepUneditedValues). A partial edit keeps the input's timing: the tempo
// rule is off, so output frame f is input frame f.
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_EDIT_REGION_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_EDIT_REGION_H_

#include <cstdint>
#include <string_view>
#include <vector>

#include "engine/common/interval.h"
#include "engine/common/status.h"
#include "engine/motion/bvh.h"
#include "engine/motion/clip.h"
#include "engine/motion/humanoid.h"

namespace circumplex {

enum class BodyRegion : uint8_t {
  kUpper,  // every joint above the pelvis: spine, chest, arms, neck, head
  kLower,  // both legs to the toes, and the joints between them and the root
  kArms,   // both arms from the shoulder, hands and fingers included
  kHead,   // neck and head, and what hangs below them
  kRoot,   // the root joint: the whole body's placement and heading
};
constexpr int kNumBodyRegions = 5;

const char* BodyRegionName(BodyRegion region);                    // "upper", ...
bool ParseBodyRegion(std::string_view name, BodyRegion* region);  // exact, lower case

struct EditRegion {
  // Input seconds; end_s 0 means the clip's end. The whole clip: 0, 0.
  double start_s = 0.0;
  double end_s = 0.0;
  double blend_in_s = 0.0;
  double blend_out_s = 0.0;
  // Bit i set: BodyRegion i is edited. 0 means the whole body.
  uint32_t parts = 0;

  void Add(BodyRegion region) { parts |= 1u << static_cast<int>(region); }
  bool Has(BodyRegion region) const { return (parts >> static_cast<int>(region)) & 1u; }
  // True when the edit applies everywhere (the default).
  bool IsWhole() const { return start_s == 0.0 && end_s == 0.0 && parts == 0; }

  // Finite, start_s >= 0, end_s == 0 or > start_s, blends >= 0 and
  // together no longer than the range. Errors name the field as `name`
  // maps it ("region.start_s" by default).
  Status Validate(const OptionNamer& name = {}) const;

  // The edit's weight at input time t_s of a clip lasting duration_s, in
  // [0, 1]: 0 outside the range, 1 inside it past the blends.
  double TimeWeight(double t_s, double duration_s) const;
};

// Per joint of the mapped skeleton: 1 when its rotation is edited, else 0.
std::vector<double> JointWeights(const Skeleton& skeleton, const HumanoidMap& map,
                                 const EditRegion& region);

// The partial edit of `input` by `edited` (same skeleton and frame count):
// per frame and joint, slerp from the input's rotation towards the edited
// one by TimeWeight x JointWeights (and lerp the root's translation).
Result<Clip> BlendEdit(const Clip& input, const Clip& edited, const HumanoidMap& map,
                       const EditRegion& region);

// Copies the input's channel values into `output` (the same layout and
// frame count) wherever the weight is 0, so those are bit for bit the
// input's (a quaternion round trip through Euler angles is not).
void KeepUneditedValues(const RawBvh& input, const HumanoidMap& map, const EditRegion& region,
                        RawBvh* output);

// Stylize's output clip as channel values on the input's Euler branch
// (ClipToRawBvh with the input as hint), the unedited values restored: what
// a caller writes or sends for an edit of `input_raw` under `region`.
Result<RawBvh> EditedRawBvh(const Clip& edited, const RawBvh& input_raw, const EditRegion& region);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_EDIT_REGION_H_
