// The one-window evaluator: refusals, equality with ComputeWindowFeatures
// on real clips (T = double), Jet derivatives against central finite
// differences, and no NaN on degenerate input.
#include "engine/features/window_evaluator.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "engine/features/features.h"
#include "engine/motion/bvh.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/humanoid.h"
#include "engine/motion/resample.h"
#include "tests/engine/features/analysed_file.h"
#include "tests/engine/features/star_clip.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using P = BodyPart;
using Jet3 = ceres::Jet<double, 3>;
using Jet1 = ceres::Jet<double, 1>;

// Agreement of the evaluator with the sliding path: relative above 1.
constexpr double kEqualTol = 1e-9;

struct Analysed {
  BodyTrack track;
  WindowFeatures features;
};

Result<Analysed> Analyse(const std::string& path) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(testing::AnalysedFile a, testing::AnalyseFile(path));
  CIRCUMPLEX_ASSIGN_OR_RETURN(BodyTrack track, BuildBodyTrack(a.clip_30hz, a.map, a.body));
  return Analysed{std::move(track), std::move(a.features)};
}

Result<Analysed> AnalyseStar(const std::vector<testing::StarPose>& poses) {
  const Clip clip = testing::MakeStarClip(poses);
  CIRCUMPLEX_ASSIGN_OR_RETURN(WindowFeatures features,
                              ComputeWindowFeatures(clip, testing::StarMap(), testing::StarBody()));
  CIRCUMPLEX_ASSIGN_OR_RETURN(BodyTrack track,
                              BuildBodyTrack(clip, testing::StarMap(), testing::StarBody()));
  return Analysed{std::move(track), std::move(features)};
}

// A waving, walking star figure (2 m, metres), so every feature moves.
std::vector<testing::StarPose> Waving(int frames) {
  std::vector<testing::StarPose> poses(frames, testing::StandingPose());
  for (int f = 0; f < frames; ++f) {
    const double t = f / 30.0;
    const Eigen::Vector3d root(0.1 * t + 0.05 * std::sin(2 * t), 0.02 * std::sin(7 * t), 0.8 * t);
    for (auto& p : poses[f]) p += root;
    testing::At(poses[f], P::kLeftHand) += Eigen::Vector3d(0.5 * std::sin(6 * t), 0.9, 0.1);
    testing::At(poses[f], P::kRightFoot) += Eigen::Vector3d(0, 0.1 * std::sin(3 * t), 0.2);
  }
  return poses;
}

template <typename W>
std::vector<double> Evaluate(const W& w, const std::vector<int>& columns) {
  std::vector<double> out(columns.size());
  EvaluateWindowFeatures(w, Span<const int>(columns), out.data());
  return out;
}

template <typename T>
std::vector<T> EvaluateT(const WindowTrackT<T>& w, const std::vector<int>& columns) {
  std::vector<T> out(columns.size());
  EvaluateWindowFeatures(w, Span<const int>(columns), out.data());
  return out;
}

void ExpectWindowMatches(const Analysed& a, int window, const std::vector<int>& columns) {
  const int length = std::min(kWindowFrames, a.track.num_frames);
  const int context = WindowContextFrames(Span<const int>(columns), a.track.frame_time_s);
  auto w = MakeWindowTrack(a.track, window, window + length, context);
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  const std::vector<double> got = Evaluate(*w, columns);
  for (size_t i = 0; i < columns.size(); ++i) {
    const double want = a.features.values(window, columns[i]);
    EXPECT_NEAR(got[i], want, kEqualTol * std::max(1.0, std::abs(want)))
        << FeatureSchema()[columns[i]].name << " window " << window;
  }
}

