// Tests engine/motion/humanoid.cc on skeletons built in code: one per naming
// convention (CMU, Bandai-Namco, Mixamo, Unreal, Unity, SMPL, Aalto/Motive,
// 3ds Max Biped), the override file, the unmappable-skeleton message, and
// MeasureBody on a standing figure of known size in several units and axes.
#include "engine/motion/humanoid.h"

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "engine/motion/bvh.h"
#include "engine/motion/forward_kinematics.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

void ExpectContains(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << "'" << part << "' not in: " << text;
}

// ---------------------------------------------------------------------------
// Skeleton templates: "{Side}" -> Left/Right, "{S}" -> L/R, "{s}" -> l/r,
// "{side}" -> left/right. An entry with a placeholder expands to a left
// then a right joint, so parents always come first.

struct J {
  std::string name;
  std::string parent;    // "" for the root
  double length = 10.0;  // 0: a zero-length connector
};

bool HasPlaceholder(const std::string& s) { return s.find('{') != std::string::npos; }

std::string Substitute(std::string s, bool left) {
  const std::pair<const char*, const char*> keys[] = {{"{Side}", left ? "Left" : "Right"},
                                                      {"{side}", left ? "left" : "right"},
                                                      {"{S}", left ? "L" : "R"},
                                                      {"{s}", left ? "l" : "r"}};
  for (const auto& [key, value] : keys) {
    for (size_t at = s.find(key); at != std::string::npos; at = s.find(key)) {
      s.replace(at, std::string(key).size(), value);
    }
  }
  return s;
}

Skeleton BuildSkeleton(const std::vector<J>& templ) {
  std::vector<JointDesc> joints;
  std::map<std::string, int> index;
  for (const J& t : templ) {
    const bool sided = HasPlaceholder(t.name);
    for (int pass = 0; pass < (sided ? 2 : 1); ++pass) {
      const bool left = pass == 0;
      JointDesc d;
      d.name = Substitute(t.name, left);
      const std::string parent = Substitute(t.parent, left);
      d.parent = parent.empty() ? -1 : index.at(parent);
      const double x = sided ? (left ? 1.0 : -1.0) : 0.0;
      d.offset = t.length == 0.0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(x, t.length, 0.5);
      d.channels = {ChannelType::kZrotation, ChannelType::kXrotation, ChannelType::kYrotation};
      index[d.name] = static_cast<int>(joints.size());
      joints.push_back(std::move(d));
    }
  }
  Result<Skeleton> s = Skeleton::Create(std::move(joints));
  EXPECT_TRUE(s.ok()) << s.status().ToString();
  return std::move(s).value();
}

// Expected joint per part ("" = none); templated like the joints.
using Expected = std::vector<std::pair<std::string, std::string>>;

void ExpectMapping(const Skeleton& s, const HumanoidMap& map, const Expected& expected) {
  std::map<std::string, std::string> want;
  for (const auto& [part, joint] : expected) {
    for (int pass = 0; pass < (HasPlaceholder(part) ? 2 : 1); ++pass) {
      want[Substitute(part, pass == 0)] = Substitute(joint, pass == 0);
    }
  }
  ASSERT_EQ(want.size(), static_cast<size_t>(kNumBodyParts)) << "test lists every part";
  for (int i = 0; i < kNumBodyParts; ++i) {
    const BodyPart p = static_cast<BodyPart>(i);
    const int j = map[p];
    EXPECT_EQ(j < 0 ? "" : s.name(j), want.at(BodyPartName(p))) << BodyPartName(p);
  }
}

void ExpectConvention(const std::vector<J>& joints, const Expected& expected) {
  const Skeleton s = BuildSkeleton(joints);
  Result<HumanoidMap> map = MapHumanoid(s);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  ExpectMapping(s, *map, expected);
}

const std::vector<J> kCmu = {
    {"Hips", ""},
    {"{S}HipJoint", "Hips", 0},
    {"{Side}Hip", "{S}HipJoint"},
    {"{Side}Knee", "{Side}Hip"},
    {"{Side}Ankle", "{Side}Knee"},
    {"{Side}Toe", "{Side}Ankle"},
    {"lowerback", "Hips", 0},
    {"Chest", "lowerback"},
    {"Chest2", "Chest"},
    {"lowerneck", "Chest2", 0},
    {"Neck", "lowerneck"},
    {"Head", "Neck"},
    {"{Side}Collar", "Chest2", 0},
    {"{Side}Shoulder", "{Side}Collar"},
    {"{Side}Elbow", "{Side}Shoulder"},
    {"{Side}Wrist", "{Side}Elbow"},
    {"{s}hand", "{Side}Wrist", 0},
    {"{S}Fingers", "{s}hand"},
    {"{S}Thumb", "{s}hand", 0},
};

TEST(MapHumanoidTest, Cmu) {
  ExpectConvention(kCmu, {{"pelvis", "Hips"},
                          {"chest", "Chest2"},
                          {"neck", "Neck"},
                          {"head", "Head"},
                          {"{side}_shoulder", "{Side}Shoulder"},
                          {"{side}_elbow", "{Side}Elbow"},
                          {"{side}_hand", "{Side}Wrist"},
                          {"{side}_hip", "{Side}Hip"},
                          {"{side}_knee", "{Side}Knee"},
                          {"{side}_foot", "{Side}Ankle"},
                          {"{side}_toe", "{Side}Toe"}});
}

