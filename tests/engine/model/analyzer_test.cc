#include "engine/model/analyzer.h"

#include <cmath>
#include <filesystem>
#include <memory>
#include <numeric>
#include <string>

#include <gtest/gtest.h>

#include "engine/model/trainer.h"
#include "engine/motion/bvh.h"
#include "engine/motion/resample.h"
#include "tests/engine/model/tiny_model.h"
#include "tests/support/rescaled_clip.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::Rescaled;

Clip LoadOrDie(const std::string& path) {
  auto clip = LoadBvhClip(path);
  EXPECT_TRUE(clip.ok()) << clip.status().ToString();
  return std::move(clip).value();
}

// Checks that hold for every report.
void ExpectSane(const AnalysisReport& r, const Model& model) {
  EXPECT_LE(Radius(r.point), 1.0 + 1e-12);
  EXPECT_EQ(r.quadrant, QuadrantOf(r.point));
  EXPECT_EQ(r.nearest_word, DescribeAffect(r.point));
  // One timeline entry per window: a window at every 30 Hz frame that fits.
  const int expected_windows =
      r.analysed_frames >= kWindowFrames ? r.analysed_frames - kWindowFrames + 1 : 1;
  EXPECT_EQ(static_cast<int>(r.timeline.size()), expected_windows);
  ASSERT_EQ(r.cluster_occupancy.size(), static_cast<size_t>(model.clusters.num_clusters()));
  EXPECT_NEAR(std::accumulate(r.cluster_occupancy.begin(), r.cluster_occupancy.end(), 0.0), 1.0,
              1e-12);
  std::vector<int> counts(r.cluster_occupancy.size(), 0);
  double previous_s = -1.0;
  for (const WindowPrediction& w : r.timeline) {
    EXPECT_GT(w.time_s, previous_s);
    EXPECT_LE(w.time_s, r.duration_s + 1e-9);
    previous_s = w.time_s;
    EXPECT_LE(Radius(w.point), 1.0 + 1e-12);
    ASSERT_GE(w.cluster, 0);
    ASSERT_LT(w.cluster, model.clusters.num_clusters());
    ++counts[w.cluster];
  }
  for (size_t c = 0; c < counts.size(); ++c) {
    EXPECT_DOUBLE_EQ(r.cluster_occupancy[c], static_cast<double>(counts[c]) / r.timeline.size());
  }
}

TEST(AnalyzerValidity, RefusesBadOptionsAndClips) {
  const Model model = testing::TinyModel();
  AnalyzeOptions bad;
  bad.window_stride = 0;
  EXPECT_EQ(bad.Validate().message(), "AnalyzeOptions.window_stride must be in [1, 1000], got 0");
  AnalyzeOptions too_many;
  too_many.explain_features = kNumDerivedFeatures + 1;
  EXPECT_EQ(too_many.Validate().message(),
            "AnalyzeOptions.explain_features must be in [0, 121], got 122");
  // A skeleton that is not a humanoid.
  std::vector<JointDesc> joints(1);
  joints[0].name = "Box";
  joints[0].channels = {ChannelType::kXposition, ChannelType::kYposition, ChannelType::kZposition};
  auto box = Skeleton::Create(joints);
  ASSERT_TRUE(box.ok());
  auto clip = Clip::Create(*box, 1.0 / 30, 10,
                           std::vector<Eigen::Quaterniond>(10, Eigen::Quaterniond::Identity()),
                           std::vector<Eigen::Vector3d>(10, Eigen::Vector3d::Zero()));
  ASSERT_TRUE(clip.ok());
  auto r = AnalyzeClip(model, *clip, bad);
  EXPECT_FALSE(r.ok());
  r = AnalyzeClip(model, *clip);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("pelvis"), std::string::npos) << r.status().message();
}

// A model trained once, without evaluation (a few seconds).
class AnalyzerOnRealData : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!testing::HaveData()) return;
    auto manifest = LoadManifest(testing::DataDir() + "/bandai-namco-1/emotions.csv");
    ASSERT_TRUE(manifest.ok()) << manifest.status().ToString();
    TrainingOptions options;
    options.evaluate = false;
    auto model = TrainModel(*manifest, options);
    ASSERT_TRUE(model.ok()) << model.status().ToString();
    model_ = std::make_shared<const Model>(std::move(model).value());
  }
  static void TearDownTestSuite() { model_.reset(); }
  void SetUp() override {
    CIRCUMPLEX_REQUIRE_DATA();
    ASSERT_TRUE(model_ != nullptr);
  }
  static std::shared_ptr<const Model> model_;
};
std::shared_ptr<const Model> AnalyzerOnRealData::model_;

TEST_F(AnalyzerOnRealData, BandaiClipsLandNearTheirLabels) {
  // The walk group's first take of each emotion (training clips): with the
  // exemplar predictor each should sit in its labelled quadrant.
  const struct {
    const char* file;
    Quadrant quadrant;
  } cases[] = {
      {"dataset-1_walk_active_001.bvh", Quadrant::kIntensePleasant},
      {"dataset-1_walk_angry_001.bvh", Quadrant::kIntenseUnpleasant},
      {"dataset-1_walk_happy_001.bvh", Quadrant::kIntensePleasant},
      {"dataset-1_walk_not-confident_001.bvh", Quadrant::kMildUnpleasant},
      {"dataset-1_walk_proud_001.bvh", Quadrant::kIntensePleasant},
      {"dataset-1_walk_sad_001.bvh", Quadrant::kMildUnpleasant},
      {"dataset-1_walk_tired_001.bvh", Quadrant::kMildUnpleasant},
  };
  int hits = 0;
  for (const auto& c : cases) {
    const Clip clip = LoadOrDie(testing::DataDir() + "/bandai-namco-1/bvh/" + c.file);
    auto r = AnalyzeClip(*model_, clip);
    ASSERT_TRUE(r.ok()) << c.file << ": " << r.status().ToString();
    ExpectSane(*r, *model_);
    EXPECT_EQ(r->source_frames, clip.num_frames());
    EXPECT_EQ(r->analysed_frames, clip.num_frames());  // already 30 Hz
    EXPECT_EQ(r->body.unit_name, "cm");
    hits += r->quadrant == c.quadrant;
  }
  EXPECT_GE(hits, 6);
}