TEST(WindowEvaluatorValidity, RefusesBadInput) {
  auto a = AnalyseStar(Waving(40));
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  const BodyTrack& track = a->track;
  EXPECT_FALSE(MakeWindowTrack(track, -1, 10, 0).ok());
  EXPECT_FALSE(MakeWindowTrack(track, 10, 10, 0).ok());  // empty
  EXPECT_FALSE(MakeWindowTrack(track, 0, 41, 0).ok());   // past the end
  EXPECT_FALSE(MakeWindowTrack(track, 0, 10, -1).ok());
  EXPECT_FALSE(MakeWindowTrack(track, 5, 7, 0).ok());  // 2 frames held, jerk needs 4
  EXPECT_TRUE(MakeWindowTrack(track, 5, 7, 1).ok());

  auto good = MakeWindowTrack(track, 2, 37, 3);
  ASSERT_TRUE(good.ok()) << good.status().ToString();
  const std::vector<int> all = AllFeatureColumns();
  EXPECT_TRUE(CheckWindowTrack(*good, Span<const int>(all)).ok());

  std::vector<WindowTrack> bad(8, *good);
  bad[0].frame_time_s = 0.0;
  bad[1].frame_time_s = std::nan("");
  bad[2].positions.pop_back();
  bad[3].side_axes.pop_back();
  bad[4].window_end = bad[4].num_frames + 1;
  bad[5].window_begin = bad[5].window_end;
  bad[6].num_frames = 3;
  bad[7].window_begin = -1;
  for (size_t i = 0; i < bad.size(); ++i) {
    SCOPED_TRACE("case " + std::to_string(i));
    EXPECT_FALSE(CheckWindowTrack(bad[i], Span<const int>(all)).ok());
    for (double v : Evaluate(bad[i], all)) EXPECT_TRUE(std::isnan(v));
  }
  for (int column : {-1, kNumDerivedFeatures}) {
    const std::vector<int> columns = {0, column};
    EXPECT_FALSE(CheckWindowTrack(*good, Span<const int>(columns)).ok());
    for (double v : Evaluate(*good, columns)) EXPECT_TRUE(std::isnan(v));
  }
  // The T view checks its own frame time.
  WindowTrackT<Jet1> jet(*good);
  EXPECT_TRUE(CheckWindowTrack(jet, Span<const int>(all)).ok());
  jet.set_frame_time_s(Jet1(-1.0 / 30.0, 0));
  EXPECT_FALSE(CheckWindowTrack(jet, Span<const int>(all)).ok());
  for (const Jet1& v : EvaluateT(jet, all)) EXPECT_TRUE(std::isnan(v.a));
}

TEST(WindowEvaluator, ContextFramesFollowTheColumns) {
  auto context = [](const std::string& name) {
    const std::vector<int> columns = {FindFeature(name)};
    return WindowContextFrames(Span<const int>(columns), 1.0 / 30.0);
  };
  EXPECT_EQ(context("hand_hand_distance.mean"), 0);
  EXPECT_EQ(context("volume_all_joints.max"), 0);
  EXPECT_EQ(context("total_volume.value"), 0);
  EXPECT_EQ(context("pelvis_speed.max"), 1);
  EXPECT_EQ(context("hand_acceleration_left.std"), 1);
  EXPECT_EQ(context("jerk.max"), 2);
  EXPECT_EQ(context("deceleration_peaks.value"), 3);
  EXPECT_EQ(context("area_per_second.mean"), 15);
  const std::vector<int> all = AllFeatureColumns();
  EXPECT_EQ(WindowContextFrames(Span<const int>(all), 1.0 / 60.0), 30);

  const FeatureDependencies hand = ColumnDependencies(FindFeature("hand_hand_distance.max"));
  EXPECT_EQ(hand.body_parts,
            (1u << static_cast<int>(P::kLeftHand)) | (1u << static_cast<int>(P::kRightHand)));
  EXPECT_FALSE(hand.frame_time);
  EXPECT_TRUE(ColumnDependencies(FindFeature("jerk.std")).frame_time);
  EXPECT_TRUE(ColumnDependencies(FindFeature("hands_level.up")).piecewise_constant);
  EXPECT_TRUE(ColumnDependencies(FindFeature("deceleration_peaks.value")).piecewise_constant);
  EXPECT_FALSE(ColumnDependencies(FindFeature("torso_height.mean")).piecewise_constant);
}

