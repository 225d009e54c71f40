#include "engine/model/trainer.h"

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "engine/model/bundle.h"
#include "engine/model/evaluation.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

std::string SharedManifest() { return testing::DataDir() + "/bandai-namco-1/emotions.csv"; }

TEST(TrainerValidity, RefusesBadOptions) {
  auto error = [](auto edit) {
    TrainingOptions o;
    edit(&o);
    return o.Validate().message();
  };
  EXPECT_EQ(TrainingOptions{}.Validate().message(), "");
  EXPECT_EQ(error([](TrainingOptions* o) { o->window_stride = 0; }),
            "option window_stride must be in 1..1000");
  EXPECT_EQ(error([](TrainingOptions* o) { o->clustering.num_clusters = 0; }),
            "option clusters must be in 1..256");
  EXPECT_EQ(error([](TrainingOptions* o) { o->clustering.max_poses = 2; }),
            "option max_cluster_poses must be in clusters..20000");
  EXPECT_EQ(error([](TrainingOptions* o) { o->selection.effective_fraction = 1.5; }),
            "option selection fractions must be in [0, 1]");
  EXPECT_EQ(error([](TrainingOptions* o) { o->selection.min_features = 0; }),
            "option min_features must be in 1..121");
  EXPECT_EQ(error([](TrainingOptions* o) { o->pca.variance_fraction = 0; }),
            "option pca_variance must be in (0, 1]");
  EXPECT_EQ(error([](TrainingOptions* o) { o->regression.ridge = -1; }),
            "option ridge must be >= 0");
  EXPECT_EQ(error([](TrainingOptions* o) { o->exemplar_bandwidth_scale = -1; }),
            "option exemplar_bandwidth must be in [0, 100]");
  EXPECT_EQ(error([](TrainingOptions* o) { o->num_threads = -1; }), "option threads must be >= 0");

  TrainingSet empty;
  EXPECT_EQ(FitModel(empty, {}, TrainingOptions{}).status().message(), "no clips to fit");
  EXPECT_EQ(FitModel(empty, {3}, TrainingOptions{}).status().message(), "clip index out of range");
}

TEST(TrainerValidity, NamesTheClipThatFails) {
  const auto dir = std::filesystem::temp_directory_path() / "circumplex_trainer_test";
  std::filesystem::create_directories(dir);
  for (const char* f : {"a.bvh", "b.bvh", "c.bvh", "d.bvh"}) {
    std::ofstream(dir / f) << "HIERARCHY\nROOT Hips\n{\n";  // truncated
  }
  std::ofstream(dir / "m.csv") << "file,group,label,valence,arousal\n"
                                  "a.bvh,walk,happy,0.9,0.1\nb.bvh,walk,sad,-0.8,-0.4\n"
                                  "c.bvh,bow,happy,0.9,0.1\nd.bvh,bow,sad,-0.8,-0.4\n";
  auto manifest = LoadManifest((dir / "m.csv").string());
  ASSERT_TRUE(manifest.ok()) << manifest.status().ToString();
  auto set = ExtractTrainingSet(*manifest, TrainingOptions{});
  ASSERT_FALSE(set.ok());
  // The first clip in manifest order, whatever thread finished first.
  EXPECT_EQ(set.status().message().rfind((dir / "a.bvh").string() + ":", 0), 0u)
      << set.status().message();
  std::filesystem::remove_all(dir);
}

// Training on the shared manifest is the slow part (~10-30 s on two cores):
// it runs once, with the default options of the documented command, and
// every test below reads its result.
class SharedManifestTraining : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!testing::HaveData()) return;
    auto manifest = LoadManifest(SharedManifest());
    ASSERT_TRUE(manifest.ok()) << manifest.status().ToString();
    auto set = ExtractTrainingSet(*manifest, TrainingOptions{});
    ASSERT_TRUE(set.ok()) << set.status().ToString();
    set_ = std::make_unique<TrainingSet>(std::move(set).value());
    auto model = TrainModel(*set_, TrainingOptions{});
    ASSERT_TRUE(model.ok()) << model.status().ToString();
    model_ = std::make_unique<Model>(std::move(model).value());
    auto bytes = SerializeBundle(*model_);
    ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
    bytes_ = *bytes;
  }
  static void TearDownTestSuite() {
    set_.reset();
    model_.reset();
  }
  void SetUp() override {
    CIRCUMPLEX_REQUIRE_DATA();
    ASSERT_TRUE(model_ != nullptr);
  }

  static std::unique_ptr<TrainingSet> set_;
  static std::unique_ptr<Model> model_;
  static std::string bytes_;
};
std::unique_ptr<TrainingSet> SharedManifestTraining::set_;
std::unique_ptr<Model> SharedManifestTraining::model_;
std::string SharedManifestTraining::bytes_;

