// Every kind of bad input ends its own call with the right status code and
// an actionable message, and never the process: after all of them the same
// server still answers a good request.
#include <algorithm>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "server/status.h"
#include "tests/server/server_test_util.h"
#include "tests/support/error_details.h"

namespace circumplex::testing {
namespace {

using Requests = std::vector<pb::AnalyzeEmotionRequest>;
using StylizeRequests = std::vector<pb::StylizeRequest>;

struct BadCase {
  std::string name;
  grpc::StatusCode code;
  std::string message;                             // must appear in the status message
  std::function<Requests(const RawBvh&)> analyze;  // one of the two
  std::function<StylizeRequests(const RawBvh&)> stylize;
};

// The clip's valid request, then `edit` applied to it.
Requests Edit(const RawBvh& raw, const std::function<void(Requests&)>& edit,
              int frames_per_batch = 16) {
  Requests r = AnalyzeRequestsFor(raw, frames_per_batch);
  edit(r);
  return r;
}

pb::ClipHeader& Clip(Requests& r) { return *r[0].mutable_header()->mutable_clip(); }
pb::Skeleton& Skel(Requests& r) { return *Clip(r).mutable_skeleton(); }

StylizeRequests StylizeEdit(const RawBvh& raw,
                            const std::function<void(pb::StylizeHeader&)>& edit) {
  pb::StylizeHeader h;
  h.set_target_word("happy");
  edit(h);
  return StylizeRequestsFor(raw, 64, h);
}

using grpc::StatusCode;
constexpr StatusCode kInvalid = StatusCode::INVALID_ARGUMENT;
constexpr StatusCode kExhausted = StatusCode::RESOURCE_EXHAUSTED;
constexpr StatusCode kOutOfRange = StatusCode::OUT_OF_RANGE;
constexpr StatusCode kPrecondition = StatusCode::FAILED_PRECONDITION;

struct CaseList {
  std::vector<BadCase> cases;