// Every column of several windows (first, last, near the ends where the
// context is cut, and inside) of real clips.
TEST(WindowEvaluator, DoubleEqualsComputeWindowFeaturesOnBandaiClips) {
  CIRCUMPLEX_REQUIRE_DATA();
  const std::vector<std::string> paths = testing::ListBvh("bandai-namco-1/bvh");
  ASSERT_GE(paths.size(), 6u);
  const std::vector<int> all = AllFeatureColumns();
  for (size_t c = 0; c < paths.size(); c += paths.size() / 6) {
    SCOPED_TRACE(paths[c]);
    auto a = Analyse(paths[c]);
    ASSERT_TRUE(a.ok()) << a.status().ToString();
    const int count = a->features.num_windows();
    std::set<int> windows;
    for (int k :
         {0, 1, 2, 3, 14, 15, 16, count / 2, count - 17, count - 16, count - 4, count - 1}) {
      if (k >= 0 && k < count) windows.insert(k);
    }
    for (int k : windows) ExpectWindowMatches(*a, k, all);
  }
}

// Columns in any order, repeated, alone or with others: the same values
// (the per-series work does not depend on what else is asked), and the
// context of a subset suffices.
TEST(WindowEvaluator, SubsetsAndOrderDoNotChangeValues) {
  auto a = AnalyseStar(Waving(90));
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  const std::vector<int> all = AllFeatureColumns();
  auto w = MakeWindowTrack(a->track, 30, 65, 15);
  ASSERT_TRUE(w.ok());
  const std::vector<double> full = Evaluate(*w, all);
  const std::vector<int> subset = {120, 3, 3, 0, 64, 65, 59, 88, 110};
  const std::vector<double> got = Evaluate(*w, subset);
  for (size_t i = 0; i < subset.size(); ++i) EXPECT_EQ(got[i], full[subset[i]]) << subset[i];
  for (int c : all) EXPECT_EQ(Evaluate(*w, {c})[0], full[c]) << FeatureSchema()[c].name;
  ExpectWindowMatches(*a, 30, subset);
  ExpectWindowMatches(*a, 0, all);
  ExpectWindowMatches(*a, 55, all);  // the last window
}

// A clip shorter than a window: one window over all of it.
TEST(WindowEvaluator, ShortClipIsOneWindow) {
  auto a = AnalyseStar(Waving(20));
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ASSERT_EQ(a->features.num_windows(), 1);
  ExpectWindowMatches(*a, 0, AllFeatureColumns());
}

// ---- Derivatives ----

// Weight of the displacement at held frame f of n: a smooth bump, so the
// part's velocity, acceleration and jerk change too (a rigid shift would
// leave them alone).
double Bump(int f, int n) { return 0.5 - 0.5 * std::cos(2.0 * M_PI * (f + 1) / (n + 1)); }

template <typename T>
WindowTrackT<T> Displaced(const WindowTrack& base, P part, const Eigen::Matrix<T, 3, 1>& delta) {
  WindowTrackT<T> w(base);
  w.Displace(part);
  for (int f = 0; f < w.num_frames(); ++f) {
    w.displaced(f, part) += Bump(f, w.num_frames()) * delta;
  }
  return w;
}

std::vector<double> EvaluateDisplaced(const WindowTrack& base, P part, const Eigen::Vector3d& delta,
                                      const std::vector<int>& columns) {
  return Evaluate(Displaced<double>(base, part, delta), columns);
}

// Jet derivative d against central differences of f around 0 with step h,
// where the forward and backward differences agree (the feature is smooth
// there: no max, min, box extreme or hull vertex switches within +-h). They
// differ by about h * f'' where smooth, by a jump of f' at a kink; the
// absolute allowance admits a zero derivative with curvature (the length of
// a vector displaced across itself).
struct DerivativeCheck {
  int checked = 0, skipped = 0;

  void Check(double jet, double f_minus, double f0, double f_plus, double h,
             const std::string& what) {
    const double central = (f_plus - f_minus) / (2 * h);
    const double forward = (f_plus - f0) / h, backward = (f0 - f_minus) / h;
    // Rounding of a difference quotient: a few ulps of the feature over h.
    const double noise = 1e-15 * std::max(1.0, std::abs(f0)) / h;
    if (std::abs(forward - backward) > 1e-3 * std::max(std::abs(forward), std::abs(backward)) +
                                           1e-4 * (1.0 + std::abs(f0)) + 100 * noise) {
      ++skipped;
      return;
    }
    ++checked;
    EXPECT_NEAR(jet, central, 1e-5 * std::max(std::abs(central), std::abs(jet)) + 100 * noise)
        << what;
  }
};

