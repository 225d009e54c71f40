#include "engine/synthesis/rule_tracks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "engine/features/features.h"
#include "engine/features/window_evaluator.h"
#include "engine/model/clip_analysis.h"
#include "engine/motion/bvh.h"
#include "tests/engine/synthesis/real_walk.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

// Spans of this many keyframes make a long clip of the walk's ~50.
constexpr int kSmallSpan = 4;

// A Bandai-Namco walk at 30 Hz, its features and the windows of keyframes
// every 5 frames (stylize.cc's ChooseKeyframes: the window centred on the
// keyframe, shifted inside the clip at its ends).
class RuleTracksTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!testing::HaveData()) GTEST_SKIP() << "no shared data at " << testing::DataDir();
    ASSERT_NO_FATAL_FAILURE(testing::LoadRealWalk(&clip_, &features_));
    const int n = clip_->num_frames();
    const int windows = features_->windows.num_windows();
    for (int f = 0; f < n; f += 5) {
      frames_.push_back(f);
      window_begins_.push_back(std::clamp(f - kWindowFrames / 2, 0, windows - 1));
    }
    ASSERT_GT(window_begins_.size(), 3u * kSmallSpan) << "too short to need spans";
  }

  Result<RuleTracks> Make(int span_keyframes) const {
    return RuleTracks::Create(*clip_, features_->map, features_->body, window_begins_,
                              kWindowFrames, span_keyframes);
  }

  RuleKeyframe Target(int k, const FeatureNormalization& norm, double shift) const {
    RuleKeyframe t;
    t.frame = frames_[k];
    t.window_begin = window_begins_[k];
    t.window_end = t.window_begin + kWindowFrames;
    const Eigen::VectorXd raw = features_->windows.values.row(t.window_begin).transpose();
    t.current = norm.ApplyRowUnclamped(raw);
    t.desired = t.current.array() + shift;
    t.selected = &columns_;
    return t;
  }

  std::unique_ptr<Clip> clip_;
  std::unique_ptr<ClipFeatures> features_;
  std::vector<int> frames_, window_begins_;
  std::vector<int> columns_ = AllFeatureColumns();
};

void ExpectSameWindow(const WindowTrack& a, const WindowTrack& b) {
  ASSERT_EQ(a.num_frames, b.num_frames);
  EXPECT_EQ(a.first_frame, b.first_frame);
  EXPECT_EQ(a.window_begin, b.window_begin);
  EXPECT_EQ(a.window_end, b.window_end);
  ASSERT_EQ(a.positions.size(), b.positions.size());
  for (size_t i = 0; i < a.positions.size(); ++i) ASSERT_EQ(a.positions[i], b.positions[i]) << i;
  ASSERT_EQ(a.side_axes.size(), b.side_axes.size());
  for (size_t i = 0; i < a.side_axes.size(); ++i) ASSERT_EQ(a.side_axes[i], b.side_axes[i]) << i;
}

TEST_F(RuleTracksTest, SpansGiveTheWholeTracksWindowsAndBodyBitForBit) {
  Result<RuleTracks> whole = Make(1000);
  Result<RuleTracks> spans = Make(kSmallSpan);
  ASSERT_TRUE(whole.ok()) << whole.status().ToString();
  ASSERT_TRUE(spans.ok()) << spans.status().ToString();
  EXPECT_TRUE(whole->whole());
  EXPECT_FALSE(spans->whole());
  // MeasureRuleBody on the whole track, and the meter fed frame by frame.
  EXPECT_EQ(whole->rule_body().pelvis_tpose_height, spans->rule_body().pelvis_tpose_height);
  EXPECT_EQ(whole->rule_body().torso_tpose_length, spans->rule_body().torso_tpose_length);
  EXPECT_EQ(whole->rule_body().torso_reach, spans->rule_body().torso_reach);
  EXPECT_EQ(whole->rule_body().arm_reach, spans->rule_body().arm_reach);
  const int context = WindowContextFrames(Span<const int>(columns_), clip_->frame_time_s());
  ASSERT_GT(context, 0);
  KeyframeCoefficients c;
  c.pelvis = 0.9;
  c.torso = 1.1;
  c.hands.fill(1.05);
  for (size_t k = 0; k < window_begins_.size(); ++k) {
    SCOPED_TRACE("keyframe " + std::to_string(k));
    Result<const BodyTrack*> a = whole->ForKeyframe(static_cast<int>(k));
    Result<const BodyTrack*> b = spans->ForKeyframe(static_cast<int>(k));
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ((*b)->num_frames, clip_->num_frames());
    EXPECT_LT((*b)->held_frames(), clip_->num_frames() / 2) << "a span holds the whole clip";
    const int begin = window_begins_[k];
    for (const int frames : {0, context}) {
      Result<WindowTrack> wa = MakeWindowTrack(**a, begin, begin + kWindowFrames, frames);
      Result<WindowTrack> wb = MakeWindowTrack(**b, begin, begin + kWindowFrames, frames);
      ASSERT_TRUE(wa.ok() && wb.ok()) << wb.status().ToString();
      ExpectSameWindow(*wa, *wb);
    }
    EXPECT_TRUE(EditFrame(**a, whole->rule_body(), frames_[k], c) ==
                EditFrame(**b, spans->rule_body(), frames_[k], c));
  }
}

