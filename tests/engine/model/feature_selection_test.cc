// Tests engine/model/feature_selection.cc on tables built so that each
// feature's verdict is known by construction, the presence mask, the
// fraction boundaries, and the top-score fallback.
#include "engine/model/feature_selection.h"

#include <cmath>
#include <functional>

#include <gtest/gtest.h>

namespace circumplex {
namespace {

constexpr int kGroups = 4;
constexpr int kEmotions = 4;
// Sample std of {0, 0.3, 0.6, 0.9}.
const double kSpreadStd = std::sqrt(0.15);

// Feature columns, each built from (group, emotion):
//  0 emotion only        -> effective and consistent
//  1 emotion, rotated    -> effective, not consistent (each group's order
//    by group               differs, so one emotion varies across groups)
//  2 constant            -> consistent, not effective
//  3 group only          -> neither
//  4 emotion in 2 of 4 groups, constant in the others -> not effective
GroupEmotionTable BuildTable() {
  const std::function<double(int, int)> columns[] = {
      [](int, int e) { return 0.3 * e; },
      [](int g, int e) { return 0.3 * ((e + g) % kEmotions); },
      [](int, int) { return 0.5; },
      [](int g, int) { return 0.3 * g; },
      [](int g, int e) { return g < 2 ? 0.3 * e : 0.45; },
  };
  GroupEmotionTable t;
  t.num_groups = kGroups;
  t.num_emotions = kEmotions;
  t.means.resize(kGroups * kEmotions, 5);
  t.present.assign(kGroups * kEmotions, 1);
  for (int g = 0; g < kGroups; ++g) {
    for (int e = 0; e < kEmotions; ++e) {
      for (int f = 0; f < 5; ++f) t.means(t.Row(g, e), f) = columns[f](g, e);
    }
  }
  return t;
}

TEST(SelectionValidity, RefusesBadTablesAndOptions) {
  GroupEmotionTable t = BuildTable();
  t.present.pop_back();
  EXPECT_FALSE(SelectFeatures(t).ok()) << "mask size";
  t = BuildTable();
  t.means(t.Row(1, 2), 3) = std::nan("");
  EXPECT_FALSE(SelectFeatures(t).ok()) << "NaN in a present cell";
  t.present[t.Row(1, 2)] = 0;
  EXPECT_TRUE(SelectFeatures(t).ok()) << "NaN in an absent cell is ignored";

  FeatureSelectionOptions o;
  o.effective_fraction = 1.2;
  EXPECT_FALSE(SelectFeatures(BuildTable(), o).ok());
  o = {};
  o.consistent_threshold = -0.1;
  EXPECT_FALSE(SelectFeatures(BuildTable(), o).ok());
  o = {};
  o.min_features = -1;
  EXPECT_FALSE(SelectFeatures(BuildTable(), o).ok());
}

TEST(Selection, KnownVerdictsPerFeature) {
  FeatureSelectionOptions o;
  o.min_features = 1;
  auto s = SelectFeatures(BuildTable(), o);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->rows.size(), 5u);
  EXPECT_EQ(s->selected, std::vector<int>({0}));
  EXPECT_FALSE(s->used_fallback);

  const auto& r = s->rows;
  EXPECT_EQ(r[0].reason, SelectionReason::kEffectiveAndConsistent);
  EXPECT_TRUE(r[0].kept);
  EXPECT_EQ(r[0].effective_groups, 4);
  EXPECT_EQ(r[0].evaluable_groups, 4);
  EXPECT_EQ(r[0].consistent_emotions, 4);
  EXPECT_EQ(r[0].evaluable_emotions, 4);
  EXPECT_NEAR(r[0].mean_effective_std, kSpreadStd, 1e-12);
  EXPECT_NEAR(r[0].mean_consistent_std, 0.0, 1e-12);

  EXPECT_EQ(r[1].reason, SelectionReason::kNotConsistent);
  EXPECT_TRUE(r[1].effective);
  EXPECT_EQ(r[1].consistent_emotions, 0);
  EXPECT_NEAR(r[1].mean_consistent_std, kSpreadStd, 1e-12);
  EXPECT_NEAR(r[1].score, 1.0, 1e-9);

  EXPECT_EQ(r[2].reason, SelectionReason::kNotEffective);
  EXPECT_TRUE(r[2].consistent);
  EXPECT_EQ(r[2].effective_groups, 0);