void CheckPartDerivatives(const WindowTrack& base, P part, DerivativeCheck* check) {
  const std::vector<int> all = AllFeatureColumns();
  Eigen::Matrix<Jet3, 3, 1> delta;
  for (int a = 0; a < 3; ++a) delta[a] = Jet3(0.0, a);
  const std::vector<Jet3> jets = EvaluateT(Displaced<Jet3>(base, part, delta), all);
  const std::vector<double> f0 = Evaluate(base, all);
  constexpr double h = 1e-6;  // body heights
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3d step = h * Eigen::Vector3d::Unit(a);
    const std::vector<double> plus = EvaluateDisplaced(base, part, step, all);
    const std::vector<double> minus = EvaluateDisplaced(base, part, -step, all);
    for (int c : all) {
      const std::string what = std::string(FeatureSchema()[c].name) + " d/d" + BodyPartName(part) +
                               "[" + std::to_string(a) + "]";
      ASSERT_TRUE(std::isfinite(jets[c].v[a])) << what;
      EXPECT_NEAR(jets[c].a, f0[c], 1e-12 * std::max(1.0, std::abs(f0[c]))) << what;
      if (ColumnDependencies(c).piecewise_constant) {
        EXPECT_EQ(jets[c].v[a], 0.0) << what;
        continue;
      }
      check->Check(jets[c].v[a], minus[c], f0[c], plus[c], h, what);
    }
  }
}

