#include "engine/synthesis/rules.h"

#include <ceres/gradient_checker.h>
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include "engine/features/features.h"
#include "engine/model/clip_analysis.h"
#include "engine/motion/bvh.h"
#include "engine/synthesis/costs/rule_tempo_cost.h"
#include "engine/synthesis/costs/rule_window_cost.h"
#include "tests/engine/synthesis/real_walk.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using P = BodyPart;
using Frame = std::array<Eigen::Vector3d, kNumBodyParts>;

// A standing body in body heights (x forward-ish, y sideways, h up).
Frame StandingFrame() {
  Frame f;
  f.fill(Eigen::Vector3d::Zero());
  auto set = [&](P p, double x, double y, double h) { f[static_cast<int>(p)] = {x, y, h}; };
  set(P::kPelvis, 0, 0, 0.55);
  set(P::kChest, 0.01, 0, 0.70);
  set(P::kNeck, 0.02, 0, 0.80);
  set(P::kHead, 0.05, 0, 0.84);
  set(P::kLeftShoulder, 0.01, 0.10, 0.80);
  set(P::kRightShoulder, 0.01, -0.10, 0.80);
  set(P::kLeftElbow, 0.02, 0.12, 0.64);
  set(P::kRightElbow, 0.02, -0.12, 0.64);
  set(P::kLeftHand, 0.05, 0.12, 0.50);
  set(P::kRightHand, 0.05, -0.12, 0.50);
  set(P::kLeftHip, 0, 0.06, 0.52);
  set(P::kRightHip, 0, -0.06, 0.52);
  set(P::kLeftKnee, 0.02, 0.06, 0.28);
  set(P::kRightKnee, 0.02, -0.06, 0.28);
  set(P::kLeftFoot, 0, 0.06, 0.04);
  set(P::kRightFoot, 0, -0.06, 0.04);
  set(P::kLeftToe, 0.08, 0.06, 0.0);
  set(P::kRightToe, 0.08, -0.06, 0.0);
  return f;
}

RuleBody MakeBody() {
  RuleBody b;
  b.pelvis_tpose_height = 0.58;
  b.torso_tpose_length = 0.31;
  b.torso_reach = 0.30;
  b.arm_reach = {0.33, 0.33};
  return b;
}

const Eigen::Vector3d& At(const Frame& f, P p) { return f[static_cast<int>(p)]; }

TEST(RuleGeometryTest, CoefficientOneIsTheIdentity) {
  const Frame in = StandingFrame();
  Frame f = in;
  ApplyPelvisRule(MakeBody(), 1.0, f.data());
  const double hands[kNumHandCoefficients] = {1, 1, 1, 1, 1, 1, 1, 1};
  ApplyHandRule(MakeBody(), hands, f.data());
  for (int p = 0; p < kNumBodyParts; ++p) EXPECT_EQ(f[p], in[p]) << BodyPartName(static_cast<P>(p));
  ApplyTorsoRule(MakeBody(), 1.0, f.data());
  for (int p = 0; p < kNumBodyParts; ++p) EXPECT_LT((f[p] - in[p]).norm(), 1e-15);
  EXPECT_TRUE(KeyframeCoefficients().IsIdentity());
}

TEST(RuleGeometryTest, PelvisLowersWithTheUpperBodyAndKeepsTheFeet) {
  const Frame in = StandingFrame();
  Frame f = in;
  ApplyPelvisRule(MakeBody(), 1.1, f.data());
  const double dh = 0.55 / 1.1 - 0.55;
  EXPECT_NEAR(At(f, P::kPelvis).z(), 0.55 / 1.1, 1e-15);
  for (P p : {P::kHead, P::kLeftHand, P::kChest, P::kRightHip}) {
    EXPECT_NEAR(At(f, p).z() - At(in, p).z(), dh, 1e-15);
    EXPECT_EQ(At(f, p).x(), At(in, p).x());
  }
  EXPECT_NEAR(At(f, P::kLeftKnee).z() - At(in, P::kLeftKnee).z(), 0.5 * dh, 1e-15);
  for (P p : {P::kLeftFoot, P::kRightFoot, P::kLeftToe}) EXPECT_EQ(At(f, p), At(in, p));
}

