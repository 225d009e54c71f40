#include "engine/model/clip_analysis.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "engine/model/bundle.h"
#include "engine/model/feature_attribution.h"
#include "engine/motion/bvh.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

Result<ClipFeatures> Extract(const Clip& clip, const PoseClusters* assign) {
  ClipExtractionOptions options;
  options.assign_clusters = assign;
  return ExtractClipFeatures(clip, options);
}

void ExpectSamePrediction(const ClipPrediction& a, const ClipPrediction& b) {
  EXPECT_EQ(a.point.valence, b.point.valence);
  EXPECT_EQ(a.point.arousal, b.point.arousal);
  EXPECT_EQ(a.occupancy, b.occupancy);
  ASSERT_EQ(a.windows.size(), b.windows.size());
  for (size_t w = 0; w < a.windows.size(); ++w) {
    EXPECT_EQ(a.windows[w].cluster, b.windows[w].cluster) << "window " << w;
    EXPECT_EQ(a.windows[w].point.valence, b.windows[w].point.valence) << "window " << w;
    EXPECT_EQ(a.windows[w].point.arousal, b.windows[w].point.arousal) << "window " << w;
  }
}

// Clusters assigned while the features are made keep a cluster per window
// instead of a pose, and every prediction is what the poses would give, to
// the bit, for each predictor (the CMU sample: 120 Hz, resampled).
TEST(ClipAnalysis, ClustersAssignedDuringExtractionPredictAsThePosesDo) {
  Result<std::shared_ptr<const Model>> loaded =
      LoadBundle(testing::SourceDir() + "/models/default.bundle");
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  Result<Clip> clip = LoadBvhClip(testing::SourceDir() + "/samples/131_01.bvh");
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();

  const Result<ClipFeatures> posed = Extract(*clip, nullptr);
  ASSERT_TRUE(posed.ok()) << posed.status().ToString();
  const Result<ClipFeatures> assigned = Extract(*clip, &(*loaded)->clusters);
  ASSERT_TRUE(assigned.ok()) << assigned.status().ToString();
  const int windows = posed->windows.num_windows();
  ASSERT_GT(windows, 100);
  EXPECT_EQ(posed->assigned_by, nullptr);
  EXPECT_TRUE(posed->window_clusters.empty());
  EXPECT_EQ(assigned->assigned_by, &(*loaded)->clusters);
  EXPECT_TRUE(assigned->window_poses.empty()) << "the poses are not kept";
  ASSERT_EQ(assigned->window_clusters.size(), static_cast<size_t>(windows));
  EXPECT_TRUE(assigned->windows.values == posed->windows.values);
  for (int w = 0; w < windows; ++w) {
    ASSERT_EQ(assigned->window_clusters[w],
              AssignCluster((*loaded)->clusters, posed->window_poses[w]))
        << "window " << w;
    ASSERT_EQ(assigned->ClusterOf((*loaded)->clusters, w),
              posed->ClusterOf((*loaded)->clusters, w));
  }

  for (const Predictor predictor : {Predictor::kCueRidge, Predictor::kRbf, Predictor::kExemplars}) {
    SCOPED_TRACE(static_cast<int>(predictor));
    Model model = **loaded;
    model.options.predictor = predictor;
    // The copy's clusters are other clusters: its features must be its own.
    const Result<ClipFeatures> own = Extract(*clip, &model.clusters);
    ASSERT_TRUE(own.ok());
    ExpectSamePrediction(PredictClip(model, *own), PredictClip(model, *posed));
    Result<FeatureProbe> from_clusters = FeatureProbe::Create(model, *own);
    ASSERT_TRUE(from_clusters.ok()) << from_clusters.status().ToString();
    Result<FeatureProbe> from_poses = FeatureProbe::Create(model, *posed);
    ASSERT_TRUE(from_poses.ok()) << from_poses.status().ToString();
    EXPECT_EQ(from_clusters->point().valence, from_poses->point().valence);
    EXPECT_EQ(from_clusters->point().arousal, from_poses->point().arousal);
    EXPECT_EQ(from_clusters->read_features(), from_poses->read_features());
  }
}

// Clusters assigned by another model's clusters are not taken for this
// one's: without poses to assign again, the probe refuses the features.
TEST(ClipAnalysis, AProbeRefusesClustersAnotherModelAssigned) {
  Result<std::shared_ptr<const Model>> loaded =
      LoadBundle(testing::SourceDir() + "/models/default.bundle");
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  Result<Clip> clip = LoadBvhClip(testing::SourceDir() + "/samples/131_01.bvh");
  ASSERT_TRUE(clip.ok());
  Model other = **loaded;
  other.options.predictor = Predictor::kRbf;
  const Result<ClipFeatures> assigned = Extract(*clip, &(*loaded)->clusters);
  ASSERT_TRUE(assigned.ok());
  const Result<FeatureProbe> probe = FeatureProbe::Create(other, *assigned);
  ASSERT_FALSE(probe.ok());
  EXPECT_NE(probe.status().message().find("0 poses for"), std::string::npos)
      << probe.status().message();
}

}  // namespace
}  // namespace circumplex
