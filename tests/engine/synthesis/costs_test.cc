// Every cost functor's derivatives against finite differences
// (ceres::GradientChecker), plus its residual at known points.
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "engine/synthesis/costs/end_effector_cost.h"
#include "engine/synthesis/costs/joint_limit_cost.h"
#include "engine/synthesis/costs/kinematic_chain.h"
#include "engine/synthesis/costs/limb_reach_cost.h"
#include "engine/synthesis/costs/pose_regularization_cost.h"
#include "engine/synthesis/costs/rule_tempo_cost.h"
#include "engine/synthesis/joint_limits.h"

namespace circumplex {
namespace {

// Relative Jacobian error GradientChecker may report: central differences
// of smooth functions of order-1 parameters reach ~1e-9.
constexpr double kGradientTolerance = 1e-7;

// Probes `cost` at `params` (one vector per parameter block).
void ExpectGradientsMatch(const ceres::CostFunction& cost,
                          std::vector<std::vector<double>> params) {
  // GradientChecker differentiates with Ridders' method, whose first step
  // (1e-2 of the parameter by default) could cross a joint-limit face.
  ceres::NumericDiffOptions numeric;
  numeric.ridders_relative_initial_step_size = 1e-4;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(&cost, no_manifolds, numeric);
  std::vector<const double*> blocks;
  for (const auto& p : params) blocks.push_back(p.data());
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(blocks.data(), kGradientTolerance, &results)) << results.error_log;
  EXPECT_TRUE(results.return_value);
}

std::vector<double> Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// ---------------------------------------------------------------------------
// PoseRegularizationCost

TEST(PoseRegularizationCost, ResidualIsScaledParameter) {
  std::unique_ptr<ceres::CostFunction> cost(PoseRegularizationCost::Create(3.0));
  const double x[3] = {0.1, -0.2, 0.5};
  const double* params[1] = {x};
  double r[3];
  ASSERT_TRUE(cost->Evaluate(params, r, nullptr));
  EXPECT_DOUBLE_EQ(r[0], 0.3);
  EXPECT_DOUBLE_EQ(r[1], -0.6);
  EXPECT_DOUBLE_EQ(r[2], 1.5);
}

TEST(PoseRegularizationCost, GradientCheck) {
  std::unique_ptr<ceres::CostFunction> cost(PoseRegularizationCost::Create(2.5));
  ExpectGradientsMatch(*cost, {{0.3, -1.2, 0.7}});
  ExpectGradientsMatch(*cost, {{0.0, 0.0, 0.0}});
}

// ---------------------------------------------------------------------------
// JointLimitCost

TEST(JointLimitCost, ZeroInsideBoxLinearOutside) {
  const Eigen::Quaterniond q_in(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d lower(-0.5, -0.5, -0.5), upper(0.5, 0.5, 0.5);
  std::unique_ptr<ceres::CostFunction> cost(JointLimitCost::Create(q_in, lower, upper, 2.0));
  double r[3];
  {
    const double delta[3] = {0.0, 0.0, 0.1};  // total 0.4 rad about Z: inside
    const double* params[1] = {delta};
    ASSERT_TRUE(cost->Evaluate(params, r, nullptr));
    EXPECT_EQ(r[0], 0.0);
    EXPECT_EQ(r[1], 0.0);
    EXPECT_EQ(r[2], 0.0);
  }
  {
    const double delta[3] = {0.0, 0.0, 0.5};  // 0.8 rad about Z: 0.3 past the box
    const double* params[1] = {delta};
    ASSERT_TRUE(cost->Evaluate(params, r, nullptr));
    EXPECT_NEAR(r[2], 2.0 * 0.3, 1e-12);
    EXPECT_NEAR(r[0], 0.0, 1e-12);
  }
  {
    const double delta[3] = {0.0, 0.0, -1.0};  // -0.7 rad: 0.2 below
    const double* params[1] = {delta};
    ASSERT_TRUE(cost->Evaluate(params, r, nullptr));
    EXPECT_NEAR(r[2], 2.0 * -0.2, 1e-12);
  }
}

TEST(JointLimitCost, GradientCheckOutsideTheBox) {
  // Points at least 0.05 rad from every box face, where the residual is
  // smooth (on a face it has a kink, as intended).
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d lower(-0.1, -0.2, -0.15), upper(0.05, 0.1, 0.2);
  int checked = 0;
  for (int trial = 0; trial < 200 && checked < 20; ++trial) {
    const Eigen::Quaterniond q_in(Eigen::AngleAxisd(
        1.5 * std::abs(u(rng)), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()));
    const Eigen::Vector3d delta(0.4 * u(rng), 0.4 * u(rng), 0.4 * u(rng));
    const Eigen::Vector3d r = RotationVector(
        q_in * Eigen::Quaterniond(Eigen::AngleAxisd(delta.norm(), delta.normalized())));
    const double face_distance =
        std::min((r - lower).cwiseAbs().minCoeff(), (r - upper).cwiseAbs().minCoeff());
    if (face_distance < 0.05) continue;
    std::unique_ptr<ceres::CostFunction> cost(JointLimitCost::Create(q_in, lower, upper, 3.0));
    ExpectGradientsMatch(*cost, {Vec(delta)});
    ++checked;
  }
  EXPECT_EQ(checked, 20);
}

TEST(JointLimitCost, GradientCheckAtZeroDeltaAndIdentityInput) {
  // The Taylor branches of Ceres' conversions at exactly zero rotation.
  const Eigen::Vector3d lower(0.1, 0.1, 0.1), upper(0.2, 0.2, 0.2);
  std::unique_ptr<ceres::CostFunction> cost(
      JointLimitCost::Create(Eigen::Quaterniond::Identity(), lower, upper, 1.0));
  const double delta[3] = {0.0, 0.0, 0.0};
  const double* params[1] = {delta};
  double r[3];
  double jac[9];
  double* jacobians[1] = {jac};
  ASSERT_TRUE(cost->Evaluate(params, r, jacobians));
  // r = delta - lower below the box, and d Log(Exp(delta)) / d delta = I.
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r[i], -0.1, 1e-15);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(jac[3 * i + k], i == k ? 1.0 : 0.0, 1e-12);
  }
}

