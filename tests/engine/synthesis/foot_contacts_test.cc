#include "engine/synthesis/foot_contacts.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/motion/bvh.h"
#include "engine/motion/forward_kinematics.h"
#include "tests/engine/synthesis/test_humanoid.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

// A four-joint "skeleton" of feet only: left ankle, left toe, right ankle,
// right toe; positions in cm, Y up, a 170 cm body standing on y = 0.
constexpr int kJoints = 4;
constexpr double kFrameTimeS = 1.0 / 30;

HumanoidMap FeetMap() {
  HumanoidMap m;
  m.joint.fill(-1);
  m.joint[static_cast<int>(BodyPart::kLeftFoot)] = 0;
  m.joint[static_cast<int>(BodyPart::kLeftToe)] = 1;
  m.joint[static_cast<int>(BodyPart::kRightFoot)] = 2;
  m.joint[static_cast<int>(BodyPart::kRightToe)] = 3;
  return m;
}

BodyMetrics Body() {
  BodyMetrics b;
  b.up_axis = 1;
  b.up_sign = 1.0;
  b.metres_per_unit = 0.01;
  b.unit_name = "cm";
  b.height_units = 170.0;
  b.height_m = 1.7;
  b.floor_height_units = 0.0;
  return b;
}

// A foot whose ankle is at `ankle`; the toe 12 cm ahead (+X) and 6 cm lower.
void PlaceFoot(std::vector<Eigen::Vector3d>* p, int frame, int side, const Eigen::Vector3d& ankle) {
  (*p)[frame * kJoints + 2 * side] = ankle;
  (*p)[frame * kJoints + 2 * side + 1] = ankle + Eigen::Vector3d(12, -6, 0);
}

// Walking along +X: 1 s gait cycles of 18 stance and 12 swing frames, the
// right foot half a cycle behind the left; during swing the ankle travels a
// 120 cm stride with zero speed at both ends and lifts up to 12 cm. The
// planted ankle is 8 cm above the floor (its toe 2 cm).
struct Walk {
  std::vector<Eigen::Vector3d> positions;
  std::vector<bool> stance[2];
};

Walk MakeWalk(int frames) {
  Walk w;
  w.positions.resize(static_cast<size_t>(frames) * kJoints);
  for (int side = 0; side < 2; ++side) {
    w.stance[side].resize(frames);
    for (int f = 0; f < frames; ++f) {
      const int t = f + (side == 1 ? 15 : 0);
      const int cycle = t / 30;
      const int phase = t % 30;
      double x = 120.0 * cycle, y = 8.0;
      if (phase >= 18) {
        const double s = (phase - 18 + 0.5) / 12.0;
        x += 120.0 * (s - std::sin(2 * M_PI * s) / (2 * M_PI));
        y += 12.0 * std::sin(M_PI * s);
      }
      w.stance[side][f] = phase < 18;
      PlaceFoot(&w.positions, f, side, Eigen::Vector3d(x, y, side == 0 ? 10 : -10));
    }
  }
  return w;
}

