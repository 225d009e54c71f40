// clip_codec.h: the one check of request fields, and proto <-> engine.
#include "wire/clip_codec.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "tests/wire/wire_test_util.h"

namespace circumplex::server {
namespace {

using ::circumplex::testing::BandaiClip;
using ::circumplex::testing::BatchesFor;
using ::circumplex::testing::ClipHeaderFor;
using ::circumplex::testing::LoadRaw;

// A two-joint skeleton: root with 6 channels, child with 3.
pb::ClipHeader TinyHeader(int num_frames) {
  pb::ClipHeader h;
  h.set_clip_id("tiny");
  pb::Joint* root = h.mutable_skeleton()->add_joints();
  root->set_name("Hips");
  root->set_parent(-1);
  for (int c = 1; c <= 6; ++c) root->add_channels(static_cast<pb::Channel>(c));
  pb::Joint* child = h.mutable_skeleton()->add_joints();
  child->set_name("Spine");
  child->set_parent(0);
  child->mutable_offset()->set_y(10);
  child->add_channels(pb::CHANNEL_Z_ROTATION);
  child->add_channels(pb::CHANNEL_X_ROTATION);
  child->add_channels(pb::CHANNEL_Y_ROTATION);
  h.set_frame_time_s(1.0 / 30);
  h.set_num_frames(num_frames);
  return h;
}

pb::FrameBatch Batch(int first, int frames, double value = 1.0) {
  pb::FrameBatch b;
  b.set_first_frame(first);
  for (int i = 0; i < frames * 9; ++i) b.add_values(value);
  return b;
}

TEST(ClipReceiverValidity, RefusesEveryMalformedStep) {
  RequestLimits limits;
  {
    ClipReceiver r(limits);
    EXPECT_EQ(r.AcceptBatch(Batch(0, 1)).code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(r.Finish().status().code(), StatusCode::kInvalidArgument);
  }
  {
    ClipReceiver r(limits);
    ASSERT_TRUE(r.AcceptHeader(TinyHeader(4), "header.clip").ok());
    EXPECT_EQ(r.AcceptHeader(TinyHeader(4), "header.clip").code(), StatusCode::kInvalidArgument);
    const Status gap = r.AcceptBatch(Batch(1, 1));
    EXPECT_NE(gap.message().find("first_frame is 1, expected 0"), std::string::npos)
        << gap.message();
    ASSERT_TRUE(r.AcceptBatch(Batch(0, 2)).ok());
    const Status over = r.AcceptBatch(Batch(2, 3));
    EXPECT_NE(over.message().find("declared num_frames 4"), std::string::npos) << over.message();
    pb::FrameBatch ragged = Batch(2, 1);
    ragged.add_values(0);
    EXPECT_NE(r.AcceptBatch(ragged).message().find("not a whole number"), std::string::npos);
    pb::FrameBatch nan = Batch(2, 1);
    nan.set_values(8, std::numeric_limits<double>::quiet_NaN());
    const Status nan_status = r.AcceptBatch(nan);
    EXPECT_NE(nan_status.message().find("frame 2 (joint 'Spine' Yrotation)"), std::string::npos)
        << nan_status.message();
    const Status early = r.Finish().status();
    EXPECT_NE(early.message().find("after 2 of the 4 frames"), std::string::npos)
        << early.message();
  }
  {
    RequestLimits small = limits;
    small.max_clip_seconds = 1.0;
    ClipReceiver r(small);
    const Status s = r.AcceptHeader(TinyHeader(100), "header.clip");
    EXPECT_EQ(s.code(), StatusCode::kOutOfRange);
    EXPECT_NE(s.message().find("lasts 3.3 s"), std::string::npos) << s.message();
  }
  {
    RequestLimits small = limits;
    small.max_values = 50;
    ClipReceiver r(small);
    EXPECT_EQ(r.AcceptHeader(TinyHeader(6), "header.clip").code(), StatusCode::kOutOfRange);
  }
}

TEST(ClipReceiver, OneFrameClip) {
  ClipReceiver r(RequestLimits{});
  ASSERT_TRUE(r.AcceptHeader(TinyHeader(1), "header.clip").ok());
  ASSERT_TRUE(r.AcceptBatch(Batch(0, 1, 0.0)).ok());
  auto clip = r.Finish();
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  EXPECT_EQ(clip->clip.num_frames(), 1);
  EXPECT_EQ(clip->clip.num_joints(), 2);
  EXPECT_EQ(clip->clip_id, "tiny");
}

TEST(ClipReceiver, StreamedRealClipEqualsTheFileReader) {
  CIRCUMPLEX_REQUIRE_DATA();
  const std::string path = BandaiClip("dataset-1_walk_sad_002.bvh");
  const RawBvh raw = LoadRaw(path);
  auto expected = LoadBvhClip(path);
  ASSERT_TRUE(expected.ok());
  ClipReceiver r(RequestLimits{});
  ASSERT_TRUE(r.AcceptHeader(ClipHeaderFor(raw, "walk"), "header.clip").ok());
  for (const pb::FrameBatch& b : BatchesFor(raw, 37)) ASSERT_TRUE(r.AcceptBatch(b).ok());
  auto got = r.Finish();
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  ASSERT_EQ(got->clip.num_frames(), expected->num_frames());
  EXPECT_EQ(got->clip.frame_time_s(), expected->frame_time_s());
  EXPECT_EQ(got->raw.values, raw.values);
  for (int f = 0; f < expected->num_frames(); ++f) {
    for (int j = 0; j < expected->num_joints(); ++j) {
      ASSERT_EQ(got->clip.local_rotation(f, j).coeffs(), expected->local_rotation(f, j).coeffs());
      ASSERT_EQ(got->clip.local_translation(f, j), expected->local_translation(f, j));
    }
  }
  // And the skeleton survives proto and back.
  pb::Skeleton proto;
  SkeletonToProto(got->clip.skeleton(), &proto);
  auto again = SkeletonFromProto(proto, Skeleton::kMaxJoints, "s");
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(FormatBvh(RawBvh{*again, raw.frame_time_s, raw.num_frames, raw.values}),
            FormatBvh(raw));
}

TEST(ClipReceiver, BvhTextHeaderIsTheWholeClip) {
  CIRCUMPLEX_REQUIRE_DATA();
  const RawBvh raw = LoadRaw(BandaiClip("dataset-1_bow_active_001.bvh"));
  pb::ClipHeader h;
  h.set_bvh_text(FormatBvh(raw));
  ClipReceiver r(RequestLimits{});
  ASSERT_TRUE(r.AcceptHeader(h, "header.clip").ok());
  EXPECT_EQ(r.AcceptBatch(Batch(0, 1)).code(), StatusCode::kInvalidArgument);
  auto got = r.Finish();
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->raw.num_frames, raw.num_frames);
}

TEST(StylizeOptionsFromProto, DefaultsAndWords) {
  pb::StylizeHeader h;
  h.set_target_word("HAPPY");
  auto o = StylizeOptionsFromProto(h);
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  EXPECT_EQ(o->target_word, "happy");
  EXPECT_DOUBLE_EQ(o->engine.strength, 1.0);
  EXPECT_EQ(o->engine.keyframe_stride, StylizeOptions{}.keyframe_stride);
  EXPECT_EQ(o->engine.max_passes, StylizeOptions{}.max_passes);
  EXPECT_EQ(o->engine.pass_tolerance, StylizeOptions{}.pass_tolerance);
  EXPECT_TRUE(o->engine.edit_tempo);
  EXPECT_TRUE(o->engine.exemplar_guidance);
  EXPECT_NEAR(Radius(o->engine.target), 1.0, 1e-12);
  h.set_strength(0.0);  // present, so not the default
  h.set_pin_feet(false);
  h.set_max_passes(1);
  h.set_pass_tolerance(0.0);
  h.set_edit_tempo(false);
  h.set_exemplar_guidance(false);
  o = StylizeOptionsFromProto(h);
  ASSERT_TRUE(o.ok());
  EXPECT_EQ(o->engine.strength, 0.0);
  EXPECT_FALSE(o->engine.pin_feet);
  EXPECT_EQ(o->engine.max_passes, 1);
  EXPECT_EQ(o->engine.pass_tolerance, 0.0);
  EXPECT_FALSE(o->engine.edit_tempo);
  EXPECT_FALSE(o->engine.exemplar_guidance);
}

TEST(StylizeOptionsFromProto, CoefficientRangesOverTheDefaults) {
  pb::StylizeHeader h;
  h.set_target_word("sad");
  h.mutable_tempo_range()->set_min(0.9);  // max unset: the default stays
  h.mutable_hand_range()->set_min(0.8);
  h.mutable_hand_range()->set_max(1.2);
  h.mutable_pelvis_range()->set_max(1.0);
  h.mutable_torso_range()->set_min(1.0);
  auto o = StylizeOptionsFromProto(h);
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  const StylizeOptions defaults;
  EXPECT_EQ(o->engine.tempo_range.min, 0.9);
  EXPECT_EQ(o->engine.tempo_range.max, defaults.tempo_range.max);
  EXPECT_EQ(o->engine.hand_range.min, 0.8);
  EXPECT_EQ(o->engine.hand_range.max, 1.2);
  EXPECT_EQ(o->engine.pelvis_range.min, defaults.pelvis_range.min);
  EXPECT_EQ(o->engine.pelvis_range.max, 1.0);
  EXPECT_EQ(o->engine.torso_range.min, 1.0);
  EXPECT_EQ(o->engine.torso_range.max, defaults.torso_range.max);

  auto refused = [](auto edit, const std::string& message) {
    pb::StylizeHeader bad;
    bad.set_target_word("sad");
    edit(bad);
    const auto r = StylizeOptionsFromProto(bad);
    ASSERT_FALSE(r.ok()) << message;
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(r.status().message().find(message), std::string::npos) << r.status().message();
  };
  refused([](pb::StylizeHeader& b) { b.mutable_tempo_range()->set_min(0.1); },
          "header.tempo_range.min must be in [0.25, 1], got 0.1");
  refused([](pb::StylizeHeader& b) { b.mutable_tempo_range()->set_max(5); },
          "header.tempo_range.max must be in [1, 4], got 5");
  refused([](pb::StylizeHeader& b) { b.mutable_hand_range()->set_min(1.2); },
          "header.hand_range.min must be in [0.1, 1], got 1.2");
  refused([](pb::StylizeHeader& b) { b.mutable_pelvis_range()->set_max(0.5); },
          "header.pelvis_range.max must be in [1, 10], got 0.5");
  refused([](pb::StylizeHeader& b) { b.mutable_torso_range()->set_max(std::nan("")); },
          "header.torso_range.max must be in [1, 10], got nan");
}

TEST(OutputFramesPerBatch, StaysUnderTheMessageLimit) {
  EXPECT_EQ(OutputFramesPerBatch(132, 0, 4 << 20), static_cast<int>((1 << 20) / (132 * 8)));
  EXPECT_EQ(OutputFramesPerBatch(132, 10, 4 << 20), 10);
  // Asked for more than fits: capped.
  const int capped = OutputFramesPerBatch(132, 1'000'000, 4 << 20);
  EXPECT_LE(static_cast<size_t>(capped) * 132 * 8, size_t{4} << 20);
  EXPECT_EQ(OutputFramesPerBatch(100'000, 0, 2048), 1);  // never 0
}

TEST(ReportToProto, CarriesEveryField) {
  AnalysisReport r;
  r.point = AffectPoint{0.5, -0.5};
  r.quadrant = Quadrant::kMildPleasant;
  r.nearest_word = "serene";
  r.cluster_occupancy = {0.25, 0.75};
  r.timeline.push_back(WindowPrediction{0.5, AffectPoint{0.1, 0.2}, 1});
  r.source_frames = 30;
  r.body.unit_name = "cm";
  pb::AnalyzeEmotionResponse out;
  ReportToProto(r, "id", &out);
  EXPECT_EQ(out.quadrant(), pb::QUADRANT_MILD_PLEASANT);
  EXPECT_EQ(out.quadrant_name(), "mild-pleasant");
  EXPECT_NEAR(out.radius(), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(out.angle_deg(), 315.0, 1e-9);
  ASSERT_EQ(out.timeline_size(), 1);
  EXPECT_EQ(out.timeline(0).cluster(), 1);
  EXPECT_EQ(out.cluster_occupancy_size(), 2);
  EXPECT_EQ(out.unit_name(), "cm");
  EXPECT_EQ(out.clip_id(), "id");
}

}  // namespace
}  // namespace circumplex::server
