// The cross-dataset checks' mechanics, not the shipped model's quality
// (the model is retrained and replaced; its figures move). Each test
// recomputes what a report says from AnalyzeClip, PlayedAtSpeed or the clip
// itself, so a check that counts, pairs, converts or seeds wrongly fails
// here whatever the model predicts.
#include "engine/model/generalization.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/features/features.h"
#include "engine/model/bundle.h"
#include "engine/model/clip_analysis.h"
#include "engine/motion/bvh.h"
#include "engine/motion/resample.h"
#include "tests/support/rescaled_clip.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

// --- Pure functions (no data needed) -----------------------------------------

TEST(AverageRanks, TiesShareTheMeanOfTheirRanks) {
  const std::vector<double> ranks = AverageRanks({3.0, 1.0, 2.0, 2.0, 5.0, 2.0});
  const std::vector<double> want = {5.0, 1.0, 3.0, 3.0, 6.0, 3.0};
  EXPECT_EQ(ranks, want);
  EXPECT_TRUE(AverageRanks({}).empty());
}

TEST(SpearmanRankCorrelation, OrderedIsOneReversedIsMinusOneEvenWithTies) {
  const std::vector<double> x = {1.0, 2.0, 2.0, 3.0, 7.0};
  // Any increasing transform of x has the same ranks.
  EXPECT_DOUBLE_EQ(SpearmanRankCorrelation(x, {0.1, 5.0, 5.0, 9.0, 100.0}), 1.0);
  EXPECT_DOUBLE_EQ(SpearmanRankCorrelation(x, {9.0, 4.0, 4.0, 3.0, -1.0}), -1.0);
}

TEST(SpearmanRankCorrelation, MatchesTheTextbookFormulaWithoutTies) {
  // rho = 1 - 6 sum d^2 / (n (n^2 - 1)); d = (1, 1, 1, 1, 0): 1 - 24 / 120.
  EXPECT_NEAR(SpearmanRankCorrelation({1, 2, 3, 4, 5}, {2, 1, 4, 3, 5}), 0.8, 1e-15);
}

TEST(SpearmanRankCorrelation, UndefinedCasesAreNaN) {
  EXPECT_TRUE(std::isnan(SpearmanRankCorrelation({1.0, 2.0}, {1.0})));
  EXPECT_TRUE(std::isnan(SpearmanRankCorrelation({1.0}, {1.0})));
  EXPECT_TRUE(std::isnan(SpearmanRankCorrelation({1.0, 2.0, 3.0}, {4.0, 4.0, 4.0})));
}

TEST(ParseDevClipName, ReadsMotionStyleTakeFromTheFileName) {
  const auto n = ParseDevClipName("/any/folder/dataset-2_walk-turn-left_active_003.bvh");
  ASSERT_TRUE(n.has_value());
  EXPECT_EQ(n->motion, "walk-turn-left");
  EXPECT_EQ(n->style, "active");
  EXPECT_EQ(n->take, "003");
  for (const char* bad :
       {"dataset-2_walk_active.bvh", "dataset-2_walk_active_001_x.bvh", "clip_walk_active_001.bvh",
        "dataset-2_walk_active_01a.bvh", "dataset-2__active_001.bvh",
        "dataset-2_walk_active_001.txt", "my_clip.bvh"}) {
    EXPECT_FALSE(ParseDevClipName(bad).has_value()) << bad;
  }
}

TEST(GeneralizationOptions, ValidateNamesTheBadOption) {
  GeneralizationOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.tempo_speeds = {0.8, 1.0, 1.0};
  EXPECT_NE(o.Validate().message().find("strictly increasing"), std::string::npos);
  o = GeneralizationOptions();
  o.tempo_speeds = {1.0};
  EXPECT_NE(o.Validate().message().find("tempo speeds"), std::string::npos);
  o = GeneralizationOptions();
  o.noise_std_mm = 0.0;
  EXPECT_NE(o.Validate().message().find("noise std"), std::string::npos);
  o = GeneralizationOptions();
  o.trim_frames = 0;
  EXPECT_NE(o.Validate().message().find("trim frames"), std::string::npos);
}

