// Partial edits: the time weight, the body-part masks on real rigs, and a
// stylized clip that equals its input bit for bit outside the region.
#include "engine/synthesis/edit_region.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "engine/motion/bvh.h"
#include "engine/synthesis/stylize.h"
#include "tests/engine/synthesis/stylize_fixtures.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

TEST(EditRegion, TheTimeWeightIsZeroOutsideOneInsideAndRampsSmoothly) {
  EditRegion r;
  r.start_s = 1.0;
  r.end_s = 3.0;
  r.blend_in_s = 0.5;
  r.blend_out_s = 0.5;
  EXPECT_EQ(r.TimeWeight(0.5, 10), 0.0);
  EXPECT_EQ(r.TimeWeight(1.0, 10), 0.0);  // the ramp starts at 0
  EXPECT_EQ(r.TimeWeight(3.5, 10), 0.0);
  EXPECT_EQ(r.TimeWeight(2.0, 10), 1.0);
  EXPECT_DOUBLE_EQ(r.TimeWeight(1.25, 10), 0.5);
  EXPECT_DOUBLE_EQ(r.TimeWeight(2.75, 10), 0.5);
  double previous = 0.0;
  for (double t = 1.0; t <= 1.5; t += 0.01) {  // monotone through the blend-in
    EXPECT_GE(r.TimeWeight(t, 10), previous);
    previous = r.TimeWeight(t, 10);
  }
  EditRegion to_end;
  to_end.start_s = 2.0;  // end_s 0: the clip's end
  EXPECT_EQ(to_end.TimeWeight(9.0, 10), 1.0);
  EXPECT_EQ(to_end.TimeWeight(1.9, 10), 0.0);
  EXPECT_TRUE(EditRegion().IsWhole());
  EXPECT_FALSE(to_end.IsWhole());
}

TEST(EditRegion, ValidateNamesTheField) {
  const auto message = [](EditRegion r) { return r.Validate().message(); };
  EditRegion backwards;
  backwards.start_s = 3;
  backwards.end_s = 2;
  EXPECT_NE(message(backwards).find("region.end_s must be after start_s"), std::string::npos);
  EditRegion long_blends;
  long_blends.end_s = 1;
  long_blends.blend_in_s = 0.6;
  long_blends.blend_out_s = 0.6;
  EXPECT_NE(message(long_blends).find("region.blend_in_s + blend_out_s (1.2 s) must fit"),
            std::string::npos);
  EditRegion negative;
  negative.start_s = -1;
  EXPECT_NE(message(negative).find("region.start_s must be finite and >= 0"), std::string::npos);
  EXPECT_TRUE(EditRegion().Validate().ok());
  BodyRegion part;
  EXPECT_TRUE(ParseBodyRegion("arms", &part));
  EXPECT_EQ(part, BodyRegion::kArms);
  EXPECT_FALSE(ParseBodyRegion("Arms", &part));
  EXPECT_STREQ(BodyRegionName(BodyRegion::kHead), "head");
}

// Names of the joints a region edits.
std::vector<std::string> Edited(const Skeleton& s, const EditRegion& region) {
  const Result<HumanoidMap> map = MapHumanoid(s);
  EXPECT_TRUE(map.ok()) << map.status().ToString();
  const std::vector<double> w = JointWeights(s, *map, region);
  std::vector<std::string> names;
  for (int j = 0; j < s.num_joints(); ++j) {
    if (w[j] == 1.0) names.push_back(s.name(j));
  }
  return names;
}

bool Contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

