#include "engine/synthesis/motion_cues.h"

#include <gtest/gtest.h>

namespace circumplex {
namespace {

WindowFeatures Windows(double hand, double root, double torso) {
  WindowFeatures w;
  w.values = Eigen::MatrixXd::Zero(3, kNumDerivedFeatures);
  w.values.col(FindFeature("hand_speed_left.mean")).setConstant(hand - 0.1);
  w.values.col(FindFeature("hand_speed_right.mean")).setConstant(hand + 0.1);
  w.values.col(FindFeature("pelvis_speed.mean")).setConstant(root);
  w.values.col(FindFeature("torso_height.mean")).setConstant(torso);
  w.center_frames = {17, 18, 19};
  return w;
}

TEST(MotionCues, AreTheWindowMeansOfSpeedsAndTorsoHeight) {
  const MotionCues c = MeasureMotionCues(Windows(0.5, 0.8, 0.3));
  EXPECT_DOUBLE_EQ(c.hand_speed, 0.5);
  EXPECT_DOUBLE_EQ(c.root_speed, 0.8);
  EXPECT_DOUBLE_EQ(c.torso_height, 0.3);
  // The same from the windows' mean features (an analysis made a span at a
  // time keeps only those), and nothing from none.
  const WindowFeatures w = Windows(0.5, 0.8, 0.3);
  const MotionCues m = MotionCuesOfMean(w.values.colwise().mean().transpose());
  EXPECT_EQ(m.hand_speed, c.hand_speed);
  EXPECT_EQ(m.root_speed, c.root_speed);
  EXPECT_EQ(m.torso_height, c.torso_height);
  EXPECT_EQ(MeasureMotionCues(WindowFeatures{}).root_speed, 0.0);
}

TEST(MotionCues, RequestFollowsTheTargetOutsideTheDeadZone) {
  const CueRequest r = RequestedCues(AffectPoint{0.1, 0.1}, AffectPoint{-0.9, -0.45});
  EXPECT_EQ(r.arousal, -1);
  EXPECT_EQ(r.valence, -1);
  const CueRequest near = RequestedCues(AffectPoint{0.1, 0.1}, AffectPoint{0.12, 0.13});
  EXPECT_EQ(near.arousal, 0);
  EXPECT_EQ(near.valence, 0);
}

TEST(MotionCues, ReversedCueNamesTheFirstCueThatWentTheWrongWay) {
  const MotionCues before = MeasureMotionCues(Windows(0.5, 0.8, 0.3));
  const CueRequest calmer{-1, 0};
  EXPECT_EQ(ReversedCue(before, MeasureMotionCues(Windows(0.4, 0.7, 0.3)), calmer), "");
  // Within the 1% tolerance: not a reversal.
  EXPECT_EQ(ReversedCue(before, MeasureMotionCues(Windows(0.504, 0.8, 0.3)), calmer), "");
  const std::string hands = ReversedCue(before, MeasureMotionCues(Windows(0.6, 0.7, 0.3)), calmer);
  EXPECT_NE(hands.find("hand speed 0.5000 -> 0.6000"), std::string::npos) << hands;
  EXPECT_NE(hands.find("lower-arousal"), std::string::npos) << hands;
  const std::string root =
      ReversedCue(before, MeasureMotionCues(Windows(0.5, 1.0, 0.3)), CueRequest{-1, 0});
  EXPECT_NE(root.find("root speed"), std::string::npos) << root;
  const std::string torso =
      ReversedCue(before, MeasureMotionCues(Windows(0.5, 0.8, 0.25)), CueRequest{0, 1});
  EXPECT_NE(torso.find("torso height"), std::string::npos) << torso;
  EXPECT_NE(torso.find("positive-valence"), std::string::npos) << torso;
  // No request on an axis: anything goes.
  EXPECT_EQ(ReversedCue(before, MeasureMotionCues(Windows(2.0, 2.0, 0.1)), CueRequest{}), "");
}

}  // namespace
}  // namespace circumplex
