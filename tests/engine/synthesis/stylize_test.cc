#include "engine/synthesis/stylize.h"
#include "engine/synthesis/time_warp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "engine/features/body_track.h"
#include "engine/features/features.h"
#include "engine/model/clip_analysis.h"
#include "engine/model/feature_attribution.h"
#include "engine/motion/bvh.h"
#include "engine/motion/rotation.h"
#include "tests/engine/synthesis/stylize_fixtures.h"
#include "tests/support/test_data.h"
#include "tests/support/time_scale.h"

namespace circumplex {
namespace {

using Clock = std::chrono::steady_clock;

std::string Bandai(const std::string& name) {
  return testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_" + name + ".bvh";
}

// Largest rotation (degrees) and translation (file units) difference.
void ExpectSameClip(const Clip& a, const Clip& b, double tol) {
  ASSERT_EQ(a.num_frames(), b.num_frames());
  ASSERT_EQ(a.num_joints(), b.num_joints());
  double worst_rad = 0.0, worst_units = 0.0;
  for (int f = 0; f < a.num_frames(); ++f) {
    for (int j = 0; j < a.num_joints(); ++j) {
      worst_rad = std::max(worst_rad, QuaternionAngleRad(a.local_rotation(f, j).conjugate() *
                                                         b.local_rotation(f, j)));
    }
  }
  for (size_t i = 0; i < a.translations().size(); ++i) {
    worst_units = std::max(worst_units, (a.translations()[i] - b.translations()[i]).norm());
  }
  EXPECT_LT(worst_rad, tol);
  EXPECT_LT(worst_units, tol);
}

class StylizeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!testing::HaveData()) GTEST_SKIP() << "no shared data at " << testing::DataDir();
    model_ = testing::StylizeModel();
    ASSERT_NE(model_, nullptr) << "no model: models/default.bundle missing and training failed";
  }
  Clip Load(const std::string& path) {
    Result<Clip> clip = LoadBvhClip(path);
    EXPECT_TRUE(clip.ok()) << clip.status().ToString();
    return std::move(clip).value();
  }
  const Model* model_ = nullptr;
};

TEST(StylizeOptionsTest, ValidateNamesTheOption) {
  EXPECT_TRUE(StylizeOptions().Validate().ok());
  auto refused = [](auto edit, const std::string& name) {
    StylizeOptions o;
    edit(o);
    const Status s = o.Validate();
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << name;
    EXPECT_NE(s.message().find(name), std::string::npos) << s.message();
  };
  refused([](StylizeOptions& o) { o.target = {0.9, 0.9}; }, "target");
  refused([](StylizeOptions& o) { o.target.valence = std::nan(""); }, "target");
  refused([](StylizeOptions& o) { o.strength = -0.1; }, "strength");
  refused([](StylizeOptions& o) { o.strength = 2.5; }, "strength");
  refused([](StylizeOptions& o) { o.keyframe_stride = 0; }, "keyframe_stride");
  refused([](StylizeOptions& o) { o.pelvis_range.min = 1.1; }, "pelvis");
  refused([](StylizeOptions& o) { o.torso_range.max = 0.9; }, "torso");
  refused([](StylizeOptions& o) { o.hand_range.min = 0.0; }, "hand");
  refused([](StylizeOptions& o) { o.tempo_range.max = std::nan(""); }, "tempo");
  refused([](StylizeOptions& o) { o.hand_range.max = 10.5; },
          "StylizeOptions.hand_range.max must be in [1, 10], got 10.5");
  refused([](StylizeOptions& o) { o.pelvis_range.min = 0.05; }, "pelvis");
  // A tempo floor bounds how many frames an edit can add.
  refused([](StylizeOptions& o) { o.tempo_range.min = 0.2; },
          "StylizeOptions.tempo_range.min must be in [0.25, 1], got 0.2");
  refused([](StylizeOptions& o) { o.tempo_range.max = 4.5; }, "tempo");
  refused([](StylizeOptions& o) { o.max_solver_iterations = 0; }, "max_solver_iterations");
  refused([](StylizeOptions& o) { o.max_passes = 0; }, "max_passes");
  refused([](StylizeOptions& o) { o.pass_tolerance = -1; }, "pass_tolerance");
  refused([](StylizeOptions& o) { o.max_new_step_deg = 0; }, "max_new_step_deg");
  refused([](StylizeOptions& o) { o.max_new_step_deg = 181; }, "max_new_step_deg");
  refused([](StylizeOptions& o) { o.coefficient_smoothing_keyframes = -1; }, "smoothing");
  EXPECT_STREQ(StylizeStageName(StylizeStage::kIk), "ik");
}