// ---------------------------------------------------------------------------
// KinematicChain (the Jacobian shared by the position costs)

TEST(KinematicChain, InvalidChains) {
  EXPECT_FALSE(KinematicChain({}, -1).Valid());
  EXPECT_FALSE(KinematicChain(std::vector<ChainLink>(2), 2).Valid());
  EXPECT_FALSE(KinematicChain(std::vector<ChainLink>(2), -2).Valid());
  EXPECT_TRUE(KinematicChain(std::vector<ChainLink>(2), 1).Valid());
}

TEST(KinematicChain, ExpMatchesAngleAxis) {
  const Eigen::Vector3d phi(0.3, -1.1, 0.8);
  const Eigen::Matrix3d expected =
      Eigen::AngleAxisd(phi.norm(), phi.normalized()).toRotationMatrix();
  EXPECT_TRUE(KinematicChain::ExpSo3(phi).isApprox(expected, 1e-14));
  EXPECT_TRUE(KinematicChain::ExpSo3(Eigen::Vector3d::Zero()).isIdentity(0.0));
  const Eigen::Vector3d tiny(1e-10, 0, 0);
  EXPECT_NEAR(KinematicChain::ExpSo3(tiny)(2, 1), 1e-10, 1e-24);
}

// A random chain of n links (cm-like lengths, any rotations); every link
// but the last free unless (i + seed) % 3 == 0, the first always free.
KinematicChain RandomChain(std::mt19937* rng, int n, int offset_link, int seed) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<ChainLink> links(n);
  for (int i = 0; i < n; ++i) {
    links[i].translation = Eigen::Vector3d(u(*rng), u(*rng), u(*rng)) * 30.0;
    links[i].rotation =
        Eigen::AngleAxisd(M_PI * u(*rng), Eigen::Vector3d(u(*rng), u(*rng), u(*rng)).normalized())
            .toRotationMatrix();
    links[i].free = i + 1 < n && (i + seed) % 3 != 0;
  }
  links[0].free = true;
  return KinematicChain(std::move(links), offset_link);
}