// --- On the dev set and the shipped bundle -----------------------------------

std::string DevDir() { return testing::DataDir() + "/bandai-namco-2-dev/bvh"; }
std::string BundlePath() { return testing::SourceDir() + "/models/default.bundle"; }
std::string DevFile(const std::string& motion, const std::string& style, const std::string& take) {
  return DevDir() + "/dataset-2_" + motion + "_" + style + "_" + take + ".bvh";
}

Clip LoadOrDie(const std::string& path) {
  auto clip = LoadBvhClip(path);
  EXPECT_TRUE(clip.ok()) << clip.status().ToString();
  return std::move(clip).value();
}

using testing::Rescaled;

class GeneralizationOnDevSet : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto model = LoadBundle(BundlePath());
    if (model.ok()) model_ = *model;
  }
  static void TearDownTestSuite() { model_.reset(); }

  void SetUp() override {
    if (!std::filesystem::is_directory(DevDir())) {
      GTEST_SKIP() << "no dev set at " << DevDir() << " (set CIRCUMPLEX_DATA_DIR)";
    }
    if (!std::filesystem::exists(BundlePath())) GTEST_SKIP() << "no " << BundlePath();
    ASSERT_NE(model_, nullptr) << "cannot load " << BundlePath();
    scratch_ = ::testing::TempDir() + "/generalization_test";
    std::filesystem::create_directories(scratch_);
  }

  AffectPoint PointOf(const Clip& clip) {
    auto r = AnalyzeClip(*model_, clip);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return r.ok() ? r->point : AffectPoint{};
  }

  // Writes `clip` as a BVH file in the scratch folder.
  std::string WriteClip(const Clip& clip, const std::string& name) {
    const std::string path = scratch_ + "/" + name;
    const Status s = WriteBvhFile(path, ClipToRawBvh(clip));
    EXPECT_TRUE(s.ok()) << s.ToString();
    return path;
  }

  static std::vector<std::string> OneMotion() {
    std::vector<std::string> files;
    for (const char* style : {"active", "exhausted", "normal"}) {
      files.push_back(DevFile("wave-right-hand", style, "001"));
    }
    return files;
  }

  static std::shared_ptr<const Model> model_;
  std::string scratch_;
};
std::shared_ptr<const Model> GeneralizationOnDevSet::model_;

