// Tests engine/model/rbf_regression.cc: exact interpolation with a tiny
// ridge, generalisation on a smooth function, sigma's definition and guard,
// the unit-disk clamp, and refusals.
#include "engine/model/rbf_regression.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace circumplex {
namespace {

Eigen::MatrixXd UniformRows(int n, int d, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::MatrixXd m(n, d);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < d; ++j) m(i, j) = u(rng);
  }
  return m;
}

// A smooth map from [0,1]^2 into the disk, not linear.
Eigen::Vector2d Smooth(const Eigen::VectorXd& f) {
  return Eigen::Vector2d(0.6 * std::sin(3.0 * f[0]) - 0.3 * f[1],
                         0.5 * std::cos(2.5 * f[1]) * f[0] - 0.2);
}

TEST(RbfValidity, RefusesBadInput) {
  const Eigen::MatrixXd f = UniformRows(5, 2, 1);
  const Eigen::MatrixXd y = Eigen::MatrixXd::Zero(5, 2);
  EXPECT_FALSE(FitRbfRegression(Eigen::MatrixXd(0, 2), Eigen::MatrixXd(0, 2), f).ok());
  EXPECT_FALSE(FitRbfRegression(f, Eigen::MatrixXd::Zero(4, 2), f).ok()) << "row count";
  EXPECT_FALSE(FitRbfRegression(f, Eigen::MatrixXd::Zero(5, 3), f).ok()) << "3 outputs";
  EXPECT_FALSE(FitRbfRegression(f, y, UniformRows(3, 3, 2)).ok()) << "centre width";
  RbfRegressionOptions neg;
  neg.ridge = -1.0;
  EXPECT_FALSE(FitRbfRegression(f, y, f, neg).ok());
  Eigen::MatrixXd nan = f;
  nan(0, 0) = std::nan("");
  EXPECT_FALSE(FitRbfRegression(nan, y, f).ok());

  auto good = FitRbfRegression(f, y, f.topRows(3));
  ASSERT_TRUE(good.ok());
  EXPECT_TRUE(good->Validate().ok());
  RbfRegression broken = *good;
  broken.rbf = Eigen::MatrixXd::Zero(2, 2);
  EXPECT_FALSE(broken.Validate().ok()) << "rbf rows != centres";
  broken = *good;
  broken.sigma = 0.0;
  EXPECT_FALSE(broken.Validate().ok());
  broken = *good;
  broken.linear(0, 1) = std::nan("");
  EXPECT_FALSE(broken.Validate().ok());
}

TEST(Rbf, SigmaIsMeanCentreDistanceWithGuard) {
  Eigen::MatrixXd centers(3, 2);
  centers << 0, 0, 3, 0, 0, 4;  // distances 3, 4, 5
  const Eigen::MatrixXd f = UniformRows(6, 2, 4);
  auto fit = FitRbfRegression(f, Eigen::MatrixXd::Zero(6, 2), centers);
  ASSERT_TRUE(fit.ok());
  EXPECT_NEAR(fit->sigma, 4.0, 1e-12);

  auto same = FitRbfRegression(f, Eigen::MatrixXd::Zero(6, 2), Eigen::MatrixXd::Ones(3, 2));
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same->sigma, 1.0) << "coincident centres";
  auto none = FitRbfRegression(f, Eigen::MatrixXd::Zero(6, 2), Eigen::MatrixXd(0, 2));
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->sigma, 1.0);
  EXPECT_EQ(none->num_centers(), 0);
  EXPECT_TRUE(none->Validate().ok());
}