TEST(FootContactsValidity, RefusesBadInputs) {
  const Walk walk = MakeWalk(10);
  const HumanoidMap map = FeetMap();
  EXPECT_EQ(DetectFootContacts(walk.positions, 0, map, Body(), kFrameTimeS).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(DetectFootContacts(walk.positions, 3, map, Body(), kFrameTimeS).status().code(),
            StatusCode::kInvalidArgument);  // 40 positions are not frames of 3
  EXPECT_EQ(DetectFootContacts(walk.positions, kJoints, map, Body(), 0.0).status().code(),
            StatusCode::kInvalidArgument);
  BodyMetrics body = Body();
  body.height_units = 0.0;
  EXPECT_EQ(DetectFootContacts(walk.positions, kJoints, map, body, kFrameTimeS).status().code(),
            StatusCode::kInvalidArgument);
  body = Body();
  body.up_axis = 3;
  EXPECT_EQ(DetectFootContacts(walk.positions, kJoints, map, body, kFrameTimeS).status().code(),
            StatusCode::kInvalidArgument);
  HumanoidMap bad = map;
  bad.joint[static_cast<int>(BodyPart::kRightFoot)] = 4;
  EXPECT_EQ(DetectFootContacts(walk.positions, kJoints, bad, Body(), kFrameTimeS).status().code(),
            StatusCode::kInvalidArgument);
  bad = map;
  bad.joint[static_cast<int>(BodyPart::kRightFoot)] = -1;  // the ankle is required
  EXPECT_EQ(DetectFootContacts(walk.positions, kJoints, bad, Body(), kFrameTimeS).status().code(),
            StatusCode::kInvalidArgument);
  FootContactOptions options;
  options.release_factor = 0.5;
  EXPECT_EQ(options.Validate().code(), StatusCode::kInvalidArgument);
  options = {};
  options.speed_threshold_body_per_s = -1;
  EXPECT_EQ(DetectFootContacts(walk.positions, kJoints, map, Body(), kFrameTimeS, options)
                .status()
                .code(),
            StatusCode::kInvalidArgument);
  std::vector<Eigen::Vector3d> nan_positions = walk.positions;
  nan_positions[5].x() = std::nan("");
  EXPECT_EQ(DetectFootContacts(nan_positions, kJoints, map, Body(), kFrameTimeS).status().code(),
            StatusCode::kInvalidArgument);
  // Sliding: contacts of the wrong length.
  FootContacts contacts;
  contacts.left.resize(3);
  contacts.right.resize(3);
  EXPECT_EQ(MeasureFootSliding(walk.positions, kJoints, map, Body(), kFrameTimeS, contacts)
                .status()
                .code(),
            StatusCode::kInvalidArgument);
}

TEST(FootContacts, NoFramesAndOneFrame) {
  auto none = DetectFootContacts({}, kJoints, FeetMap(), Body(), kFrameTimeS);
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->num_frames(), 0);
  // One standing frame: both feet planted (a stance at the clip's edge is
  // kept however short).
  std::vector<Eigen::Vector3d> p(kJoints);
  PlaceFoot(&p, 0, 0, Eigen::Vector3d(0, 8, 10));
  PlaceFoot(&p, 0, 1, Eigen::Vector3d(0, 8, -10));
  auto one = DetectFootContacts(p, kJoints, FeetMap(), Body(), kFrameTimeS);
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->left, std::vector<uint8_t>{1});
  EXPECT_EQ(one->right, std::vector<uint8_t>{1});
}

TEST(FootContacts, ConstructedWalkMatchesTheStancePhases) {
  const int frames = 120;
  const Walk walk = MakeWalk(frames);
  auto c = DetectFootContacts(walk.positions, kJoints, FeetMap(), Body(), kFrameTimeS);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  ASSERT_EQ(c->num_frames(), frames);
  for (int side = 0; side < 2; ++side) {
    const std::vector<uint8_t>& got = side == 0 ? c->left : c->right;
    int agree = 0;
    for (int f = 0; f < frames; ++f) {
      const int phase = (f + (side == 1 ? 15 : 0)) % 30;
      if (walk.stance[side][f]) {
        EXPECT_EQ(got[f], 1) << "side " << side << " frame " << f;
      }
      // Mid-swing (away from lift-off and touch-down) is never contact.
      if (phase >= 20 && phase < 28) {
        EXPECT_EQ(got[f], 0) << "side " << side << " frame " << f;
      }
      agree += (got[f] == 1) == walk.stance[side][f] ? 1 : 0;
    }
    EXPECT_GE(agree, frames * 9 / 10) << "side " << side;
  }
}

TEST(FootContacts, ARaisedStillFootIsNotInContact) {
  const int frames = 20;
  std::vector<Eigen::Vector3d> p(frames * kJoints);
  for (int f = 0; f < frames; ++f) {
    PlaceFoot(&p, f, 0, Eigen::Vector3d(0, 8, 10));    // planted
    PlaceFoot(&p, f, 1, Eigen::Vector3d(0, 30, -10));  // held up 22 cm higher
  }
  auto c = DetectFootContacts(p, kJoints, FeetMap(), Body(), kFrameTimeS);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->CountLeft(), frames);
  EXPECT_EQ(c->CountRight(), 0);
}

TEST(FootContacts, BlipsAreDroppedAndGapsFilled) {
  const int frames = 41;
  std::vector<Eigen::Vector3d> p(frames * kJoints);
  for (int f = 0; f < frames; ++f) {
    // Left: in the air except one frame touching down mid-clip.
    PlaceFoot(&p, f, 0, Eigen::Vector3d(0, f == 20 ? 8 : 40, 10));
    // Right: planted, with one frame of tracking noise 10 cm up.
    PlaceFoot(&p, f, 1, Eigen::Vector3d(0, f == 20 ? 18 : 8, -10));
  }
  // Levels come from the 5th percentile, so give the left foot a floor:
  // touch down for the first 3 frames too (a contact at the clip's edge).
  for (int f = 0; f < 3; ++f) PlaceFoot(&p, f, 0, Eigen::Vector3d(0, 8, 10));
  auto c = DetectFootContacts(p, kJoints, FeetMap(), Body(), kFrameTimeS);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->left[20], 0);  // a one-frame touch is not a step
  EXPECT_EQ(c->left[0], 1);
  EXPECT_EQ(c->CountRight(), frames);  // the noisy frame is filled in
}

