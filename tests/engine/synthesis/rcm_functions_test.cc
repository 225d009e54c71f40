#include "engine/synthesis/rcm_functions.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/features/features.h"
#include "engine/model/bundle.h"
#include "tests/engine/model/tiny_model.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

std::vector<AffectPoint> FiveCentres() {
  return {{0.0, 0.0}, {0.9, 0.1}, {-0.8, -0.4}, {-0.2, 0.95}, {0.1, -0.9}};
}

TEST(RcmInterpolantTest, PassesThroughEveryCentre) {
  const std::vector<AffectPoint> centres = FiveCentres();
  Eigen::MatrixXd values(5, 2);
  values << 0.5, 0.1,  //
      0.9, 0.2,        //
      0.1, 0.7,        //
      0.6, 0.3,        //
      0.2, 0.9;
  const Result<RcmInterpolant> f = RcmInterpolant::Fit(centres, values);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_EQ(f->num_outputs(), 2);
  for (int k = 0; k < 5; ++k) {
    const Eigen::VectorXd v = f->Evaluate(centres[k]);
    EXPECT_NEAR(v[0], values(k, 0), 1e-12);
    EXPECT_NEAR(v[1], values(k, 1), 1e-12);
  }
}

TEST(RcmInterpolantTest, SigmaIsTheMeanPairwiseDistance) {
  const std::vector<AffectPoint> centres = {{0, 0}, {1, 0}, {0, 1}};
  const Result<RcmInterpolant> f = RcmInterpolant::Fit(centres, Eigen::MatrixXd::Zero(3, 1));
  ASSERT_TRUE(f.ok());
  EXPECT_NEAR(f->sigma(), (1.0 + 1.0 + std::sqrt(2.0)) / 3.0, 1e-15);
}

// With the side conditions, data that is linear in e is reproduced exactly
// everywhere (the lambdas vanish), not only at the centres.
TEST(RcmInterpolantTest, ReproducesLinearDataEverywhere) {
  const std::vector<AffectPoint> centres = FiveCentres();
  Eigen::MatrixXd values(5, 1);
  for (int k = 0; k < 5; ++k)
    values(k, 0) = 0.3 + 0.2 * centres[k].valence - 0.1 * centres[k].arousal;
  const Result<RcmInterpolant> f = RcmInterpolant::Fit(centres, values);
  ASSERT_TRUE(f.ok());
  for (const AffectPoint& e : {AffectPoint{0.5, 0.5}, AffectPoint{-0.7, 0.2}, AffectPoint{0, -1}}) {
    EXPECT_NEAR(f->Evaluate(e)[0], 0.3 + 0.2 * e.valence - 0.1 * e.arousal, 1e-12);
  }
}

TEST(RcmInterpolantTest, MergesCoincidentCentres) {
  const std::vector<AffectPoint> centres = {{0, 0}, {0.5, 0.5}, {0.5, 0.5}, {-0.5, 0.2}};
  Eigen::MatrixXd values(4, 1);
  values << 0.1, 0.4, 0.6, 0.9;
  const Result<RcmInterpolant> f = RcmInterpolant::Fit(centres, values);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_EQ(f->num_centres(), 3);
  EXPECT_NEAR(f->Evaluate({0.5, 0.5})[0], 0.5, 1e-12);  // the two values' mean
}

TEST(RcmInterpolantTest, FewOrCollinearCentresDropTheLinearTerms) {
  // Collinear: still exact at the centres.
  const std::vector<AffectPoint> line = {{-1, 0}, {0, 0}, {1, 0}};
  Eigen::MatrixXd values(3, 1);
  values << 0.2, 0.7, 0.4;
  const Result<RcmInterpolant> f = RcmInterpolant::Fit(line, values);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(f->Evaluate(line[k])[0], values(k, 0), 1e-12);
  // One centre: a constant.
  const Result<RcmInterpolant> one =
      RcmInterpolant::Fit({{0.3, 0.3}}, Eigen::MatrixXd::Constant(1, 1, 0.8));
  ASSERT_TRUE(one.ok());
  EXPECT_DOUBLE_EQ(one->Evaluate({-0.9, 0.1})[0], 0.8);
}

TEST(RcmInterpolantTest, RefusesBadInput) {
  EXPECT_FALSE(RcmInterpolant::Fit({}, Eigen::MatrixXd()).ok());
  EXPECT_FALSE(RcmInterpolant::Fit({{0, 0}, {1, 0}}, Eigen::MatrixXd::Zero(3, 1)).ok());
  Eigen::MatrixXd nan = Eigen::MatrixXd::Zero(2, 1);
  nan(1, 0) = std::nan("");
  EXPECT_FALSE(RcmInterpolant::Fit({{0, 0}, {1, 0}}, nan).ok());
}