// Parameters for a chain: an offset of ~10 units, deltas up to ~2.5 rad
// (the full right Jacobian), or all deltas zero (the IK's start).
std::vector<std::vector<double>> RandomParams(std::mt19937* rng, const KinematicChain& chain,
                                              bool zero_deltas) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<std::vector<double>> params;
  if (chain.has_offset()) params.push_back(Vec(Eigen::Vector3d(u(*rng), u(*rng), u(*rng)) * 10.0));
  for (int b = 0; b < chain.num_free_links(); ++b) {
    const double scale = zero_deltas ? 0.0 : 1.4;
    params.push_back(Vec(Eigen::Vector3d(u(*rng), u(*rng), u(*rng)) * scale));
  }
  return params;
}

// ---------------------------------------------------------------------------
// EndEffectorCost

TEST(EndEffectorCost, CreateRefusesChainsItCannotMove) {
  EXPECT_EQ(EndEffectorCost::Create(KinematicChain({}, -1), Eigen::Vector3d::Zero(), 1.0), nullptr);
  // Two fixed links and no offset: no parameters.
  EXPECT_EQ(EndEffectorCost::Create(KinematicChain(std::vector<ChainLink>(2), -1),
                                    Eigen::Vector3d::Zero(), 1.0),
            nullptr);
}

// A planar two-link arm: base at the origin, link 0 free, effector 2 units
// along link 0's X. With delta = (0, 0, pi/2) the effector is at (0, 2, 0).
TEST(EndEffectorCost, ResidualOfKnownArm) {
  std::vector<ChainLink> links(2);
  links[0].free = true;
  links[1].translation = Eigen::Vector3d(2, 0, 0);
  std::unique_ptr<EndEffectorCost> cost(
      EndEffectorCost::Create(KinematicChain(links, -1), Eigen::Vector3d(0, 1, 0), 10.0));
  ASSERT_EQ(cost->parameter_block_sizes().size(), 1u);
  const double delta[3] = {0, 0, M_PI / 2};
  const double* params[1] = {delta};
  double r[3];
  ASSERT_TRUE(cost->Evaluate(params, r, nullptr));
  EXPECT_NEAR(r[0], 0.0, 1e-12);
  EXPECT_NEAR(r[1], 10.0, 1e-12);  // effector (0, 2, 0) - target (0, 1, 0)
  EXPECT_NEAR(r[2], 0.0, 1e-12);
}

TEST(EndEffectorCost, JacobianAtZeroIsCrossProductRule) {
  // At delta = 0: dp_e/ddelta_k = (W_j e_k) x (p_e - p_j).
  std::vector<ChainLink> links(3);
  links[0].translation = Eigen::Vector3d(1, 2, 3);
  links[0].rotation =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  links[1].translation = Eigen::Vector3d(0.5, 0, 0);
  links[1].rotation = Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  links[1].free = true;
  links[2].translation = Eigen::Vector3d(0, 3, 0);
  std::unique_ptr<EndEffectorCost> cost(
      EndEffectorCost::Create(KinematicChain(links, -1), Eigen::Vector3d::Zero(), 1.0));
  const double delta[3] = {0, 0, 0};
  const double* params[1] = {delta};
  double r[3];
  double jac[9];
  double* jacobians[1] = {jac};
  ASSERT_TRUE(cost->Evaluate(params, r, jacobians));
  const Eigen::Matrix3d w_j = links[0].rotation * links[1].rotation;
  const Eigen::Vector3d p_j = links[0].translation + links[0].rotation * links[1].translation;
  const Eigen::Vector3d p_e = p_j + w_j * links[2].translation;
  EXPECT_TRUE(Eigen::Map<const Eigen::Vector3d>(r).isApprox(p_e, 1e-14));
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d column = (w_j.col(k)).cross(p_e - p_j);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(jac[3 * i + k], column[i], 1e-12);
  }
}

TEST(EndEffectorCost, GradientCheckOnRandomChains) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 30; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const int n = 3 + trial % 6;
    // Offsets at the root, mid-chain (below free joints), or none.
    const int offset_link = trial % 2 == 0 ? -1 : trial % (n - 1);
    KinematicChain chain = RandomChain(&rng, n, offset_link, trial);
    const Eigen::Vector3d target(u(rng) * 50, u(rng) * 50, u(rng) * 50);
    auto params = RandomParams(&rng, chain, trial % 3 == 0);
    std::unique_ptr<EndEffectorCost> cost(EndEffectorCost::Create(chain, target, 3.0 / 150.0));
    ASSERT_NE(cost, nullptr);
    ASSERT_EQ(params.size(), cost->parameter_block_sizes().size());
    ExpectGradientsMatch(*cost, params);
  }
}