TEST(Rbf, InterpolatesTrainingDataWithTinyRidge) {
  // Centres at the training points: 1 + 3 + 12 unknowns for 12 equations,
  // so the fit can pass through every point.
  const Eigen::MatrixXd f = UniformRows(12, 3, 5);
  Eigen::MatrixXd y(12, 2);
  for (int i = 0; i < 12; ++i) y.row(i) = Smooth(f.row(i).transpose()).transpose();
  RbfRegressionOptions tiny;
  tiny.ridge = 1e-12;
  auto fit = FitRbfRegression(f, y, f, tiny);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  EXPECT_TRUE(fit->Validate().ok());
  double worst = 0.0;
  for (int i = 0; i < 12; ++i) {
    const Eigen::Vector2d e = fit->Evaluate(f.row(i).transpose());
    worst = std::max(worst, (e - y.row(i).transpose()).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-5);

  // A strong ridge no longer interpolates: the penalty is doing something.
  RbfRegressionOptions strong;
  strong.ridge = 1.0;
  auto smooth = FitRbfRegression(f, y, f, strong);
  ASSERT_TRUE(smooth.ok());
  double worst_strong = 0.0;
  for (int i = 0; i < 12; ++i) {
    const Eigen::Vector2d e = smooth->Evaluate(f.row(i).transpose());
    worst_strong = std::max(worst_strong, (e - y.row(i).transpose()).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(worst_strong, 1e-2);
}

TEST(Rbf, GeneralisesOnSmoothFunctionBetterThanLinear) {
  const Eigen::MatrixXd train = UniformRows(200, 2, 6);
  Eigen::MatrixXd y(200, 2);
  for (int i = 0; i < 200; ++i) y.row(i) = Smooth(train.row(i).transpose()).transpose();
  // Centres on a 3 x 3 grid, as per-label means would scatter over the space.
  Eigen::MatrixXd centers(9, 2);
  for (int i = 0; i < 9; ++i) centers.row(i) << (i % 3 + 0.5) / 3.0, (i / 3 + 0.5) / 3.0;
  auto rbf = FitRbfRegression(train, y, centers);
  auto linear = FitRbfRegression(train, y, Eigen::MatrixXd(0, 2));
  ASSERT_TRUE(rbf.ok());
  ASSERT_TRUE(linear.ok());

  const Eigen::MatrixXd test = UniformRows(100, 2, 7);
  double rbf_err = 0.0, linear_err = 0.0;
  for (int i = 0; i < 100; ++i) {
    const Eigen::VectorXd f = test.row(i).transpose();
    rbf_err += (rbf->Evaluate(f) - Smooth(f)).norm() / 100;
    linear_err += (linear->Evaluate(f) - Smooth(f)).norm() / 100;
  }
  EXPECT_LT(rbf_err, 0.03);
  EXPECT_LT(rbf_err, 0.5 * linear_err) << "rbf " << rbf_err << " linear " << linear_err;
}

TEST(Rbf, LinearDataIsFitExactlyWithoutCentres) {
  const Eigen::MatrixXd f = UniformRows(20, 3, 8);
  Eigen::MatrixXd y(20, 2);
  for (int i = 0; i < 20; ++i) {
    y(i, 0) = 0.1 + 0.3 * f(i, 0) - 0.2 * f(i, 2);
    y(i, 1) = -0.4 + 0.5 * f(i, 1);
  }
  RbfRegressionOptions none;
  none.ridge = 0.0;
  auto fit = FitRbfRegression(f, y, Eigen::MatrixXd(0, 3), none);
  ASSERT_TRUE(fit.ok());
  EXPECT_NEAR(fit->bias[0], 0.1, 1e-12);
  EXPECT_NEAR(fit->bias[1], -0.4, 1e-12);
  EXPECT_NEAR(fit->linear(0, 0), 0.3, 1e-12);
  EXPECT_NEAR(fit->linear(2, 0), -0.2, 1e-12);
  EXPECT_NEAR(fit->linear(1, 1), 0.5, 1e-12);
}

TEST(Rbf, RidgeDoesNotShrinkTheBias) {
  // Constant targets far from 0: with a huge ridge every weight but w0 goes
  // to zero, and w0 must still carry the mean.
  const Eigen::MatrixXd f = UniformRows(30, 2, 9);
  const Eigen::MatrixXd y = Eigen::MatrixXd::Constant(30, 2, 0.7);
  RbfRegressionOptions huge;
  huge.ridge = 1e6;
  auto fit = FitRbfRegression(f, y, f.topRows(4), huge);
  ASSERT_TRUE(fit.ok());
  EXPECT_NEAR(fit->bias[0], 0.7, 1e-6);
  EXPECT_NEAR(fit->bias[1], 0.7, 1e-6);
}

TEST(Rbf, PredictClampsIntoUnitDisk) {
  RbfRegression m;
  m.linear = Eigen::MatrixXd::Zero(2, 2);
  m.linear(0, 0) = 3.0;  // valence = 3 f0
  m.linear(1, 1) = 4.0;  // arousal = 4 f1
  m.centers = Eigen::MatrixXd(0, 2);
  m.rbf = Eigen::MatrixXd(0, 2);
  ASSERT_TRUE(m.Validate().ok());
  const AffectPoint far = m.Predict(Eigen::Vector2d(1.0, 1.0));
  EXPECT_NEAR(far.valence, 0.6, 1e-12);
  EXPECT_NEAR(far.arousal, 0.8, 1e-12);
  const AffectPoint near = m.Predict(Eigen::Vector2d(0.1, -0.05));
  EXPECT_NEAR(near.valence, 0.3, 1e-12);
  EXPECT_NEAR(near.arousal, -0.2, 1e-12);
  EXPECT_NEAR(m.Evaluate(Eigen::Vector2d(1.0, 1.0))[1], 4.0, 1e-12) << "Evaluate is unclamped";
}

}  // namespace
}  // namespace circumplex
