#include "engine/model/feature_attribution.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/features/features.h"
#include "engine/model/bundle.h"
#include "engine/model/clip_analysis.h"
#include "engine/motion/bvh.h"
#include "engine/motion/resample.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

std::string Bandai(const std::string& name) {
  return testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_" + name + ".bvh";
}

ClipFeatures FeaturesOf(const Clip& clip) {
  Result<ClipFeatures> features = ExtractClipFeatures(clip, {});
  EXPECT_TRUE(features.ok()) << features.status().ToString();
  return std::move(features).value();
}

ClipFeatures FeaturesOf(const std::string& path) {
  Result<Clip> clip = LoadBvhClip(path);
  EXPECT_TRUE(clip.ok()) << clip.status().ToString();
  return FeaturesOf(*clip);
}

// The committed model (the cue ridge predictor) and its clusters' models
// under the other predictors and fit targets.
class FeatureAttributionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    CIRCUMPLEX_REQUIRE_DATA();
    Result<std::shared_ptr<const Model>> loaded =
        LoadBundle(testing::SourceDir() + "/models/default.bundle");
    ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
    model_ = *loaded;
    ASSERT_EQ(model_->options.predictor, Predictor::kCueRidge);
  }
  Model WithPredictor(Predictor predictor, FitTarget fit) const {
    Model m = *model_;
    m.options.predictor = predictor;
    m.options.fit_target = fit;
    return m;
  }
  std::shared_ptr<const Model> model_;
};