  EXPECT_EQ(r[3].reason, SelectionReason::kNeither);
  EXPECT_EQ(r[4].effective_groups, 2);
  EXPECT_FALSE(r[4].effective) << "2 of 4 groups < 0.75";
  EXPECT_FALSE(r[4].kept);
  EXPECT_STREQ(SelectionReasonName(r[3].reason), "neither effective nor consistent");
}

TEST(Selection, PopulationStdOption) {
  FeatureSelectionOptions o;
  o.sample_std = false;
  auto s = SelectFeatures(BuildTable(), o);
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(s->rows[0].mean_effective_std, std::sqrt(0.1125), 1e-12);  // N, not N - 1
}

TEST(Selection, FractionBoundaryIsInclusive) {
  // Feature 4 made effective in exactly 3 of 4 groups: 0.75 of them.
  GroupEmotionTable t = BuildTable();
  for (int e = 0; e < kEmotions; ++e) t.means(t.Row(2, e), 4) = 0.3 * e;
  FeatureSelectionOptions o;
  o.min_features = 0;
  o.consistent_threshold = 1.0;  // isolate the effectiveness rule
  auto s = SelectFeatures(t, o);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->rows[4].effective_groups, 3);
  EXPECT_TRUE(s->rows[4].effective);
  o.effective_fraction = 0.76;
  s = SelectFeatures(t, o);
  ASSERT_TRUE(s.ok());
  EXPECT_FALSE(s->rows[4].effective);
}

TEST(Selection, PresenceMaskDropsCellsAndSingletonGroups) {
  GroupEmotionTable t = BuildTable();
  // Group 3 saw only emotion 0: it cannot vary over emotions.
  for (int e = 1; e < kEmotions; ++e) t.present[t.Row(3, e)] = 0;
  // Poison the absent cells: they must not be read.
  for (int e = 1; e < kEmotions; ++e) t.means(t.Row(3, e), 0) = 100.0;
  auto s = SelectFeatures(t);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->rows[0].evaluable_groups, 3);
  EXPECT_EQ(s->rows[0].effective_groups, 3);
  EXPECT_EQ(s->rows[0].evaluable_emotions, 4) << "every emotion still has >= 2 groups";
  EXPECT_NEAR(s->rows[0].mean_consistent_std, 0.0, 1e-12);
  EXPECT_TRUE(s->rows[0].kept);
}

TEST(Selection, FallbackAddsBestScoresAndSaysSo) {
  FeatureSelectionOptions o;
  o.min_features = 3;
  auto s = SelectFeatures(BuildTable(), o);
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(s->used_fallback);
  ASSERT_EQ(s->selected.size(), 3u);
  // Scores: f1 = 0.387 / 0.387 = 1; f4 = (2 * 0.387 / 4) / mean over
  // emotions of the std of {0.3e, 0.3e, 0.45, 0.45} = sqrt(5) / 2; f2 and
  // f3 have no effective spread, score 0. Feature 0 stays on its merit.
  EXPECT_EQ(s->selected, std::vector<int>({0, 1, 4}));
  EXPECT_EQ(s->rows[0].reason, SelectionReason::kEffectiveAndConsistent);
  EXPECT_EQ(s->rows[1].reason, SelectionReason::kFallback);
  EXPECT_EQ(s->rows[4].reason, SelectionReason::kFallback);
  EXPECT_FALSE(s->rows[2].kept);
  EXPECT_NEAR(s->rows[4].score, std::sqrt(5.0) / 2, 1e-9);
  EXPECT_EQ(s->rows[3].score, 0.0);

  // One slot: the higher score (f4) wins it.
  o.min_features = 2;
  s = SelectFeatures(BuildTable(), o);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->selected, std::vector<int>({0, 4}));
  EXPECT_EQ(s->rows[1].reason, SelectionReason::kNotConsistent);
  EXPECT_TRUE(s->rows[1].effective) << "verdicts survive the fallback";

  // Asking for more features than exist keeps every evaluable one.
  o.min_features = 50;
  s = SelectFeatures(BuildTable(), o);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->selected.size(), 5u);
}

TEST(Selection, NothingEvaluable) {
  GroupEmotionTable t = BuildTable();
  // Each group saw a single emotion: no std over emotions exists.
  for (int g = 0; g < kGroups; ++g) {
    for (int e = 0; e < kEmotions; ++e) t.present[t.Row(g, e)] = (e == g) ? 1 : 0;
  }
  auto s = SelectFeatures(t);
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(s->selected.empty());
  EXPECT_TRUE(s->used_fallback);
  EXPECT_EQ(s->rows[0].reason, SelectionReason::kNotEvaluable);
}

}  // namespace
}  // namespace circumplex
