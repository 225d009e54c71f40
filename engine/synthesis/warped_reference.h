// A clip played through one uniform tempo after another, as a source of
// frames: what a stylization's later passes are judged against (the input
// through the same warps, frame for frame; stylize.cc). Frame k is the one
// ApplyTimeWarp, warp after warp, would give, to the bit, but only the few
// frames of each warp around the last ones read are held: a warped copy of
// a long clip is as large as the clip, and larger when it is slowed.
//
// Reading frames in increasing order costs about one blend per frame and
// warp; any order gives the same frames.
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_WARPED_REFERENCE_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_WARPED_REFERENCE_H_

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "engine/common/status.h"
#include "engine/motion/clip.h"
#include "engine/synthesis/time_warp.h"

namespace circumplex {

class WarpedReference {
 public:
  // The clip itself, no warp yet; it must outlive this.
  explicit WarpedReference(const Clip& clip);

  // Plays the reference so far at `tempo` too (1 changes nothing). Errors
  // as TimeWarp::Uniform and ApplyTimeWarp do.
  Status AddTempo(double tempo);
  bool IsIdentity() const { return warps_.empty(); }

  const Skeleton& skeleton() const { return clip_.skeleton(); }
  double frame_time_s() const { return clip_.frame_time_s(); }
  int num_frames() const;

  // Frame k's local rotations (num_joints) and translations
  // (num_translated_joints, slot order), 0 <= k < num_frames(). Valid until
  // two more frames are read.
  const Eigen::Quaterniond* rotations(int k);
  const Eigen::Vector3d* translations(int k);

 private:
  struct Pose {
    int frame = -1;
    std::int64_t used = 0;  // when last read, for evicting the oldest
    std::vector<Eigen::Quaterniond> rotations;
    std::vector<Eigen::Vector3d> translations;
  };
  struct Warp {
    TimeWarp warp;
    WarpTiming timing;
    std::array<Pose, 4> poses;  // the frames read last
  };

  struct FrameView {
    const Eigen::Quaterniond* rotations = nullptr;
    const Eigen::Vector3d* translations = nullptr;
  };
  // Frame k of the clip through the first `level` warps (0: the clip
  // itself, read in place).
  FrameView Frame(int level, int k);
  int FramesAt(int level) const;

  const Clip& clip_;
  std::vector<Warp> warps_;
  std::int64_t reads_ = 0;
};

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_WARPED_REFERENCE_H_