TEST(StylizeOptionsTest, ValidateNamesTheFieldAsTheCallerSays) {
  StylizeOptions o;
  o.strength = 3;
  auto flag = [](std::string_view field) { return "--" + std::string(field); };
  EXPECT_EQ(o.Validate(flag).message(), "--strength must be in [0, 2], got 3");
  o.strength = 1;
  o.pelvis_range = {0.7, 0.9};
  EXPECT_EQ(o.Validate(flag).message(), "--pelvis_range.max must be in [1, 10], got 0.9");
}

// A rig whose hand names defeat matching: the overrides set on the clip
// carry it through analysis, editing and into the output clip.
TEST_F(StylizeTest, HumanoidOverridesTravelWithTheClip) {
  const std::string path = Bandai("walk_normal_002");
  std::string text = testing::ReadFileOrDie(path);
  for (const auto& [from, to] : {std::pair{"Hand_L", "Paw_L"}, std::pair{"Hand_R", "Paw_R"}}) {
    const size_t at = text.find(std::string("JOINT ") + from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at + 6, std::string(from).size(), to);
  }
  Result<RawBvh> raw = ParseBvh(text, "paws.bvh");
  ASSERT_TRUE(raw.ok()) << raw.status().ToString();
  Result<Clip> clip = BuildClip(*raw);
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  StylizeOptions o;
  o.target = WordPoint(*FindWord("sad"));

  const Result<StylizeResult> unmapped = Stylize(*model_, *clip, o);
  ASSERT_FALSE(unmapped.ok());
  EXPECT_NE(unmapped.status().message().find("left_hand"), std::string::npos)
      << unmapped.status().ToString();

  Result<HumanoidOverrides> overrides =
      ParseHumanoidOverrides("left_hand = Paw_L\nright_hand = Paw_R\n", "paws.map");
  ASSERT_TRUE(overrides.ok()) << overrides.status().ToString();
  clip->set_humanoid_overrides(*overrides);
  const Result<StylizeResult> r = Stylize(*model_, *clip, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_LT(Distance(r->achieved, r->target), Distance(r->input, r->target));
  const HumanoidOverrides& kept = r->clip.skeleton().humanoid_overrides();
  ASSERT_EQ(kept.entries.size(), 2u);
  EXPECT_EQ(kept.entries[0].first, BodyPart::kLeftHand);
  EXPECT_EQ(kept.entries[1].second, "Paw_R");
}

// The explanation of an edit: each rule's spread over the keyframes, and
// the features most asked for with what the output achieved, measured
// against the caller's input whichever pass was returned.
TEST_F(StylizeTest, TheDiagnosticsExplainWhatChanged) {
  const Clip clip = Load(Bandai("walk_normal_002"));
  StylizeOptions o;
  o.target = WordPoint(*FindWord("excited"));
  const Result<StylizeResult> r = Stylize(*model_, clip, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const StylizeDiagnostics& d = r->diagnostics;
  for (const CoefficientSpread& s : {d.pelvis, d.torso, d.left_hand, d.right_hand}) {
    EXPECT_LE(s.min, s.mean);
    EXPECT_LE(s.mean, s.max);
  }
  EXPECT_NEAR(d.pelvis.mean, d.mean_pelvis, 1e-12);
  EXPECT_NEAR((d.left_hand.mean + d.right_hand.mean) / 2, d.mean_hands, 1e-12);
  ASSERT_FALSE(d.feature_changes.empty());
  ASSERT_LE(d.feature_changes.size(), static_cast<size_t>(kMaxFeatureChanges));
  for (size_t i = 1; i < d.feature_changes.size(); ++i) {
    EXPECT_GE(std::abs(d.feature_changes[i - 1].desired), std::abs(d.feature_changes[i].desired));
  }
  EXPECT_NE(d.feature_changes[0].desired, 0.0);
  // Achieved: the output's mean normalized feature minus the input's.
  const Result<ClipFeatures> in = ExtractClipFeatures(clip, {});
  const Result<ClipFeatures> out = ExtractClipFeatures(r->clip, {});
  ASSERT_TRUE(in.ok() && out.ok());
  const Eigen::VectorXd in_mean =
      model_->normalization.ApplyRow(in->windows.values.colwise().mean().transpose());
  const Eigen::VectorXd out_mean =
      model_->normalization.ApplyRow(out->windows.values.colwise().mean().transpose());
  for (const FeatureChange& c : d.feature_changes) {
    EXPECT_NEAR(c.achieved, out_mean[c.feature] - in_mean[c.feature], 1e-9)
        << model_->feature_names[c.feature];
  }
  // Pushed towards: the input's estimate with only that feature moved by
  // its achieved change, minus the input's point, and the direction's word.
  const Result<FeatureProbe> probe = FeatureProbe::Create(*model_, *in);
  ASSERT_TRUE(probe.ok()) << probe.status().ToString();
  EXPECT_EQ(probe->point().valence, r->input.valence);
  EXPECT_EQ(probe->point().arousal, r->input.arousal);
  for (const FeatureChange& c : d.feature_changes) {
    const Result<AffectPoint> push = probe->Push(c.feature, c.achieved);
    ASSERT_TRUE(push.ok()) << push.status().ToString();
    EXPECT_EQ(c.push.valence, push->valence) << model_->feature_names[c.feature];
    EXPECT_EQ(c.push.arousal, push->arousal) << model_->feature_names[c.feature];
    EXPECT_EQ(c.push_word, DescribePush(c.push));
    const bool read = std::find(probe->read_features().begin(), probe->read_features().end(),
                                c.feature) != probe->read_features().end();
    // A feature the cue ridge does not read pushes nothing (most of the
    // rules' features: they are the pose clusters' selections).
    if (!read || c.achieved == 0.0) {
      EXPECT_EQ(Radius(c.push), 0.0) << model_->feature_names[c.feature];
    } else {
      EXPECT_GT(Radius(c.push), 0.0) << model_->feature_names[c.feature];
    }
  }
  // What the analysis saw: read features only, the largest pushes first,
  // each the probe's push of its achieved change; an edit towards excited
  // moves at least one of them visibly.
  const std::vector<int>& read = probe->read_features();
  ASSERT_EQ(d.read_feature_changes.size(),
            std::min(read.size(), static_cast<size_t>(kMaxFeatureChanges)));
  int named = 0;
  for (size_t i = 0; i < d.read_feature_changes.size(); ++i) {
    const FeatureChange& c = d.read_feature_changes[i];
    EXPECT_NE(std::find(read.begin(), read.end(), c.feature), read.end());
    if (i > 0) EXPECT_GE(Radius(d.read_feature_changes[i - 1].push), Radius(c.push));
    EXPECT_NEAR(c.achieved, out_mean[c.feature] - in_mean[c.feature], 1e-9);
    const Result<AffectPoint> push = probe->Push(c.feature, c.achieved);
    ASSERT_TRUE(push.ok());
    EXPECT_EQ(c.push.valence, push->valence);
    EXPECT_EQ(c.push.arousal, push->arousal);
    EXPECT_EQ(c.push_word, DescribePush(c.push));
    double desired = 0.0;
    for (const FeatureChange& a : d.feature_changes) {
      if (a.feature == c.feature) desired = a.desired;
    }
    EXPECT_EQ(c.desired, desired);
    named += c.push_word != "none";
  }
  EXPECT_GE(named, 1) << "no read feature moved the analysis";
}

// With the exemplar predictor the analyser reads the clusters' selected
// features, the ones the rules aim at: every achieved change pushes, and
// the pushes are the exemplar analysis's own finite differences.
TEST_F(StylizeTest, EachAchievedChangePushesTheExemplarAnalysis) {
  const Model* exemplar_model = testing::ExemplarModel();
  ASSERT_NE(exemplar_model, nullptr);
  const Clip clip = Load(Bandai("walk_normal_002"));
  StylizeOptions o;
  o.target = WordPoint(*FindWord("excited"));
  o.max_passes = 1;
  const Result<StylizeResult> r = Stylize(*exemplar_model, clip, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const Result<ClipFeatures> in = ExtractClipFeatures(clip, {});
  ASSERT_TRUE(in.ok());
  const Result<FeatureProbe> probe = FeatureProbe::Create(*exemplar_model, *in);
  ASSERT_TRUE(probe.ok()) << probe.status().ToString();
  const std::vector<FeatureChange>& changes = r->diagnostics.feature_changes;
  ASSERT_FALSE(changes.empty());
  int named = 0;
  for (const FeatureChange& c : changes) {
    const std::vector<int>& read = probe->read_features();
    EXPECT_NE(std::find(read.begin(), read.end(), c.feature), read.end())
        << exemplar_model->feature_names[c.feature];
    const Result<AffectPoint> push = probe->Push(c.feature, c.achieved);
    ASSERT_TRUE(push.ok());
    EXPECT_EQ(c.push.valence, push->valence);
    EXPECT_EQ(c.push.arousal, push->arousal);
    EXPECT_TRUE(std::isfinite(c.push.valence) && std::isfinite(c.push.arousal));
    EXPECT_EQ(c.push_word, DescribePush(c.push));
    named += c.push_word != "none";
  }
  EXPECT_GT(named, 0);
}

TEST_F(StylizeTest, StrengthZeroReturnsTheInput) {
  const Clip clip = Load(Bandai("walk_normal_002"));
  StylizeOptions o;
  o.target = WordPoint(*FindWord("sad"));
  o.strength = 0.0;
  const Result<StylizeResult> r = Stylize(*model_, clip, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ExpectSameClip(r->clip, clip, 1e-5);
  EXPECT_EQ(r->diagnostics.edited_keyframes, 0);
  EXPECT_EQ(r->diagnostics.tempo, 1.0);
  EXPECT_EQ(r->diagnostics.tempo_held, TempoHold::kFree)
      << "a whole edit may move the tempo: nothing held it";
  EXPECT_STREQ(TempoHoldText(TempoHold::kFree), "");
  EXPECT_NEAR(Distance(r->achieved, r->input), 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(r->output_duration_s, r->input_duration_s);
}

TEST_F(StylizeTest, TargetAtTheInputPointReturnsTheInput) {
  const Clip clip = Load(Bandai("bye_normal_001"));
  StylizeOptions probe;
  probe.strength = 0.0;
  const Result<StylizeResult> analysed = Stylize(*model_, clip, probe);
  ASSERT_TRUE(analysed.ok());
  StylizeOptions o;
  o.target = analysed->input;
  const Result<StylizeResult> r = Stylize(*model_, clip, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ExpectSameClip(r->clip, clip, 1e-5);
}

// With several passes each warps its own input: the diagnostics list every
// pass's rate, their product is the reported tempo and stays within the
// tempo bounds, and the input played through those warps in turn has the
// output's frame count.
TEST_F(StylizeTest, SeveralPassesReportTheirCompoundTempo) {
  const Clip clip = Load(Bandai("walk_normal_001"));
  StylizeOptions o;
  o.target = WordPoint(*FindWord("angry"));
  o.max_passes = 5;
  o.pass_tolerance = 0.0;  // run every pass the guard allows
  const Result<StylizeResult> r = Stylize(*model_, clip, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const StylizeDiagnostics& d = r->diagnostics;
  EXPECT_GE(d.passes, 2);
  ASSERT_FALSE(d.pass_tempos.empty());
  EXPECT_LE(static_cast<int>(d.pass_tempos.size()), d.passes);
  double product = 1.0;
  Clip reference = clip.Copy();
  for (double t : d.pass_tempos) {
    product *= t;
    const Result<TimeWarp> warp = TimeWarp::Uniform(t);
    ASSERT_TRUE(warp.ok());
    Result<Clip> warped = ApplyTimeWarp(reference, *warp);
    ASSERT_TRUE(warped.ok());
    reference = std::move(warped).value();
  }
  EXPECT_NEAR(d.tempo, product, 1e-12);
  EXPECT_GE(d.tempo, o.tempo_range.min - 1e-9);
  EXPECT_LE(d.tempo, o.tempo_range.max + 1e-9);
  EXPECT_EQ(reference.num_frames(), r->clip.num_frames());
  EXPECT_NEAR(r->output_duration_s, r->clip.duration_s(), 1e-12);
}

// With the exemplar predictor (not the default: the model here is trained
// with it), walk_normal_001 is a training clip, so it analyses on its own
// `normal` exemplar; the RCMF passes towards tired leave it there. The
// guided rerun aims at an exemplar labelled closer to tired and gets there.
TEST_F(StylizeTest, ExemplarGuidanceRescuesAnEditTheRcmfPassesMiss) {
  const Model* exemplar_model = testing::ExemplarModel();
  ASSERT_NE(exemplar_model, nullptr);
  const Model* model_ = exemplar_model;  // this test's analyser
  const Clip clip = Load(Bandai("walk_normal_001"));
  StylizeOptions o;
  o.target = WordPoint(*FindWord("tired"));
  o.exemplar_guidance = false;
  o.cue_guard = false;  // the guidance alone, as it was built
  o.max_passes = 6;
  const Result<StylizeResult> plain = Stylize(*model_, clip, o);
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  const auto distance = [&](const StylizeResult& r) {
    return std::hypot(r.achieved.valence - o.target.valence, r.achieved.arousal - o.target.arousal);
  };
  const double before =
      std::hypot(plain->input.valence - o.target.valence, plain->input.arousal - o.target.arousal);
  EXPECT_EQ(plain->diagnostics.guided_passes, 0);
  EXPECT_GT(distance(*plain), before - 0.01) << "the RCMF passes alone now land: pick another edit";

  o.exemplar_guidance = true;
  const Result<StylizeResult> guided = Stylize(*model_, clip, o);
  ASSERT_TRUE(guided.ok()) << guided.status().ToString();
  EXPECT_GT(guided->diagnostics.guided_passes, 0);
  EXPECT_GT(guided->diagnostics.passes, plain->diagnostics.passes);
  EXPECT_LE(guided->diagnostics.passes, 2 * o.max_passes);
  EXPECT_LT(distance(*guided), before - 0.1);

  // An edit the RCMF passes land runs no second loop: the same result.
  StylizeOptions happy;
  happy.target = WordPoint(*FindWord("happy"));
  const Result<StylizeResult> a = Stylize(*model_, clip, happy);
  happy.exemplar_guidance = false;
  const Result<StylizeResult> b = Stylize(*model_, clip, happy);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->diagnostics.guided_passes, 0);
  EXPECT_EQ(a->diagnostics.passes, b->diagnostics.passes);
  EXPECT_EQ(a->achieved.valence, b->achieved.valence);
  EXPECT_EQ(a->achieved.arousal, b->achieved.arousal);
}

// A first pass whose spatial edit adds a rotation jump (here any step over
// half a degree where the input has none) is redone with the tempo alone,
// found so before it is validated: the result is the tempo-only edit's,
// bit for bit, with the discarded try counted.
TEST_F(StylizeTest, AFirstPassThatAddsARotationJumpIsRedoneWithTheTempoAlone) {
  const Clip clip = Load(Bandai("walk_normal_001"));
  StylizeOptions o;
  o.target = WordPoint(*FindWord("tired"));
  o.max_passes = 1;
  o.max_new_step_deg = 0.5;
  const Result<StylizeResult> redone = Stylize(*model_, clip, o);
  ASSERT_TRUE(redone.ok()) << redone.status().ToString();
  EXPECT_EQ(redone->diagnostics.passes, 2);
  EXPECT_EQ(redone->diagnostics.rejected_passes, 1);
  EXPECT_EQ(redone->diagnostics.edited_keyframes, 0);
  EXPECT_NE(redone->diagnostics.tempo, 1.0) << "the tempo alone still moves";

  StylizeOptions tempo_only = o;
  tempo_only.pelvis_range.min = tempo_only.pelvis_range.max = 1.0;
  tempo_only.torso_range.min = tempo_only.torso_range.max = 1.0;
  tempo_only.hand_range.min = tempo_only.hand_range.max = 1.0;
  const Result<StylizeResult> direct = Stylize(*model_, clip, tempo_only);
  ASSERT_TRUE(direct.ok()) << direct.status().ToString();
  EXPECT_EQ(direct->diagnostics.passes, 1);
  EXPECT_EQ(direct->diagnostics.rejected_passes, 0);
  EXPECT_EQ(redone->diagnostics.tempo, direct->diagnostics.tempo);
  EXPECT_EQ(redone->achieved.valence, direct->achieved.valence);
  EXPECT_EQ(redone->achieved.arousal, direct->achieved.arousal);
  ASSERT_EQ(redone->clip.num_frames(), direct->clip.num_frames());
  EXPECT_TRUE(redone->clip.local_rotations() == direct->clip.local_rotations());
  EXPECT_TRUE(redone->clip.translations() == direct->clip.translations());
}

TEST_F(StylizeTest, NarrowCoefficientRangesBoundTheEdit) {
  const Clip clip = Load(Bandai("walk_normal_001"));
  StylizeOptions o;
  o.target = WordPoint(*FindWord("tired"));
  o.pelvis_range.min = o.torso_range.min = o.hand_range.min = 0.95;
  o.pelvis_range.max = o.torso_range.max = o.hand_range.max = 1.05;
  o.tempo_range.min = 0.9;
  o.tempo_range.max = 1.1;
  const Result<StylizeResult> narrow = Stylize(*model_, clip, o);
  ASSERT_TRUE(narrow.ok()) << narrow.status().ToString();
  // Each pass's tempo and their product stay inside the range.
  for (double t : narrow->diagnostics.pass_tempos) {
    EXPECT_GE(t, 0.9 - 1e-9);
    EXPECT_LE(t, 1.1 + 1e-9);
  }
  EXPECT_GE(narrow->diagnostics.tempo, 0.9 - 1e-9);
  EXPECT_LE(narrow->diagnostics.tempo, 1.1 + 1e-9);
  // The spatial edit is smaller: the joints move less from the input.
  auto mean_step = [&](const StylizeResult& r) {
    if (r.clip.num_frames() != clip.num_frames()) return -1.0;
    double sum = 0.0;
    for (int f = 0; f < clip.num_frames(); ++f) {
      for (int j = 0; j < clip.num_joints(); ++j) {
        sum +=
            QuaternionAngleRad(clip.local_rotation(f, j).conjugate() * r.clip.local_rotation(f, j));
      }
    }
    return sum / (clip.num_frames() * clip.num_joints());
  };
  // One pass each, at the input's tempo: the rotations compare frame for
  // frame, and no further pass compounds the narrow edit.
  StylizeOptions keep = o;
  keep.edit_tempo = false;
  keep.max_passes = 1;
  StylizeOptions keep_wide;
  keep_wide.target = o.target;
  keep_wide.edit_tempo = false;
  keep_wide.max_passes = 1;
  const Result<StylizeResult> a = Stylize(*model_, clip, keep_wide);
  const Result<StylizeResult> b = Stylize(*model_, clip, keep);
  ASSERT_TRUE(a.ok() && b.ok());
  const double wide_step = mean_step(*a), narrow_step = mean_step(*b);
  ASSERT_GT(wide_step, 0.0);
  ASSERT_GE(narrow_step, 0.0);
  EXPECT_LT(narrow_step, 0.5 * wide_step) << "wide " << wide_step << " narrow " << narrow_step;
}

TEST_F(StylizeTest, OutputKeepsSkeletonRateAndBvhLayout) {
  const Result<RawBvh> raw = ReadBvhFile(Bandai("walk_normal_002"));
  ASSERT_TRUE(raw.ok());
  const Result<Clip> clip = BuildClip(*raw);
  ASSERT_TRUE(clip.ok());
  StylizeOptions o;
  o.target = WordPoint(*FindWord("happy"));
  const Result<StylizeResult> r = Stylize(*model_, *clip, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_GT(r->diagnostics.edited_keyframes, 0);
  EXPECT_DOUBLE_EQ(r->clip.frame_time_s(), clip->frame_time_s());
  EXPECT_NEAR(r->output_duration_s, r->clip.duration_s(), 1e-12);
  // Each pass's warp rounds its output to whole frames.
  const double passes = std::max<size_t>(1, r->diagnostics.pass_tempos.size());
  EXPECT_NEAR(r->output_duration_s, r->input_duration_s / r->diagnostics.tempo,
              passes * clip->frame_time_s());
  // Written and read back: same joints, names and channel order.
  const Result<RawBvh> back = ParseBvh(FormatBvh(ClipToRawBvh(r->clip, &*raw)), "<stylized>");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->skeleton.num_joints(), raw->skeleton.num_joints());
  for (int j = 0; j < raw->skeleton.num_joints(); ++j) {
    EXPECT_EQ(back->skeleton.name(j), raw->skeleton.name(j));
    EXPECT_EQ(back->skeleton.parent(j), raw->skeleton.parent(j));
    EXPECT_EQ(back->skeleton.joint(j).channels, raw->skeleton.joint(j).channels);
  }
  EXPECT_NEAR(back->frame_time_s, raw->frame_time_s, 1e-12);
  EXPECT_EQ(back->num_frames, r->clip.num_frames());
}

// A CMU clip at 120 Hz: the output stays at 120 Hz on the same skeleton.
TEST_F(StylizeTest, Keeps120HzInput) {
  const Clip clip = Load(testing::DataDir() + "/cmu-131/131_02.bvh");
  StylizeOptions o;
  o.target = WordPoint(*FindWord("tired"));
  const Result<StylizeResult> r = Stylize(*model_, clip, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_DOUBLE_EQ(r->clip.frame_rate_hz(), clip.frame_rate_hz());
  EXPECT_EQ(r->clip.num_joints(), clip.num_joints());
  // Each pass resamples its input to whole frames: the output has the
  // frame count of the input played through every pass's warp in turn, and
  // its duration is input / tempo within a frame per pass.
  Clip warped = clip.Copy();
  for (const double t : r->diagnostics.pass_tempos) {
    const Result<TimeWarp> warp = TimeWarp::Uniform(t);
    ASSERT_TRUE(warp.ok());
    Result<Clip> next = ApplyTimeWarp(warped, *warp);
    ASSERT_TRUE(next.ok());
    warped = std::move(next).value();
  }
  EXPECT_EQ(r->clip.num_frames(), warped.num_frames());
  EXPECT_NEAR(r->output_duration_s, r->input_duration_s / r->diagnostics.tempo,
              static_cast<double>(r->diagnostics.pass_tempos.size()) * clip.frame_time_s());
  testing::ExpectNatural(testing::MeasureNaturalness(clip, *r), "131_02 tired");
}

TEST_F(StylizeTest, ProgressRisesToOne) {
  const Clip clip = Load(Bandai("walk_normal_002"));
  StylizeOptions o;
  o.target = WordPoint(*FindWord("angry"));
  std::vector<double> seen;
  StylizeControl control;
  control.progress = [&](StylizeStage, double fraction) { seen.push_back(fraction); };
  ASSERT_TRUE(Stylize(*model_, clip, o, control).ok());
  ASSERT_GT(seen.size(), 5u);
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i], seen[i - 1] - 1e-12);
  EXPECT_DOUBLE_EQ(seen.back(), 1.0);
}

TEST_F(StylizeTest, CancelledBeforeTheStart) {
  const Clip clip = Load(Bandai("walk_normal_002"));
  std::atomic<bool> cancel{true};
  StylizeControl control;
  control.stop.cancel = &cancel;
  const Result<StylizeResult> r = Stylize(*model_, clip, StylizeOptions(), control);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kCancelled);
  control.stop.cancel = nullptr;
  control.stop.deadline = Clock::now() - std::chrono::milliseconds(1);
  const Result<StylizeResult> late = Stylize(*model_, clip, StylizeOptions(), control);
  ASSERT_FALSE(late.ok());
  EXPECT_EQ(late.status().code(), StatusCode::kDeadlineExceeded);
}

// Cancelled from another thread's point of view while the rules or the IK
// run: the call returns within 50 ms of the flag being set.
TEST_F(StylizeTest, CancelledMidwayStopsWithin50Ms) {
  const Clip clip = Load(testing::DataDir() + "/cmu-131/131_01.bvh");
  for (StylizeStage stage : {StylizeStage::kRules, StylizeStage::kIk}) {
    std::atomic<bool> cancel{false};
    Clock::time_point set_at{};
    StylizeControl control;
    control.stop.cancel = &cancel;
    control.progress = [&](StylizeStage s, double) {
      if (s == stage && !cancel.load()) {
        set_at = Clock::now();
        cancel.store(true);
      }
    };
    StylizeOptions o;
    o.target = WordPoint(*FindWord("happy"));
    const Result<StylizeResult> r = Stylize(*model_, clip, o, control);
    const double after_ms =
        std::chrono::duration<double, std::milli>(Clock::now() - set_at).count();
    ASSERT_FALSE(r.ok()) << StylizeStageName(stage);
    EXPECT_EQ(r.status().code(), StatusCode::kCancelled);
    EXPECT_LT(after_ms, 50.0 * testing::kTimeScale) << StylizeStageName(stage);
  }
}

TEST_F(StylizeTest, DeadlineInsideTheSolvesStopsPromptly) {
  const Clip clip = Load(testing::DataDir() + "/cmu-131/131_01.bvh");
  StylizeControl control;
  control.stop.deadline = Clock::now() + std::chrono::milliseconds(30);
  StylizeOptions o;
  o.target = WordPoint(*FindWord("sad"));
  const Result<StylizeResult> r = Stylize(*model_, clip, o, control);
  const double over_ms =
      std::chrono::duration<double, std::milli>(Clock::now() - *control.stop.deadline).count();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kDeadlineExceeded);
  EXPECT_LT(over_ms, 50.0 * testing::kTimeScale);
}

// Pinned regression on a short clip: walk_normal_002 (31 frames) towards
// sad, with the committed model and default options. Update the pins only
// with a reason (a new model, a deliberate change of the rules). Last
// update: the cue-ridge model, whose points sit near the centre (sad is
// (-0.887, -0.462); the cue ridge reads the training `normal` clip at
// (+0.19, +0.19) and the two-pass edit at (+0.05, +0.12)).
constexpr double kPinnedInputValence = 0.186, kPinnedInputArousal = 0.193;
constexpr double kPinnedValence = 0.049;
constexpr double kPinnedArousal = 0.115;
constexpr double kPinnedTempo = 0.60;  // the lower bound: sad walks slowly
constexpr int kPinnedKeyframes = 11;   // of the returned (last) pass's input
TEST_F(StylizeTest, RegressionShortWalkTowardsSad) {
  const Clip clip = Load(Bandai("walk_normal_002"));
  StylizeOptions o;
  o.target = WordPoint(*FindWord("sad"));
  const Result<StylizeResult> r = Stylize(*model_, clip, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_NEAR(r->input.valence, kPinnedInputValence, 0.01);  // a `normal` training clip
  EXPECT_NEAR(r->input.arousal, kPinnedInputArousal, 0.01);
  EXPECT_NEAR(r->achieved.valence, kPinnedValence, 0.05);
  EXPECT_NEAR(r->achieved.arousal, kPinnedArousal, 0.05);
  EXPECT_NEAR(r->diagnostics.tempo, kPinnedTempo, 0.02);
  EXPECT_EQ(r->diagnostics.keyframes, kPinnedKeyframes);
}

}  // namespace
}  // namespace circumplex