TEST(RuleGeometryTest, PelvisRisesTowardsTheTPoseNeverAbove) {
  Frame f = StandingFrame();
  ApplyPelvisRule(MakeBody(), 0.5, f.data());  // half of the 3 cm gap
  EXPECT_NEAR(At(f, P::kPelvis).z(), 0.55 + 0.5 * 0.03, 1e-15);
  ApplyPelvisRule(MakeBody(), 0.7, f.data());
  EXPECT_LE(At(f, P::kPelvis).z(), 0.58 + 1e-15);
  Frame jump = StandingFrame();
  for (auto& p : jump) p.z() += 0.2;  // mid-air, above h_T
  const Frame before = jump;
  ApplyPelvisRule(MakeBody(), 0.7, jump.data());
  EXPECT_EQ(At(jump, P::kPelvis), At(before, P::kPelvis));
}

TEST(RuleGeometryTest, TorsoStraightensOrBendsFromTheTPose) {
  const Frame in = StandingFrame();
  auto lean = [](const Frame& f) {
    const Eigen::Vector3d d = At(f, P::kHead) - At(f, P::kPelvis);
    return std::atan2(d.head<2>().norm(), d.z());
  };
  Frame straight = in, bent = in;
  ApplyTorsoRule(MakeBody(), 1.5, straight.data());
  ApplyTorsoRule(MakeBody(), 0.7, bent.data());
  EXPECT_LT(lean(straight), lean(in));
  EXPECT_GT(lean(bent), lean(in));
  // The head moves by d - d', d' = d_T - (d_T - d) / c2 (within reach here).
  const Eigen::Vector3d d = At(in, P::kPelvis) - At(in, P::kHead);
  const Eigen::Vector3d d_t(0, 0, -0.31);
  const Eigen::Vector3d d_new = d_t - (d_t - d) / 0.7;
  ASSERT_LT(d_new.norm(), 0.30);
  EXPECT_LT((At(bent, P::kHead) - (At(in, P::kHead) + d - d_new)).norm(), 1e-15);
  // The neck follows by its share of the torso, the pelvis and legs stay.
  const double share = (At(in, P::kNeck) - At(in, P::kPelvis)).norm() / d.norm();
  EXPECT_LT((At(bent, P::kNeck) - At(in, P::kNeck) - share * (d - d_new)).norm(), 1e-15);
  EXPECT_EQ(At(bent, P::kPelvis), At(in, P::kPelvis));
  EXPECT_EQ(At(bent, P::kLeftKnee), At(in, P::kLeftKnee));
  // Never beyond the clip's own reach.
  RuleBody short_reach = MakeBody();
  short_reach.torso_reach = 0.2;
  Frame clamped = in;
  ApplyTorsoRule(short_reach, 1.5, clamped.data());
  EXPECT_NEAR((At(clamped, P::kHead) - At(clamped, P::kPelvis)).norm(), 0.2, 1e-12);
}

TEST(RuleGeometryTest, HandsMoveByTheTableFormula) {
  const Frame in = StandingFrame();
  Frame f = in;
  double c[kNumHandCoefficients] = {1, 1, 1, 0.6, 1.4, 1, 1, 1};
  ApplyHandRule(MakeBody(), c, f.data());
  // Left: towards the ground by (0.6 - 1) / 4 of its height, i.e. up 10%.
  EXPECT_NEAR(At(f, P::kLeftHand).z(), 0.5 * 1.1, 1e-15);
  EXPECT_NEAR(At(f, P::kLeftElbow).z() - At(in, P::kLeftElbow).z(), 0.5 * 0.05, 1e-15);
  // Right: 10% of the way to the head.
  const Eigen::Vector3d expected =
      At(in, P::kRightHand) + 0.1 * (At(in, P::kHead) - At(in, P::kRightHand));
  EXPECT_LT((At(f, P::kRightHand) - expected).norm(), 1e-15);
  // Within the arm's reach of the shoulder, whatever the coefficients.
  Frame far = in;
  double out[kNumHandCoefficients] = {0.0, 0.0, 0.0, 0.0, 1, 1, 1, 1};
  ApplyHandRule(MakeBody(), out, far.data());
  EXPECT_LE((At(far, P::kLeftHand) - At(far, P::kLeftShoulder)).norm(), 0.33 + 1e-12);
}

