// Edits of clips the model never saw, judged by something that did not
// steer them.
//
// The closed loop optimises the analyser (models/default.bundle), so its
// own reading of an edit is no proof. Here 44 edits (the dev set's 9
// `normal` clips of another capture, and the two CMU walks, towards happy,
// sad, angry and tired) are judged by:
//   - a second model over other inputs: a ridge over all 121 derived
//     features (kinematics logged, ridge 300), fitted in the test on the
//     same manifest (CueRidgeOptions::all_features): closer to the target
//     by it, or not;
//   - the motion cues (motion_cues.h): hand and root speed down towards sad
//     and tired, up towards angry; torso height up towards happy, down
//     towards sad; and the tempo: never faster towards a lower arousal,
//     never slower towards a higher one;
//   - the naturalness measures every edit must pass.
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/model/cue_ridge.h"
#include "engine/motion/bvh.h"
#include "engine/synthesis/motion_cues.h"
#include "tests/engine/synthesis/stylize_fixtures.h"

namespace circumplex {
namespace {

// Measured on this machine with the committed bundle (the closing note of
// the issue has the per-edit table); the bounds sit a little below.
constexpr int kMinJudgedCloser = 40;  // of 44; 42 measured (mean reduction 10%)
constexpr int kMinCuesRight = 42;     // of 44; 44 measured

const CueRidge* Judge() {
  static const std::optional<CueRidge> judge = []() -> std::optional<CueRidge> {
    Result<Manifest> manifest = LoadManifest(testing::DataDir() + "/bandai-namco-1/emotions.csv");
    if (!manifest.ok()) return std::nullopt;
    TrainingOptions options;
    Result<TrainingSet> set = ExtractTrainingSet(*manifest, options);
    if (!set.ok()) return std::nullopt;
    Eigen::MatrixXd rows(set->clips.size(), kNumDerivedFeatures);
    Eigen::MatrixXd targets(set->clips.size(), 2);
    for (size_t i = 0; i < set->clips.size(); ++i) {
      rows.row(i) = set->clips[i].features.windows.values.colwise().mean();
      targets(i, 0) = set->clips[i].target.valence;
      targets(i, 1) = set->clips[i].target.arousal;
    }
    CueRidgeOptions o;
    o.all_features = true;
    o.ridge = 300;
    Result<CueRidge> fitted = FitCueRidge(rows, targets, o);
    if (!fitted.ok()) return std::nullopt;
    return std::move(fitted).value();
  }();
  return judge ? &*judge : nullptr;
}

struct Judged {
  AffectPoint point;
  MotionCues cues;
};

Judged JudgeClip(const CueRidge& judge, const Clip& clip) {
  const Result<ClipFeatures> f = ExtractClipFeatures(clip);
  EXPECT_TRUE(f.ok()) << f.status().ToString();
  if (!f.ok()) return {};
  return {judge.Predict(f->windows.values.colwise().mean().transpose()),
          MeasureMotionCues(f->windows)};
}

// What a viewer expects of each target, whatever the clip: the axes where
// the word lies clearly off the centre (|coordinate| >= 0.3).
CueRequest ExpectedCues(const AffectPoint& target) {
  return RequestedCues(AffectPoint{}, target, 0.3);
}

std::vector<std::string> UnseenClips() {
  std::vector<std::string> out;
  for (const char* motion : {"walk-turn-left", "wave-right-hand", "raise-up-left-hand"}) {
    for (const char* take : {"001", "002", "003"}) {
      out.push_back(testing::DataDir() + "/bandai-namco-2-dev/bvh/dataset-2_" + motion +
                    "_normal_" + take + ".bvh");
    }
  }
  out.push_back(testing::DataDir() + "/cmu-131/131_01.bvh");
  out.push_back(testing::DataDir() + "/cmu-131/131_02.bvh");
  return out;
}

TEST(StylizeUnseenTest, EditsMoveTheJudgeAndTheCuesTheRequestedWay) {
  if (!testing::HaveData()) GTEST_SKIP() << "no shared data at " << testing::DataDir();
  const Model* model = testing::StylizeModel();
  ASSERT_NE(model, nullptr);
  const CueRidge* judge = Judge();
  ASSERT_NE(judge, nullptr);
  int edits = 0, closer = 0, cues_right = 0;
  double reduction = 0;
  for (const std::string& file : UnseenClips()) {
    const Result<Clip> clip = LoadBvhClip(file);
    ASSERT_TRUE(clip.ok()) << clip.status().ToString();
    const Judged before = JudgeClip(*judge, *clip);
    for (const char* word : {"happy", "sad", "angry", "tired"}) {
      StylizeOptions o;
      o.target = WordPoint(*FindWord(word));
      const Result<StylizeResult> r = Stylize(*model, *clip, o);
      ASSERT_TRUE(r.ok()) << file << " " << word << ": " << r.status().ToString();
      const Judged after = JudgeClip(*judge, r->clip);
      const double d0 = Distance(before.point, o.target);
      const double d1 = Distance(after.point, o.target);
      const CueRequest expected = ExpectedCues(o.target);
      std::string reversed = ReversedCue(before.cues, after.cues, expected);
      const double tempo = r->diagnostics.tempo;
      if (reversed.empty() && expected.arousal < 0 && tempo > 1.0) reversed = "faster";
      if (reversed.empty() && expected.arousal > 0 && tempo < 1.0) reversed = "slower";
      ++edits;
      closer += d1 < d0 ? 1 : 0;
      reduction += (d0 - d1) / d0;
      cues_right += reversed.empty() ? 1 : 0;
      testing::ExpectNatural(testing::MeasureNaturalness(*clip, *r), file + " " + word);
      std::printf("%-44s %-6s judge %.3f -> %.3f  steering %.3f -> %.3f  tempo %.2f  %s\n",
                  file.substr(file.rfind('/') + 1).c_str(), word, d0, d1,
                  Distance(r->input, o.target), Distance(r->achieved, o.target), tempo,
                  reversed.empty() ? "cues right" : reversed.c_str());
    }
  }
  std::printf(
      "%d edits: %d closer by the judge (%.0f%%, mean reduction %.0f%%), cues right in %d "
      "(%.0f%%)\n",
      edits, closer, 100.0 * closer / edits, 100.0 * reduction / edits, cues_right,
      100.0 * cues_right / edits);
  EXPECT_EQ(edits, 44);
  EXPECT_GE(closer, kMinJudgedCloser);
  EXPECT_GE(cues_right, kMinCuesRight);
}

// Whatever the analyser reads, a lower-arousal target (bored, calm) never
// speeds a clip up and a higher one (excited, afraid) never slows it down
// (StylizeOptions::cue_guard).
TEST(StylizeUnseenTest, TempoFollowsTheRequestedArousal) {
  if (!testing::HaveData()) GTEST_SKIP() << "no shared data at " << testing::DataDir();
  const Model* model = testing::StylizeModel();
  ASSERT_NE(model, nullptr);
  for (const std::string& file : UnseenClips()) {
    const Result<Clip> clip = LoadBvhClip(file);
    ASSERT_TRUE(clip.ok());
    for (const char* word : {"bored", "calm", "excited", "afraid"}) {
      StylizeOptions o;
      o.target = WordPoint(*FindWord(word));
      o.max_passes = 2;
      const Result<StylizeResult> r = Stylize(*model, *clip, o);
      ASSERT_TRUE(r.ok()) << r.status().ToString();
      // Every clip here starts within 0.5 of the centre once its
      // confidence is weighed (EditOrigin in stylize.cc), so the words'
      // own signs say which way each edit goes.
      if (o.target.arousal < 0) {
        EXPECT_LE(r->diagnostics.tempo, 1.0) << file << " " << word;
      } else {
        EXPECT_GE(r->diagnostics.tempo, 1.0) << file << " " << word;
      }
    }
  }
}

// Fast motions stay natural: every dataset-1 run and dash clip (30, of
// every style, 14 of them outside the manifest) edited towards the two
// arousal extremes, where the time warp and the spatial edits are largest.
TEST(StylizeUnseenTest, RunsAndDashesStayNatural) {
  if (!testing::HaveData()) GTEST_SKIP() << "no shared data at " << testing::DataDir();
  const Model* model = testing::StylizeModel();
  ASSERT_NE(model, nullptr);
  int edits = 0;
  for (const std::string& file : testing::ListBvh("bandai-namco-1/bvh")) {
    const std::string name = file.substr(file.rfind('/') + 1);
    if (name.find("_run_") == std::string::npos && name.find("_dash_") == std::string::npos) {
      continue;
    }
    const Result<Clip> clip = LoadBvhClip(file);
    ASSERT_TRUE(clip.ok()) << clip.status().ToString();
    for (const char* word : {"angry", "tired"}) {
      StylizeOptions o;
      o.target = WordPoint(*FindWord(word));
      const Result<StylizeResult> r = Stylize(*model, *clip, o);
      ASSERT_TRUE(r.ok()) << name << " " << word << ": " << r.status().ToString();
      const testing::Naturalness n = testing::MeasureNaturalness(*clip, *r);
      testing::ExpectNatural(n, name + " " + word);
      ++edits;
    }
  }
  EXPECT_EQ(edits, 60);
}

}  // namespace
}  // namespace circumplex