// The tiny model: cluster 0 has its own analysis model, cluster 1 defers to
// the global one; every emotion has windows in cluster 0.
Model TinyModelWithCentres() {
  Model model = testing::TinyModel();
  const int clusters = model.clusters.num_clusters();
  model.emotions.clear();
  const AffectPoint points[4] = {{0, 0}, {0.99, 0.14}, {-0.89, -0.46}, {-0.16, 0.99}};
  for (int e = 0; e < 4; ++e) {
    EmotionCentre c;
    c.label = "e" + std::to_string(e);
    c.point = points[e];
    c.num_clips = 3;
    c.mean_raw_features = Eigen::VectorXd::Constant(kNumDerivedFeatures, 0.1 * e);
    c.mean_normalized_features = Eigen::VectorXd::Constant(kNumDerivedFeatures, 0.1 * e);
    c.cluster_mean_normalized = Eigen::MatrixXd::Constant(clusters, kNumDerivedFeatures, 0.2 * e);
    c.cluster_windows.assign(clusters, kMinCentreWindows);
    model.emotions.push_back(c);
  }
  return model;
}

TEST(RcmFunctionsTest, ClustersOwnOrGlobalFunctions) {
  const Model model = TinyModelWithCentres();
  ASSERT_TRUE(model.cluster_models[1].uses_global);
  const Result<RcmFunctions> rcm = RcmFunctions::Fit(model);
  ASSERT_TRUE(rcm.ok()) << rcm.status().ToString();
  EXPECT_FALSE(rcm->UsesGlobal(0));
  EXPECT_TRUE(rcm->UsesGlobal(1));
  for (int e = 0; e < 4; ++e) {
    EXPECT_NEAR(rcm->Evaluate(0, model.emotions[e].point)[7], 0.2 * e, 1e-12);  // cluster means
    EXPECT_NEAR(rcm->Evaluate(1, model.emotions[e].point)[7], 0.1 * e, 1e-12);  // global means
  }
}

TEST(RcmFunctionsTest, ShiftIsExactlyZeroForEqualPoints) {
  const Result<RcmFunctions> rcm = RcmFunctions::Fit(TinyModelWithCentres());
  ASSERT_TRUE(rcm.ok());
  const Eigen::VectorXd zero = rcm->Shift(0, {0.31, -0.42}, {0.31, -0.42});
  EXPECT_EQ(zero.size(), kNumDerivedFeatures);
  EXPECT_TRUE((zero.array() == 0.0).all());
  const Eigen::VectorXd happy = rcm->Shift(0, {0, 0}, {0.99, 0.14});
  EXPECT_NEAR(happy[0], 0.2, 1e-12);
}

// A cluster whose emotions have too few windows there uses the global
// function rather than a surface through noise.
TEST(RcmFunctionsTest, SparseClusterFallsBackToGlobal) {
  Model model = TinyModelWithCentres();
  for (int e = 1; e < 4; ++e) model.emotions[e].cluster_windows[0] = kMinCentreWindows - 1;
  const Result<RcmFunctions> rcm = RcmFunctions::Fit(model);
  ASSERT_TRUE(rcm.ok());
  EXPECT_TRUE(rcm->UsesGlobal(0));
}

// On the committed model: every usable centre's cluster mean is hit.
TEST(RcmFunctionsTest, DefaultModelInterpolatesItsCentres) {
  const Result<std::shared_ptr<const Model>> loaded =
      LoadBundle(testing::SourceDir() + "/models/default.bundle");
  if (!loaded.ok()) GTEST_SKIP() << "no models/default.bundle: " << loaded.status().ToString();
  const Model& model = **loaded;
  const Result<RcmFunctions> rcm = RcmFunctions::Fit(model);
  ASSERT_TRUE(rcm.ok()) << rcm.status().ToString();
  for (int c = 0; c < rcm->num_clusters(); ++c) {
    for (const EmotionCentre& e : model.emotions) {
      const Eigen::VectorXd v = rcm->Evaluate(c, e.point);
      const Eigen::VectorXd expected =
          rcm->UsesGlobal(c) ? e.mean_normalized_features
                             : Eigen::VectorXd(e.cluster_mean_normalized.row(c).transpose());
      if (!rcm->UsesGlobal(c) && e.cluster_windows[c] < kMinCentreWindows) continue;
      EXPECT_LT((v - expected).cwiseAbs().maxCoeff(), 1e-9) << "cluster " << c << " " << e.label;
    }
  }
}

}  // namespace
}  // namespace circumplex