TEST(WindowEvaluatorJet, DerivativesMatchFiniteDifferencesOnARealWalk) {
  CIRCUMPLEX_REQUIRE_DATA();
  auto a = Analyse(testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_walk_happy_001.bvh");
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  const std::vector<int> all = AllFeatureColumns();
  const int context = WindowContextFrames(Span<const int>(all), a->track.frame_time_s);
  DerivativeCheck check;
  for (int window : {0, 60}) {  // at the clip start (context cut) and inside
    auto base = MakeWindowTrack(a->track, window, window + kWindowFrames, context);
    ASSERT_TRUE(base.ok()) << base.status().ToString();
    for (P part : {P::kLeftHand, P::kHead, P::kPelvis}) {
      SCOPED_TRACE("window " + std::to_string(window));
      CheckPartDerivatives(*base, part, &check);
    }
  }
  // Nearly everything is smooth at a generic point.
  EXPECT_GT(check.checked, 9 * check.skipped) << check.skipped << " skipped";
}

TEST(WindowEvaluatorJet, DerivativesMatchFiniteDifferencesOnAStarWalk) {
  auto a = AnalyseStar(Waving(90));
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  auto base = MakeWindowTrack(a->track, 30, 65, 15);
  ASSERT_TRUE(base.ok());
  DerivativeCheck check;
  for (P part : {P::kLeftHand, P::kHead, P::kPelvis}) CheckPartDerivatives(*base, part, &check);
  EXPECT_GT(check.checked, 9 * check.skipped) << check.skipped << " skipped";
}

// Tempo: the frame time as a Jet against differences in the frame time.
TEST(WindowEvaluatorJet, FrameTimeDerivative) {
  auto a = AnalyseStar(Waving(90));
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  auto base = MakeWindowTrack(a->track, 30, 65, 15);
  ASSERT_TRUE(base.ok());
  const std::vector<int> all = AllFeatureColumns();
  WindowTrackT<Jet1> w(*base);
  w.set_frame_time_s(Jet1(base->frame_time_s, 0));
  const std::vector<Jet1> jets = EvaluateT(w, all);
  const double h = 1e-7 * base->frame_time_s;
  auto at = [&](double dt) {
    WindowTrack v = *base;
    v.frame_time_s = dt;
    return Evaluate(v, all);
  };
  const std::vector<double> f0 = at(base->frame_time_s), plus = at(base->frame_time_s + h),
                            minus = at(base->frame_time_s - h);
  DerivativeCheck check;
  int time_dependent = 0;
  for (int c : all) {
    ASSERT_TRUE(std::isfinite(jets[c].v[0])) << FeatureSchema()[c].name;
    if (!ColumnDependencies(c).frame_time) {
      EXPECT_EQ(jets[c].v[0], 0.0) << FeatureSchema()[c].name;
      continue;
    }
    ++time_dependent;
    EXPECT_NE(jets[c].v[0], 0.0) << FeatureSchema()[c].name;  // all move in this walk
    check.Check(jets[c].v[0], minus[c], f0[c], plus[c], h, FeatureSchema()[c].name);
  }
  EXPECT_GT(time_dependent, 25);
  EXPECT_EQ(check.skipped, 0);
}

// Constant parts are computed in double, displaced ones in T: displacing
// every other part too (by zero), and the frame time (with a zero
// derivative), runs everything in T and must give the same values and
// derivatives; so must asking for a column alone (max/min evaluated at the
// selected frame only) or with everything.
TEST(WindowEvaluatorJet, MixedDoubleAndJetPathsAgree) {
  auto a = AnalyseStar(Waving(90));
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  auto base = MakeWindowTrack(a->track, 30, 65, 15);
  ASSERT_TRUE(base.ok());
  const std::vector<int> all = AllFeatureColumns();
  Eigen::Matrix<Jet3, 3, 1> delta;
  for (int i = 0; i < 3; ++i) delta[i] = Jet3(0.0, i);
  const WindowTrackT<Jet3> mixed = Displaced<Jet3>(*base, P::kRightHand, delta);
  WindowTrackT<Jet3> full = mixed;
  for (int p = 0; p < kNumBodyParts; ++p) full.Displace(static_cast<P>(p));
  full.set_frame_time_s(Jet3(base->frame_time_s));
  const std::vector<Jet3> reference = EvaluateT(full, all);
  const std::vector<Jet3> got = EvaluateT(mixed, all);
  auto expect_same = [](const Jet3& x, const Jet3& y, const std::string& what) {
    EXPECT_NEAR(x.a, y.a, 1e-12 * std::max(1.0, std::abs(x.a))) << what;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(x.v[i], y.v[i], 1e-9 * std::max(1.0, std::abs(x.v[i]))) << what;
    }
  };
  int moved = 0;
  for (int c : all) {
    const std::string name = FeatureSchema()[c].name;
    expect_same(reference[c], got[c], name + " mixed");
    expect_same(reference[c], EvaluateT(mixed, {c})[0], name + " alone");
    if (reference[c].v.norm() > 0) ++moved;
  }
  EXPECT_GT(moved, 30);  // the right hand enters many features
  // Nothing displaced: the double values, zero derivatives.
  const std::vector<Jet3> still = EvaluateT(WindowTrackT<Jet3>(*base), all);
  const std::vector<double> values = Evaluate(*base, all);
  for (int c : all) {
    EXPECT_EQ(still[c].a, values[c]) << FeatureSchema()[c].name;
    EXPECT_TRUE(still[c].v.isZero(0.0)) << FeatureSchema()[c].name;
  }
}

// The prepared evaluator of one rule: the same values and derivatives as
// the stateless call, with the columns the hands cannot move held constant,
// and refusals of windows that break its premise.
TEST(WindowFeatureEvaluator, MatchesTheStatelessEvaluation) {
  auto a = AnalyseStar(Waving(90));
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  auto base = MakeWindowTrack(a->track, 30, 65, 15);
  ASSERT_TRUE(base.ok());
  const std::vector<int> all = AllFeatureColumns();
  const uint32_t hands = PartBit(P::kLeftHand) | PartBit(P::kRightHand);
  auto evaluator = WindowFeatureEvaluator::Create(*base, Span<const int>(all), hands, false);
  ASSERT_TRUE(evaluator.ok()) << evaluator.status().ToString();
  EXPECT_EQ(evaluator->columns(), all);
  EXPECT_LT(evaluator->varying_columns().size(), all.size());
  EXPECT_GT(evaluator->varying_columns().size(), 30u);
  for (int c : evaluator->varying_columns()) {
    EXPECT_NE(ColumnDependencies(c).body_parts & hands, 0u) << FeatureSchema()[c].name;
  }
  Eigen::Matrix<Jet3, 3, 1> delta;
  for (int i = 0; i < 3; ++i) delta[i] = Jet3(0.0, i);
  const WindowTrackT<Jet3> w = Displaced<Jet3>(*base, P::kRightHand, delta);
  const std::vector<Jet3> want = EvaluateT(w, all);
  std::vector<Jet3> got(all.size());
  evaluator->Evaluate(w, got.data());
  for (int c : all) {
    EXPECT_EQ(got[c].a, want[c].a) << FeatureSchema()[c].name;
    for (int i = 0; i < 3; ++i) EXPECT_EQ(got[c].v[i], want[c].v[i]) << FeatureSchema()[c].name;
  }
  // The head is not among the displaced parts; nor is the frame time.
  WindowTrackT<Jet3> head = w;
  head.Displace(P::kHead);
  WindowTrackT<Jet3> tempo = w;
  tempo.set_frame_time_s(Jet3(base->frame_time_s));
  const WindowTrack other = *base;
  for (const WindowTrackT<Jet3>* bad : {&head, &tempo}) {
    evaluator->Evaluate(*bad, got.data());
    for (const Jet3& v : got) EXPECT_TRUE(std::isnan(v.a));
  }
  evaluator->Evaluate(WindowTrackT<Jet3>(other), got.data());
  for (const Jet3& v : got) EXPECT_TRUE(std::isnan(v.a));
  const std::vector<int> out_of_range = {0, kNumDerivedFeatures};
  EXPECT_FALSE(
      WindowFeatureEvaluator::Create(*base, Span<const int>(out_of_range), hands, false).ok());
}