TEST(FeatureAttributionValidity, RefusesBadInputAndNamesTinyPushes) {
  // Directions: too short to have one, and the nearest word of one.
  EXPECT_EQ(DescribePush({0.0, 0.0}), "none");
  EXPECT_EQ(DescribePush({0.006, -0.006}), "none");
  EXPECT_EQ(DescribePush({0.0, 0.02}), NearestWord({0.0, 1.0})->name);
  EXPECT_EQ(DescribePush({-0.3, -0.15}), NearestWord({-1.0, -0.5})->name);
  EXPECT_EQ(DescribePush({std::nan(""), 0.5}), "none");

  CIRCUMPLEX_REQUIRE_DATA();
  Result<std::shared_ptr<const Model>> model =
      LoadBundle(testing::SourceDir() + "/models/default.bundle");
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  ClipFeatures none;
  none.windows.values.resize(0, kNumDerivedFeatures);
  const Status no_windows = FeatureProbe::Create(**model, none).status();
  EXPECT_EQ(no_windows.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(no_windows.message().find("0 windows"), std::string::npos) << no_windows.message();
  ClipFeatures narrow;
  narrow.windows.values = Eigen::MatrixXd::Zero(3, 10);
  narrow.windows.center_frames = {17, 18, 19};
  EXPECT_EQ(FeatureProbe::Create(**model, narrow).status().code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(AttributeClip(**model, narrow).ok());

  const ClipFeatures features = FeaturesOf(Bandai("walk_normal_001"));
  // The cluster predictors need a pose per window.
  Model rbf = **model;
  rbf.options.predictor = Predictor::kRbf;
  ClipFeatures no_poses = features;
  no_poses.window_poses.pop_back();
  const Status missing = FeatureProbe::Create(rbf, no_poses).status();
  EXPECT_EQ(missing.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(missing.message().find("poses"), std::string::npos) << missing.message();

  Result<FeatureProbe> probe = FeatureProbe::Create(**model, features);
  ASSERT_TRUE(probe.ok()) << probe.status().ToString();
  EXPECT_FALSE(probe->Push(-1, 0.1).ok());
  EXPECT_FALSE(probe->Push(kNumDerivedFeatures, 0.1).ok());
  EXPECT_NE(probe->Push(kNumDerivedFeatures, 0.1).status().message().find("column 121"),
            std::string::npos);
  EXPECT_FALSE(probe->Push(0, std::nan("")).ok());
  EXPECT_FALSE(probe->Estimate({FeatureEdit::Set(3, INFINITY)}).ok());
  const Status few = AttributeClip(**model, features, 0).status();
  EXPECT_EQ(few.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(few.message().find("max_features"), std::string::npos) << few.message();
}

// Unedited, the probe is the analysis: the same point, for every predictor
// and fit target, and a zero edit changes nothing.
TEST_F(FeatureAttributionTest, UneditedItIsTheAnalysedPoint) {
  const ClipFeatures features = FeaturesOf(Bandai("run_happy_001"));
  const struct {
    Predictor predictor;
    FitTarget fit;
  } cases[] = {{Predictor::kCueRidge, FitTarget::kClipMeans},
               {Predictor::kRbf, FitTarget::kClipMeans},
               {Predictor::kExemplars, FitTarget::kClipMeans},
               {Predictor::kRbf, FitTarget::kWindows}};
  for (const auto& c : cases) {
    const Model m = WithPredictor(c.predictor, c.fit);
    const ClipPrediction prediction = PredictClip(m, features).value();
    Result<FeatureProbe> probe = FeatureProbe::Create(m, features);
    ASSERT_TRUE(probe.ok()) << probe.status().ToString();
    EXPECT_EQ(probe->point().valence, prediction.point.valence) << static_cast<int>(c.predictor);
    EXPECT_EQ(probe->point().arousal, prediction.point.arousal) << static_cast<int>(c.predictor);
    ASSERT_FALSE(probe->read_features().empty());
    for (size_t i = 1; i < probe->read_features().size(); ++i) {
      EXPECT_LT(probe->read_features()[i - 1], probe->read_features()[i]);
    }
    const int f = probe->read_features().front();
    Result<AffectPoint> zero = probe->Push(f, 0.0);
    ASSERT_TRUE(zero.ok());
    EXPECT_EQ(zero->valence, 0.0);
    EXPECT_EQ(zero->arousal, 0.0);
  }
  // The cue ridge reads its cues; the cluster predictors their selections.
  Result<FeatureProbe> cue = FeatureProbe::Create(*model_, features);
  ASSERT_TRUE(cue.ok());
  EXPECT_EQ(cue->read_features(), model_->cue_ridge.columns);
  const Model rbf = WithPredictor(Predictor::kRbf, FitTarget::kClipMeans);
  Result<FeatureProbe> selected = FeatureProbe::Create(rbf, features);
  ASSERT_TRUE(selected.ok());
  const ClipPrediction prediction = PredictClip(rbf, features).value();
  for (size_t c = 0; c < prediction.occupancy.size(); ++c) {
    if (prediction.occupancy[c] == 0) continue;
    for (const int f : rbf.ModelForCluster(static_cast<int>(c)).selection.selected) {
      EXPECT_NE(std::find(selected->read_features().begin(), selected->read_features().end(), f),
                selected->read_features().end())
          << "cluster " << c << " reads " << rbf.feature_names[f];
    }
  }
}

// Each cue the model weighs towards arousal pushes arousal up when the clip
// has more of it, and down when it has less; valence likewise. A feature
// the model does not read pushes nothing.
TEST_F(FeatureAttributionTest, APushFollowsTheModelsOwnWeights) {
  const ClipFeatures features = FeaturesOf(Bandai("walk_normal_001"));
  Result<FeatureProbe> probe = FeatureProbe::Create(*model_, features);
  ASSERT_TRUE(probe.ok()) << probe.status().ToString();
  ASSERT_LT(Radius(probe->point()), 0.7);  // away from the soft clamp
  const CueRidge& ridge = model_->cue_ridge;
  int checked = 0;
  for (size_t i = 0; i < ridge.columns.size(); ++i) {
    const int f = ridge.columns[i];
    for (const int axis : {0, 1}) {
      const double w = ridge.weights(static_cast<Eigen::Index>(i), axis);
      if (std::abs(w) < 1e-3) continue;
      Result<AffectPoint> up = probe->Push(f, 0.05);
      Result<AffectPoint> down = probe->Push(f, -0.05);
      ASSERT_TRUE(up.ok() && down.ok());
      const double up_axis = axis == 0 ? up->valence : up->arousal;
      const double down_axis = axis == 0 ? down->valence : down->arousal;
      EXPECT_GT(up_axis * w, 0.0) << model_->feature_names[f] << " axis " << axis;
      EXPECT_LT(down_axis * w, 0.0) << model_->feature_names[f] << " axis " << axis;
      ++checked;
    }
  }
  EXPECT_GT(checked, 10);
  const int unread = FindFeature("jerk.max");
  ASSERT_GE(unread, 0);
  ASSERT_EQ(std::find(ridge.columns.begin(), ridge.columns.end(), unread), ridge.columns.end());
  Result<AffectPoint> none = probe->Push(unread, 0.3);
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(Radius(*none), 0.0);
  EXPECT_EQ(DescribePush(*none), "none");
}

// Which features put an energetic and a tired walk where they are: sorted,
// finite, deterministic, the contributions of every read feature adding up
// to the point's distance from the training mean's point, and the
// energetic walk's movement cues pushing arousal up where the tired walk's
// push it down.
TEST_F(FeatureAttributionTest, AttributionsExplainAnEnergeticAndATiredWalk) {
  const ClipFeatures active = FeaturesOf(Bandai("walk_active_001"));
  const ClipFeatures tired = FeaturesOf(Bandai("walk_tired_001"));
  const Eigen::VectorXd training_mean = TrainingMean(*model_);
  ASSERT_EQ(training_mean.size(), kNumDerivedFeatures);
  for (int f = 0; f < kNumDerivedFeatures; ++f) {
    EXPECT_GE(training_mean[f], 0.0);
    EXPECT_LE(training_mean[f], 1.0);
  }
  AffectPoint reference[2];
  double kinematic_arousal[2] = {0.0, 0.0};
  int slot = 0;
  for (const ClipFeatures* features : {&active, &tired}) {
    const ClipPrediction prediction = PredictClip(*model_, *features).value();
    Result<ClipAttribution> top = AttributeClip(*model_, *features);
    Result<ClipAttribution> all = AttributeClip(*model_, *features, kNumDerivedFeatures);
    Result<ClipAttribution> again = AttributeClip(*model_, *features);
    ASSERT_TRUE(top.ok() && all.ok() && again.ok()) << top.status().ToString();
    EXPECT_EQ(top->point.valence, prediction.point.valence);
    EXPECT_EQ(top->point.arousal, prediction.point.arousal);
    EXPECT_EQ(top->features_read, static_cast<int>(model_->cue_ridge.columns.size()));
    ASSERT_EQ(top->features.size(), static_cast<size_t>(kDefaultAttributions));
    ASSERT_EQ(all->features.size(), static_cast<size_t>(top->features_read));
    ASSERT_EQ(again->features.size(), top->features.size());
    for (size_t i = 0; i < top->features.size(); ++i) {
      const FeatureAttribution& a = top->features[i];
      // Deterministic, and the top 8 are the first 8 of all.
      EXPECT_EQ(a.feature, again->features[i].feature);
      EXPECT_EQ(a.contribution.valence, again->features[i].contribution.valence);
      EXPECT_EQ(a.contribution.arousal, again->features[i].contribution.arousal);
      EXPECT_EQ(a.feature, all->features[i].feature);
      if (i > 0) {
        EXPECT_GE(Radius(top->features[i - 1].contribution), Radius(a.contribution));
      }
      EXPECT_TRUE(std::isfinite(a.contribution.valence) && std::isfinite(a.contribution.arousal));
      EXPECT_EQ(a.towards, DescribePush(a.contribution));
      EXPECT_EQ(a.training_mean, training_mean[a.feature]);
    }
    // The linear cue ridge, away from its soft clamp: the contributions add
    // up to the point minus the training mean's point.
    AffectPoint sum;
    bool linear = Radius(all->point) < 0.8 && Radius(all->reference) < 0.8;
    for (const FeatureAttribution& a : all->features) {
      sum.valence += a.contribution.valence;
      sum.arousal += a.contribution.arousal;
      linear = linear && Radius({all->point.valence - a.contribution.valence,
                                 all->point.arousal - a.contribution.arousal}) < 0.8;
      if (IsKinematicFeature(a.feature)) kinematic_arousal[slot] += a.contribution.arousal;
    }
    ASSERT_TRUE(linear) << "a point near the rim: pick clips the soft clamp leaves alone";
    EXPECT_NEAR(sum.valence, all->point.valence - all->reference.valence, 1e-9);
    EXPECT_NEAR(sum.arousal, all->point.arousal - all->reference.arousal, 1e-9);
    reference[slot++] = all->reference;
  }
  // Every input of the cue ridge at the training mean: one point for both.
  EXPECT_EQ(reference[0].valence, reference[1].valence);
  EXPECT_EQ(reference[0].arousal, reference[1].arousal);
  // Speeds and distances: faster than the training data's mean for the
  // active walk, slower for the tired one.
  EXPECT_GT(kinematic_arousal[0], 0.0);
  EXPECT_LT(kinematic_arousal[1], kinematic_arousal[0]);
}

// The same walk played twice as fast: its speed cues move further past the
// training mean and their arousal contribution grows.
TEST_F(FeatureAttributionTest, PlayingFasterRaisesTheSpeedContribution) {
  Result<Clip> clip = LoadBvhClip(Bandai("walk_normal_001"));
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  // Every other frame at the original rate: the motion in half the time.
  Result<Clip> fast = ResampleClip(*clip, clip->frame_rate_hz() / 2.0);
  ASSERT_TRUE(fast.ok()) << fast.status().ToString();
  Result<Clip> doubled = Clip::Create(fast->skeleton(), clip->frame_time_s(), fast->num_frames(),
                                      fast->local_rotations(), fast->translations());
  ASSERT_TRUE(doubled.ok()) << doubled.status().ToString();
  const int speed = FindFeature("pelvis_speed.mean");
  auto find = [speed](const ClipAttribution& a) {
    for (const FeatureAttribution& f : a.features) {
      if (f.feature == speed) return f;
    }
    ADD_FAILURE() << "pelvis_speed.mean not attributed";
    return FeatureAttribution{};
  };
  Result<ClipAttribution> normal = AttributeClip(*model_, FeaturesOf(*clip), kNumDerivedFeatures);
  Result<ClipAttribution> faster =
      AttributeClip(*model_, FeaturesOf(*doubled), kNumDerivedFeatures);
  ASSERT_TRUE(normal.ok() && faster.ok());
  const FeatureAttribution slow_speed = find(*normal), fast_speed = find(*faster);
  EXPECT_GT(fast_speed.value, slow_speed.value);
  EXPECT_GT(fast_speed.contribution.arousal, slow_speed.contribution.arousal);
  EXPECT_GT(faster->point.arousal, normal->point.arousal);
}

}  // namespace
}  // namespace circumplex