TEST(MapHumanoidTest, BandaiNamco) {
  ExpectConvention({{"joint_Root", ""},
                    {"Hips", "joint_Root"},
                    {"Spine", "Hips"},
                    {"Chest", "Spine"},
                    {"Neck", "Chest"},
                    {"Head", "Neck"},
                    {"Shoulder_{S}", "Chest"},
                    {"UpperArm_{S}", "Shoulder_{S}"},
                    {"LowerArm_{S}", "UpperArm_{S}"},
                    {"Hand_{S}", "LowerArm_{S}"},
                    {"UpperLeg_{S}", "Hips"},
                    {"LowerLeg_{S}", "UpperLeg_{S}"},
                    {"Foot_{S}", "LowerLeg_{S}"},
                    {"Toes_{S}", "Foot_{S}"}},
                   {{"pelvis", "Hips"},
                    {"chest", "Chest"},
                    {"neck", "Neck"},
                    {"head", "Head"},
                    {"{side}_shoulder", "UpperArm_{S}"},
                    {"{side}_elbow", "LowerArm_{S}"},
                    {"{side}_hand", "Hand_{S}"},
                    {"{side}_hip", "UpperLeg_{S}"},
                    {"{side}_knee", "LowerLeg_{S}"},
                    {"{side}_foot", "Foot_{S}"},
                    {"{side}_toe", "Toes_{S}"}});
}

TEST(MapHumanoidTest, Mixamo) {
  ExpectConvention({{"mixamorig:Hips", ""},
                    {"mixamorig:Spine", "mixamorig:Hips"},
                    {"mixamorig:Spine1", "mixamorig:Spine"},
                    {"mixamorig:Spine2", "mixamorig:Spine1"},
                    {"mixamorig:Neck", "mixamorig:Spine2"},
                    {"mixamorig:Head", "mixamorig:Neck"},
                    {"mixamorig:HeadTop_End", "mixamorig:Head"},
                    {"mixamorig:{Side}Shoulder", "mixamorig:Spine2"},
                    {"mixamorig:{Side}Arm", "mixamorig:{Side}Shoulder"},
                    {"mixamorig:{Side}ForeArm", "mixamorig:{Side}Arm"},
                    {"mixamorig:{Side}Hand", "mixamorig:{Side}ForeArm"},
                    {"mixamorig:{Side}HandThumb1", "mixamorig:{Side}Hand"},
                    {"mixamorig:{Side}HandIndex1", "mixamorig:{Side}Hand"},
                    {"mixamorig:{Side}HandIndex2", "mixamorig:{Side}HandIndex1"},
                    {"mixamorig:{Side}UpLeg", "mixamorig:Hips"},
                    {"mixamorig:{Side}Leg", "mixamorig:{Side}UpLeg"},
                    {"mixamorig:{Side}Foot", "mixamorig:{Side}Leg"},
                    {"mixamorig:{Side}ToeBase", "mixamorig:{Side}Foot"},
                    {"mixamorig:{Side}Toe_End", "mixamorig:{Side}ToeBase"}},
                   {{"pelvis", "mixamorig:Hips"},
                    {"chest", "mixamorig:Spine2"},
                    {"neck", "mixamorig:Neck"},
                    {"head", "mixamorig:Head"},
                    {"{side}_shoulder", "mixamorig:{Side}Arm"},
                    {"{side}_elbow", "mixamorig:{Side}ForeArm"},
                    {"{side}_hand", "mixamorig:{Side}Hand"},
                    {"{side}_hip", "mixamorig:{Side}UpLeg"},
                    {"{side}_knee", "mixamorig:{Side}Leg"},
                    {"{side}_foot", "mixamorig:{Side}Foot"},
                    {"{side}_toe", "mixamorig:{Side}ToeBase"}});
}

TEST(MapHumanoidTest, UnrealWithTwistBonesAndIkHelpers) {
  ExpectConvention({{"root", ""},
                    {"pelvis", "root"},
                    {"spine_01", "pelvis"},
                    {"spine_02", "spine_01"},
                    {"spine_03", "spine_02"},
                    {"neck_01", "spine_03"},
                    {"head", "neck_01"},
                    {"clavicle_{s}", "spine_03"},
                    {"upperarm_{s}", "clavicle_{s}"},
                    {"lowerarm_{s}", "upperarm_{s}"},
                    {"hand_{s}", "lowerarm_{s}"},
                    {"index_01_{s}", "hand_{s}"},
                    {"thumb_01_{s}", "hand_{s}"},
                    {"lowerarm_twist_01_{s}", "lowerarm_{s}"},
                    {"upperarm_twist_01_{s}", "upperarm_{s}"},
                    {"thigh_{s}", "pelvis"},
                    {"calf_{s}", "thigh_{s}"},
                    {"foot_{s}", "calf_{s}"},
                    {"ball_{s}", "foot_{s}"},
                    {"thigh_twist_01_{s}", "thigh_{s}"},
                    {"calf_twist_01_{s}", "calf_{s}"},
                    {"ik_foot_root", "root"},
                    {"ik_foot_{s}", "ik_foot_root"},
                    {"ik_hand_root", "root"},
                    {"ik_hand_gun", "ik_hand_root"},
                    {"ik_hand_{s}", "ik_hand_gun"}},
                   {{"pelvis", "pelvis"},
                    {"chest", "spine_03"},
                    {"neck", "neck_01"},
                    {"head", "head"},
                    {"{side}_shoulder", "upperarm_{s}"},
                    {"{side}_elbow", "lowerarm_{s}"},
                    {"{side}_hand", "hand_{s}"},
                    {"{side}_hip", "thigh_{s}"},
                    {"{side}_knee", "calf_{s}"},
                    {"{side}_foot", "foot_{s}"},
                    {"{side}_toe", "ball_{s}"}});
}

