// Fuzzes ParseBvh, the one function that reads untrusted BVH bytes, and on
// success the whole path a request takes: BuildClip, ClipToRawBvh and
// FormatBvh. Beyond "no crash, no leak, no UB" it checks that what the
// writer produces parses again with the same layout, so the fuzzer also
// finds reader/writer disagreements. Limits are tight so each input stays
// fast and a limit check that allocates first shows up as an RSS failure.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "engine/motion/bvh.h"

namespace {

using circumplex::BvhLimits;
using circumplex::RawBvh;
using circumplex::Result;

// Abort so libFuzzer records the input (no logging in the engine; this is
// the fuzzer's own check).
void Check(bool ok) {
  if (!ok) __builtin_trap();
}

BvhLimits FuzzLimits() {
  BvhLimits limits;
  limits.max_bytes = 1 << 16;
  limits.max_joints = 64;
  limits.max_frames = 4096;
  limits.max_values = 1 << 15;
  limits.max_name_length = 64;
  limits.max_depth = 16;
  return limits;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const BvhLimits limits = FuzzLimits();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  Result<RawBvh> raw = circumplex::ParseBvh(text, "fuzz", limits);
  if (!raw.ok()) {
    Check(raw.status().message().rfind("fuzz", 0) == 0);  // names the source
    return 0;
  }
  Check(raw->values.size() == static_cast<size_t>(raw->num_frames) * raw->skeleton.num_channels());

  // Parsed values are finite, so building a clip cannot fail.
  Result<circumplex::Clip> clip = circumplex::BuildClip(*raw);
  Check(clip.ok());
  const RawBvh written = circumplex::ClipToRawBvh(*clip, &*raw);
  const std::string out = circumplex::FormatBvh(written);

  BvhLimits loose = limits;
  loose.max_bytes = out.size();  // 9-digit values can outgrow the input
  Result<RawBvh> again = circumplex::ParseBvh(out, "fuzz-rewritten", loose);
  Check(again.ok());
  Check(again->num_frames == raw->num_frames);
  Check(again->skeleton.num_joints() == raw->skeleton.num_joints());
  for (int j = 0; j < raw->skeleton.num_joints(); ++j) {
    Check(again->skeleton.name(j) == raw->skeleton.name(j));
    Check(again->skeleton.parent(j) == raw->skeleton.parent(j));
    Check(again->skeleton.joint(j).channels == raw->skeleton.joint(j).channels);
  }
  return 0;
}