TEST(FootContacts, HysteresisHoldsAContactNearTheSpeedThreshold) {
  // Planted and still for 10 frames, then creeping at 0.3 body heights/s
  // (above the 0.25 entry threshold, below the 0.375 exit) for 10 frames,
  // then away at 2 body heights/s.
  const int frames = 30;
  std::vector<Eigen::Vector3d> p(frames * kJoints);
  double x = 0.0;
  for (int f = 0; f < frames; ++f) {
    if (f >= 10) x += (f < 20 ? 0.3 : 2.0) * 170.0 * kFrameTimeS;
    PlaceFoot(&p, f, 0, Eigen::Vector3d(x, 8, 10));
    PlaceFoot(&p, f, 1, Eigen::Vector3d(0, 8, -10));
  }
  FootContactOptions options;
  auto c = DetectFootContacts(p, kJoints, FeetMap(), Body(), kFrameTimeS, options);
  ASSERT_TRUE(c.ok());
  for (int f = 0; f < 19; ++f) EXPECT_EQ(c->left[f], 1) << f;
  for (int f = 21; f < frames; ++f) EXPECT_EQ(c->left[f], 0) << f;
  // Without hysteresis the creeping frames are lost.
  options.release_factor = 1.0;
  auto strict = DetectFootContacts(p, kJoints, FeetMap(), Body(), kFrameTimeS, options);
  ASSERT_TRUE(strict.ok());
  EXPECT_EQ(strict->left[15], 0);
}

TEST(FootSliding, MeasuresThePivotSpeedDuringContact) {
  const int frames = 20;
  std::vector<Eigen::Vector3d> p(frames * kJoints);
  for (int f = 0; f < frames; ++f) {
    // Left: the whole foot slides at 10 cm/s. Right: the ankle lifts and
    // moves (heel-off) while the toe stays put.
    PlaceFoot(&p, f, 0, Eigen::Vector3d(10.0 * f * kFrameTimeS, 8, 10));
    p[f * kJoints + 2] = Eigen::Vector3d(-12 + 0.5 * f, 8 + 0.5 * f, -10);
    p[f * kJoints + 3] = Eigen::Vector3d(0, 2, -10);
  }
  FootContacts contacts;
  contacts.left.assign(frames, 0);
  contacts.right.assign(frames, 0);
  for (int f = 5; f < 15; ++f) contacts.left[f] = contacts.right[f] = 1;
  auto s = MeasureFootSliding(p, kJoints, FeetMap(), Body(), kFrameTimeS, contacts);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_NEAR(s->left_speed_units_per_s, 10.0, 1e-9);
  EXPECT_NEAR(s->right_speed_units_per_s, 0.0, 1e-12);
  EXPECT_NEAR(s->mean_speed_units_per_s, 5.0, 1e-9);
  EXPECT_NEAR(s->mean_speed_body_per_s, 5.0 / 170.0, 1e-12);
  EXPECT_EQ(s->contact_frames, 20);
  // No contact: zero, not NaN.
  contacts.left.assign(frames, 0);
  contacts.right.assign(frames, 0);
  auto none = MeasureFootSliding(p, kJoints, FeetMap(), Body(), kFrameTimeS, contacts);
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->mean_speed_units_per_s, 0.0);
}