// Twist bones inside the chain (some exporters put them there) are skipped.
TEST(MapHumanoidTest, TwistBonesInsideTheChainAreSkipped) {
  ExpectConvention({{"Hips", ""},
                    {"Spine", "Hips"},
                    {"Chest", "Spine"},
                    {"Neck", "Chest"},
                    {"Head", "Neck"},
                    {"{Side}Shoulder", "Chest"},
                    {"{Side}Arm", "{Side}Shoulder"},
                    {"{Side}ArmRoll", "{Side}Arm"},
                    {"{Side}ForeArm", "{Side}ArmRoll"},
                    {"{Side}ForeArmTwist", "{Side}ForeArm"},
                    {"{Side}Hand", "{Side}ForeArmTwist"},
                    {"{Side}UpLeg", "Hips"},
                    {"{Side}UpLegRoll", "{Side}UpLeg"},
                    {"{Side}Leg", "{Side}UpLegRoll"},
                    {"{Side}Foot", "{Side}Leg"}},
                   {{"pelvis", "Hips"},
                    {"chest", "Chest"},
                    {"neck", "Neck"},
                    {"head", "Head"},
                    {"{side}_shoulder", "{Side}Arm"},
                    {"{side}_elbow", "{Side}ForeArm"},
                    {"{side}_hand", "{Side}Hand"},
                    {"{side}_hip", "{Side}UpLeg"},
                    {"{side}_knee", "{Side}Leg"},
                    {"{side}_foot", "{Side}Foot"},
                    {"{side}_toe", ""}});  // a foot without children: no toe
}

TEST(MapHumanoidTest, UnityHumanoid) {
  ExpectConvention({{"Hips", ""},
                    {"Spine", "Hips"},
                    {"Chest", "Spine"},
                    {"UpperChest", "Chest"},
                    {"Neck", "UpperChest"},
                    {"Head", "Neck"},
                    {"{Side}Shoulder", "UpperChest"},
                    {"{Side}UpperArm", "{Side}Shoulder"},
                    {"{Side}LowerArm", "{Side}UpperArm"},
                    {"{Side}Hand", "{Side}LowerArm"},
                    {"{Side}ThumbProximal", "{Side}Hand"},
                    {"{Side}IndexProximal", "{Side}Hand"},
                    {"{Side}UpperLeg", "Hips"},
                    {"{Side}LowerLeg", "{Side}UpperLeg"},
                    {"{Side}Foot", "{Side}LowerLeg"},
                    {"{Side}Toes", "{Side}Foot"}},
                   {{"pelvis", "Hips"},
                    {"chest", "UpperChest"},
                    {"neck", "Neck"},
                    {"head", "Head"},
                    {"{side}_shoulder", "{Side}UpperArm"},
                    {"{side}_elbow", "{Side}LowerArm"},
                    {"{side}_hand", "{Side}Hand"},
                    {"{side}_hip", "{Side}UpperLeg"},
                    {"{side}_knee", "{Side}LowerLeg"},
                    {"{side}_foot", "{Side}Foot"},
                    {"{side}_toe", "{Side}Toes"}});
}

TEST(MapHumanoidTest, Smpl) {
  ExpectConvention({{"Pelvis", ""},
                    {"{S}_Hip", "Pelvis"},
                    {"Spine1", "Pelvis"},
                    {"{S}_Knee", "{S}_Hip"},
                    {"Spine2", "Spine1"},
                    {"{S}_Ankle", "{S}_Knee"},
                    {"Spine3", "Spine2"},
                    {"{S}_Foot", "{S}_Ankle"},
                    {"Neck", "Spine3"},
                    {"{S}_Collar", "Spine3"},
                    {"Head", "Neck"},
                    {"{S}_Shoulder", "{S}_Collar"},
                    {"{S}_Elbow", "{S}_Shoulder"},
                    {"{S}_Wrist", "{S}_Elbow"},
                    {"{S}_Hand", "{S}_Wrist"}},
                   {{"pelvis", "Pelvis"},
                    {"chest", "Spine3"},
                    {"neck", "Neck"},
                    {"head", "Head"},
                    {"{side}_shoulder", "{S}_Shoulder"},
                    {"{side}_elbow", "{S}_Elbow"},
                    {"{side}_hand", "{S}_Wrist"},
                    {"{side}_hip", "{S}_Hip"},
                    {"{side}_knee", "{S}_Knee"},
                    {"{side}_foot", "{S}_Ankle"},
                    {"{side}_toe", "{S}_Foot"}});
}

TEST(MapHumanoidTest, AaltoMotiveThighShin) {
  ExpectConvention({{"Hips", ""},
                    {"{Side}Thigh", "Hips"},
                    {"{Side}Shin", "{Side}Thigh"},
                    {"{Side}Foot", "{Side}Shin"},
                    {"{Side}Toe", "{Side}Foot"},
                    {"Spine", "Hips"},
                    {"Spine1", "Spine"},
                    {"Neck", "Spine1"},
                    {"Head", "Neck"},
                    {"{Side}Shoulder", "Spine1"},
                    {"{Side}Arm", "{Side}Shoulder"},
                    {"{Side}ForeArm", "{Side}Arm"},
                    {"{Side}Hand", "{Side}ForeArm"}},
                   {{"pelvis", "Hips"},
                    {"chest", "Spine1"},
                    {"neck", "Neck"},
                    {"head", "Head"},
                    {"{side}_shoulder", "{Side}Arm"},
                    {"{side}_elbow", "{Side}ForeArm"},
                    {"{side}_hand", "{Side}Hand"},
                    {"{side}_hip", "{Side}Thigh"},
                    {"{side}_knee", "{Side}Shin"},
                    {"{side}_foot", "{Side}Foot"},
                    {"{side}_toe", "{Side}Toe"}});
}