TEST(RuleColumnsTest, EachRuleAffectsItsFeatures) {
  EXPECT_TRUE(RuleAffectsColumn(RuleId::kPelvis, FindFeature("hip_ground_distance.mean")));
  EXPECT_TRUE(RuleAffectsColumn(RuleId::kPelvis, FindFeature("foot_hip_distance_left.max")));
  EXPECT_FALSE(RuleAffectsColumn(RuleId::kPelvis, FindFeature("hand_hand_distance.max")));
  EXPECT_TRUE(RuleAffectsColumn(RuleId::kTorso, FindFeature("torso_height.mean")));
  EXPECT_FALSE(RuleAffectsColumn(RuleId::kTorso, FindFeature("foot_foot_distance.min")));
  EXPECT_TRUE(RuleAffectsColumn(RuleId::kHands, FindFeature("hand_hand_distance.std")));
  EXPECT_FALSE(RuleAffectsColumn(RuleId::kHands, FindFeature("hands_level.up")));  // no gradient
  EXPECT_TRUE(RuleAffectsColumn(RuleId::kTempo, FindFeature("pelvis_speed.mean")));
  EXPECT_FALSE(RuleAffectsColumn(RuleId::kTempo, FindFeature("torso_height.mean")));
  EXPECT_EQ(TempoOrder(FindFeature("hand_speed_left.max")), 1);
  EXPECT_EQ(TempoOrder(FindFeature("foot_acceleration_right.std")), 2);
  EXPECT_EQ(TempoOrder(FindFeature("jerk.max")), 3);
  EXPECT_EQ(TempoOrder(FindFeature("deceleration_peaks.value")), 1);
  EXPECT_EQ(TempoOrder(FindFeature("total_distance.value")), 0);
  EXPECT_FALSE(RuleAffectsColumn(RuleId::kHands, -1));
  EXPECT_FALSE(RuleAffectsColumn(RuleId::kHands, kNumDerivedFeatures));
}

TEST(RuleColumnsTest, BodyToWorldDeltaInvertsTheTrackAxes) {
  BodyMetrics y_up;
  y_up.up_axis = 1;
  y_up.height_units = 170.0;
  EXPECT_LT(
      (BodyToWorldDelta(y_up, {0.1, 0.2, 0.3}) - Eigen::Vector3d(0.2 * 170, 0.3 * 170, 0.1 * 170))
          .norm(),
      1e-12);
  BodyMetrics z_down;
  z_down.up_axis = 2;
  z_down.up_sign = -1.0;
  z_down.height_units = 1.0;
  EXPECT_LT((BodyToWorldDelta(z_down, {0.1, 0.2, 0.3}) - Eigen::Vector3d(0.1, 0.2, -0.3)).norm(),
            1e-12);
}

TEST(SmoothCoefficientsTest, KeepsIdentityAndConstantsAndDampsSpikes) {
  std::vector<KeyframeCoefficients> c(9);
  SmoothCoefficients(1.0, Span<KeyframeCoefficients>(c));
  for (const auto& k : c) EXPECT_TRUE(k.IsIdentity());
  for (auto& k : c) k.torso = 0.8;
  SmoothCoefficients(1.0, Span<KeyframeCoefficients>(c));
  for (const auto& k : c) EXPECT_NEAR(k.torso, 0.8, 1e-15);
  for (auto& k : c) k.torso = 1.0;
  c[4].hands[2] = 1.4;
  SmoothCoefficients(1.0, Span<KeyframeCoefficients>(c));
  EXPECT_LT(c[4].hands[2], 1.2);
  EXPECT_GT(c[3].hands[2], 1.0);
  EXPECT_NEAR(c[3].hands[2], c[5].hands[2], 1e-15);
  std::vector<KeyframeCoefficients> untouched(3);
  untouched[1].pelvis = 1.3;
  SmoothCoefficients(0.0, Span<KeyframeCoefficients>(untouched));
  EXPECT_EQ(untouched[1].pelvis, 1.3);
}