TEST_F(AnalyzerOnRealData, CmuClipsOfAnotherSkeletonRateAndUnit) {
  for (const std::string& path : testing::ListBvh("cmu-131")) {
    const Clip clip = LoadOrDie(path);
    auto r = AnalyzeClip(*model_, clip);
    ASSERT_TRUE(r.ok()) << path << ": " << r.status().ToString();
    ExpectSane(*r, *model_);
    EXPECT_NEAR(r->source_rate_hz, 120.0, 0.01);
    // 120 Hz resampled to 30 Hz: a quarter of the frames (plus the first).
    EXPECT_EQ(r->analysed_frames, (clip.num_frames() - 1) / 4 + 1) << path;
    EXPECT_NEAR(r->body.height_m, 1.75, 0.25) << path;
  }
}

TEST_F(AnalyzerOnRealData, ResultDoesNotDependOnUnitOrRate) {
  const Clip clip = LoadOrDie(testing::DataDir() + "/cmu-131/131_01.bvh");
  auto original = AnalyzeClip(*model_, clip);
  ASSERT_TRUE(original.ok()) << original.status().ToString();
  // The same motion in metres (CMU units are 0.0564 m).
  auto metres = AnalyzeClip(*model_, Rescaled(clip, 0.0564));
  ASSERT_TRUE(metres.ok()) << metres.status().ToString();
  EXPECT_EQ(metres->body.unit_name, "m");
  EXPECT_NEAR(metres->point.valence, original->point.valence, 1e-6);
  EXPECT_NEAR(metres->point.arousal, original->point.arousal, 1e-6);
  // The same motion resampled to 30 Hz beforehand.
  auto clip_30hz = ResampleClip(clip, 30.0);
  ASSERT_TRUE(clip_30hz.ok());
  auto resampled = AnalyzeClip(*model_, *clip_30hz);
  ASSERT_TRUE(resampled.ok());
  EXPECT_EQ(resampled->timeline.size(), original->timeline.size());
  EXPECT_NEAR(resampled->point.valence, original->point.valence, 1e-6);
  EXPECT_NEAR(resampled->point.arousal, original->point.arousal, 1e-6);
}

TEST_F(AnalyzerOnRealData, WindowStrideThinsTheTimeline) {
  const Clip clip = LoadOrDie(testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_bow_sad_001.bvh");
  AnalyzeOptions every_fifth;
  every_fifth.window_stride = 5;
  auto fine = AnalyzeClip(*model_, clip);
  auto coarse = AnalyzeClip(*model_, clip, every_fifth);
  ASSERT_TRUE(fine.ok() && coarse.ok());
  EXPECT_EQ(static_cast<int>(coarse->timeline.size()), (clip.num_frames() - kWindowFrames) / 5 + 1);
  EXPECT_DOUBLE_EQ(coarse->timeline[1].time_s - coarse->timeline[0].time_s, 5.0 / 30.0);
}

TEST_F(AnalyzerOnRealData, RepositorySample) {
  const std::string path = testing::SourceDir() + "/samples/131_01.bvh";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  const Clip clip = LoadOrDie(path);
  auto r = AnalyzeClip(*model_, clip);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ExpectSane(*r, *model_);
  EXPECT_FALSE(r->attribution) << "not asked for";

  // Asked for, the explanation comes from the same windows as the point
  // (no second extraction), for the cue ridge (which reads the clip mean
  // only) and for a predictor that reads every window's row.
  for (const Predictor predictor : {Predictor::kCueRidge, Predictor::kRbf}) {
    SCOPED_TRACE(static_cast<int>(predictor));
    Model model = *model_;
    model.options.predictor = predictor;
    AnalyzeOptions options;
    options.explain_features = 5;
    auto explained = AnalyzeClip(model, clip, options);
    ASSERT_TRUE(explained.ok()) << explained.status().ToString();
    ASSERT_TRUE(explained->attribution);
    EXPECT_EQ(explained->attribution->point.valence, explained->point.valence);
    EXPECT_EQ(explained->attribution->point.arousal, explained->point.arousal);
    EXPECT_EQ(explained->attribution->features.size(), 5u);
    const Result<ClipFeatures> features = ExtractClipFeatures(clip);
    ASSERT_TRUE(features.ok());
    const Result<ClipAttribution> separate = AttributeClip(model, *features, 5);
    ASSERT_TRUE(separate.ok()) << separate.status().ToString();
    ASSERT_EQ(separate->features.size(), 5u);
    for (size_t i = 0; i < separate->features.size(); ++i) {
      EXPECT_EQ(explained->attribution->features[i].feature, separate->features[i].feature);
      EXPECT_EQ(explained->attribution->features[i].contribution.valence,
                separate->features[i].contribution.valence);
    }
  }
}

}  // namespace
}  // namespace circumplex
