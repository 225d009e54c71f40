// The cue ridge on made-up rows (no shared data): it fits what a linear map
// can, logs the kinematic cues so tempo moves every clip the same way,
// stays in the disk smoothly, and scores novelty against its training rows.
#include "engine/model/cue_ridge.h"

#include <cmath>

#include <gtest/gtest.h>

#include "engine/features/features.h"

namespace circumplex {
namespace {

// Rows whose arousal is the log of a speed cue and whose valence is the
// torso height, exactly; every other column a varying nuisance.
struct Data {
  Eigen::MatrixXd rows;
  Eigen::MatrixXd targets;
};

Data MakeData(int n) {
  const int speed = FindFeature("pelvis_speed.mean");
  const int torso = FindFeature("torso_height.mean");
  Data d;
  d.rows.resize(n, kNumDerivedFeatures);
  d.targets.resize(n, 2);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < kNumDerivedFeatures; ++c) d.rows(r, c) = 0.2 + 0.01 * ((r * 7 + c) % 11);
    d.rows(r, speed) = 0.3 + 0.05 * r;
    d.rows(r, torso) = 0.25 + 0.01 * ((r * 3) % 7);
    d.targets(r, 0) = 2.0 * (d.rows(r, torso) - 0.28);
    d.targets(r, 1) = 0.5 * std::log(d.rows(r, speed) / 0.6);
  }
  return d;
}

TEST(CueRidge, ColumnsAreTheCuesAndOnlyKinematicOnesAreLogged) {
  const std::vector<int>& cues = CueColumns();
  EXPECT_EQ(cues.size(), 26u);
  EXPECT_TRUE(std::is_sorted(cues.begin(), cues.end()));
  EXPECT_TRUE(IsKinematicFeature(FindFeature("hand_speed_left.mean")));
  EXPECT_TRUE(IsKinematicFeature(FindFeature("jerk.max")));
  EXPECT_FALSE(IsKinematicFeature(FindFeature("torso_height.mean")));
  EXPECT_FALSE(IsKinematicFeature(-1));
  // Noise-amplifying differences are not cues.
  EXPECT_EQ(std::count(cues.begin(), cues.end(), FindFeature("jerk.max")), 0);
}

TEST(CueRidge, WithoutRidgeItFitsALinearMapOfTheCues) {
  const Data d = MakeData(30);
  CueRidgeOptions o;
  o.ridge = 0.0;
  o.log_offset_fraction = 1e-9;  // log(x) itself
  const Result<CueRidge> m = FitCueRidge(d.rows, d.targets, o);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  for (int r = 0; r < 30; ++r) {
    const Eigen::Vector2d e = m->Evaluate(d.rows.row(r).transpose());
    EXPECT_NEAR(e[0], d.targets(r, 0), 1e-6) << r;
    EXPECT_NEAR(e[1], d.targets(r, 1), 1e-6) << r;
  }
}

TEST(CueRidge, PlayingFasterRaisesArousalByTheSameAmountForEveryClip) {
  const Data d = MakeData(30);
  const Result<CueRidge> m = FitCueRidge(d.rows, d.targets);
  ASSERT_TRUE(m.ok());
  // Speeds scale with tempo; with offsets far below the speeds the log
  // makes the change nearly clip-independent.
  std::vector<double> gains;
  for (int r = 0; r < 30; r += 7) {
    Eigen::VectorXd x = d.rows.row(r).transpose();
    const double before = m->Evaluate(x)[1];
    for (int c = 0; c < kNumDerivedFeatures; ++c) {
      if (IsKinematicFeature(c)) x[c] *= 1.25;
    }
    gains.push_back(m->Evaluate(x)[1] - before);
    EXPECT_GT(gains.back(), 0.0) << r;
  }
  for (const double g : gains) EXPECT_NEAR(g, gains.front(), 0.2 * gains.front());
}

TEST(CueRidge, PredictionsStayInTheDiskAndKeepTheirOrder) {
  const Data d = MakeData(30);
  CueRidgeOptions o;
  o.ridge = 0.0;
  const Result<CueRidge> m = FitCueRidge(d.rows, d.targets, o);
  ASSERT_TRUE(m.ok());
  const int speed = FindFeature("pelvis_speed.mean");
  double previous = -2.0;
  for (double v = 0.01; v < 1000.0; v *= 1.5) {
    Eigen::VectorXd x = d.rows.row(0).transpose();
    x[speed] = v;
    const AffectPoint p = m->Predict(x);
    EXPECT_LE(std::hypot(p.valence, p.arousal), 1.0);
    EXPECT_GT(p.arousal, previous) << v;  // the soft clamp is monotone
    previous = p.arousal;
  }
}

TEST(CueRidge, NoveltyIsZeroOnATrainingRowAndGrowsAwayFromThem) {
  const Data d = MakeData(30);
  const Result<CueRidge> m = FitCueRidge(d.rows, d.targets);
  ASSERT_TRUE(m.ok());
  EXPECT_NEAR(m->Novelty(d.rows.row(4).transpose()), 0.0, 1e-12);
  Eigen::VectorXd far = d.rows.row(4).transpose();
  far[FindFeature("torso_height.mean")] = 3.0;
  const double novelty = m->Novelty(far);
  EXPECT_GT(novelty, 3.0);
  EXPECT_DOUBLE_EQ(ConfidenceFromNovelty(0.5), 1.0);
  EXPECT_NEAR(ConfidenceFromNovelty(2.0), std::exp(-1.0), 1e-12);
  EXPECT_LT(ConfidenceFromNovelty(novelty), 0.2);
  EXPECT_EQ(ConfidenceFromNovelty(std::nan("")), 0.0);
}

TEST(CueRidge, RefusesBadInputAndValidatesItsOwnSizes) {
  const Data d = MakeData(30);
  EXPECT_FALSE(FitCueRidge(d.rows.topRows(1), d.targets.topRows(1)).ok());
  EXPECT_FALSE(FitCueRidge(d.rows.leftCols(10), d.targets).ok());
  CueRidgeOptions negative;
  negative.ridge = -1;
  EXPECT_FALSE(FitCueRidge(d.rows, d.targets, negative).ok());
  Eigen::MatrixXd nan_rows = d.rows;
  nan_rows(3, 3) = std::nan("");
  EXPECT_FALSE(FitCueRidge(nan_rows, d.targets).ok());
  Result<CueRidge> m = FitCueRidge(d.rows, d.targets);
  ASSERT_TRUE(m.ok());
  EXPECT_TRUE(m->Validate().ok());
  CueRidge broken = *m;
  broken.scale[0] = 0.0;
  EXPECT_FALSE(broken.Validate().ok());
  broken = *m;
  broken.weights.conservativeResize(3, 2);
  EXPECT_FALSE(broken.Validate().ok());
}

}  // namespace
}  // namespace circumplex