// Real-data fixture: a Bandai-Namco walk, its features and body track.
class RulesRealDataTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!testing::HaveData()) GTEST_SKIP() << "no shared data at " << testing::DataDir();
    ASSERT_NO_FATAL_FAILURE(testing::LoadRealWalk(&clip_, &features_));
    Result<BodyTrack> track = BuildBodyTrack(*clip_, features_->map, features_->body);
    ASSERT_TRUE(track.ok());
    track_ = std::make_unique<BodyTrack>(std::move(track).value());
    Result<RuleBody> body = MeasureRuleBody(*clip_, features_->map, features_->body, *track_);
    ASSERT_TRUE(body.ok()) << body.status().ToString();
    body_ = *body;
    // A normalisation with the clip's own window ranges, widened.
    const Eigen::MatrixXd& v = features_->windows.values;
    norm_.min = v.colwise().minCoeff().transpose().array() -
                0.1 * v.cwiseAbs().colwise().maxCoeff().transpose().array();
    norm_.max = v.colwise().maxCoeff().transpose().array() +
                0.1 * v.cwiseAbs().colwise().maxCoeff().transpose().array() + 1e-9;
  }

  RuleKeyframe Keyframe(int frame, const Eigen::VectorXd& shift) const {
    RuleKeyframe k;
    k.frame = frame;
    k.window_begin = frame - kWindowFrames / 2;
    k.window_end = k.window_begin + kWindowFrames;
    const Eigen::VectorXd raw = features_->windows.values.row(k.window_begin).transpose();
    k.current = (raw - norm_.min).cwiseQuotient(norm_.max - norm_.min);
    k.desired = k.current + shift;
    k.selected = &all_columns_;
    return k;
  }

  std::unique_ptr<Clip> clip_;
  std::unique_ptr<ClipFeatures> features_;
  std::unique_ptr<BodyTrack> track_;
  RuleBody body_;
  FeatureNormalization norm_;
  std::vector<int> all_columns_ = AllFeatureColumns();
};

TEST_F(RulesRealDataTest, RuleBodyIsPlausible) {
  EXPECT_GT(body_.pelvis_tpose_height, 0.45);
  EXPECT_LT(body_.pelvis_tpose_height, 0.65);
  double max_pelvis = 0.0;
  for (int f = 0; f < track_->num_frames; ++f)
    max_pelvis = std::max(max_pelvis, track_->at(f, P::kPelvis).z());
  EXPECT_GT(body_.pelvis_tpose_height, max_pelvis - 0.03);  // a walk's pelvis stays near it
  EXPECT_GT(body_.torso_tpose_length, 0.2);
  EXPECT_LT(body_.torso_tpose_length, 0.4);
  EXPECT_LE(body_.torso_reach, body_.torso_tpose_length + 1e-9);
  EXPECT_GT(body_.arm_reach[0], 0.25);
  EXPECT_LT(body_.arm_reach[0], 0.45);
}

// The power law the tempo cost uses equals the evaluator at dt / c4 for the
// kinematic columns, and approximates the two per-second rates.
TEST_F(RulesRealDataTest, TempoPowerLawMatchesTheEvaluator) {
  std::vector<int> columns;
  for (int c = 0; c < kNumDerivedFeatures; ++c) {
    if (TempoOrder(c) > 0) columns.push_back(c);
  }
  const Result<WindowTrack> base =
      MakeWindowTrack(*track_, 60, 95, WindowContextFrames(columns, track_->frame_time_s));
  ASSERT_TRUE(base.ok());
  std::vector<double> at1(columns.size()), warped(columns.size());
  EvaluateWindowFeatures(*base, Span<const int>(columns), at1.data());
  for (double c4 : {0.7, 1.3}) {
    WindowTrackT<double> w(*base);
    w.set_frame_time_s(base->frame_time_s / c4);
    EvaluateWindowFeatures(w, Span<const int>(columns), warped.data());
    for (size_t i = 0; i < columns.size(); ++i) {
      const int row = FeatureSchema()[columns[i]].basic;
      const double predicted = at1[i] * std::pow(c4, TempoOrder(columns[i]));
      if (row == 15 || row == 36) {
        EXPECT_NEAR(warped[i], predicted, 0.5 * std::abs(predicted) + 0.2)
            << FeatureSchema()[columns[i]].name;
      } else {
        EXPECT_NEAR(warped[i], predicted, 1e-9 * std::abs(predicted) + 1e-12)
            << FeatureSchema()[columns[i]].name;
      }
    }
  }
}

