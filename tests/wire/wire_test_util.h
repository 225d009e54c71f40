// Helpers for tests that build requests from real clips the way a client
// would (header, then frame batches of the BVH channel values), with the
// wire codec alone: no server. tests/server/server_test_util.h includes
// this for the in-process server tests.
#ifndef CIRCUMPLEX_TESTS_WIRE_WIRE_TEST_UTIL_H_
#define CIRCUMPLEX_TESTS_WIRE_WIRE_TEST_UTIL_H_

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "circumplex/v1/stylizer.pb.h"
#include "engine/motion/bvh.h"
#include "tests/support/test_data.h"
#include "wire/clip_codec.h"

namespace circumplex::testing {

namespace pb = ::circumplex::v1;

inline RawBvh LoadRaw(const std::string& path) {
  auto raw = ReadBvhFile(path);
  EXPECT_TRUE(raw.ok()) << raw.status().ToString();
  return std::move(raw).value();
}

inline std::string BandaiClip(const std::string& name) {
  return DataDir() + "/bandai-namco-1/bvh/" + name;
}

// Header describing `raw` (skeleton layout, frame time, frame count).
inline pb::ClipHeader ClipHeaderFor(const RawBvh& raw, const std::string& clip_id) {
  pb::ClipHeader h;
  h.set_clip_id(clip_id);
  server::SkeletonToProto(raw.skeleton, h.mutable_skeleton());
  h.set_frame_time_s(raw.frame_time_s);
  h.set_num_frames(raw.num_frames);
  return h;
}

// Frame batches of `frames_per_batch` frames each.
inline std::vector<pb::FrameBatch> BatchesFor(const RawBvh& raw, int frames_per_batch) {
  std::vector<pb::FrameBatch> out;
  for (int f = 0; f < raw.num_frames; f += frames_per_batch) {
    out.emplace_back();
    server::FramesToProto(raw, f, std::min(frames_per_batch, raw.num_frames - f), &out.back());
  }
  return out;
}

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_WIRE_WIRE_TEST_UTIL_H_
