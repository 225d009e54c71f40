// Tests engine/model/normalization.cc: learned ranges, clamping of new
// input, constant features, and refusals.
#include "engine/model/normalization.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace circumplex {
namespace {

TEST(NormalizationValidity, RefusesBadInputAndRanges) {
  EXPECT_FALSE(FitNormalization(Eigen::MatrixXd(0, 3)).ok());
  EXPECT_FALSE(FitNormalization(Eigen::MatrixXd(3, 0)).ok());
  Eigen::MatrixXd nan = Eigen::MatrixXd::Zero(2, 2);
  nan(1, 1) = std::nan("");
  EXPECT_FALSE(FitNormalization(nan).ok());

  FeatureNormalization n;
  EXPECT_FALSE(n.Validate().ok()) << "empty";
  n.min = Eigen::Vector2d(0, 1);
  n.max = Eigen::Vector2d(1, 0);
  EXPECT_FALSE(n.Validate().ok()) << "min > max";
  n.max = Eigen::Vector3d(1, 2, 3);
  EXPECT_FALSE(n.Validate().ok()) << "size mismatch";
  n.max = Eigen::Vector2d(1, std::numeric_limits<double>::infinity());
  EXPECT_FALSE(n.Validate().ok()) << "infinite";
  n.max = Eigen::Vector2d(1, 1);
  EXPECT_TRUE(n.Validate().ok());
}

TEST(Normalization, MapsTrainingRangeOntoUnitIntervalAndClamps) {
  Eigen::MatrixXd train(3, 3);
  train << 1.0, -2.0, 5.0, 3.0, 0.0, 5.0, 2.0, 2.0, 5.0;
  auto fit = FitNormalization(train);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  EXPECT_TRUE(fit->Validate().ok());
  EXPECT_EQ(fit->num_features(), 3);
  EXPECT_EQ(fit->min, Eigen::Vector3d(1, -2, 5));
  EXPECT_EQ(fit->max, Eigen::Vector3d(3, 2, 5));

  const Eigen::MatrixXd t = fit->Apply(train);
  EXPECT_NEAR(t(0, 0), 0.0, 1e-15);
  EXPECT_NEAR(t(1, 0), 1.0, 1e-15);
  EXPECT_NEAR(t(2, 0), 0.5, 1e-15);
  EXPECT_NEAR(t(1, 1), 0.5, 1e-15);
  for (int r = 0; r < 3; ++r) EXPECT_EQ(t(r, 2), 0.5) << "constant feature maps to 0.5";

  // New input outside the training range clamps.
  const Eigen::VectorXd out = fit->ApplyRow(Eigen::Vector3d(10.0, -7.0, 100.0));
  EXPECT_EQ(out[0], 1.0);
  EXPECT_EQ(out[1], 0.0);
  EXPECT_EQ(out[2], 0.5);
  const Eigen::VectorXd in = fit->ApplyRow(Eigen::Vector3d(2.5, 1.0, 5.0));
  EXPECT_NEAR(in[0], 0.75, 1e-15);
  EXPECT_NEAR(in[1], 0.75, 1e-15);
  const Eigen::VectorXd bad = fit->ApplyRow(Eigen::Vector3d(std::nan(""), 1.0, 5.0));
  EXPECT_EQ(bad[0], 0.5) << "non-finite input stays in range";
}

TEST(Normalization, UnclampedSaysHowFarPastTheTrainingRangeAValueLies) {
  Eigen::MatrixXd train(2, 3);
  train << 1.0, -2.0, 5.0, 3.0, 2.0, 5.0;
  auto fit = FitNormalization(train);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  const Eigen::VectorXd past = fit->ApplyRowUnclamped(Eigen::Vector3d(10.0, -7.0, 100.0));
  EXPECT_NEAR(past[0], 4.5, 1e-15) << "(10 - 1) / 2";
  EXPECT_NEAR(past[1], -1.25, 1e-15) << "(-7 + 2) / 4";
  EXPECT_EQ(past[2], 0.5) << "a constant feature has no scale";
  // Inside the range it is ApplyRow's value exactly.
  const Eigen::Vector3d inside(2.5, 1.0, 5.0);
  EXPECT_EQ(fit->ApplyRowUnclamped(inside), fit->ApplyRow(inside));
  EXPECT_TRUE(std::isnan(fit->ApplyRowUnclamped(Eigen::Vector3d(std::nan(""), 0, 5))[0]))
      << "a non-finite input is not hidden";
}

}  // namespace
}  // namespace circumplex