// Automatic derivatives of the hand rule's cost against finite differences,
// on smooth columns (means of distances; the max, min and box volumes
// switch the frame or point they select, where finite differences across
// the switch mean nothing) and with the arms' reach out of the way (its
// branch is checked on its own below).
TEST_F(RulesRealDataTest, HandCostJacobianMatchesFiniteDifferences) {
  const Result<WindowTrack> base = MakeWindowTrack(*track_, 40, 75, 0);
  ASSERT_TRUE(base.ok());
  RuleResidualColumns columns;
  for (const char* name : {"hand_hand_distance.mean", "hand_chest_distance_left.mean",
                           "hand_hip_distance_right.mean", "hand_head_distance_left.std"}) {
    const int c = FindFeature(name);
    columns.columns.push_back(c);
    columns.desired.push_back(0.5);
    columns.min.push_back(norm_.min[c]);
    columns.inv_range.push_back(1.0 / (norm_.max[c] - norm_.min[c]));
  }
  RuleBody body = body_;
  body.arm_reach = {10.0, 10.0};
  std::unique_ptr<ceres::CostFunction> cost(
      RuleWindowCost<RuleId::kHands>::Create(&body, &*base, columns));
  const double c[kNumHandCoefficients] = {1.05, 0.93, 1.1, 0.97, 0.9, 1.02, 1.04, 1.08};
  const double* parameters[1] = {c};
  ceres::NumericDiffOptions numeric;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(cost.get(), no_manifolds, numeric);
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(parameters, 1e-5, &results)) << results.error_log;
}

// The cost keeps scratch buffers between evaluations (rule_window_cost.h):
// evaluating the same point again, or a new one, must equal a fresh cost's
// evaluation bit for bit, so nothing of the last evaluation leaks.
TEST_F(RulesRealDataTest, ReusedHandCostEqualsAFreshOne) {
  const Result<WindowTrack> base = MakeWindowTrack(*track_, 40, 75, 0);
  ASSERT_TRUE(base.ok());
  RuleResidualColumns columns;
  for (const char* name :
       {"hand_hand_distance.mean", "hand_chest_distance_left.max", "hand_head_distance_left.std"}) {
    const int c = FindFeature(name);
    columns.columns.push_back(c);
    columns.desired.push_back(0.5);
    columns.min.push_back(norm_.min[c]);
    columns.inv_range.push_back(1.0 / (norm_.max[c] - norm_.min[c]));
  }
  const int m = columns.size() + kNumHandCoefficients;
  // Residuals then the Jacobian, of `cost` at c.
  auto evaluate = [&](const ceres::CostFunction& cost, const double* c) {
    std::vector<double> out(static_cast<size_t>(m) * (1 + kNumHandCoefficients));
    const double* parameters[1] = {c};
    double* jacobians[1] = {out.data() + m};
    EXPECT_TRUE(cost.Evaluate(parameters, out.data(), jacobians));
    return out;
  };
  const double a[kNumHandCoefficients] = {1.05, 0.93, 1.1, 0.97, 0.9, 1.02, 1.04, 1.08};
  const double b[kNumHandCoefficients] = {1.2, 0.8, 1.0, 1.0, 1.1, 0.95, 1.0, 1.3};
  std::unique_ptr<ceres::CostFunction> reused(
      RuleWindowCost<RuleId::kHands>::Create(&body_, &*base, columns));
  const std::vector<double> first = evaluate(*reused, a);
  const std::vector<double> again = evaluate(*reused, a);
  const std::vector<double> moved = evaluate(*reused, b);
  std::unique_ptr<ceres::CostFunction> fresh_a(
      RuleWindowCost<RuleId::kHands>::Create(&body_, &*base, columns));
  std::unique_ptr<ceres::CostFunction> fresh_b(
      RuleWindowCost<RuleId::kHands>::Create(&body_, &*base, columns));
  EXPECT_EQ(again, first);
  EXPECT_EQ(first, evaluate(*fresh_a, a));
  EXPECT_EQ(moved, evaluate(*fresh_b, b));
  EXPECT_NE(moved, first);
}