TEST(MapHumanoidTest, AaltoMotiveUpLegWrist) {
  ExpectConvention({{"Hips", ""},
                    {"{Side}UpLeg", "Hips"},
                    {"{Side}Leg", "{Side}UpLeg"},
                    {"{Side}Foot", "{Side}Leg"},
                    {"{Side}Toe", "{Side}Foot"},
                    {"Spine", "Hips"},
                    {"Spine1", "Spine"},
                    {"Neck", "Spine1"},
                    {"Head", "Neck"},
                    {"{Side}Shoulder", "Spine1"},
                    {"{Side}Arm", "{Side}Shoulder"},
                    {"{Side}ForeArm", "{Side}Arm"},
                    {"{Side}Wrist", "{Side}ForeArm"}},
                   {{"pelvis", "Hips"},
                    {"chest", "Spine1"},
                    {"neck", "Neck"},
                    {"head", "Head"},
                    {"{side}_shoulder", "{Side}Arm"},
                    {"{side}_elbow", "{Side}ForeArm"},
                    {"{side}_hand", "{Side}Wrist"},
                    {"{side}_hip", "{Side}UpLeg"},
                    {"{side}_knee", "{Side}Leg"},
                    {"{side}_foot", "{Side}Foot"},
                    {"{side}_toe", "{Side}Toe"}});
}

// Biped hangs the clavicles from the neck; names have spaces.
TEST(MapHumanoidTest, MaxBiped) {
  ExpectConvention({{"Bip01", ""},
                    {"Bip01 Pelvis", "Bip01", 0},
                    {"Bip01 Spine", "Bip01 Pelvis"},
                    {"Bip01 {S} Thigh", "Bip01 Pelvis"},
                    {"Bip01 {S} Calf", "Bip01 {S} Thigh"},
                    {"Bip01 {S} Foot", "Bip01 {S} Calf"},
                    {"Bip01 {S} Toe0", "Bip01 {S} Foot"},
                    {"Bip01 Spine1", "Bip01 Spine"},
                    {"Bip01 Neck", "Bip01 Spine1"},
                    {"Bip01 Head", "Bip01 Neck"},
                    {"Bip01 HeadNub", "Bip01 Head"},
                    {"Bip01 {S} Clavicle", "Bip01 Neck"},
                    {"Bip01 {S} UpperArm", "Bip01 {S} Clavicle"},
                    {"Bip01 {S} Forearm", "Bip01 {S} UpperArm"},
                    {"Bip01 {S} Hand", "Bip01 {S} Forearm"},
                    {"Bip01 {S} Finger0", "Bip01 {S} Hand"}},
                   {{"pelvis", "Bip01 Pelvis"},
                    {"chest", "Bip01 Spine1"},
                    {"neck", "Bip01 Neck"},
                    {"head", "Bip01 Head"},
                    {"{side}_shoulder", "Bip01 {S} UpperArm"},
                    {"{side}_elbow", "Bip01 {S} Forearm"},
                    {"{side}_hand", "Bip01 {S} Hand"},
                    {"{side}_hip", "Bip01 {S} Thigh"},
                    {"{side}_knee", "Bip01 {S} Calf"},
                    {"{side}_foot", "Bip01 {S} Foot"},
                    {"{side}_toe", "Bip01 {S} Toe0"}});
}

TEST(BodyPartTest, NamesRoundTrip) {
  for (int i = 0; i < kNumBodyParts; ++i) {
    BodyPart p;
    ASSERT_TRUE(ParseBodyPart(BodyPartName(static_cast<BodyPart>(i)), &p));
    EXPECT_EQ(static_cast<int>(p), i);
  }
  BodyPart p;
  EXPECT_TRUE(ParseBodyPart("Left_Hand", &p));
  EXPECT_EQ(p, BodyPart::kLeftHand);
  EXPECT_FALSE(ParseBodyPart("left hand", &p));
  EXPECT_FALSE(ParseBodyPart("", &p));
  EXPECT_STREQ(BodyPartName(BodyPart::kRightToe), "right_toe");
}

// ---------------------------------------------------------------------------
// Overrides.

TEST(HumanoidOverridesTest, Validity) {
  struct Bad {
    const char* text;
    std::vector<std::string> message_parts;
  };
  const Bad bad[] = {
      {"left_hnd = LeftWrist\n", {"over.txt:1:", "unknown body part 'left_hnd'", "left_hand"}},
      {"# header\nleft_hand LeftWrist\n", {"over.txt:2:", "expected 'body_part = JointName'"}},
      {"left_hand = A\n\n# again\nleft_hand = B\n",
       {"over.txt:4:", "left_hand is assigned twice", "line 1"}},
      {"left_hand =   # nothing\n", {"over.txt:1:", "no joint name", "left_hand"}},
      {"= LeftWrist\n", {"over.txt:1:", "unknown body part ''"}},
      {"head = A = B\n", {"over.txt:1:", "one joint name", "'A = B'"}},
      {"pelvis = Hips\r\nneck\r\n", {"over.txt:2:", "expected"}},
  };
  for (const Bad& b : bad) {
    Result<HumanoidOverrides> r = ParseHumanoidOverrides(b.text, "over.txt");
    ASSERT_FALSE(r.ok()) << b.text;
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    for (const std::string& part : b.message_parts) ExpectContains(r.status().message(), part);
  }
}

TEST(HumanoidOverridesTest, ParsesCommentsBlanksAndWhitespace) {
  Result<HumanoidOverrides> r = ParseHumanoidOverrides(
      "# CMU fixes\n\n  left_hand = LeftWrist  # not lhand\n\tRIGHT_HAND=RightWrist\r\n"
      "head = Bip01 Head\n",
      "x");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->entries.size(), 3u);
  EXPECT_EQ(r->entries[0].first, BodyPart::kLeftHand);
  EXPECT_EQ(r->entries[0].second, "LeftWrist");
  EXPECT_EQ(r->entries[1].first, BodyPart::kRightHand);
  EXPECT_EQ(r->entries[1].second, "RightWrist");
  EXPECT_EQ(r->entries[2].second, "Bip01 Head");  // names may hold spaces
  Result<HumanoidOverrides> empty = ParseHumanoidOverrides("", "x");
  ASSERT_TRUE(empty.ok());
  EXPECT_TRUE(empty->entries.empty());
}