// A real walk: both feet plant, in turn, and barely slide while planted.
TEST(FootContactsBandai, WalkHasAlternatingContacts) {
  CIRCUMPLEX_REQUIRE_DATA();
  auto clip = LoadBvhClip(testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_walk_normal_001.bvh");
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  const HumanoidMap map = testing::BandaiMap(clip->skeleton());
  const std::vector<Eigen::Vector3d> positions = WorldPositions(*clip);
  auto body = MeasureBody(*clip, map, positions);
  ASSERT_TRUE(body.ok()) << body.status().ToString();
  auto c = DetectFootContacts(positions, clip->num_joints(), map, *body, clip->frame_time_s());
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  const int frames = clip->num_frames();
  EXPECT_GT(c->CountLeft(), frames / 5);
  EXPECT_GT(c->CountRight(), frames / 5);
  EXPECT_LT(c->CountLeft(), frames);
  EXPECT_LT(c->CountRight(), frames);
  // Touch-downs (0 -> 1) alternate between the feet.
  std::vector<int> sides;
  for (int f = 1; f < frames; ++f) {
    if (c->left[f] && !c->left[f - 1]) sides.push_back(0);
    if (c->right[f] && !c->right[f - 1]) sides.push_back(1);
  }
  ASSERT_GE(sides.size(), 4u);
  int alternations = 0;
  for (size_t i = 1; i < sides.size(); ++i) alternations += sides[i] != sides[i - 1] ? 1 : 0;
  EXPECT_GE(alternations, static_cast<int>(sides.size() - 1) * 4 / 5);
  // Single support happens on each side.
  int left_only = 0, right_only = 0;
  for (int f = 0; f < frames; ++f) {
    left_only += c->left[f] && !c->right[f] ? 1 : 0;
    right_only += c->right[f] && !c->left[f] ? 1 : 0;
  }
  EXPECT_GT(left_only, 10);
  EXPECT_GT(right_only, 10);
  auto sliding =
      MeasureFootSliding(positions, clip->num_joints(), map, *body, clip->frame_time_s(), *c);
  ASSERT_TRUE(sliding.ok());
  EXPECT_LT(sliding->mean_speed_body_per_s, 0.1);
  EXPECT_GT(sliding->contact_frames, 0);
}

TEST(DilateContacts, AddsOneFrameEitherSideOfEachContact) {
  std::vector<uint8_t> planted = {0, 0, 1, 0, 0, 0, 1, 1, 0, 0, 0, 0};
  DilateContacts(&planted);
  EXPECT_EQ(planted, (std::vector<uint8_t>{0, 1, 1, 1, 0, 1, 1, 1, 1, 0, 0, 0}));
  // Contacts at the clip's ends grow inwards only; one frame only grows.
  std::vector<uint8_t> ends = {1, 0, 0, 0, 1};
  DilateContacts(&ends);
  EXPECT_EQ(ends, (std::vector<uint8_t>{1, 1, 0, 1, 1}));
  std::vector<uint8_t> empty;
  DilateContacts(&empty);
  EXPECT_TRUE(empty.empty());
}

TEST(MarkFootFloorViolations, HoldsOnlyFeetPushedThroughTheFloor) {
  // Three frames, both feet with the ankle 8 cm and the toe 2 cm above the
  // floor in the input; the slack is 0.002 * 170 cm = 0.34 cm.
  const int frames = 3;
  std::vector<Eigen::Vector3d> input(static_cast<size_t>(frames) * kJoints);
  for (int f = 0; f < frames; ++f) {
    PlaceFoot(&input, f, 0, Eigen::Vector3d(0, 8, 10));
    PlaceFoot(&input, f, 1, Eigen::Vector3d(0, 8, -10));
  }
  std::vector<Eigen::Vector3d> output = input;
  // Frame 0: the left toe 0.3 cm below the floor (within the slack).
  output[0 * kJoints + 1].y() = -0.3;
  // Frame 1: the left toe 1 cm below it; the right foot lifted.
  output[1 * kJoints + 1].y() = -1.0;
  output[1 * kJoints + 2].y() += 5.0;
  output[1 * kJoints + 3].y() += 5.0;
  // Frame 2: the right ankle 2 cm below the floor.
  output[2 * kJoints + 2].y() = -2.0;
  FootContacts contacts;
  contacts.left = {0, 0, 0};
  contacts.right = {1, 0, 0};
  MarkFootFloorViolations(input, output, kJoints, FeetMap(), Body(), &contacts);
  EXPECT_EQ(contacts.left, (std::vector<uint8_t>{0, 1, 0}));
  EXPECT_EQ(contacts.right, (std::vector<uint8_t>{1, 0, 1}));  // existing contacts stay

  // A foot the input already had below the floor is held only when the
  // edit lowers it further than the slack.
  std::vector<Eigen::Vector3d> sunk = input;
  for (int f = 0; f < frames; ++f) sunk[f * kJoints + 1].y() = -2.0;
  std::vector<Eigen::Vector3d> edited = sunk;
  edited[0 * kJoints + 1].y() = -2.2;
  edited[1 * kJoints + 1].y() = -3.0;
  FootContacts held;
  held.left = {0, 0, 0};
  held.right = {0, 0, 0};
  MarkFootFloorViolations(sunk, edited, kJoints, FeetMap(), Body(), &held);
  EXPECT_EQ(held.left, (std::vector<uint8_t>{0, 1, 0}));
  EXPECT_EQ(held.right, (std::vector<uint8_t>{0, 0, 0}));

  // Without toes only the ankles count.
  HumanoidMap no_toes = FeetMap();
  no_toes.joint[static_cast<int>(BodyPart::kLeftToe)] = -1;
  no_toes.joint[static_cast<int>(BodyPart::kRightToe)] = -1;
  FootContacts ankles;
  ankles.left = {0, 0, 0};
  ankles.right = {0, 0, 0};
  MarkFootFloorViolations(input, output, kJoints, no_toes, Body(), &ankles);
  EXPECT_EQ(ankles.left, (std::vector<uint8_t>{0, 0, 0}));
  EXPECT_EQ(ankles.right, (std::vector<uint8_t>{0, 0, 1}));
}

}  // namespace
}  // namespace circumplex