// The reach clamp's derivative: a hand pushed past the arm's length moves
// on the sphere of that radius, and the Jet follows it.
TEST(RuleGeometryTest, ReachClampIsDifferentiated) {
  using Jet = ceres::Jet<double, kNumHandCoefficients>;
  const Frame in = StandingFrame();
  RuleBody body = MakeBody();
  body.arm_reach = {0.28, 0.28};
  double c[kNumHandCoefficients] = {0.3, 1.0, 0.2, 1.0, 1, 1, 1, 1};
  Jet cj[kNumHandCoefficients];
  for (int i = 0; i < kNumHandCoefficients; ++i) cj[i] = Jet(c[i], i);
  std::array<Eigen::Matrix<Jet, 3, 1>, kNumBodyParts> out;
  HandRuleMove(body, cj, in.data(), out.data());
  const Eigen::Vector3d hand(out[6][0].a, out[6][1].a, out[6][2].a);  // left hand
  // Clamped to the reach, which is never below the hand's own distance.
  const double reach = std::max(0.28, (At(in, P::kLeftHand) - At(in, P::kLeftShoulder)).norm());
  ASSERT_NEAR((hand - At(in, P::kLeftShoulder)).norm(), reach, 1e-12);
  for (int i = 0; i < 3; ++i) {
    double up[kNumHandCoefficients], down[kNumHandCoefficients];
    std::copy(c, c + kNumHandCoefficients, up);
    std::copy(c, c + kNumHandCoefficients, down);
    up[i] += 1e-6;
    down[i] -= 1e-6;
    Frame fu = in, fd = in;
    ApplyHandRule(body, up, fu.data());
    ApplyHandRule(body, down, fd.data());
    const Eigen::Vector3d numeric = (At(fu, P::kLeftHand) - At(fd, P::kLeftHand)) / 2e-6;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(out[6][k].v[i], numeric[k], 1e-6) << i << " " << k;
  }
}

TEST_F(RulesRealDataTest, SpatialRulesMoveFeaturesTowardsTheirTargets) {
  Eigen::VectorXd shift = Eigen::VectorXd::Zero(kNumDerivedFeatures);
  const int hip = FindFeature("hip_ground_distance.mean");
  const int hands = FindFeature("hand_hand_distance.mean");
  const int torso = FindFeature("torso_height.min");
  shift[hip] = -0.05;
  shift[hands] = 0.08;
  const RuleKeyframe k = Keyframe(80, shift);
  std::vector<int> selected = {hip, hands, torso};
  RuleKeyframe kf = k;
  kf.selected = &selected;
  RuleSolveOptions options;
  RuleStats stats;
  const Result<KeyframeCoefficients> c =
      SolveSpatialRules(*track_, body_, norm_, kf, options, nullptr, &stats);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_GT(c->pelvis, 1.0);  // lower
  EXPECT_GT(stats.solves, 0);
  EXPECT_LT(stats.final_cost, 0.5 * stats.initial_cost);
  // Evaluate the edited window.
  Result<WindowTrack> w = MakeWindowTrack(*track_, kf.window_begin, kf.window_end, 0);
  ASSERT_TRUE(w.ok());
  for (int f = 0; f < w->num_frames; ++f) {
    ApplySpatialRules(body_, *c, w->positions.data() + static_cast<size_t>(f) * kNumBodyParts);
  }
  std::vector<double> after(selected.size());
  EvaluateWindowFeatures(*w, Span<const int>(selected), after.data());
  auto normalised = [&](int col, double raw) {
    return (raw - norm_.min[col]) / (norm_.max[col] - norm_.min[col]);
  };
  EXPECT_LT(std::abs(normalised(hip, after[0]) - kf.desired[hip]), 0.5 * 0.05);
  EXPECT_LT(std::abs(normalised(hands, after[1]) - kf.desired[hands]), 0.5 * 0.08);
  // Bounds hold.
  for (double h : c->hands) {
    EXPECT_GE(h, options.bounds.hand.min);
    EXPECT_LE(h, options.bounds.hand.max);
  }
}