// `s` carrying the overrides parsed from `text`.
Skeleton WithOverrides(Skeleton s, const char* text) {
  Result<HumanoidOverrides> r = ParseHumanoidOverrides(text, "test");
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  s.set_humanoid_overrides(r.ok() ? std::move(r).value() : HumanoidOverrides{});
  return s;
}

// Hands named "Paw": not found; the message lists every part that depends
// on them. Overriding the hands lets the hierarchy do the rest.
const std::vector<J> kPaws = {
    {"Hips", ""},
    {"Spine", "Hips"},
    {"Chest", "Spine"},
    {"Neck", "Chest"},
    {"Head", "Neck"},
    {"{Side}Shoulder", "Chest"},
    {"{Side}Arm", "{Side}Shoulder"},
    {"{Side}ForeArm", "{Side}Arm"},
    {"Paw_{S}", "{Side}ForeArm"},
    {"{Side}UpLeg", "Hips"},
    {"{Side}Leg", "{Side}UpLeg"},
    {"{Side}Foot", "{Side}Leg"},
};

TEST(MapHumanoidTest, MissingHandsNameEveryDependentPart) {
  const Skeleton s = BuildSkeleton(kPaws);
  Result<HumanoidMap> r = MapHumanoid(s);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
  const std::string& m = r.status().message();
  ExpectContains(m, "cannot find left_hand, right_hand (no joint named like hand/wrist");
  for (const char* part :
       {"left_elbow", "left_shoulder", "right_elbow", "right_shoulder", "chest"}) {
    ExpectContains(m, part);
  }
  ExpectContains(m, "add an override 'left_hand = <joint>'");
  EXPECT_EQ(m.find("left_foot"), std::string::npos) << m;
}

