// Tests engine/model/pca.cc: recovery of a known subspace, the variance
// rule on data with exactly known eigenvalues, the sign convention,
// identity mode, and refusals.
#include "engine/model/pca.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/QR>

namespace circumplex {
namespace {

// A fixed 5x5 orthonormal basis (QR of a seeded random matrix).
Eigen::MatrixXd RandomRotation(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd m(5, 5);
  for (int i = 0; i < 25; ++i) m(i / 5, i % 5) = normal(rng);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(m);
  return qr.householderQ() * Eigen::MatrixXd::Identity(5, 5);
}

// 8 rows whose 5 columns are the non-constant columns of the 8x8 Sylvester
// Hadamard matrix: zero mean, mutually orthogonal, sample variance 8/7 each.
// Scaled by sqrt(v * 7/8) and rotated, the covariance has eigenvalues
// exactly v.
Eigen::MatrixXd DataWithEigenvalues(const Eigen::VectorXd& v, const Eigen::MatrixXd& rotation) {
  Eigen::MatrixXd h(8, 8);
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 8; ++j) h(i, j) = (__builtin_popcount(i & j) % 2) ? -1.0 : 1.0;
  }
  Eigen::MatrixXd x(8, 5);
  for (int c = 0; c < 5; ++c) x.col(c) = h.col(c + 1) * std::sqrt(v[c] * 7.0 / 8.0);
  Eigen::MatrixXd rows = x * rotation.transpose();
  rows.rowwise() += Eigen::RowVectorXd::LinSpaced(5, 1.0, 5.0);  // a non-zero mean
  return rows;
}

TEST(PcaValidity, RefusesBadInput) {
  EXPECT_FALSE(FitPca(Eigen::MatrixXd(10, 0)).ok());
  EXPECT_FALSE(FitPca(Eigen::MatrixXd::Ones(1, 3)).ok()) << "one row";
  Eigen::MatrixXd nan = Eigen::MatrixXd::Random(4, 3);
  nan(2, 1) = std::nan("");
  EXPECT_FALSE(FitPca(nan).ok());
  PcaOptions bad;
  bad.variance_fraction = 0.0;
  EXPECT_FALSE(FitPca(Eigen::MatrixXd::Random(4, 3), bad).ok());
  bad.variance_fraction = 1.5;
  EXPECT_FALSE(FitPca(Eigen::MatrixXd::Random(4, 3), bad).ok());

  Pca p;
  EXPECT_FALSE(p.Validate().ok());
  p.mean = Eigen::VectorXd::Zero(3);
  p.components = Eigen::MatrixXd::Identity(3, 2);
  p.variances = Eigen::VectorXd::Ones(1);
  EXPECT_FALSE(p.Validate().ok()) << "variances size";
  p.variances = Eigen::VectorXd::Ones(2);
  EXPECT_TRUE(p.Validate().ok());
  p.components(0, 0) = std::nan("");
  EXPECT_FALSE(p.Validate().ok());
}

TEST(Pca, RecoversTwoDimensionalSubspaceOfFiveDimensionalData) {
  const Eigen::MatrixXd basis = RandomRotation(7).leftCols(2);  // 5 x 2
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  const int n = 500;
  Eigen::MatrixXd rows(n, 5);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d latent(2.0 * normal(rng), 1.0 * normal(rng));
    Eigen::VectorXd noise(5);
    for (int c = 0; c < 5; ++c) noise[c] = 0.01 * normal(rng);
    rows.row(i) = (basis * latent + noise).transpose();
    rows.row(i) += Eigen::RowVectorXd::Constant(5, 3.0);
  }
  auto pca = FitPca(rows);
  ASSERT_TRUE(pca.ok()) << pca.status().ToString();
  EXPECT_TRUE(pca->Validate().ok());
  ASSERT_EQ(pca->output_dim(), 2) << "95% of the variance lies in the 2-D subspace";
  EXPECT_EQ(pca->input_dim(), 5);
  // Same subspace: projecting the true basis onto the components keeps it.
  const Eigen::MatrixXd c = pca->components;
  EXPECT_LT((basis - c * (c.transpose() * basis)).norm(), 1e-2);
  EXPECT_LT((c.transpose() * c - Eigen::MatrixXd::Identity(2, 2)).norm(), 1e-12);
  // Leading component first, variances ~4 and ~1.
  EXPECT_NEAR(pca->variances[0], 4.0, 0.6);
  EXPECT_NEAR(pca->variances[1], 1.0, 0.2);
  EXPECT_GT(pca->variances[0], pca->variances[1]);
  EXPECT_NEAR(pca->mean.mean(), 3.0, 0.2);
  // Reconstruction from 2 components loses only the noise.
  const Eigen::MatrixXd projected = pca->Project(rows);
  ASSERT_EQ(projected.rows(), n);
  const Eigen::MatrixXd back = (projected * c.transpose()).rowwise() + pca->mean.transpose();
  EXPECT_LT((back - rows).cwiseAbs().maxCoeff(), 0.1);
  EXPECT_TRUE(pca->ProjectRow(rows.row(3).transpose()).isApprox(projected.row(3).transpose()));
}