TEST_F(GeneralizationOnDevSet, OrdinalChecksPairEveryMotionAndTakeAndCountAsAnalyzeClip) {
  auto files = ListBvhFiles(DevDir());
  ASSERT_TRUE(files.ok()) << files.status().ToString();
  ASSERT_EQ(files->size(), 63u);
  auto report = EvaluateDevSet(*model_, *files, GeneralizationOptions());
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_EQ(report->clips.size(), 63u);
  EXPECT_TRUE(report->skipped.empty());
  EXPECT_TRUE(report->unnamed.empty());
  ASSERT_EQ(report->checks.size(), kOrdinalChecks.size());
  for (const OrdinalCheckResult& c : report->checks) {
    EXPECT_EQ(c.pairs.size(), 9u) << c.spec.higher_style << " > " << c.spec.lower_style;
  }
  EXPECT_EQ(report->arousal.num_pairs, 18);
  EXPECT_EQ(report->valence.num_pairs, 18);
  EXPECT_EQ(report->arousal.num_correct,
            report->checks[0].num_correct + report->checks[1].num_correct);
  EXPECT_EQ(report->valence.num_correct,
            report->checks[2].num_correct + report->checks[3].num_correct);

  // arousal(active) > arousal(exhausted), recomputed clip by clip.
  ASSERT_EQ(report->checks[0].spec.axis, AffectAxis::kArousal);
  ASSERT_STREQ(report->checks[0].spec.higher_style, "active");
  int correct = 0;
  for (const char* motion : {"raise-up-left-hand", "walk-turn-left", "wave-right-hand"}) {
    for (const char* take : {"001", "002", "003"}) {
      const AffectPoint active = PointOf(LoadOrDie(DevFile(motion, "active", take)));
      const AffectPoint exhausted = PointOf(LoadOrDie(DevFile(motion, "exhausted", take)));
      correct += active.arousal > exhausted.arousal;
    }
  }
  EXPECT_EQ(report->checks[0].num_correct, correct);
  const OrdinalPair& first = report->checks[0].pairs.front();
  EXPECT_EQ(first.motion, "raise-up-left-hand");
  EXPECT_EQ(first.take, "001");
  EXPECT_EQ(report->clips[first.higher_clip].file, DevFile(first.motion, "active", "001"));
  EXPECT_EQ(report->clips[first.lower_clip].file, DevFile(first.motion, "exhausted", "001"));

  // Seven styles of nine clips, and their means are the clips' means.
  ASSERT_EQ(report->styles.size(), 7u);
  for (const StyleMean& s : report->styles) {
    EXPECT_EQ(s.num_clips, 9) << s.style;
    double sum_arousal = 0.0;
    for (const DevClipResult& c : report->clips) {
      if (c.name->style == s.style) sum_arousal += c.point.arousal;
    }
    EXPECT_NEAR(s.mean_point.arousal, sum_arousal / 9, 1e-12) << s.style;
  }

  // The correlation is over the clips' own figures, and the windows add up.
  std::vector<double> arousal, speed;
  int windows = 0, snapped = 0;
  for (const DevClipResult& c : report->clips) {
    arousal.push_back(c.point.arousal);
    speed.push_back(c.mean_root_speed);
    EXPECT_GT(c.mean_root_speed, 0.0) << c.file;
    EXPECT_LT(c.mean_root_speed, 10.0) << c.file << ": body heights per second";
    windows += c.num_windows;
    snapped += c.snapped_windows;
  }
  EXPECT_EQ(report->root_speed_spearman, SpearmanRankCorrelation(arousal, speed));
  EXPECT_EQ(report->timeline_windows, windows);
  EXPECT_EQ(report->snapped_windows, snapped);
}

TEST_F(GeneralizationOnDevSet, RootSpeedAndSnappingOfAClipAreRecomputable) {
  const std::string file = DevFile("walk-turn-left", "youthful", "002");
  GeneralizationOptions options;
  auto report = EvaluateDevSet(*model_, {file}, options);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  ASSERT_EQ(report->clips.size(), 1u);
  const DevClipResult& r = report->clips[0];
  const Clip clip = LoadOrDie(file);

  auto features = ExtractClipFeatures(clip);
  ASSERT_TRUE(features.ok()) << features.status().ToString();
  const int column = FindFeature("pelvis_speed.mean");
  ASSERT_GE(column, 0);
  EXPECT_NEAR(r.mean_root_speed, features->windows.values.col(column).mean(), 1e-12);

  auto analysis = AnalyzeClip(*model_, clip);
  ASSERT_TRUE(analysis.ok());
  EXPECT_EQ(r.point.valence, analysis->point.valence);
  EXPECT_EQ(r.point.arousal, analysis->point.arousal);
  ASSERT_EQ(r.num_windows, static_cast<int>(analysis->timeline.size()));
  int snapped = 0;
  for (const WindowPrediction& w : analysis->timeline) {
    bool near = false;
    for (const EmotionCentre& e : model_->emotions) {
      near = near || std::hypot(w.point.valence - e.point.valence,
                                w.point.arousal - e.point.arousal) <= options.snap_tolerance;
    }
    snapped += near;
  }
  EXPECT_EQ(r.snapped_windows, snapped);
  // One clip: no rank order to correlate.
  EXPECT_TRUE(std::isnan(report->root_speed_spearman));
}