TEST(MapHumanoidTest, OverridesFillWhatNamesCannot) {
  const Skeleton s = BuildSkeleton(kPaws);
  Result<HumanoidMap> r = MapHumanoid(WithOverrides(s, "left_hand = Paw_L\nright_hand = paw_r\n"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ExpectMapping(s, *r,
                {{"pelvis", "Hips"},
                 {"chest", "Chest"},
                 {"neck", "Neck"},
                 {"head", "Head"},
                 {"{side}_shoulder", "{Side}Arm"},
                 {"{side}_elbow", "{Side}ForeArm"},
                 {"{side}_hand", "Paw_{S}"},
                 {"{side}_hip", "{Side}UpLeg"},
                 {"{side}_knee", "{Side}Leg"},
                 {"{side}_foot", "{Side}Foot"},
                 {"{side}_toe", ""}});
}

TEST(MapHumanoidTest, OverridesWinOverNames) {
  const Skeleton s = BuildSkeleton(kCmu);
  Result<HumanoidMap> r = MapHumanoid(WithOverrides(s, "left_hand = lhand\nchest = Chest\n"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(s.name((*r)[BodyPart::kLeftHand]), "lhand");
  EXPECT_EQ(s.name((*r)[BodyPart::kLeftElbow]), "LeftElbow");
  EXPECT_EQ(s.name((*r)[BodyPart::kRightHand]), "RightWrist");
  EXPECT_EQ(s.name((*r)[BodyPart::kChest]), "Chest");
}

TEST(MapHumanoidTest, UnmappableSkeletonNamesEveryRequiredPart) {
  const Skeleton s = BuildSkeleton({{"a", ""}, {"b", "a"}, {"c", "b"}, {"d", "a"}});
  Result<HumanoidMap> r = MapHumanoid(s);
  ASSERT_FALSE(r.ok());
  const std::string& m = r.status().message();
  for (int i = 0; i < kNumBodyParts; ++i) {
    const BodyPart p = static_cast<BodyPart>(i);
    if (IsOptionalBodyPart(p)) {
      EXPECT_EQ(m.find(BodyPartName(p)), std::string::npos) << m;
    } else {
      ExpectContains(m, BodyPartName(p));
    }
  }
  ExpectContains(m, "hand/wrist");
  ExpectContains(m, "foot/ankle");
  ExpectContains(m, "no joint named like head");
}

TEST(MapHumanoidTest, OverrideErrors) {
  const Skeleton s = BuildSkeleton(kCmu);
  // A joint the skeleton lacks.
  Result<HumanoidMap> r = MapHumanoid(WithOverrides(s, "left_hand = LeftPaw\n"));
  ASSERT_FALSE(r.ok());
  ExpectContains(r.status().message(), "no joint named 'LeftPaw'");
  // Two parts on one joint.
  r = MapHumanoid(WithOverrides(s, "neck = Head\n"));
  ASSERT_FALSE(r.ok());
  ExpectContains(r.status().message(), "neck and head are both mapped to joint 'Head'");
  // A hand that is not below its elbow.
  r = MapHumanoid(WithOverrides(s, "left_hand = LThumb\nleft_elbow = LFingers\n"));
  ASSERT_FALSE(r.ok());
  ExpectContains(r.status().message(), "left_hand ('LThumb') is not below left_elbow ('LFingers')");
  // An arm that is not below its shoulder.
  r = MapHumanoid(WithOverrides(s, "left_shoulder = lowerneck\n"));
  ASSERT_FALSE(r.ok());
  ExpectContains(r.status().message(), "left_elbow ('LeftElbow') is not below left_shoulder");
}

// ---------------------------------------------------------------------------
// MeasureBody on a standing figure 170 cm tall by Winter's proportions: ankle
// joint 0.039 H = 6.63 cm above the sole, head joint at 0.870 H = 147.9 cm,
// hips 90 cm, pelvis 95 cm. Toes end 2.63 cm above the ground.

constexpr double kHeightCm = 170.0;
constexpr double kToeHeightCm = 2.63;

struct Figure {
  std::vector<JointDesc> joints;
  int left_knee = -1, left_hip = -1;
};

Figure StandingFigureCm() {
  Figure fig;
  auto add = [&](const std::string& name, const std::string& parent, Eigen::Vector3d offset) {
    JointDesc d;
    d.name = name;
    for (size_t j = 0; j < fig.joints.size(); ++j) {
      if (fig.joints[j].name == parent) d.parent = static_cast<int>(j);
    }
    d.offset = offset;
    d.channels = {ChannelType::kZrotation, ChannelType::kXrotation, ChannelType::kYrotation};
    if (parent.empty()) {
      d.channels.insert(d.channels.begin(), {ChannelType::kXposition, ChannelType::kYposition,
                                             ChannelType::kZposition});
    }
    fig.joints.push_back(d);
    return static_cast<int>(fig.joints.size()) - 1;
  };
  add("Hips", "", {0, 95, 0});
  add("Spine", "Hips", {0, 15, 0});
  add("Chest", "Spine", {0, 15, 0});
  add("Neck", "Chest", {0, 15, 0});
  add("Head", "Neck", {0, 7.9, 0});
  for (int side = 0; side < 2; ++side) {
    const double x = side == 0 ? 1.0 : -1.0;
    const std::string s = side == 0 ? "Left" : "Right";
    add(s + "Shoulder", "Chest", {3 * x, 12, 0});
    add(s + "UpperArm", s + "Shoulder", {12 * x, 0, 0});
    add(s + "LowerArm", s + "UpperArm", {0, -28, 0});
    add(s + "Hand", s + "LowerArm", {0, -25, 0});
  }
  for (int side = 0; side < 2; ++side) {
    const double x = side == 0 ? 1.0 : -1.0;
    const std::string s = side == 0 ? "Left" : "Right";
    const int hip = add(s + "UpperLeg", "Hips", {9 * x, -5, 0});
    const int knee = add(s + "LowerLeg", s + "UpperLeg", {0, -41.7, 0});
    add(s + "Foot", s + "LowerLeg", {0, -(90 - 41.7 - 0.039 * kHeightCm), 0});
    add(s + "Toes", s + "Foot", {0, -(0.039 * kHeightCm - kToeHeightCm), 13});
    if (side == 0) {
      fig.left_hip = hip;
      fig.left_knee = knee;
    }
  }
  return fig;
}

// The figure walks along +x for `frames` frames, bending its left knee by
// 60 degrees (and the hip by -30) every other frame. `file_from_std` maps the
// standard Y-up cm frame into the file's (scale, axes); `rest_from_std`
// rotates the rest pose only, undone by the root's rotation in every frame
// (Bandai-Namco's bones point along +X at rest).
Result<Clip> WalkingClip(int frames, const Eigen::Matrix3d& file_from_std,
                         const Eigen::Quaterniond& rest_from_std = Eigen::Quaterniond::Identity()) {
  Figure fig = StandingFigureCm();
  const Eigen::Vector3d root_offset = fig.joints[0].offset;
  for (JointDesc& d : fig.joints) d.offset = rest_from_std * (file_from_std * d.offset);
  const int n = static_cast<int>(fig.joints.size());
  CIRCUMPLEX_ASSIGN_OR_RETURN(Skeleton skeleton, Skeleton::Create(fig.joints));
  // Rotations act in the file's axes: conjugate by the linear part's rotation.
  const double scale = std::cbrt(std::abs(file_from_std.determinant()));
  const Eigen::Matrix3d axes = file_from_std / scale;
  std::vector<Eigen::Quaterniond> rotations(static_cast<size_t>(frames) * n,
                                            Eigen::Quaterniond::Identity());
  std::vector<Eigen::Vector3d> translations(frames);
  for (int f = 0; f < frames; ++f) {
    rotations[f * n] = rest_from_std.conjugate();
    if (f % 2 == 1) {
      const Eigen::Quaterniond knee(Eigen::AngleAxisd(60 * M_PI / 180, Eigen::Vector3d::UnitX()));
      const Eigen::Quaterniond hip(Eigen::AngleAxisd(-30 * M_PI / 180, Eigen::Vector3d::UnitX()));
      rotations[f * n + fig.left_knee] =
          Eigen::Quaterniond(axes * knee.toRotationMatrix() * axes.transpose());
      rotations[f * n + fig.left_hip] =
          Eigen::Quaterniond(axes * hip.toRotationMatrix() * axes.transpose());
      // In the rest-rotated frame, local rotations are conjugated too.
      rotations[f * n + fig.left_knee] =
          rest_from_std * rotations[f * n + fig.left_knee] * rest_from_std.conjugate();
      rotations[f * n + fig.left_hip] =
          rest_from_std * rotations[f * n + fig.left_hip] * rest_from_std.conjugate();
    }
    translations[f] = file_from_std * (root_offset + Eigen::Vector3d(2.0 * f, 0, 0));
  }
  return Clip::Create(std::move(skeleton), 1.0 / 30, frames, std::move(rotations),
                      std::move(translations));
}

struct Measured {
  BodyMetrics metrics;
  std::vector<Eigen::Vector3d> world;
  HumanoidMap map;
};

Measured Measure(const Clip& clip) {
  Measured m;
  Result<HumanoidMap> map = MapHumanoid(clip.skeleton());
  EXPECT_TRUE(map.ok()) << map.status().ToString();
  if (!map.ok()) return m;
  m.map = *map;
  m.world = WorldPositions(clip);
  Result<BodyMetrics> metrics = MeasureBody(clip, m.map, m.world);
  EXPECT_TRUE(metrics.ok()) << metrics.status().ToString();
  if (metrics.ok()) m.metrics = *metrics;
  return m;
}

TEST(MeasureBodyTest, Validity) {
  Result<Clip> clip = WalkingClip(4, Eigen::Matrix3d::Identity());
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  Result<HumanoidMap> map = MapHumanoid(clip->skeleton());
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  const std::vector<Eigen::Vector3d> world = WorldPositions(*clip);

  // No frames.
  Result<Clip> empty = WalkingClip(0, Eigen::Matrix3d::Identity());
  ASSERT_TRUE(empty.ok());
  Result<BodyMetrics> r = MeasureBody(*empty, *map, {});
  ASSERT_FALSE(r.ok());
  ExpectContains(r.status().message(), "no frames");
  // Positions that do not match the clip.
  r = MeasureBody(*clip, *map, Span<const Eigen::Vector3d>(world.data(), world.size() - 1));
  ASSERT_FALSE(r.ok());
  ExpectContains(r.status().message(), "world positions");
  // A map that does not fit the skeleton.
  HumanoidMap bad = *map;
  bad.joint[static_cast<int>(BodyPart::kHead)] = clip->num_joints();
  r = MeasureBody(*clip, bad, world);
  ASSERT_FALSE(r.ok());
  ExpectContains(r.status().message(), "head");
  bad = *map;
  bad.joint[static_cast<int>(BodyPart::kLeftKnee)] = -1;
  EXPECT_FALSE(MeasureBody(*clip, bad, world).ok());
  // Zero-length legs: every frame has the knees and ankles on the hips.
  std::vector<Eigen::Vector3d> flat = world;
  const int n = clip->num_joints();
  for (int f = 0; f < clip->num_frames(); ++f) {
    for (BodyPart p :
         {BodyPart::kLeftKnee, BodyPart::kLeftFoot, BodyPart::kRightKnee, BodyPart::kRightFoot}) {
      const BodyPart hip = (p == BodyPart::kLeftKnee || p == BodyPart::kLeftFoot)
                               ? BodyPart::kLeftHip
                               : BodyPart::kRightHip;
      flat[f * n + (*map)[p]] = flat[f * n + (*map)[hip]];
    }
  }
  r = MeasureBody(*clip, *map, flat);
  ASSERT_FALSE(r.ok());
  ExpectContains(r.status().message(), "zero length");
  // Head on the pelvis: no up axis.
  flat = world;
  for (int f = 0; f < clip->num_frames(); ++f) {
    flat[f * n + (*map)[BodyPart::kHead]] = flat[f * n + (*map)[BodyPart::kPelvis]];
  }
  r = MeasureBody(*clip, *map, flat);
  ASSERT_FALSE(r.ok());
  ExpectContains(r.status().message(), "up axis");
}

TEST(MeasureBodyTest, OneFrameStandingInCentimetres) {
  Result<Clip> clip = WalkingClip(1, Eigen::Matrix3d::Identity());
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  const Measured m = Measure(*clip);
  EXPECT_EQ(m.metrics.up_axis, 1);
  EXPECT_EQ(m.metrics.up_sign, 1.0);
  EXPECT_EQ(m.metrics.unit_name, "cm");
  EXPECT_DOUBLE_EQ(m.metrics.metres_per_unit, 0.01);
  EXPECT_NEAR(m.metrics.height_units, kHeightCm, 0.05 * kHeightCm);
  EXPECT_NEAR(m.metrics.height_m, kHeightCm / 100, 0.05 * kHeightCm / 100);
  EXPECT_NEAR(m.metrics.floor_height_units, kToeHeightCm, 1e-9);
}

TEST(MeasureBodyTest, WalkingFigureHeightIsPoseInvariant) {
  Result<Clip> clip = WalkingClip(40, Eigen::Matrix3d::Identity());
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  const Measured m = Measure(*clip);
  EXPECT_EQ(m.metrics.unit_name, "cm");
  EXPECT_NEAR(m.metrics.height_units, kHeightCm, 0.05 * kHeightCm);
  // The right toe is down in every frame, so it sets the floor.
  EXPECT_NEAR(m.metrics.floor_height_units, kToeHeightCm, 1e-9);
  const int n = clip->num_joints();
  const Eigen::Vector3d toe = m.world[5 * n + m.map[BodyPart::kRightToe]];
  EXPECT_NEAR(m.metrics.HeightAboveFloor(toe), 0.0, 1e-9);
  const Eigen::Vector3d lifted = m.world[5 * n + m.map[BodyPart::kLeftFoot]];
  EXPECT_GT(m.metrics.HeightAboveFloor(lifted), 10.0);  // a bent knee lifts the foot
}

TEST(MeasureBodyTest, UnitsFromHeight) {
  const std::pair<const char*, double> units[] = {
      {"m", 1.0}, {"cm", 0.01}, {"mm", 0.001}, {"inch", 0.0254}, {"cmu", 0.056444}};
  for (const auto& [name, metres] : units) {
    const double scale = 0.01 / metres;  // file units per cm
    Result<Clip> clip = WalkingClip(10, scale * Eigen::Matrix3d::Identity());
    ASSERT_TRUE(clip.ok()) << clip.status().ToString();
    const Measured m = Measure(*clip);
    EXPECT_EQ(m.metrics.unit_name, name);
    EXPECT_DOUBLE_EQ(m.metrics.metres_per_unit, metres);
    EXPECT_NEAR(m.metrics.height_m, kHeightCm / 100, 0.05 * kHeightCm / 100) << name;
    EXPECT_NEAR(m.metrics.height_units, kHeightCm * scale, 0.05 * kHeightCm * scale) << name;
    EXPECT_NEAR(m.metrics.floor_height_units, kToeHeightCm * scale, 1e-9 * scale) << name;
  }
}

TEST(MeasureBodyTest, ZUpInMetres) {
  Eigen::Matrix3d z_up;  // standard Y up -> file Z up: (x, y, z) -> (x, -z, y)
  z_up << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  Result<Clip> clip = WalkingClip(20, 0.01 * z_up);
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  const Measured m = Measure(*clip);
  EXPECT_EQ(m.metrics.up_axis, 2);
  EXPECT_EQ(m.metrics.up_sign, 1.0);
  EXPECT_EQ(m.metrics.unit_name, "m");
  EXPECT_NEAR(m.metrics.height_m, 1.70, 0.05 * 1.70);
  EXPECT_NEAR(m.metrics.floor_height_units, kToeHeightCm / 100, 1e-9);
}

TEST(MeasureBodyTest, YDownKeepsTheSign) {
  Eigen::Matrix3d y_down;  // 180 degrees about X
  y_down << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  Result<Clip> clip = WalkingClip(6, y_down);
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  const Measured m = Measure(*clip);
  EXPECT_EQ(m.metrics.up_axis, 1);
  EXPECT_EQ(m.metrics.up_sign, -1.0);
  EXPECT_NEAR(m.metrics.floor_height_units, kToeHeightCm, 1e-9);
  EXPECT_NEAR(
      m.metrics.HeightAboveFloor(m.world[m.map[BodyPart::kHead]]) + m.metrics.floor_height_units,
      0.87 * kHeightCm, 1e-9);
}

// Bandai-Namco: bones point along +X at rest, the root rotation stands the
// figure up in every frame. The rest pose says "X up"; the frames say Y.
TEST(MeasureBodyTest, UpAxisComesFromFramesNotTheRestPose) {
  const Eigen::Quaterniond rest(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitZ()));
  ASSERT_NEAR((rest * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitX()).norm(), 0, 1e-12);
  Result<Clip> clip = WalkingClip(12, Eigen::Matrix3d::Identity(), rest);
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  EXPECT_GT(clip->skeleton().offset(1).x(), 10.0);  // Spine points along +X
  const Measured m = Measure(*clip);
  EXPECT_EQ(m.metrics.up_axis, 1);
  EXPECT_EQ(m.metrics.up_sign, 1.0);
  EXPECT_EQ(m.metrics.unit_name, "cm");
  EXPECT_NEAR(m.metrics.height_units, kHeightCm, 0.05 * kHeightCm);
  EXPECT_NEAR(m.metrics.floor_height_units, kToeHeightCm, 1e-9);
}

// MeasureBody without positions (forward kinematics frame by frame) gives
// the body MeasureBody gives from the whole clip's positions, to the bit,
// whatever the up axis, sign and unit, and past the 256 frames the bone
// lengths sample (so only some frames are sampled).
void ExpectSameBody(const BodyMetrics& a, const BodyMetrics& b, const std::string& what) {
  EXPECT_EQ(a.up_axis, b.up_axis) << what;
  EXPECT_EQ(a.up_sign, b.up_sign) << what;
  EXPECT_EQ(a.unit_name, b.unit_name) << what;
  EXPECT_EQ(a.metres_per_unit, b.metres_per_unit) << what;
  EXPECT_EQ(a.height_units, b.height_units) << what;
  EXPECT_EQ(a.height_m, b.height_m) << what;
  EXPECT_EQ(a.floor_height_units, b.floor_height_units) << what;
}

TEST(MeasureBodyTest, FrameByFrameEqualsWholeClipPositions) {
  Eigen::Matrix3d z_up, y_down, x_down;
  z_up << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  y_down << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  x_down << 0, -1, 0, 1, 0, 0, 0, 0, 1;  // standard Y up -> file -X
  const std::pair<const char*, Eigen::Matrix3d> frames_of[] = {
      {"y up cm", Eigen::Matrix3d::Identity()},
      {"z up m", 0.01 * z_up},
      {"y down", y_down},
      {"x down, inch", x_down / 2.54}};
  for (const auto& [name, file_from_std] : frames_of) {
    for (int frames : {1, 7, 256, 601}) {
      Result<Clip> clip = WalkingClip(frames, file_from_std);
      ASSERT_TRUE(clip.ok()) << clip.status().ToString();
      const Measured m = Measure(*clip);
      Result<BodyMetrics> streamed = MeasureBody(*clip, m.map);
      ASSERT_TRUE(streamed.ok()) << streamed.status().ToString();
      ExpectSameBody(*streamed, m.metrics, std::string(name) + ", " + std::to_string(frames));
    }
  }
  // A real clip, whose bone lengths vary a little from frame to frame.
  Result<Clip> sample = LoadBvhClip(testing::SampleClip());
  ASSERT_TRUE(sample.ok()) << sample.status().ToString();
  const Measured m = Measure(*sample);
  ASSERT_GT(sample->num_frames(), 256);
  Result<BodyMetrics> streamed = MeasureBody(*sample, m.map);
  ASSERT_TRUE(streamed.ok()) << streamed.status().ToString();
  ExpectSameBody(*streamed, m.metrics, "sample clip");
}

TEST(MeasureBodyTest, FrameByFrameValidity) {
  Result<Clip> clip = WalkingClip(4, Eigen::Matrix3d::Identity());
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  Result<HumanoidMap> map = MapHumanoid(clip->skeleton());
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  Result<Clip> empty = WalkingClip(0, Eigen::Matrix3d::Identity());
  ASSERT_TRUE(empty.ok());
  Result<BodyMetrics> r = MeasureBody(*empty, *map);
  ASSERT_FALSE(r.ok());
  ExpectContains(r.status().message(), "no frames");
  HumanoidMap bad = *map;
  bad.joint[static_cast<int>(BodyPart::kHead)] = clip->num_joints();
  r = MeasureBody(*clip, bad);
  ASSERT_FALSE(r.ok());
  ExpectContains(r.status().message(), "head");
}

}  // namespace
}  // namespace circumplex