TEST_F(RuleTracksTest, RulesSolvedOnSpansEqualTheWholeTracks) {
  Result<RuleTracks> whole = Make(1000);
  Result<RuleTracks> spans = Make(kSmallSpan);
  ASSERT_TRUE(whole.ok() && spans.ok());
  // The clip's own window ranges, widened, and a push on every column.
  const Eigen::MatrixXd& v = features_->windows.values;
  FeatureNormalization norm;
  norm.min = v.colwise().minCoeff().transpose().array() - 0.1;
  norm.max = v.colwise().maxCoeff().transpose().array() + 0.1;
  RuleSolveOptions options;
  std::vector<KeyframeCoefficients> coefficients;
  for (int k = 0; k < static_cast<int>(window_begins_.size()); ++k) {
    const RuleKeyframe target = Target(k, norm, k % 2 == 0 ? 0.08 : -0.05);
    const Result<KeyframeCoefficients> a = SolveSpatialRules(
        **whole->ForKeyframe(k), whole->rule_body(), norm, target, options, nullptr, nullptr);
    const Result<KeyframeCoefficients> b = SolveSpatialRules(
        **spans->ForKeyframe(k), spans->rule_body(), norm, target, options, nullptr, nullptr);
    ASSERT_TRUE(a.ok() && b.ok()) << b.status().ToString();
    EXPECT_EQ(a->pelvis, b->pelvis) << k;
    EXPECT_EQ(a->torso, b->torso) << k;
    EXPECT_EQ(a->hands, b->hands) << k;
    coefficients.push_back(*a);
  }
  const RuleKeyframeSource targets = [&](int k, RuleKeyframe* out) { *out = Target(k, norm, 0.1); };
  const Result<double> a = SolveTempoRule(**whole->ForKeyframe(0), whole->rule_body(),
                                          Span<const KeyframeCoefficients>(coefficients), targets,
                                          norm, options, nullptr);
  const Result<double> b = SolveTempoRule(spans->Source(), spans->rule_body(),
                                          Span<const KeyframeCoefficients>(coefficients), targets,
                                          norm, options, nullptr);
  ASSERT_TRUE(a.ok() && b.ok()) << b.status().ToString();
  EXPECT_NE(*a, 1.0) << "the tempo rule did not move";
  EXPECT_EQ(*a, *b);
}

TEST_F(RuleTracksTest, RefusesWindowsOutsideTheClipAndMissingFrames) {
  std::vector<int> outside = window_begins_;
  outside.back() = clip_->num_frames();
  const Result<RuleTracks> refused = RuleTracks::Create(*clip_, features_->map, features_->body,
                                                        outside, kWindowFrames, kSmallSpan);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("keyframe " + std::to_string(outside.size() - 1)),
            std::string::npos)
      << refused.status().ToString();
  EXPECT_FALSE(Make(0).ok());
  Result<RuleTracks> spans = Make(kSmallSpan);
  ASSERT_TRUE(spans.ok());
  EXPECT_FALSE(spans->ForKeyframe(-1).ok());
  EXPECT_FALSE(spans->ForKeyframe(static_cast<int>(window_begins_.size())).ok());
  // Span 0's track does not hold the last keyframe's window.
  Result<const BodyTrack*> first = spans->ForKeyframe(0);
  ASSERT_TRUE(first.ok());
  const int last = window_begins_.back();
  const Result<WindowTrack> missing = MakeWindowTrack(**first, last, last + kWindowFrames, 0);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("not all in the track's frames"), std::string::npos)
      << missing.status().ToString();
}

}  // namespace
}  // namespace circumplex