TEST_F(RulesRealDataTest, NoRequestedChangeKeepsTheIdentityExactly) {
  const RuleKeyframe k = Keyframe(100, Eigen::VectorXd::Zero(kNumDerivedFeatures));
  RuleStats stats;
  const Result<KeyframeCoefficients> c =
      SolveSpatialRules(*track_, body_, norm_, k, {}, nullptr, &stats);
  ASSERT_TRUE(c.ok());
  EXPECT_TRUE(c->IsIdentity());
  EXPECT_EQ(stats.solves, 0);
  const std::vector<KeyframeCoefficients> coefficients(1);
  const Result<double> c4 =
      SolveTempoRule(*track_, body_, Span<const KeyframeCoefficients>(coefficients),
                     Span<const RuleKeyframe>(&k, 1), norm_, {}, nullptr);
  ASSERT_TRUE(c4.ok());
  EXPECT_EQ(*c4, 1.0);
}

// Desired tempo features consistent with playing 25% faster: c4 comes out
// near 1.25 (the weak prior pulls a little towards 1).
TEST_F(RulesRealDataTest, TempoRuleRecoversAConsistentSpeedUp) {
  std::vector<RuleKeyframe> keys;
  std::vector<int> columns;
  for (int c = 0; c < kNumDerivedFeatures; ++c) {
    if (TempoOrder(c) > 0) columns.push_back(c);
  }
  const int context = WindowContextFrames(AllFeatureColumns(), track_->frame_time_s);
  for (int frame = 40; frame <= 150; frame += 10) {
    RuleKeyframe k = Keyframe(frame, Eigen::VectorXd::Zero(kNumDerivedFeatures));
    Result<WindowTrack> w = MakeWindowTrack(*track_, k.window_begin, k.window_end, context);
    ASSERT_TRUE(w.ok());
    std::vector<double> v(columns.size());
    EvaluateWindowFeatures(*w, Span<const int>(columns), v.data());
    for (size_t i = 0; i < columns.size(); ++i) {
      const int c = columns[i];
      k.desired[c] =
          (v[i] * std::pow(1.25, TempoOrder(c)) - norm_.min[c]) / (norm_.max[c] - norm_.min[c]);
    }
    keys.push_back(k);
  }
  const std::vector<KeyframeCoefficients> identity(keys.size());
  RuleStats stats;
  const Result<double> c4 =
      SolveTempoRule(*track_, body_, Span<const KeyframeCoefficients>(identity),
                     Span<const RuleKeyframe>(keys), norm_, {}, &stats);
  ASSERT_TRUE(c4.ok()) << c4.status().ToString();
  EXPECT_NEAR(*c4, 1.25, 0.03);
}

TEST_F(RulesRealDataTest, CancelledSolveStops) {
  Eigen::VectorXd shift = Eigen::VectorXd::Constant(kNumDerivedFeatures, 0.05);
  const RuleKeyframe k = Keyframe(80, shift);
  std::atomic<bool> cancel{true};
  RuleSolveOptions options;
  options.stop.cancel = &cancel;
  const Result<KeyframeCoefficients> c =
      SolveSpatialRules(*track_, body_, norm_, k, options, nullptr, nullptr);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kCancelled);
  options.stop.cancel = nullptr;
  options.stop.deadline = std::chrono::steady_clock::now();
  const Result<KeyframeCoefficients> d =
      SolveSpatialRules(*track_, body_, norm_, k, options, nullptr, nullptr);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code(), StatusCode::kDeadlineExceeded);
}

}  // namespace
}  // namespace circumplex