TEST_F(GeneralizationOnDevSet, TempoSweepGivesExactlyThePointsOfPlayedAtSpeedClips) {
  const std::vector<std::string> files = OneMotion();
  GeneralizationOptions options;
  auto sweep = RunTempoSweep(*model_, files, options);
  ASSERT_TRUE(sweep.ok()) << sweep.status().ToString();
  EXPECT_EQ(sweep->speeds, options.tempo_speeds);
  ASSERT_EQ(sweep->clips.size(), files.size());
  int increasing = 0;
  for (size_t i = 0; i < files.size(); ++i) {
    const TempoSweepClip& c = sweep->clips[i];
    EXPECT_EQ(c.file, files[i]);
    ASSERT_EQ(c.points.size(), options.tempo_speeds.size());
    const Clip clip = LoadOrDie(files[i]);
    bool strictly = true;
    for (size_t k = 0; k < options.tempo_speeds.size(); ++k) {
      auto played = PlayedAtSpeed(clip, options.tempo_speeds[k]);
      ASSERT_TRUE(played.ok());
      const AffectPoint want = PointOf(*played);
      EXPECT_EQ(c.points[k].valence, want.valence) << files[i] << " at " << options.tempo_speeds[k];
      EXPECT_EQ(c.points[k].arousal, want.arousal) << files[i] << " at " << options.tempo_speeds[k];
      if (k > 0) strictly = strictly && c.points[k].arousal > c.points[k - 1].arousal;
    }
    EXPECT_EQ(c.strictly_increasing, strictly) << files[i];
    increasing += strictly;
  }
  EXPECT_EQ(sweep->num_strictly_increasing, increasing);
  EXPECT_EQ(sweep->failing.size(), files.size() - increasing);
}

TEST_F(GeneralizationOnDevSet, ResultsDoNotDependOnThreadCount) {
  const std::vector<std::string> files = OneMotion();
  GeneralizationOptions one, two;
  one.num_threads = 1;
  two.num_threads = 2;
  auto a = EvaluateGeneralization(*model_, files, files, one);
  auto b = EvaluateGeneralization(*model_, files, files, two);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  ASSERT_EQ(a->dev.clips.size(), b->dev.clips.size());
  for (size_t i = 0; i < a->dev.clips.size(); ++i) {
    EXPECT_EQ(a->dev.clips[i].file, b->dev.clips[i].file);
    EXPECT_EQ(a->dev.clips[i].point.arousal, b->dev.clips[i].point.arousal);
    EXPECT_EQ(a->dev.clips[i].mean_root_speed, b->dev.clips[i].mean_root_speed);
  }
  ASSERT_EQ(a->tempo.clips.size(), b->tempo.clips.size());
  for (size_t i = 0; i < a->tempo.clips.size(); ++i) {
    for (size_t k = 0; k < a->tempo.clips[i].points.size(); ++k) {
      EXPECT_EQ(a->tempo.clips[i].points[k].arousal, b->tempo.clips[i].points[k].arousal);
    }
  }
  EXPECT_EQ(a->perturbation.noise.displacements, b->perturbation.noise.displacements);
  EXPECT_EQ(a->perturbation.trim.displacements, b->perturbation.trim.displacements);
}

TEST_F(GeneralizationOnDevSet, NoiseIsSeededNonzeroAndOnlyOnTranslationChannels) {
  const Clip clip = LoadOrDie(DevFile("walk-turn-left", "normal", "001"));
  ASSERT_GT(clip.skeleton().num_translated_joints(), 0);
  const double std_units = 0.1;
  auto a = WithTranslationNoise(clip, std_units, 42);
  auto b = WithTranslationNoise(clip, std_units, 42);
  auto c = WithTranslationNoise(clip, std_units, 43);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(a->translations(), b->translations()) << "same seed, different noise";
  EXPECT_NE(a->translations(), c->translations()) << "the seed is not used";
  EXPECT_EQ(a->local_rotations().size(), clip.local_rotations().size());
  // Clip::Create renormalises the quaternions, which may move the last bit.
  for (size_t i = 0; i < clip.local_rotations().size(); ++i) {
    ASSERT_LE((a->local_rotations()[i].coeffs() - clip.local_rotations()[i].coeffs())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-15)
        << "rotations must not get noise";
  }
  // Every joint here has X/Y/Z position channels: the differences are
  // N(0, std_units^2) samples.
  double sum = 0.0, sum_sq = 0.0;
  int n = 0;
  for (size_t i = 0; i < clip.translations().size(); ++i) {
    const Eigen::Vector3d d = a->translations()[i] - clip.translations()[i];
    for (int k = 0; k < 3; ++k) {
      sum += d[k];
      sum_sq += d[k] * d[k];
      ++n;
    }
  }
  ASSERT_GT(n, 1000);
  EXPECT_NEAR(sum / n, 0.0, 5 * std_units / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sum_sq / n), std_units, 0.05 * std_units);
}