TEST(EditRegion, BodyPartsSplitTheRigsWeShip) {
  // The CMU rig (31 joints, 120 Hz): the sample that is always present.
  const Result<Clip> cmu = LoadBvhClip(testing::SampleClip());
  ASSERT_TRUE(cmu.ok()) << cmu.status().ToString();
  const Skeleton& s = cmu->skeleton();
  EditRegion upper, lower, arms, head, root;
  upper.Add(BodyRegion::kUpper);
  lower.Add(BodyRegion::kLower);
  arms.Add(BodyRegion::kArms);
  head.Add(BodyRegion::kHead);
  root.Add(BodyRegion::kRoot);
  const auto up = Edited(s, upper), low = Edited(s, lower), arm = Edited(s, arms),
             hd = Edited(s, head), rt = Edited(s, root);
  EXPECT_EQ(rt, std::vector<std::string>{s.name(0)});
  EXPECT_EQ(up.size() + low.size() + 1, static_cast<size_t>(s.num_joints()))
      << "upper, lower and root partition the body";
  for (const std::string& j : arm) EXPECT_TRUE(Contains(up, j)) << j << ": arms are upper";
  for (const std::string& j : hd) EXPECT_TRUE(Contains(up, j)) << j << ": the head is upper";
  EXPECT_TRUE(Contains(arm, "LeftWrist") && Contains(arm, "rhand") && Contains(arm, "LThumb"));
  EXPECT_FALSE(Contains(arm, "LeftCollar"));  // above the shoulder: upper, not arms
  EXPECT_TRUE(Contains(up, "LeftCollar") && Contains(up, "lowerback"));
  EXPECT_TRUE(Contains(hd, "Head") && Contains(hd, "Neck"));
  EXPECT_FALSE(Contains(hd, "Chest"));
  EXPECT_TRUE(Contains(low, "LeftAnkle") && Contains(low, "RightToe"));
  EXPECT_TRUE(Contains(low, "LHipJoint")) << "the connector between root and hip is the leg's";
  EXPECT_FALSE(Contains(up, "LeftAnkle"));
  EditRegion both = arms;
  both.Add(BodyRegion::kHead);
  EXPECT_EQ(Edited(s, both).size(), arm.size() + hd.size());
  EXPECT_EQ(Edited(s, EditRegion()).size(), static_cast<size_t>(s.num_joints()));
}

// Index of the first channel of each joint in a row of channel values.
std::vector<size_t> FirstChannels(const Skeleton& s) {
  std::vector<size_t> first(s.num_joints() + 1, 0);
  for (int j = 0; j < s.num_joints(); ++j) first[j + 1] = first[j] + s.joint(j).channels.size();
  return first;
}

TEST(EditRegion, AStylizedClipIsItsInputBitForBitOutsideTheRegion) {
  CIRCUMPLEX_REQUIRE_DATA();
  const Model* model = testing::StylizeModel();
  ASSERT_NE(model, nullptr);
  const Result<RawBvh> raw =
      ReadBvhFile(testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_walk_normal_001.bvh");
  ASSERT_TRUE(raw.ok()) << raw.status().ToString();
  const Result<Clip> clip = BuildClip(*raw);
  ASSERT_TRUE(clip.ok());
  StylizeOptions options;
  options.target = AffectPoint{-0.6, -0.5};
  options.region.start_s = 1.0;
  options.region.end_s = 3.0;
  options.region.blend_in_s = 0.5;
  options.region.blend_out_s = 0.5;
  options.region.Add(BodyRegion::kUpper);
  const Result<StylizeResult> result = Stylize(*model, *clip, options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->diagnostics.tempo, 1.0) << "a partial edit keeps the timing";
  EXPECT_EQ(result->diagnostics.tempo_held, TempoHold::kByRegion) << "and says so";
  EXPECT_STREQ(TempoHoldText(result->diagnostics.tempo_held),
               "a partial edit keeps the input's timing");
  const Result<RawBvh> out = EditedRawBvh(result->clip, *raw, options.region);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  ASSERT_EQ(out->num_frames, raw->num_frames);
  ASSERT_EQ(out->values.size(), raw->values.size());

  const Skeleton& s = raw->skeleton;
  const Result<HumanoidMap> map = MapHumanoid(s);
  ASSERT_TRUE(map.ok());
  const std::vector<double> joint_weight = JointWeights(s, *map, options.region);
  const std::vector<size_t> first = FirstChannels(s);
  const size_t row = first.back();
  int kept_values = 0, changed_inside = 0;
  for (int f = 0; f < raw->num_frames; ++f) {
    const double t = f * raw->frame_time_s;
    for (int j = 0; j < s.num_joints(); ++j) {
      for (size_t c = first[j]; c < first[j + 1]; ++c) {
        const double in = raw->values[f * row + c], got = out->values[f * row + c];
        if (t < 1.0 - 1e-9 || t > 3.0 + 1e-9 || joint_weight[j] == 0.0) {
          ASSERT_EQ(got, in) << "frame " << f << " joint " << s.name(j) << " channel " << c;
          ++kept_values;
        } else if (t > 1.5 && t < 2.5 && got != in) {
          ++changed_inside;
        }
      }
    }
  }
  EXPECT_GT(kept_values, raw->num_frames * 60);
  EXPECT_GT(changed_inside, 100) << "the upper body is edited inside the range";
}

}  // namespace
}  // namespace circumplex