TEST_F(SharedManifestTraining, ModelDescribesTheManifest) {
  const Model& m = *model_;
  EXPECT_EQ(m.training_data.num_clips, 88);
  EXPECT_EQ(m.training_data.groups.size(), 10u);
  EXPECT_EQ(m.clusters.num_clusters(), 5);
  ASSERT_EQ(m.emotions.size(), 8u);
  for (const EmotionCentre& e : m.emotions) {
    EXPECT_EQ(e.num_clips, 11) << e.label;
    int windows = 0;
    for (const int n : e.cluster_windows) windows += n;
    EXPECT_GT(windows, 0) << e.label;
  }
  EXPECT_EQ(m.emotions[5].label, "proud");
  EXPECT_DOUBLE_EQ(m.emotions[5].point.valence, 0.693);
  int own_models = 0;
  for (const ClusterModel& c : m.cluster_models) {
    if (c.uses_global) continue;
    ++own_models;
    EXPECT_GE(c.training_clips, m.options.min_cluster_clips);
    EXPECT_GE(static_cast<int>(c.selection.selected.size()), m.options.selection.min_features);
    EXPECT_EQ(c.selection.rows.size(), 121u);
  }
  EXPECT_GE(own_models, 2);
  // The committed model must stay small.
  EXPECT_LT(bytes_.size(), size_t{512} << 10);
}

TEST_F(SharedManifestTraining, LeaveOneGroupOutBeatsTheBaseline) {
  ASSERT_TRUE(model_->evaluation.has_value());
  const Evaluation& ev = *model_->evaluation;
  EXPECT_EQ(ev.num_folds, 10);
  EXPECT_EQ(ev.clips.size(), 88u);
  EXPECT_EQ(ev.overall.num_clips, 88);
  // Measured with the default options (the cue ridge): quadrant 0.69,
  // arousal sign 0.84, mean distance 0.68 vs the baseline's 0.81. The cue
  // ridge's points sit near the centre (strong ridge), so its distances are
  // long; it was chosen on held-out data, not on these folds
  // (models/README.md). The floors leave a margin for legitimate changes to
  // features or maths; the baseline must be beaten.
  EXPECT_LT(ev.overall.mean_distance, ev.baseline_overall.mean_distance);
  EXPECT_LT(ev.overall.mean_distance, 0.9 * ev.baseline_overall.mean_distance);
  EXPECT_GE(ev.overall.quadrant_accuracy, 0.65);
  EXPECT_GE(ev.overall.arousal_sign_accuracy, 0.80);
  EXPECT_GT(ev.overall.quadrant_accuracy, ev.baseline_overall.quadrant_accuracy);
}

TEST_F(SharedManifestTraining, SameInputGivesIdenticalBytesWhateverTheThreads) {
  TrainingOptions one_thread;
  one_thread.num_threads = 1;
  one_thread.evaluate = false;
  auto manifest = LoadManifest(SharedManifest());
  ASSERT_TRUE(manifest.ok());
  auto set = ExtractTrainingSet(*manifest, one_thread);
  ASSERT_TRUE(set.ok());
  EXPECT_EQ(set->clips_hash, set_->clips_hash);
  auto a = TrainModel(*set, one_thread);
  TrainingOptions two_threads = one_thread;
  two_threads.num_threads = 2;
  auto b = TrainModel(*set_, two_threads);
  ASSERT_TRUE(a.ok() && b.ok());
  auto bytes_a = SerializeBundle(*a);
  auto bytes_b = SerializeBundle(*b);
  ASSERT_TRUE(bytes_a.ok() && bytes_b.ok());
  EXPECT_EQ(*bytes_a, *bytes_b);
  // Without evaluation the bundle differs from the evaluated one only there.
  Model evaluated_without = *model_;
  evaluated_without.evaluation.reset();
  EXPECT_EQ(*SerializeBundle(evaluated_without), *bytes_a);
}

TEST_F(SharedManifestTraining, MatchesTheCommittedDefaultBundle) {
  // models/default.bundle is made by the documented command:
  //   circumplex-offline train --manifest ../shared/data/bandai-namco-1/emotions.csv
  //   -o models/default.bundle
  // i.e. default options; retrain it when this fails after a deliberate change.
  const std::string path = testing::SourceDir() + "/models/default.bundle";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  auto committed = ReadBundleBytes(path);
  ASSERT_TRUE(committed.ok()) << committed.status().ToString();
  EXPECT_TRUE(*committed == bytes_)
      << "models/default.bundle differs from a fresh training (" << committed->size() << " vs "
      << bytes_.size() << " bytes): retrain it with the documented command";
}

}  // namespace
}  // namespace circumplex