TEST(EndEffectorCost, OffsetMovesEffectorRigidly) {
  std::vector<ChainLink> links(3);
  links[0].translation = Eigen::Vector3d(0, 100, 0);
  links[1].translation = Eigen::Vector3d(0, 10, 0);
  links[1].free = true;
  links[2].translation = Eigen::Vector3d(20, 0, 0);
  std::unique_ptr<EndEffectorCost> cost(
      EndEffectorCost::Create(KinematicChain(links, 0), Eigen::Vector3d::Zero(), 1.0));
  const double offset[3] = {1, 2, 3};
  const double delta[3] = {0, 0, 0};
  const double* params[2] = {offset, delta};
  double r[3];
  ASSERT_TRUE(cost->Evaluate(params, r, nullptr));
  EXPECT_NEAR(r[0], 21.0, 1e-12);
  EXPECT_NEAR(r[1], 112.0, 1e-12);
  EXPECT_NEAR(r[2], 3.0, 1e-12);
}

// ---------------------------------------------------------------------------
// LimbReachCost

TEST(LimbReachCost, CreateRefusesBadRanges) {
  std::vector<ChainLink> links(2);
  links[0].free = true;
  const KinematicChain chain(links, -1);
  EXPECT_EQ(LimbReachCost::Create(chain, Eigen::Vector3d::Zero(), 2.0, 1.0, 1.0), nullptr);
  EXPECT_EQ(LimbReachCost::Create(chain, Eigen::Vector3d::Zero(), -1.0, 1.0, 1.0), nullptr);
  EXPECT_NE(std::unique_ptr<LimbReachCost>(
                LimbReachCost::Create(chain, Eigen::Vector3d::Zero(), 0.5, 1.0, 1.0)),
            nullptr);
}

TEST(LimbReachCost, ZeroWithinReachLinearOutside) {
  // The limb root sits at (0, 0, 10) + offset; the goal at the origin.
  std::vector<ChainLink> links(2);
  links[1].translation = Eigen::Vector3d(0, 0, 10);
  std::unique_ptr<LimbReachCost> cost(
      LimbReachCost::Create(KinematicChain(links, 0), Eigen::Vector3d::Zero(), 4.0, 8.0, 2.0));
  double r;
  auto eval = [&](double z) {
    const double offset[3] = {0, 0, z};
    const double* params[1] = {offset};
    EXPECT_TRUE(cost->Evaluate(params, &r, nullptr));
    return r;
  };
  EXPECT_EQ(eval(-4.0), 0.0);                  // distance 6: within [4, 8]
  EXPECT_NEAR(eval(0.0), 2.0 * 2.0, 1e-12);    // distance 10: 2 too far
  EXPECT_NEAR(eval(-7.0), 2.0 * -1.0, 1e-12);  // distance 3: 1 too near
}

TEST(LimbReachCost, GradientCheckOutsideTheRange) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 100 && checked < 20; ++trial) {
    const int n = 3 + trial % 5;
    const int offset_link = trial % 2 == 0 ? 0 : -1;
    KinematicChain chain = RandomChain(&rng, n, offset_link, trial);
    auto params = RandomParams(&rng, chain, trial % 4 == 0);
    std::vector<const double*> blocks;
    for (const auto& p : params) blocks.push_back(p.data());
    const Eigen::Vector3d goal(u(rng) * 50, u(rng) * 50, u(rng) * 50);
    const double d = (chain.Position(blocks.data()) - goal).norm();
    // A range 5 units away from d on either side, so the kink is far.
    const bool too_far = trial % 3 != 0;
    const double lo = too_far ? std::max(0.0, d - 30.0) : d + 5.0;
    const double hi = too_far ? d - 5.0 : d + 30.0;
    if (!(lo <= hi) || (too_far && d < 10.0)) continue;
    std::unique_ptr<LimbReachCost> cost(LimbReachCost::Create(chain, goal, lo, hi, 0.02));
    ASSERT_NE(cost, nullptr);
    SCOPED_TRACE("trial " + std::to_string(trial));
    ExpectGradientsMatch(*cost, params);
    ++checked;
  }
  EXPECT_EQ(checked, 20);
}

