// A BVH file taken through the analysis pipeline's first steps (load, map,
// measure, resample to 30 Hz, window features), for the feature tests.
#ifndef CIRCUMPLEX_TESTS_ENGINE_FEATURES_ANALYSED_FILE_H_
#define CIRCUMPLEX_TESTS_ENGINE_FEATURES_ANALYSED_FILE_H_

#include <string>
#include <utility>
#include <vector>

#include "engine/features/body_track.h"
#include "engine/features/features.h"
#include "engine/motion/bvh.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/humanoid.h"
#include "engine/motion/resample.h"

namespace circumplex::testing {

struct AnalysedFile {
  Clip clip_30hz;
  HumanoidMap map;
  BodyMetrics body;
  WindowFeatures features;
};

inline Result<AnalysedFile> AnalyseFile(const std::string& path) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(Clip clip, LoadBvhClip(path));
  CIRCUMPLEX_ASSIGN_OR_RETURN(HumanoidMap map, MapHumanoid(clip.skeleton()));
  const std::vector<Eigen::Vector3d> world = WorldPositions(clip);
  CIRCUMPLEX_ASSIGN_OR_RETURN(BodyMetrics body,
                              MeasureBody(clip, map, Span<const Eigen::Vector3d>(world)));
  CIRCUMPLEX_ASSIGN_OR_RETURN(Clip clip_30hz, ResampleClip(clip, kAnalysisRateHz));
  CIRCUMPLEX_ASSIGN_OR_RETURN(WindowFeatures features, ComputeWindowFeatures(clip_30hz, map, body));
  return AnalysedFile{std::move(clip_30hz), map, body, std::move(features)};
}

// The 30 Hz body track of a BVH file, as AnalyseFile measures it.
inline Result<BodyTrack> TrackOfFile(const std::string& path) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(AnalysedFile analysed, AnalyseFile(path));
  return BuildBodyTrack(analysed.clip_30hz, analysed.map, analysed.body);
}

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_ENGINE_FEATURES_ANALYSED_FILE_H_
