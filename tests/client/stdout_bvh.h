// What both CLIs' "-o -" tests check of their stdout: the edited BVH alone,
// parsing like the input (same joints and frame count: the tests keep the
// tempo) and carrying an edit.
#ifndef CIRCUMPLEX_TESTS_CLIENT_STDOUT_BVH_H_
#define CIRCUMPLEX_TESTS_CLIENT_STDOUT_BVH_H_

#include <gtest/gtest.h>

#include <string>

#include "engine/motion/bvh.h"

namespace circumplex::testing {

// `bvh` (a command's whole stdout) is an edited copy of the clip at
// `input_path`: it starts with the hierarchy, parses, has the input's
// joints, frames and frame time, and its values differ. Returns the input's
// frame count (-1 when a file does not parse, a failure already reported).
inline int ExpectStdoutIsEditedCopyOf(const std::string& bvh, const std::string& input_path) {
  EXPECT_EQ(bvh.rfind("HIERARCHY\n", 0), 0u) << bvh.substr(0, 200);
  const auto piped = ParseBvh(bvh, "stdout");
  const auto input = ReadBvhFile(input_path);
  if (!piped.ok() || !input.ok()) {
    ADD_FAILURE() << "stdout: " << piped.status().ToString() << "; " << input_path << ": "
                  << input.status().ToString();
    return -1;
  }
  EXPECT_EQ(piped->skeleton.num_joints(), input->skeleton.num_joints());
  EXPECT_EQ(piped->num_frames, input->num_frames);
  EXPECT_DOUBLE_EQ(piped->frame_time_s, input->frame_time_s);
  EXPECT_NE(piped->values, input->values) << "the clip came back unedited";
  return input->num_frames;
}

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_CLIENT_STDOUT_BVH_H_
