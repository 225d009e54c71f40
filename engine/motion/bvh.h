// BVH in and out.
//
// ParseBvh is the only code that reads untrusted BVH bytes. It produces a
// RawBvh, which mirrors the file (hierarchy, channel layout, channel values
// as written, file units, degrees); BuildClip turns that into a Clip
// (quaternions, frame-major). Every limit below is enforced while parsing, so
// hostile input can never make the reader allocate without bound: counts are
// checked against the limits and against the bytes actually present before
// anything is reserved.
//
// Errors read "<source>:<line>: <what was expected>, got <what was found>"
// (lines from 1, frames from 0). Malformed text is kInvalidArgument with
// reason kBadBvh; text that exceeds a BvhLimits bound is kOutOfRange with a
// reason naming the kind of limit (the frame-time range excepted: a frame
// time outside it is kInvalidArgument).
#ifndef CIRCUMPLEX_ENGINE_MOTION_BVH_H_
#define CIRCUMPLEX_ENGINE_MOTION_BVH_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "engine/common/status.h"
#include "engine/motion/clip.h"
#include "engine/motion/skeleton.h"

namespace circumplex {

struct BvhLimits {
  size_t max_bytes = size_t{512} << 20;  // whole file
  int max_joints = Skeleton::kMaxJoints;
  int max_frames = 1'000'000;
  // Channel values in the MOTION section (frames x channels).
  int64_t max_values = 100'000'000;
  int max_name_length = 256;
  int max_depth = 256;             // nesting of joint blocks; ROOT alone is depth 1
  double min_frame_time_s = 1e-5;  // 100 kHz
  double max_frame_time_s = 10.0;
};

// The file's content, as written.
struct RawBvh {
  Skeleton skeleton;
  double frame_time_s = 0.0;
  int num_frames = 0;
  // num_frames x skeleton.num_channels(), frame-major, in file order: the
  // joints in hierarchy order, each joint's channels in its CHANNELS order.
  std::vector<double> values;
};

// Parses BVH text. `source` names the input in error messages (a path, or
// "<request>").
Result<RawBvh> ParseBvh(std::string_view text, std::string_view source,
                        const BvhLimits& limits = {});

// Converts channel values to quaternions and translations.
Result<Clip> BuildClip(const RawBvh& raw);

// Reads and parses a file, refusing files larger than limits.max_bytes before
// reading them.
Result<RawBvh> ReadBvhFile(const std::string& path, const BvhLimits& limits = {});
// ReadBvhFile followed by BuildClip.
Result<Clip> LoadBvhClip(const std::string& path, const BvhLimits& limits = {});

// Converts a clip back to channel values in its skeleton's layout. When
// `hint` is given (the RawBvh the clip came from, or any RawBvh with the same
// layout), each frame's Euler angles are chosen nearest to the hint's angles
// at the same frame (the last hint frame past its end), so an unmodified clip
// reproduces its input values and an edited one stays on the input's Euler
// branch. Without a hint, each frame is chosen nearest to the previous one.
RawBvh ClipToRawBvh(const Clip& clip, const RawBvh* hint = nullptr);

// Formats BVH text: tab-indented hierarchy, "Frame Time" with enough digits
// to round-trip, values with `precision` significant digits.
std::string FormatBvh(const RawBvh& raw, int precision = 9);

// FormatBvh written to `path` (atomically: a temporary file, then rename).
Status WriteBvhFile(const std::string& path, const RawBvh& raw);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MOTION_BVH_H_