TEST_F(GeneralizationOnDevSet, OneMillimetreIsConvertedToTheFileUnit) {
  const Clip cm = LoadOrDie(DevFile("walk-turn-left", "normal", "001"));
  auto in_cm = AnalyzeClip(*model_, cm);
  auto in_m = AnalyzeClip(*model_, Rescaled(cm, 0.01));
  ASSERT_TRUE(in_cm.ok() && in_m.ok());
  ASSERT_EQ(in_cm->body.unit_name, "cm");
  ASSERT_EQ(in_m->body.unit_name, "m");
  EXPECT_NEAR(MillimetresInFileUnits(1.0, in_cm->body), 0.1, 1e-12);
  EXPECT_NEAR(MillimetresInFileUnits(1.0, in_m->body), 0.001, 1e-15);
}

TEST_F(GeneralizationOnDevSet, PerturbationsAreDeterministicAndMeasureThePoint) {
  const std::vector<std::string> files = OneMotion();
  GeneralizationOptions options;
  auto a = RunPerturbationChecks(*model_, files, options);
  auto b = RunPerturbationChecks(*model_, files, options);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(a->files, files);
  EXPECT_EQ(a->noise.displacements, b->noise.displacements);
  EXPECT_EQ(a->trim.displacements, b->trim.displacements);
  ASSERT_EQ(a->trim.displacements.size(), files.size());

  // The trim figure of the first clip, recomputed.
  const Clip clip = LoadOrDie(files[0]);
  auto trimmed = WithoutFirstFrames(clip, 1);
  ASSERT_TRUE(trimmed.ok());
  ASSERT_EQ(trimmed->num_frames(), clip.num_frames() - 1);
  EXPECT_LE((trimmed->local_rotation(0, 3).coeffs() - clip.local_rotation(1, 3).coeffs())
                .cwiseAbs()
                .maxCoeff(),
            1e-15);
  const AffectPoint base = PointOf(clip), cut = PointOf(*trimmed);
  EXPECT_EQ(a->trim.displacements[0],
            std::hypot(cut.valence - base.valence, cut.arousal - base.arousal));

  // Median of three is the middle one; max is the largest.
  std::vector<double> sorted = a->noise.displacements;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(a->noise.median, sorted[1]);
  EXPECT_EQ(a->noise.max, sorted[2]);
  EXPECT_FALSE(WithoutFirstFrames(clip, clip.num_frames()).ok());
}

TEST_F(GeneralizationOnDevSet, UnreadableFilesAreErrorsNamingThem) {
  const std::string missing = scratch_ + "/dataset-2_walk_active_001.bvh";
  std::filesystem::remove(missing);
  const std::string garbage = scratch_ + "/not_motion.bvh";
  std::ofstream(garbage) << "HIERARCHY\nthis is not a skeleton\n";
  for (const std::string& bad : {missing, garbage}) {
    const std::vector<std::string> files = {DevFile("wave-right-hand", "active", "001"), bad};
    auto dev = EvaluateDevSet(*model_, files, GeneralizationOptions());
    ASSERT_FALSE(dev.ok());
    EXPECT_NE(dev.status().message().find(bad), std::string::npos) << dev.status().message();
    auto sweep = RunTempoSweep(*model_, files, GeneralizationOptions());
    ASSERT_FALSE(sweep.ok());
    EXPECT_NE(sweep.status().message().find(bad), std::string::npos) << sweep.status().message();
    auto perturb = RunPerturbationChecks(*model_, files, GeneralizationOptions());
    ASSERT_FALSE(perturb.ok());
    EXPECT_NE(perturb.status().message().find(bad), std::string::npos)
        << perturb.status().message();
  }
  auto listed = ListBvhFiles(missing);
  ASSERT_FALSE(listed.ok());
  EXPECT_NE(listed.status().message().find(missing), std::string::npos);
}