  void add(std::string name, StatusCode code, std::string message,
           std::function<Requests(const RawBvh&)> f) {
    cases.push_back(BadCase{std::move(name), code, std::move(message), std::move(f), nullptr});
  }
  void add_stylize(std::string name, std::string message,
                   std::function<void(pb::StylizeHeader&)> edit) {
    cases.push_back(BadCase{std::move(name), kInvalid, std::move(message), nullptr,
                            [edit](const RawBvh& raw) { return StylizeEdit(raw, edit); }});
  }
};

// The stream's order, the clip header's kind and the size limits.
void AddHeaderCases(CaseList& c) {
  c.add("empty stream", kInvalid, "ended without a header",
        [](const RawBvh&) { return Requests{}; });
  c.add("frames before header", kInvalid,
        "first message must be the header (AnalyzeEmotionRequest.header), got frames",
        [](const RawBvh& raw) {
          auto r = AnalyzeRequestsFor(raw, 16);
          r.erase(r.begin());
          return r;
        });
  c.add("empty first message", kInvalid, "got an empty message",
        [](const RawBvh&) { return Requests(1); });
  c.add("header with no motion", kInvalid, "set either skeleton",
        [](const RawBvh& raw) { return Edit(raw, [](Requests& r) { Clip(r).clear_skeleton(); }); });
  c.add("bvh_text with frame_time_s", kInvalid, "must be 0 with bvh_text", [](const RawBvh& raw) {
    Requests r(1);
    Clip(r).set_bvh_text(FormatBvh(raw));
    Clip(r).set_frame_time_s(0.1);
    return r;
  });
  c.add("malformed bvh_text", kInvalid, "header.clip.bvh_text:2: expected ROOT", [](const RawBvh&) {
    Requests r(1);
    Clip(r).set_bvh_text("HIERARCHY\nJOINT oops\n");
    return r;
  });
  c.add("frames after bvh_text", kInvalid, "no frame batches may follow", [](const RawBvh& raw) {
    Requests r = AnalyzeRequestsFor(raw, 16);
    r.resize(2);
    Clip(r).set_bvh_text(FormatBvh(raw));
    Clip(r).set_frame_time_s(0);
    Clip(r).set_num_frames(0);
    return r;
  });
  c.add("no joints", kInvalid, "joints is empty",
        [](const RawBvh& raw) { return Edit(raw, [](Requests& r) { Skel(r).clear_joints(); }); });
  c.add("zero frame time", kInvalid, "header.clip.frame_time_s must be in [1e-05, 10], got 0",
        [](const RawBvh& raw) {
          return Edit(raw, [](Requests& r) { Clip(r).set_frame_time_s(0); });
        });
  c.add("NaN frame time", kInvalid, "frame_time_s must be in", [](const RawBvh& raw) {
    return Edit(raw, [](Requests& r) { Clip(r).set_frame_time_s(std::nan("")); });
  });
  c.add("zero frames declared", kInvalid, "num_frames must be >= 1", [](const RawBvh& raw) {
    return Edit(raw, [](Requests& r) { Clip(r).set_num_frames(0); });
  });
  c.add("frames over the limit", kOutOfRange, "num_frames is 900000, over this server's limit",
        [](const RawBvh& raw) {
          return Edit(raw, [](Requests& r) { Clip(r).set_num_frames(900000); });
        });
  c.add("joints over the limit", kOutOfRange, "over this server's limit of 64",
        [](const RawBvh& raw) {
          return Edit(raw, [](Requests& r) {
            for (int i = 0; i < 50; ++i) {
              pb::Joint* j = Skel(r).add_joints();
              j->set_name("Extra" + std::to_string(i));
              j->set_parent(0);
            }
          });
        });
  c.add("clip seconds over the limit", kOutOfRange, "over this server's limit of 600 s",
        [](const RawBvh& raw) {
          return Edit(raw, [](Requests& r) { Clip(r).set_frame_time_s(10.0); });
        });
  c.add("values over the limit", kOutOfRange, "values, over this server's limit",
        [](const RawBvh& raw) {
          return Edit(raw, [](Requests& r) {
            Clip(r).set_frame_time_s(1e-4);
            Clip(r).set_num_frames(190000);
          });
        });
}

// The skeleton, the clip id, analysis options and humanoid overrides.
void AddSkeletonCases(CaseList& c) {
  c.add("duplicate joint names", kInvalid, "duplicate joint name", [](const RawBvh& raw) {
    return Edit(raw,
                [](Requests& r) { Skel(r).mutable_joints(2)->set_name(Skel(r).joints(1).name()); });
  });
  c.add("root with a parent", kInvalid, "first joint must be the root", [](const RawBvh& raw) {
    return Edit(raw, [](Requests& r) { Skel(r).mutable_joints(0)->set_parent(0); });
  });
  c.add("parent after child", kInvalid, "parent index", [](const RawBvh& raw) {
    return Edit(raw, [](Requests& r) { Skel(r).mutable_joints(3)->set_parent(7); });
  });
  c.add("unspecified channel", kInvalid, "joints[1].channels[0] is 0", [](const RawBvh& raw) {
    return Edit(raw, [](Requests& r) {
      Skel(r).mutable_joints(1)->set_channels(0, pb::CHANNEL_UNSPECIFIED);
    });
  });
  c.add("unknown channel number", kInvalid, "is 99", [](const RawBvh& raw) {
    return Edit(raw, [](Requests& r) {
      Skel(r).mutable_joints(1)->set_channels(0, static_cast<pb::Channel>(99));
    });
  });
  c.add("repeated channel", kInvalid, "repeated", [](const RawBvh& raw) {
    return Edit(raw, [](Requests& r) {
      auto* j = Skel(r).mutable_joints(1);
      j->set_channels(4, j->channels(3));
    });
  });
  c.add("seven channels", kInvalid, "a joint has at most 6", [](const RawBvh& raw) {
    return Edit(
        raw, [](Requests& r) { Skel(r).mutable_joints(1)->add_channels(pb::CHANNEL_X_ROTATION); });
  });
  c.add("NaN offset", kInvalid, "joints[2].offset is not finite", [](const RawBvh& raw) {
    return Edit(
        raw, [](Requests& r) { Skel(r).mutable_joints(2)->mutable_offset()->set_x(std::nan("")); });
  });
  c.add("skeleton without channels", kInvalid, "has no channels", [](const RawBvh& raw) {
    return Edit(raw, [](Requests& r) {
      for (auto& j : *Skel(r).mutable_joints()) j.clear_channels();
    });
  });
  c.add("clip id too long", kInvalid, "clip_id is 300 bytes", [](const RawBvh& raw) {
    return Edit(raw, [](Requests& r) { Clip(r).set_clip_id(std::string(300, 'c')); });
  });
  c.add("window stride out of range", kInvalid,
        "header.window_stride must be in [1, 1000], got 5000", [](const RawBvh& raw) {
          return Edit(raw, [](Requests& r) { r[0].mutable_header()->set_window_stride(5000); });
        });
  c.add("unknown override body part", kInvalid, "humanoid_overrides[0].body_part 'tail'",
        [](const RawBvh& raw) {
          return Edit(raw, [](Requests& r) {
            auto* o = Clip(r).add_humanoid_overrides();
            o->set_body_part("tail");
            o->set_joint("Hips");
          });
        });
  c.add("override naming a missing joint", kInvalid, "no joint named 'Tentacle'",
        [](const RawBvh& raw) {
          return Edit(raw, [](Requests& r) {
            auto* o = Clip(r).add_humanoid_overrides();
            o->set_body_part("left_hand");
            o->set_joint("Tentacle");
          });
        });
  c.add("override given twice", kInvalid, "overridden twice", [](const RawBvh& raw) {
    return Edit(raw, [&](Requests& r) {
      for (int i = 0; i < 2; ++i) {
        auto* o = Clip(r).add_humanoid_overrides();
        o->set_body_part("pelvis");
        o->set_joint(raw.skeleton.name(0));
      }
    });
  });
}

// Frame batches, the stream's end, and clips the engine cannot process.
void AddFrameCases(CaseList& c) {
  c.add("batch out of order", kInvalid, "first_frame is 16, expected 0",
        [](const RawBvh& raw) { return Edit(raw, [](Requests& r) { std::swap(r[1], r[2]); }); });
  c.add("batch repeated", kInvalid, "first_frame is 0, expected 16", [](const RawBvh& raw) {
    return Edit(raw, [](Requests& r) { r.insert(r.begin() + 2, r[1]); });
  });
  c.add("ragged batch", kInvalid, "not a whole number of frames of 132 channels",
        [](const RawBvh& raw) {
          return Edit(raw, [](Requests& r) { r[1].mutable_frames()->add_values(0); });
        });
  c.add("empty batch", kInvalid, ".values is empty", [](const RawBvh& raw) {
    return Edit(raw, [](Requests& r) { r[1].mutable_frames()->clear_values(); });
  });
  c.add("NaN in frame 19", kInvalid, "frame 19 (joint '", [](const RawBvh& raw) {
    return Edit(raw, [](Requests& r) {
      r[2].mutable_frames()->set_values(3 * 132 + 5, std::numeric_limits<double>::quiet_NaN());
    });
  });
  c.add("infinite value", kInvalid, "values must be finite", [](const RawBvh& raw) {
    return Edit(raw, [](Requests& r) {
      r[1].mutable_frames()->set_values(0, std::numeric_limits<double>::infinity());
    });
  });
  c.add("absurd value", kInvalid, "beyond +-1e7", [](const RawBvh& raw) {
    return Edit(raw, [](Requests& r) { r[1].mutable_frames()->set_values(7, 1e9); });
  });
  c.add("more frames than declared", kInvalid, "but the header declared num_frames",
        [](const RawBvh& raw) {
          return Edit(raw, [](Requests& r) { Clip(r).set_num_frames(Clip(r).num_frames() - 5); });
        });
  c.add("stream closed mid-way", kInvalid, "ended after 96 of the 128 frames",
        [](const RawBvh& raw) { return Edit(raw, [](Requests& r) { r.resize(r.size() - 2); }); });
  c.add("second header", kInvalid, "a second header after 16 frames", [](const RawBvh& raw) {
    return Edit(raw, [](Requests& r) { r.insert(r.begin() + 2, r[0]); });
  });
  c.add("message with nothing after header", kInvalid, "neither header nor frames",
        [](const RawBvh& raw) {
          return Edit(raw,
                      [](Requests& r) { r.insert(r.begin() + 1, pb::AnalyzeEmotionRequest()); });
        });
  c.add("oversize message", kExhausted, "", [](const RawBvh& raw) {
    // One batch of about 5 MiB, over the 4 MiB receive limit.
    RawBvh big{raw.skeleton, raw.frame_time_s, 0, {}};
    while (big.values.size() * sizeof(double) < (size_t{5} << 20)) {
      big.values.insert(big.values.end(), raw.values.begin(), raw.values.end());
      big.num_frames += raw.num_frames;
    }
    return AnalyzeRequestsFor(big, big.num_frames);
  });
  c.add("clip too short to analyse", kPrecondition, "cannot be processed", [](const RawBvh& raw) {
    RawBvh shortened{raw.skeleton, raw.frame_time_s, 3,
                     std::vector<double>(raw.values.begin(), raw.values.begin() + 3 * 132)};
    return AnalyzeRequestsFor(shortened, 3);
  });
  c.add("skeleton that is not a humanoid", kPrecondition, "cannot be processed",
        [](const RawBvh& raw) {
          return Edit(raw, [](Requests& r) {
            int i = 0;
            for (auto& j : *Skel(r).mutable_joints()) j.set_name("bone" + std::to_string(i++));
          });
        });
}

// Stylize header options.
void AddStylizeCases(CaseList& c) {
  c.add_stylize("stylize without target", "set target_point, target_word or target_curve",
                [](pb::StylizeHeader& h) { h.clear_target_word(); });
  c.add_stylize("stylize unknown word", "'ecstatic' is not an emotion word; one of: ",
                [](pb::StylizeHeader& h) { h.set_target_word("ecstatic"); });
  c.add_stylize("stylize target outside the disk", "must lie in the unit disk",
                [](pb::StylizeHeader& h) {
                  h.mutable_target_point()->set_valence(0.9);
                  h.mutable_target_point()->set_arousal(0.9);
                });
  c.add_stylize("stylize NaN target", "header.target_point.valence must be in [-1, 1]",
                [](pb::StylizeHeader& h) { h.mutable_target_point()->set_valence(std::nan("")); });
  c.add_stylize("stylize strength", "header.strength must be in [0, 2], got 3",
                [](pb::StylizeHeader& h) { h.set_strength(3); });
  c.add_stylize("stylize keyframe stride", "header.keyframe_stride must be in [1, 30], got 0",
                [](pb::StylizeHeader& h) { h.set_keyframe_stride(0); });
  c.add_stylize("stylize iterations", "header.max_solver_iterations must be in [1, 200]",
                [](pb::StylizeHeader& h) { h.set_max_solver_iterations(1000); });
  c.add_stylize("stylize passes", "header.max_passes must be in [1, 10], got 0",
                [](pb::StylizeHeader& h) { h.set_max_passes(0); });
  c.add_stylize("stylize pass tolerance", "header.pass_tolerance must be in [0, 2]",
                [](pb::StylizeHeader& h) { h.set_pass_tolerance(-0.5); });
  c.add_stylize("stylize output batch", "output_frames_per_batch must be >= 0",
                [](pb::StylizeHeader& h) { h.set_output_frames_per_batch(-1); });
  const auto key = [](pb::StylizeHeader& h, double t) {
    h.clear_target_word();
    pb::EmotionCurveKey* k = h.mutable_target_curve()->add_keys();
    k->set_time_s(t);
    return k;
  };
  c.add_stylize("stylize curve without keys", "header.target_curve.keys is empty",
                [](pb::StylizeHeader& h) { h.mutable_target_curve(); });
  c.add_stylize("stylize curve backwards",
                "header.target_curve.keys[1].time_s must be after the previous key's (2 s)",
                [key](pb::StylizeHeader& h) {
                  key(h, 2)->set_word("sad");
                  key(h, 1)->set_word("angry");
                });
  c.add_stylize("stylize curve unknown word",
                "header.target_curve.keys[0].word 'ecstatic' is not an emotion word",
                [key](pb::StylizeHeader& h) { key(h, 0)->set_word("ecstatic"); });
  c.add_stylize("stylize curve point outside", "header.target_curve.keys[1].point must lie",
                [key](pb::StylizeHeader& h) {
                  key(h, 0)->set_word("neutral");
                  key(h, 3)->mutable_point()->set_valence(1.5);
                });
  c.add_stylize("stylize curve key without value", "header.target_curve.keys[0]: set point",
                [key](pb::StylizeHeader& h) { key(h, 0); });
  c.add_stylize("stylize region backwards", "header.region.end_s must be after start_s (3 s)",
                [](pb::StylizeHeader& h) {
                  h.mutable_region()->set_start_s(3);
                  h.mutable_region()->set_end_s(2);
                });
  c.add_stylize("stylize region blends", "header.region.blend_in_s + blend_out_s (1.2 s)",
                [](pb::StylizeHeader& h) {
                  h.mutable_region()->set_end_s(1);
                  h.mutable_region()->set_blend_in_s(0.6);
                  h.mutable_region()->set_blend_out_s(0.6);
                });
  c.add_stylize("stylize region NaN start", "header.region.start_s must be finite",
                [](pb::StylizeHeader& h) { h.mutable_region()->set_start_s(std::nan("")); });
  c.add_stylize("stylize region unknown part", "header.region.body_parts[1] is 9",
                [](pb::StylizeHeader& h) {
                  h.mutable_region()->add_body_parts(pb::BODY_REGION_ARMS);
                  h.mutable_region()->add_body_parts(static_cast<pb::BodyRegion>(9));
                });
}

// The google.rpc details each case must carry: the ErrorInfo reason and the
// BadRequest field ("" where none applies). Every case has a row.
struct Expected {
  std::string reason, field;
};
const std::map<std::string, Expected>& ExpectedDetails() {
  static const auto* table = new std::map<std::string, Expected>{
      {"empty stream", {"BAD_STREAM", "header"}},
      {"frames before header", {"BAD_STREAM", "header"}},
      {"empty first message", {"BAD_STREAM", "header"}},
      {"header with no motion", {"INVALID_FIELD", "header.clip"}},
      {"bvh_text with frame_time_s", {"INVALID_FIELD", "header.clip"}},
      {"malformed bvh_text", {"BAD_BVH", "header.clip.bvh_text"}},
      {"frames after bvh_text", {"BAD_STREAM", "frames"}},
      {"no joints", {"INVALID_FIELD", "header.clip.skeleton.joints"}},
      {"zero frame time", {"INVALID_FIELD", "header.clip.frame_time_s"}},
      {"NaN frame time", {"INVALID_FIELD", "header.clip.frame_time_s"}},
      {"zero frames declared", {"INVALID_FIELD", "header.clip.num_frames"}},
      {"frames over the limit", {"CLIP_TOO_LONG", "header.clip.num_frames"}},
      {"joints over the limit", {"SKELETON_TOO_LARGE", "header.clip.skeleton.joints"}},
      {"clip seconds over the limit", {"CLIP_TOO_LONG", "header.clip"}},
      {"values over the limit", {"CLIP_TOO_LONG", "header.clip.num_frames"}},
      {"duplicate joint names", {"INVALID_FIELD", "header.clip.skeleton"}},
      {"root with a parent", {"INVALID_FIELD", "header.clip.skeleton"}},
      {"parent after child", {"INVALID_FIELD", "header.clip.skeleton"}},
      {"unspecified channel", {"INVALID_FIELD", "header.clip.skeleton.joints[1].channels[0]"}},
      {"unknown channel number", {"INVALID_FIELD", "header.clip.skeleton.joints[1].channels[0]"}},
      {"repeated channel", {"INVALID_FIELD", "header.clip.skeleton"}},
      {"seven channels", {"INVALID_FIELD", "header.clip.skeleton.joints[1].channels"}},
      {"NaN offset", {"INVALID_FIELD", "header.clip.skeleton.joints[2].offset"}},
      {"skeleton without channels", {"INVALID_FIELD", "header.clip.skeleton"}},
      {"clip id too long", {"INVALID_FIELD", "header.clip.clip_id"}},
      {"window stride out of range", {"INVALID_FIELD", "header.window_stride"}},
      {"unknown override body part",
       {"INVALID_FIELD", "header.clip.humanoid_overrides[0].body_part"}},
      {"override naming a missing joint",
       {"INVALID_FIELD", "header.clip.humanoid_overrides[0].joint"}},
      {"override given twice", {"INVALID_FIELD", "header.clip.humanoid_overrides[1].body_part"}},
      {"batch out of order", {"BAD_STREAM", "frames.first_frame"}},
      {"batch repeated", {"BAD_STREAM", "frames.first_frame"}},
      {"ragged batch", {"INVALID_FIELD", "frames.values"}},
      {"empty batch", {"INVALID_FIELD", "frames.values"}},
      {"NaN in frame 19", {"INVALID_FIELD", "frames.values"}},
      {"infinite value", {"INVALID_FIELD", "frames.values"}},
      {"absurd value", {"INVALID_FIELD", "frames.values"}},
      {"more frames than declared", {"BAD_STREAM", "frames.values"}},
      {"stream closed mid-way", {"BAD_STREAM", "frames"}},
      {"second header", {"BAD_STREAM", "header"}},
      {"message with nothing after header", {"BAD_STREAM", ""}},
      // gRPC itself refuses a message over the receive limit: no details.
      {"oversize message", {"", ""}},
      {"clip too short to analyse", {"CLIP_NOT_PROCESSABLE", ""}},
      {"skeleton that is not a humanoid", {"MISSING_BODY_PART", ""}},
      {"stylize without target", {"INVALID_FIELD", "header"}},
      {"stylize unknown word", {"INVALID_FIELD", "header.target_word"}},
      {"stylize target outside the disk", {"INVALID_FIELD", "header.target_point"}},
      {"stylize NaN target", {"INVALID_FIELD", "header.target_point.valence"}},
      {"stylize strength", {"INVALID_FIELD", "header.strength"}},
      {"stylize keyframe stride", {"INVALID_FIELD", "header.keyframe_stride"}},
      {"stylize iterations", {"INVALID_FIELD", "header.max_solver_iterations"}},
      {"stylize passes", {"INVALID_FIELD", "header.max_passes"}},
      {"stylize pass tolerance", {"INVALID_FIELD", "header.pass_tolerance"}},
      {"stylize output batch", {"INVALID_FIELD", "header.output_frames_per_batch"}},
      {"stylize curve without keys", {"INVALID_FIELD", "header.target_curve.keys"}},
      {"stylize curve backwards", {"INVALID_FIELD", "header.target_curve.keys[1].time_s"}},
      {"stylize curve unknown word", {"INVALID_FIELD", "header.target_curve.keys[0].word"}},
      {"stylize curve point outside", {"INVALID_FIELD", "header.target_curve.keys[1].point"}},
      {"stylize curve key without value", {"INVALID_FIELD", "header.target_curve.keys[0]"}},
      {"stylize region backwards", {"INVALID_FIELD", "header.region.end_s"}},
      {"stylize region blends", {"INVALID_FIELD", "header.region.blend_in_s"}},
      {"stylize region NaN start", {"INVALID_FIELD", "header.region.start_s"}},
      {"stylize region unknown part", {"INVALID_FIELD", "header.region.body_parts[1]"}},
  };
  return *table;
}

// The details of one refused call against its row.
void ExpectDetails(const BadCase& c, const grpc::Status& status) {
  const auto row = ExpectedDetails().find(c.name);
  ASSERT_NE(row, ExpectedDetails().end()) << c.name << ": no row in ExpectedDetails";
  const ErrorDetails got = DecodeErrorDetails(status);
  if (row->second.reason.empty()) {
    EXPECT_FALSE(got.present) << c.name;
    return;
  }
  ASSERT_TRUE(got.present) << c.name << ": no google.rpc details";
  EXPECT_EQ(got.code, static_cast<int>(status.error_code())) << c.name;
  EXPECT_EQ(got.error_infos, 1) << c.name;
  EXPECT_EQ(got.domain, "circumplex.v1") << c.name;
  EXPECT_EQ(got.reason, row->second.reason) << c.name << ": " << status.error_message();
  if (row->second.field.empty()) {
    EXPECT_TRUE(got.fields.empty()) << c.name << ": " << ::testing::PrintToString(got.fields);
  } else {
    EXPECT_EQ(got.fields, std::vector<std::string>{row->second.field})
        << c.name << ": " << status.error_message();
  }
  EXPECT_LT(got.retry_delay_s, 0) << c.name << ": a permanent error suggests no retry";
  if (row->second.reason == "MISSING_BODY_PART") {
    EXPECT_FALSE(got.subjects.empty()) << c.name;
    for (const std::string& type : got.subject_types) EXPECT_EQ(type, "BODY_PART");
    EXPECT_NE(std::find(got.subjects.begin(), got.subjects.end(), "left_hand"), got.subjects.end())
        << c.name << ": " << ::testing::PrintToString(got.subjects);
  } else {
    EXPECT_TRUE(got.subjects.empty()) << c.name;
  }
}

std::vector<BadCase> Cases() {
  CaseList c;
  AddHeaderCases(c);
  AddSkeletonCases(c);
  AddFrameCases(c);
  AddStylizeCases(c);
  return std::move(c.cases);
}

TEST(BadInput, EachEndsItsCallWithCodeAndMessage) {
  CIRCUMPLEX_REQUIRE_DATA();
  Server::Options options = TestOptions();
  options.limits.max_joints = 64;
  options.limits.max_clip_seconds = 600;
  options.limits.max_frames = 200'000;
  options.limits.max_values = 10'000'000;
  auto server = StartServer(options);
  ASSERT_NE(server, nullptr);
  auto stub = MakeStub(server->port());
  // 128 frames of 22 joints x 6 channels.
  const RawBvh raw = LoadRaw(BandaiClip("dataset-1_bow_active_001.bvh"));
  ASSERT_EQ(raw.num_frames, 128);
  ASSERT_EQ(raw.skeleton.num_channels(), 132);
  const std::vector<BadCase> cases = Cases();
  EXPECT_GE(cases.size(), 25u);
  for (const BadCase& c : cases) {
    grpc::Status status;
    if (c.analyze) {
      status = Analyze(*stub, c.analyze(raw)).status;
    } else {
      grpc::ClientContext context;
      context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
      const StylizeOutcome got = RunStylize(*stub, c.stylize(raw), &context);
      status = got.status;
      EXPECT_EQ(got.messages, 0) << c.name << ": no output before a refusal";
    }
    EXPECT_EQ(status.error_code(), c.code)
        << c.name << ": " << status.error_code() << " " << status.error_message();
    EXPECT_NE(status.error_message().find(c.message), std::string::npos)
        << c.name << ": message was: " << status.error_message();
    EXPECT_LE(status.error_message().size(), server::kMaxStatusMessageBytes) << c.name;
    EXPECT_EQ(status.error_message().find("/work/"), std::string::npos) << c.name;
    ExpectDetails(c, status);
  }
  // The process survived all of them and still serves.
  const AnalyzeOutcome good = Analyze(*stub, AnalyzeRequestsFor(raw, 16));
  EXPECT_TRUE(good.status.ok()) << good.status.error_message();
  EXPECT_EQ(WaitForIdlePool(*server, std::chrono::seconds(5)).count() >= 0, true);
}

// Refusals the table above cannot reach with its server: text over the
// BVH text limit, a clip larger than the whole in-flight budget (both
// permanent, OUT_OF_RANGE), and a client over its share (transient).
TEST(BadInput, OverLimitsArePermanentAndAFullShareIsRetryable) {
  CIRCUMPLEX_REQUIRE_DATA();
  const RawBvh raw = LoadRaw(BandaiClip("dataset-1_bow_active_001.bvh"));
  {
    Server::Options options = TestOptions();
    options.limits.max_bvh_text_bytes = 4096;
    auto server = StartServer(options);
    ASSERT_NE(server, nullptr);
    Requests r(1);
    r[0].mutable_header()->mutable_clip()->set_bvh_text(FormatBvh(raw));
    const grpc::Status s = Analyze(*MakeStub(server->port()), r).status;
    EXPECT_EQ(s.error_code(), StatusCode::OUT_OF_RANGE) << s.error_message();
    const ErrorDetails d = DecodeErrorDetails(s);
    EXPECT_EQ(d.reason, "BVH_TEXT_TOO_LARGE");
    EXPECT_EQ(d.fields, std::vector<std::string>{"header.clip.bvh_text"});
    EXPECT_LT(d.retry_delay_s, 0);
  }
  {
    Server::Options options = TestOptions();
    options.max_inflight_bytes = int64_t{1} << 20;  // less than any call's 1 MiB base charge
    auto server = StartServer(options);
    ASSERT_NE(server, nullptr);
    const grpc::Status s = Analyze(*MakeStub(server->port()), AnalyzeRequestsFor(raw, 16)).status;
    EXPECT_EQ(s.error_code(), StatusCode::OUT_OF_RANGE) << s.error_message();
    const ErrorDetails d = DecodeErrorDetails(s);
    EXPECT_EQ(d.reason, "CLIP_TOO_LARGE");
    EXPECT_LT(d.retry_delay_s, 0);
  }
  {
    // One worker and one queue place; a client may hold half: one call.
    Server::Options options = TestOptions();
    options.workers = 1;
    options.queue_length = 1;
    options.max_client_share = 0.5;
    auto server = StartServer(options);
    ASSERT_NE(server, nullptr);
    auto stub = MakeStub(server->port());
    const Requests requests = AnalyzeRequestsFor(raw, 16);
    grpc::ClientContext holder_context;
    pb::AnalyzeEmotionResponse holder_report;
    auto holder = stub->AnalyzeEmotion(&holder_context, &holder_report);
    ASSERT_TRUE(holder->Write(requests[0]));  // holds its lease from the header on
    ASSERT_TRUE(holder->Write(requests[1]));
    // Only once the server has admitted the holder (else a second call
    // could take the share first and the holder be the one refused).
    for (int tries = 0; tries < 1000 && server->budget().in_flight_bytes() == 0; ++tries) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_GT(server->budget().in_flight_bytes(), 0) << "the holder was never admitted";
    const grpc::Status s = Analyze(*stub, requests).status;
    EXPECT_EQ(s.error_code(), StatusCode::RESOURCE_EXHAUSTED) << s.error_message();
    const ErrorDetails d = DecodeErrorDetails(s);
    EXPECT_EQ(d.reason, "CLIENT_SHARE_FULL") << s.error_message();
    EXPECT_DOUBLE_EQ(d.retry_delay_s, 0.5);
    for (size_t i = 2; i < requests.size(); ++i) ASSERT_TRUE(holder->Write(requests[i]));
    holder->WritesDone();
    EXPECT_TRUE(holder->Finish().ok());
  }
}

TEST(BadInput, ClientCancelMidUploadEndsOnlyThatCall) {
  CIRCUMPLEX_REQUIRE_DATA();
  auto server = StartServer();
  ASSERT_NE(server, nullptr);
  auto stub = MakeStub(server->port());
  const RawBvh raw = LoadRaw(BandaiClip("dataset-1_bow_active_001.bvh"));
  const Requests requests = AnalyzeRequestsFor(raw, 16);
  {
    grpc::ClientContext context;
    pb::AnalyzeEmotionResponse report;
    auto writer = stub->AnalyzeEmotion(&context, &report);
    ASSERT_TRUE(writer->Write(requests[0]));
    ASSERT_TRUE(writer->Write(requests[1]));
    context.TryCancel();
    EXPECT_EQ(writer->Finish().error_code(), grpc::StatusCode::CANCELLED);
  }
  const AnalyzeOutcome good = Analyze(*stub, requests);
  EXPECT_TRUE(good.status.ok()) << good.status.error_message();
}

}  // namespace
}  // namespace circumplex::testing
