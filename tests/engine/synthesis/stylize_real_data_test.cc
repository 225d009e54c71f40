// The stylizer on the shared data: effectiveness over the manifest's
// `normal` clips and the CMU clips, naturalness of every edit, and the
// direction of the edits. Figures are printed (the issue asks for them) and
// asserted.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/features/body_track.h"
#include "engine/features/features.h"
#include "engine/model/clip_analysis.h"
#include "engine/motion/bvh.h"
#include "engine/synthesis/stylize.h"
#include "tests/engine/synthesis/stylize_fixtures.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

const char* const kTargets[] = {"happy", "sad", "angry", "tired"};

// Pinned effectiveness (see EffectivenessOnTheNormalClips): what the
// implementation reaches with models/default.bundle, less a small margin,
// so that a regression fails. Closer counts are of 44 (Bandai) or 12 (CMU)
// edits; reductions are the mean of (d_input - d_output) / d_input. These
// edits are training clips judged by the model that steered them, so they
// no longer choose defaults (stylize_unseen_test.cc judges unseen clips by
// another model and by motion cues); they guard against regressions.
constexpr int kSinglePassCloser = 31;          // reaches 33
constexpr double kSinglePassReduction = 0.04;  // reaches 0.055
constexpr int kLoopCloser = 33;                // reaches 35 (80%)
constexpr double kLoopReduction = 0.06;        // reaches 0.074
constexpr int kCmuSinglePassCloser = 10;       // reaches 11
constexpr int kCmuCloser = 10;                 // reaches 11
constexpr double kCmuReduction = 0.03;         // reaches 0.045

struct Effectiveness {
  int edits = 0;
  int closer = 0;               // re-analysed distance to the target shrank
  double mean_reduction = 0.0;  // mean of (d_input - d_output) / d_input
  // Naturalness maxima over the edits (for the report).
  double max_bone_error = 0.0, max_sliding_excess = -1.0, max_step_deg = 0.0;
  double lowest_foot_cm = 1e300;
};

// Stylizes every clip towards every target with `options` (target filled
// in), checks each edit's naturalness, and sums up the effectiveness.
Effectiveness RunEdits(const Model& model, const std::vector<std::string>& files,
                       StylizeOptions options, const char* label) {
  Effectiveness e;
  for (const std::string& file : files) {
    Result<Clip> clip = LoadBvhClip(file);
    EXPECT_TRUE(clip.ok()) << clip.status().ToString();
    if (!clip.ok()) continue;
    const std::string name = file.substr(file.rfind('/') + 1);
    for (const char* word : kTargets) {
      options.target = WordPoint(*FindWord(word));
      const Result<StylizeResult> r = Stylize(model, *clip, options);
      EXPECT_TRUE(r.ok()) << name << " " << word << ": " << r.status().ToString();
      if (!r.ok()) continue;
      const double before = Distance(r->input, r->target);
      const double after = Distance(r->achieved, r->target);
      ++e.edits;
      e.closer += after < before ? 1 : 0;
      e.mean_reduction += (before - after) / before;
      const testing::Naturalness n = testing::MeasureNaturalness(*clip, *r);
      testing::ExpectNatural(n, name + " " + word);
      e.max_bone_error = std::max(e.max_bone_error, n.max_bone_error);
      if (n.sliding_input > 0.0) {
        e.max_sliding_excess =
            std::max(e.max_sliding_excess, n.sliding_output / n.sliding_input - 1.0);
      }
      e.max_step_deg = std::max(e.max_step_deg, n.max_step_deg);
      e.lowest_foot_cm = std::min(e.lowest_foot_cm, n.min_foot_output_cm);
      std::printf(
          "[%s] %-36s %-6s d %.2f -> %.2f  tempo %.2f passes %d  bones %.1e slide %.4f/%.4f "
          "step %.1f deg foot %.1f/%.1f cm\n",
          label, name.c_str(), word, before, after, r->diagnostics.tempo, r->diagnostics.passes,
          n.max_bone_error, n.sliding_input, n.sliding_output, n.max_step_deg, n.min_foot_input_cm,
          n.min_foot_output_cm);
    }
  }
  if (e.edits > 0) e.mean_reduction /= e.edits;
  std::printf("[%s] %d edits: %d closer to the target (%.0f%%), mean distance reduction %.0f%%\n",
              label, e.edits, e.closer, 100.0 * e.closer / std::max(e.edits, 1),
              100.0 * e.mean_reduction);
  std::printf(
      "[%s] naturalness maxima: bone error %.1e, sliding %+.0f%% vs input, largest step "
      "%.1f deg, lowest foot %.1f cm\n",
      label, e.max_bone_error, 100.0 * e.max_sliding_excess, e.max_step_deg, e.lowest_foot_cm);
  return e;
}

class StylizeRealDataTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!testing::HaveData()) GTEST_SKIP() << "no shared data at " << testing::DataDir();
    model_ = testing::StylizeModel();
    ASSERT_NE(model_, nullptr);
  }
  const Model* model_ = nullptr;
};