// ---------------------------------------------------------------------------
// RuleTempoCost

// Random tempo residuals r_i = desired_i - (base_i c4^k_i - min_i) inv_range_i.
struct TempoResidualForTest {
  double base, desired, min, inv_range;
  int order;
  double At(double c4) const { return desired - (base * std::pow(c4, order) - min) * inv_range; }
};

std::vector<TempoResidualForTest> RandomTempoResiduals(int n, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<TempoResidualForTest> out;
  for (int i = 0; i < n; ++i) {
    const double min = u(*rng), range = 0.5 + 3.0 * u(*rng);
    out.push_back({min + range * u(*rng), 1.5 * u(*rng) - 0.25, min, 1.0 / range, 1 + i % 3});
  }
  return out;
}

// The three sums per order hold the cost of the residuals one by one: at
// any c4, what Ceres minimises is the sum of their squares (plus the
// prior), and so is its derivative.
TEST(RuleTempoCost, SumsHoldTheCostOfEveryResidual) {
  std::mt19937 rng(7);
  const std::vector<TempoResidualForTest> residuals = RandomTempoResiduals(3000, &rng);
  TempoSums sums;
  for (const TempoResidualForTest& r : residuals) {
    sums.Add(r.base, r.order, r.desired, r.min, r.inv_range);
  }
  sums.Add(1.0, 4, 0.5, 0.0, 1.0);  // no such order: ignored
  EXPECT_EQ(sums.count(), 3000);
  constexpr double kPrior = 0.3;
  std::unique_ptr<ceres::CostFunction> cost(RuleTempoCost::Create(sums, kPrior));
  for (const double c4 : {0.5, 0.8, 1.0, 1.27, 2.0}) {
    double direct = 0.0, slope = 0.0;
    for (const TempoResidualForTest& r : residuals) {
      const double v = r.At(c4);
      direct += v * v;
      slope += 2.0 * v * -(r.base * r.order * std::pow(c4, r.order - 1) * r.inv_range);
    }
    EXPECT_NEAR(sums.SquaredSum(c4), direct, 1e-9 * direct) << "c4 " << c4;
    const double* params[] = {&c4};
    double out[RuleTempoCost::kNumResiduals], jacobian[RuleTempoCost::kNumResiduals];
    double* jacobians[] = {jacobian};
    ASSERT_TRUE(cost->Evaluate(params, out, jacobians));
    double squares = 0.0, gradient = 0.0;
    for (int i = 0; i < RuleTempoCost::kNumResiduals; ++i) {
      squares += out[i] * out[i];
      gradient += 2.0 * out[i] * jacobian[i];
    }
    const double prior = kPrior * (c4 - 1.0);
    EXPECT_NEAR(squares, direct + prior * prior, 1e-9 * direct) << "c4 " << c4;
    EXPECT_NEAR(gradient, slope + 2.0 * kPrior * prior, 1e-9 * std::abs(slope) + 1e-9)
        << "c4 " << c4;
  }
  ExpectGradientsMatch(*cost, {{1.1}});
}

// No residual of an order: its term is the constant it sums to.
TEST(RuleTempoCost, AnOrderWithoutResidualsAddsNothing) {
  TempoSums sums;
  sums.Add(2.0, 2, 0.25, 0.0, 0.5);  // r = 0.25 - c4^2
  std::unique_ptr<ceres::CostFunction> cost(RuleTempoCost::Create(sums, 0.0));
  const double c4 = 0.5;
  const double* params[] = {&c4};
  double out[RuleTempoCost::kNumResiduals];
  ASSERT_TRUE(cost->Evaluate(params, out, nullptr));
  double squares = 0.0;
  for (double r : out) squares += r * r;
  EXPECT_NEAR(squares, 0.0, 1e-15);  // 0.25 - 0.5^2 = 0
}

}  // namespace
}  // namespace circumplex