TEST_F(GeneralizationOnDevSet, TooShortClipsAreSkippedByNameAndTheRestAnalysed) {
  const std::string good = DevFile("wave-right-hand", "active", "001");
  const Clip clip = LoadOrDie(good);
  // Three frames cannot be analysed at all; four can at speed 1, but not
  // once played faster or trimmed.
  auto three = WithoutFirstFrames(clip, clip.num_frames() - 3);
  auto four = WithoutFirstFrames(clip, clip.num_frames() - 4);
  ASSERT_TRUE(three.ok() && four.ok());
  const std::string three_file = WriteClip(*three, "dataset-2_wave-right-hand_exhausted_001.bvh");
  const std::string four_file = WriteClip(*four, "four_frames.bvh");

  auto dev = EvaluateDevSet(*model_, {good, three_file, four_file}, GeneralizationOptions());
  ASSERT_TRUE(dev.ok()) << dev.status().ToString();
  ASSERT_EQ(dev->skipped.size(), 1u);
  EXPECT_EQ(dev->skipped[0].file, three_file);
  EXPECT_FALSE(dev->skipped[0].reason.empty());
  ASSERT_EQ(dev->clips.size(), 2u);
  EXPECT_EQ(dev->clips[0].file, good);
  EXPECT_EQ(dev->clips[1].file, four_file);
  // The four-frame clip does not follow the naming scheme: analysed, but in
  // no check; the skipped one leaves "active" without a partner.
  EXPECT_EQ(dev->unnamed, std::vector<std::string>{four_file});
  for (const OrdinalCheckResult& c : dev->checks) EXPECT_TRUE(c.pairs.empty());

  auto sweep = RunTempoSweep(*model_, {three_file, four_file, good}, GeneralizationOptions());
  ASSERT_TRUE(sweep.ok()) << sweep.status().ToString();
  ASSERT_EQ(sweep->skipped.size(), 2u);
  EXPECT_EQ(sweep->skipped[0].file, three_file);
  EXPECT_EQ(sweep->skipped[1].file, four_file);
  EXPECT_NE(sweep->skipped[1].reason.find("at speed"), std::string::npos)
      << sweep->skipped[1].reason;
  ASSERT_EQ(sweep->clips.size(), 1u);
  EXPECT_EQ(sweep->clips[0].file, good);

  auto perturb =
      RunPerturbationChecks(*model_, {three_file, four_file, good}, GeneralizationOptions());
  ASSERT_TRUE(perturb.ok()) << perturb.status().ToString();
  ASSERT_EQ(perturb->skipped.size(), 2u);
  EXPECT_EQ(perturb->skipped[1].file, four_file);
  EXPECT_NE(perturb->skipped[1].reason.find("after trimming"), std::string::npos)
      << perturb->skipped[1].reason;
  EXPECT_EQ(perturb->files, std::vector<std::string>{good});
}

TEST_F(GeneralizationOnDevSet, ListBvhFilesSortsAFolderAndPassesAFile) {
  auto folder = ListBvhFiles(DevDir());
  ASSERT_TRUE(folder.ok()) << folder.status().ToString();
  EXPECT_TRUE(std::is_sorted(folder->begin(), folder->end()));
  EXPECT_EQ(folder->front(), DevFile("raise-up-left-hand", "active", "001"));
  const std::string one = DevFile("wave-right-hand", "normal", "002");
  auto file = ListBvhFiles(one);
  ASSERT_TRUE(file.ok());
  EXPECT_EQ(*file, std::vector<std::string>{one});
  const std::string empty = scratch_ + "/empty_folder";
  std::filesystem::create_directories(empty);
  auto none = ListBvhFiles(empty);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find(empty), std::string::npos);
}

}  // namespace
}  // namespace circumplex