// All parts at one point in every frame: distances, speeds and volumes are
// zero, where an unguarded sqrt would give NaN derivatives.
TEST(WindowEvaluatorJet, DegenerateWindowHasNoNaN) {
  using Jet4 = ceres::Jet<double, 4>;
  WindowTrack base;
  base.num_frames = 40;
  base.window_begin = 3;
  base.window_end = 38;
  base.frame_time_s = 1.0 / 30.0;
  base.present.fill(true);
  base.positions.assign(static_cast<size_t>(base.num_frames) * kNumBodyParts,
                        Eigen::Vector3d(0.3, -0.2, 0.5));
  base.side_axes.assign(base.num_frames, Eigen::Vector2d::UnitX());
  WindowTrackT<Jet4> w(base);
  w.set_frame_time_s(Jet4(base.frame_time_s, 3));
  const P parts[3] = {P::kLeftHand, P::kHead, P::kPelvis};
  for (int i = 0; i < 3; ++i) {
    w.Displace(parts[i]);
    // Derivative channel i along axis i; values unchanged.
    for (int f = 0; f < w.num_frames(); ++f) w.displaced(f, parts[i])[i] += Jet4(0.0, i);
  }
  const std::vector<int> all = AllFeatureColumns();
  ASSERT_TRUE(CheckWindowTrack(w, Span<const int>(all)).ok());
  const std::vector<Jet4> out = EvaluateT(w, all);
  for (int c : all) {
    EXPECT_TRUE(std::isfinite(out[c].a)) << FeatureSchema()[c].name;
    for (int i = 0; i < 4; ++i) EXPECT_TRUE(std::isfinite(out[c].v[i])) << FeatureSchema()[c].name;
  }
  EXPECT_EQ(out[FindFeature("hand_hand_distance.mean")].a, 0.0);
  EXPECT_EQ(out[FindFeature("hand_hand_distance.std")].a, 0.0);
  EXPECT_EQ(out[FindFeature("hip_ground_distance.min")].a, 0.5);
  EXPECT_EQ(out[FindFeature("jerk.max")].a, 0.0);
  EXPECT_EQ(out[FindFeature("volume_all_joints.mean")].a, 0.0);
  EXPECT_EQ(out[FindFeature("area_per_second.max")].a, 0.0);
  EXPECT_EQ(out[FindFeature("total_volume.value")].a, 0.0);
  EXPECT_EQ(out[FindFeature("hands_level.middle")].a, 1.0);
  // The pelvis height follows the pelvis.
  EXPECT_NEAR(out[FindFeature("hip_ground_distance.mean")].v[2], 1.0, 1e-12);
  // The same values in double.
  const std::vector<double> values = Evaluate(base, all);
  for (int c : all) EXPECT_EQ(values[c], out[c].a) << FeatureSchema()[c].name;
}

}  // namespace
}  // namespace circumplex
