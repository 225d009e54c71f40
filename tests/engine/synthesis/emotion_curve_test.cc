// Emotion curves: interpolation in the disk, the mean the loop aims at,
// validation naming the key, and a stylized clip whose keyframes aim at
// the curve at their input times.
#include "engine/synthesis/emotion_curve.h"

#include <gtest/gtest.h>

#include <string>

#include "engine/motion/bvh.h"
#include "engine/synthesis/stylize.h"
#include "tests/engine/synthesis/stylize_fixtures.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

EmotionCurve ThreeKeys() {
  EmotionCurve c;
  c.keys = {{1.0, {0.0, 0.0}}, {3.0, {0.8, 0.0}}, {5.0, {0.0, -0.8}}};
  return c;
}

TEST(EmotionCurve, InterpolatesLinearlyAndHoldsTheEnds) {
  const EmotionCurve c = ThreeKeys();
  EXPECT_DOUBLE_EQ(c.At(0.0).valence, 0.0);  // before the first key: its point
  EXPECT_DOUBLE_EQ(c.At(2.0).valence, 0.4);
  EXPECT_DOUBLE_EQ(c.At(4.0).valence, 0.4);
  EXPECT_DOUBLE_EQ(c.At(4.0).arousal, -0.4);
  EXPECT_DOUBLE_EQ(c.At(9.0).arousal, -0.8);  // after the last: its point
  // On a clip played twice as fast, second 1 is input second 2.
  EmotionCurve warped = c;
  warped.input_seconds_per_second = 2.0;
  EXPECT_DOUBLE_EQ(warped.At(1.0).valence, c.At(2.0).valence);
  EXPECT_DOUBLE_EQ(EmotionCurve::OutputTime(3.0, 1.5), 2.0);
}

TEST(EmotionCurve, TheMeanIsTheTimeAverage) {
  const EmotionCurve c = ThreeKeys();
  // Over [0, 6]: valence 0 for 1 s, a triangle of area 1.6 over [1, 5], 0 after.
  EXPECT_NEAR(c.Mean(6.0).valence, 1.6 / 6.0, 1e-12);
  // Arousal: 0 until 3, a ramp to -0.8 at 5 (area -0.8), -0.8 for 1 s.
  EXPECT_NEAR(c.Mean(6.0).arousal, (-0.8 - 0.8) / 6.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.Mean(0.0).valence, 0.0);
}

TEST(EmotionCurve, ValidateNamesTheKey) {
  EmotionCurve backwards = ThreeKeys();
  backwards.keys[2].time_s = 2.0;
  EXPECT_NE(backwards.Validate().message().find(
                "StylizeOptions.curve[2].time_s must be after the previous key's (3 s), got 2"),
            std::string::npos)
      << backwards.Validate().message();
  EmotionCurve outside = ThreeKeys();
  outside.keys[1].point = {0.9, 0.9};
  EXPECT_NE(outside.Validate().message().find("curve[1].point must lie in the unit disk"),
            std::string::npos);
  EmotionCurve many;
  for (int i = 0; i <= kMaxCurveKeys; ++i) many.keys.push_back({1.0 * i, {}});
  EXPECT_NE(many.Validate().message().find("more than 64"), std::string::npos);
  EXPECT_TRUE(ThreeKeys().Validate().ok());
  AffectPoint p{1, 1};
  EXPECT_TRUE(CurveWordPoint("neutral", &p));
  EXPECT_EQ(p.valence, 0.0);
  EXPECT_TRUE(CurveWordPoint("sad", &p));
  EXPECT_LT(p.valence, 0.0);
  EXPECT_FALSE(CurveWordPoint("ecstatic", &p));
}

TEST(EmotionCurve, EachKeyframeAimsAtTheCurveAtItsInputTime) {
  const Model* model = testing::StylizeModel();
  ASSERT_NE(model, nullptr);
  const Result<Clip> clip = LoadBvhClip(testing::SampleClip());  // 120 Hz, about 8 s
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  StylizeOptions options;
  options.max_passes = 1;
  options.exemplar_guidance = false;
  options.curve.keys = {{0.0, {0.0, 0.0}}, {6.0, {-0.8, -0.5}}};
  const Result<StylizeResult> r = Stylize(*model, *clip, options);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const std::vector<AffectPoint>& targets = r->diagnostics.keyframe_targets;
  ASSERT_EQ(targets.size(), static_cast<size_t>(r->diagnostics.keyframes));
  ASSERT_GE(targets.size(), 10u);
  // Keyframes every 5th frame at 30 Hz: keyframe k sits at input second k/6.
  for (size_t k = 0; k + 1 < targets.size(); ++k) {
    const AffectPoint want = options.curve.At(k * 5 / 30.0);
    EXPECT_NEAR(targets[k].valence, want.valence, 1e-9) << k;
    EXPECT_NEAR(targets[k].arousal, want.arousal, 1e-9) << k;
  }
  EXPECT_DOUBLE_EQ(targets.front().valence, 0.0);
  EXPECT_DOUBLE_EQ(targets.back().valence, -0.8);  // past the last key
  // The loop aims at the curve's mean, which the result reports as target.
  const AffectPoint mean = options.curve.Mean(clip->duration_s());
  EXPECT_NEAR(r->target.valence, mean.valence, 1e-12);
  EXPECT_FALSE(r->achieved_timeline.empty());
}

}  // namespace
}  // namespace circumplex