TEST(Pca, VarianceRulePicksTheFewestComponents) {
  Eigen::VectorXd eig(5);
  eig << 10, 5, 3, 1, 1;  // total 20: cumulative 50%, 75%, 90%, 95%, 100%
  const Eigen::MatrixXd rows = DataWithEigenvalues(eig, RandomRotation(3));
  const auto count = [&rows](double fraction) {
    PcaOptions o;
    o.variance_fraction = fraction;
    auto pca = FitPca(rows, o);
    EXPECT_TRUE(pca.ok());
    return pca.ok() ? pca->output_dim() : -1;
  };
  EXPECT_EQ(count(0.5), 1);
  EXPECT_EQ(count(0.51), 2);
  EXPECT_EQ(count(0.9), 3);
  EXPECT_EQ(count(0.95), 4) << "exactly 95% needs no fifth component";
  EXPECT_EQ(count(0.96), 5);
  EXPECT_EQ(count(1.0), 5);

  auto pca = FitPca(rows);
  ASSERT_TRUE(pca.ok());
  EXPECT_NEAR(pca->total_variance, 20.0, 1e-9);
  EXPECT_NEAR(pca->variances[0], 10.0, 1e-9);
  EXPECT_NEAR(pca->variances[2], 3.0, 1e-9);

  PcaOptions capped;
  capped.max_components = 2;
  auto small = FitPca(rows, capped);
  ASSERT_TRUE(small.ok());
  EXPECT_EQ(small->output_dim(), 2);
}

TEST(Pca, SignConventionMakesRefitsIdentical) {
  Eigen::VectorXd eig(5);
  eig << 6, 4, 2, 1, 0.5;
  const Eigen::MatrixXd rows = DataWithEigenvalues(eig, RandomRotation(5));
  PcaOptions all;
  all.variance_fraction = 1.0;
  auto a = FitPca(rows, all);
  ASSERT_TRUE(a.ok());
  for (int c = 0; c < a->output_dim(); ++c) {
    Eigen::Index largest;
    a->components.col(c).cwiseAbs().maxCoeff(&largest);
    EXPECT_GT(a->components(largest, c), 0.0) << "component " << c;
  }
  // Reversed row order gives the same covariance up to round-off; the
  // components must come back with the same signs.
  auto b = FitPca(rows.colwise().reverse(), all);
  ASSERT_TRUE(b.ok());
  EXPECT_LT((a->components - b->components).cwiseAbs().maxCoeff(), 1e-9);
  // Permuting the features permutes the loadings; the solver's raw signs may
  // differ for the permuted matrix, the convention's may not.
  const std::vector<int> perm = {3, 0, 4, 1, 2};
  Eigen::MatrixXd permuted(rows.rows(), 5);
  for (int c = 0; c < 5; ++c) permuted.col(c) = rows.col(perm[c]);
  auto p = FitPca(permuted, all);
  ASSERT_TRUE(p.ok());
  for (int c = 0; c < 5; ++c) {
    EXPECT_LT((p->components.row(c) - a->components.row(perm[c])).cwiseAbs().maxCoeff(), 1e-9)
        << "feature " << c;
  }
}

TEST(Pca, DisabledIsIdentity) {
  const Eigen::MatrixXd rows = Eigen::MatrixXd::Random(6, 4);
  PcaOptions off;
  off.enabled = false;
  auto pca = FitPca(rows, off);
  ASSERT_TRUE(pca.ok());
  EXPECT_TRUE(pca->Validate().ok());
  EXPECT_EQ(pca->output_dim(), 4);
  EXPECT_EQ(pca->Project(rows), rows);
  auto one = FitPca(rows.topRows(1), off);
  EXPECT_TRUE(one.ok()) << "identity needs no statistics";
}

TEST(Pca, ConstantDataKeepsOneComponent) {
  auto pca = FitPca(Eigen::MatrixXd::Constant(5, 3, 2.0));
  ASSERT_TRUE(pca.ok());
  EXPECT_EQ(pca->output_dim(), 1);
  EXPECT_TRUE(pca->Validate().ok());
  EXPECT_NEAR(pca->ProjectRow(Eigen::Vector3d(2, 2, 2)).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace circumplex