// The 44 edits of the issue (11 `normal` clips x happy, sad, angry, tired)
// with the paper's single pass, then with the default options (the closed
// loop, StylizeOptions::max_passes), judged by the committed model. Its
// cue ridge reads every clip near the centre, so distances to targets on
// the rim shrink by little even when the edit goes the right way.
TEST_F(StylizeRealDataTest, EffectivenessOnTheNormalClips) {
  const std::vector<std::string> files = testing::NormalClips();
  ASSERT_EQ(files.size(), 11u);
  StylizeOptions single;
  single.max_passes = 1;
  const Effectiveness one = RunEdits(*model_, files, single, "1 pass");
  EXPECT_EQ(one.edits, 44);
  EXPECT_GE(one.closer, kSinglePassCloser);
  EXPECT_GE(one.mean_reduction, kSinglePassReduction);
  const Effectiveness loop = RunEdits(*model_, files, StylizeOptions{}, "default");
  EXPECT_EQ(loop.edits, 44);
  EXPECT_GE(loop.closer, kLoopCloser);
  EXPECT_GE(loop.mean_reduction, kLoopReduction);
}

// The three CMU clips (another skeleton, 120 Hz, one in metres): every edit
// natural, with one pass and with the default options.
TEST_F(StylizeRealDataTest, CmuClips) {
  const std::vector<std::string> files = testing::ListBvh("cmu-131");
  ASSERT_EQ(files.size(), 3u);
  StylizeOptions single;
  single.max_passes = 1;
  const Effectiveness one = RunEdits(*model_, files, single, "cmu 1 pass");
  EXPECT_EQ(one.edits, 12);
  EXPECT_GE(one.closer, kCmuSinglePassCloser);
  const Effectiveness e = RunEdits(*model_, files, StylizeOptions{}, "cmu default");
  EXPECT_EQ(e.edits, 12);
  EXPECT_GE(e.closer, kCmuCloser);
  EXPECT_GE(e.mean_reduction, kCmuReduction);
}

// What the edits do to the body, averaged over the 11 `normal` clips:
// towards happy the hands rise and the body expands; towards sad speeds
// fall, the body contracts and the torso does not rise.
TEST_F(StylizeRealDataTest, DirectionOfTheEdits) {
  struct Measures {
    double hand_height = 0, torso_height = 0, speed = 0, volume = 0;
  };
  auto measure = [](const Clip& clip) {
    Measures m;
    const Result<ClipFeatures> f = ExtractClipFeatures(clip);
    EXPECT_TRUE(f.ok());
    if (!f.ok()) return m;
    auto mean = [&](const char* name) { return f->windows.values.col(FindFeature(name)).mean(); };
    m.speed =
        (mean("pelvis_speed.mean") + mean("hand_speed_left.mean") + mean("hand_speed_right.mean")) /
        3;
    m.volume = mean("volume_all_joints.mean");
    m.torso_height = mean("torso_height.mean");
    // Hand height above the floor, body heights, over every analysed frame.
    const Result<BodyTrack> track = BuildBodyTrack(clip, f->map, f->body);
    EXPECT_TRUE(track.ok());
    if (!track.ok()) return m;
    for (int k = 0; k < track->num_frames; ++k) {
      m.hand_height +=
          0.5 * (track->at(k, BodyPart::kLeftHand).z() + track->at(k, BodyPart::kRightHand).z());
    }
    m.hand_height /= track->num_frames;
    return m;
  };
  const std::vector<std::string> files = testing::NormalClips();
  for (const char* word : {"happy", "sad"}) {
    Measures change;
    for (const std::string& file : files) {
      const Result<Clip> clip = LoadBvhClip(file);
      ASSERT_TRUE(clip.ok());
      StylizeOptions o;
      o.target = WordPoint(*FindWord(word));
      const Result<StylizeResult> r = Stylize(*model_, *clip, o);
      ASSERT_TRUE(r.ok()) << r.status().ToString();
      const Measures a = measure(*clip), b = measure(r->clip);
      change.hand_height += (b.hand_height - a.hand_height) / files.size();
      change.torso_height += (b.torso_height - a.torso_height) / files.size();
      change.speed += (b.speed - a.speed) / files.size();
      change.volume += (b.volume - a.volume) / files.size();
    }
    std::printf(
        "towards %s (mean over %zu clips): hand height %+.4f, torso height %+.4f body "
        "heights; speed %+.3f body heights/s; volume %+.4f body heights^3\n",
        word, files.size(), change.hand_height, change.torso_height, change.speed, change.volume);
    if (std::string(word) == "happy") {
      EXPECT_GT(change.hand_height, 0.01);  // ~2 cm for a 1.7 m body
      EXPECT_GT(change.volume, 0.0);
    } else {
      EXPECT_LT(change.speed, 0.0);
      EXPECT_LT(change.volume, 0.0);
      EXPECT_LE(change.torso_height, 0.0);
    }
  }
}

}  // namespace
}  // namespace circumplex
