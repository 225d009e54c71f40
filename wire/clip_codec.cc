#include "wire/clip_codec.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "engine/common/interval.h"
#include "engine/model/emotion_space.h"

namespace circumplex::server {
namespace {

std::string Num(double v) { return MessageNumber(v); }

std::string Index(const std::string& field, int i) { return field + "[" + std::to_string(i) + "]"; }

bool IsFiniteVec(const pb::Vec3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

// Joint and channel of flat channel index `c` within a frame, for messages.
std::string DescribeChannel(const Skeleton& skeleton, int c) {
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    const auto& channels = skeleton.joint(j).channels;
    if (c < static_cast<int>(channels.size())) {
      return "joint '" + skeleton.name(j) + "' " + ChannelTypeName(channels[c]);
    }
    c -= static_cast<int>(channels.size());
  }
  return "channel " + std::to_string(c);
}

}  // namespace

Status RequestLimits::Validate() const {
  if (max_frames < 1) return InvalidArgumentError("max frames must be >= 1");
  if (max_joints < 1 || max_joints > Skeleton::kMaxJoints) {
    return InvalidArgumentError("max joints must be in [1, " +
                                std::to_string(Skeleton::kMaxJoints) + "]");
  }
  if (max_values < 1) return InvalidArgumentError("max values must be >= 1");
  if (!(max_clip_seconds > 0)) return InvalidArgumentError("max clip seconds must be > 0");
  if (max_bvh_text_bytes < 1) return InvalidArgumentError("max BVH text bytes must be >= 1");
  return Status::Ok();
}

Result<Skeleton> SkeletonFromProto(const pb::Skeleton& skeleton, int max_joints,
                                   const std::string& field) {
  const std::string joints_field = field + ".joints";
  if (skeleton.joints_size() == 0) {
    return InvalidArgumentError(joints_field + " is empty; a skeleton needs at least its root");
  }
  if (skeleton.joints_size() > max_joints) {
    return OutOfRangeError(joints_field + " has " + std::to_string(skeleton.joints_size()) +
                           " joints, over this server's limit of " + std::to_string(max_joints))
        .WithReason(ErrorReason::kSkeletonTooLarge);
  }
  std::vector<JointDesc> joints(skeleton.joints_size());
  for (int j = 0; j < skeleton.joints_size(); ++j) {
    const pb::Joint& in = skeleton.joints(j);
    const std::string where = Index(joints_field, j);
    if (in.name().size() > kMaxJointNameBytes) {
      return InvalidArgumentError(where + ".name is " + std::to_string(in.name().size()) +
                                  " bytes, over " + std::to_string(kMaxJointNameBytes));
    }
    if (!IsFiniteVec(in.offset())) return InvalidArgumentError(where + ".offset is not finite");
    if (in.has_end_site() && !IsFiniteVec(in.end_site())) {
      return InvalidArgumentError(where + ".end_site is not finite");
    }
    if (in.channels_size() > 6) {
      return InvalidArgumentError(where + ".channels has " + std::to_string(in.channels_size()) +
                                  " entries; a joint has at most 6");
    }
    JointDesc& out = joints[j];
    out.name = in.name();
    out.parent = in.parent();
    out.offset = Eigen::Vector3d(in.offset().x(), in.offset().y(), in.offset().z());
    if (in.has_end_site()) {
      out.end_site = Eigen::Vector3d(in.end_site().x(), in.end_site().y(), in.end_site().z());
    }
    for (int c = 0; c < in.channels_size(); ++c) {
      const int v = in.channels(c);
      if (v < pb::CHANNEL_X_POSITION || v > pb::CHANNEL_Z_ROTATION) {
        return InvalidArgumentError(Index(where + ".channels", c) + " is " + std::to_string(v) +
                                    "; expected CHANNEL_X_POSITION .. CHANNEL_Z_ROTATION (1..6)");
      }
      out.channels.push_back(static_cast<ChannelType>(v - 1));
    }
  }
  Result<Skeleton> built = Skeleton::Create(std::move(joints));
  if (!built.ok()) return built.status().WithContext(field);
  return built;
}

void SkeletonToProto(const Skeleton& skeleton, pb::Skeleton* out) {
  out->Clear();
  for (const JointDesc& j : skeleton.joints()) {
    pb::Joint* o = out->add_joints();
    o->set_name(j.name);
    o->set_parent(j.parent);
    o->mutable_offset()->set_x(j.offset.x());
    o->mutable_offset()->set_y(j.offset.y());
    o->mutable_offset()->set_z(j.offset.z());
    for (const ChannelType c : j.channels) {
      o->add_channels(static_cast<pb::Channel>(static_cast<int>(c) + 1));
    }
    if (j.end_site) {
      o->mutable_end_site()->set_x(j.end_site->x());
      o->mutable_end_site()->set_y(j.end_site->y());
      o->mutable_end_site()->set_z(j.end_site->z());
    }
  }
}

Result<HumanoidOverrides> OverridesFromProto(
    const google::protobuf::RepeatedPtrField<pb::HumanoidOverride>& overrides,
    const Skeleton& skeleton, const std::string& field) {
  HumanoidOverrides out;
  std::vector<bool> seen(kNumBodyParts, false);
  for (int i = 0; i < overrides.size(); ++i) {
    const pb::HumanoidOverride& o = overrides[i];
    const std::string where = Index(field, i);
    BodyPart part;
    if (!ParseBodyPart(o.body_part(), &part)) {
      return InvalidArgumentError(where + ".body_part '" + o.body_part().substr(0, 64) +
                                  "' is not a body part (pelvis, chest, neck, head, "
                                  "left_shoulder, left_elbow, left_hand, ..., right_toe)");
    }
    if (seen[static_cast<int>(part)]) {
      return InvalidArgumentError(where + ".body_part '" + o.body_part() + "' is overridden twice");
    }
    seen[static_cast<int>(part)] = true;
    if (skeleton.FindJoint(o.joint()) < 0) {
      return InvalidArgumentError(where + ".joint: the skeleton has no joint named '" +
                                  o.joint().substr(0, kMaxJointNameBytes) + "'");
    }
    out.entries.emplace_back(part, o.joint());
  }
  return out;
}

Status ClipReceiver::CheckDuration(int num_frames, double frame_time_s,
                                   const std::string& field) const {
  const double duration_s = (num_frames > 1 ? num_frames - 1 : 0) * frame_time_s;
  if (duration_s > limits_.max_clip_seconds) {
    return OutOfRangeError(field + ": the clip lasts " + Num(duration_s) +
                           " s, over this server's limit of " + Num(limits_.max_clip_seconds) +
                           " s")
        .WithReason(ErrorReason::kClipTooLong);
  }
  return Status::Ok();
}

Status ClipReceiver::AcceptHeader(const pb::ClipHeader& header, const std::string& field) {
  if (has_header_) {
    return InvalidArgumentError(field + ": a second header; send it only first")
        .WithReason(ErrorReason::kBadStream);
  }
  if (header.clip_id().size() > kMaxClipIdBytes) {
    return InvalidArgumentError(field + ".clip_id is " + std::to_string(header.clip_id().size()) +
                                " bytes, over " + std::to_string(kMaxClipIdBytes));
  }
  switch (header.motion_case()) {
    case pb::ClipHeader::MOTION_NOT_SET:
      return InvalidArgumentError(field +
                                  ": set either skeleton (frame batches follow) or "
                                  "bvh_text (a whole BVH file)");
    case pb::ClipHeader::kBvhText: {
      if (header.frame_time_s() != 0 || header.num_frames() != 0) {
        return InvalidArgumentError(field +
                                    ": frame_time_s and num_frames must be 0 with "
                                    "bvh_text (the file gives them)");
      }
      if (header.bvh_text().size() > limits_.max_bvh_text_bytes) {
        return OutOfRangeError(field + ".bvh_text is " + std::to_string(header.bvh_text().size()) +
                               " bytes, over this server's limit of " +
                               std::to_string(limits_.max_bvh_text_bytes) +
                               "; send the skeleton and frame batches instead")
            .WithReason(ErrorReason::kBvhTextTooLarge);
      }
      BvhLimits bvh_limits;
      bvh_limits.max_bytes = limits_.max_bvh_text_bytes;
      bvh_limits.max_joints = limits_.max_joints;
      bvh_limits.max_frames = limits_.max_frames;
      bvh_limits.max_values = limits_.max_values;
      Result<RawBvh> raw = ParseBvh(header.bvh_text(), field + ".bvh_text", bvh_limits);
      if (!raw.ok()) return raw.status().WithField(field + ".bvh_text");
      CIRCUMPLEX_RETURN_IF_ERROR(CheckDuration(raw->num_frames, raw->frame_time_s, field));
      raw_.emplace(std::move(raw).value());
      expected_frames_ = raw_->num_frames;
      from_text_ = true;
      break;
    }
    case pb::ClipHeader::kSkeleton: {
      CIRCUMPLEX_RETURN_IF_ERROR(
          CheckIn(field + ".frame_time_s", header.frame_time_s(), {1e-5, 10.0}));
      if (header.num_frames() < 1) {
        return InvalidArgumentError(field +
                                    ".num_frames must be >= 1 (the frames that will "
                                    "follow), got " +
                                    std::to_string(header.num_frames()));
      }
      if (header.num_frames() > limits_.max_frames) {
        return OutOfRangeError(field + ".num_frames is " + std::to_string(header.num_frames()) +
                               ", over this server's limit of " +
                               std::to_string(limits_.max_frames))
            .WithReason(ErrorReason::kClipTooLong);
      }
      CIRCUMPLEX_ASSIGN_OR_RETURN(
          Skeleton skeleton,
          SkeletonFromProto(header.skeleton(), limits_.max_joints, field + ".skeleton"));
      if (skeleton.num_channels() == 0) {
        return InvalidArgumentError(field +
                                    ".skeleton has no channels, so frames cannot "
                                    "carry motion");
      }
      const int64_t values = int64_t{header.num_frames()} * skeleton.num_channels();
      if (values > limits_.max_values) {
        return OutOfRangeError(field + ": " + std::to_string(header.num_frames()) + " frames x " +
                               std::to_string(skeleton.num_channels()) + " channels is " +
                               std::to_string(values) + " values, over this server's limit of " +
                               std::to_string(limits_.max_values))
            .WithReason(ErrorReason::kClipTooLong)
            .WithField(field + ".num_frames");
      }
      CIRCUMPLEX_RETURN_IF_ERROR(CheckDuration(header.num_frames(), header.frame_time_s(), field));
      raw_.emplace(RawBvh{std::move(skeleton), header.frame_time_s(), 0, {}});
      expected_frames_ = header.num_frames();
      from_text_ = false;
      break;
    }
  }
  // The overrides ride on the skeleton, into the clip and the reply.
  CIRCUMPLEX_ASSIGN_OR_RETURN(HumanoidOverrides overrides,
                              OverridesFromProto(header.humanoid_overrides(), raw_->skeleton,
                                                 field + ".humanoid_overrides"));
  raw_->skeleton.set_humanoid_overrides(std::move(overrides));
  clip_id_ = header.clip_id();
  has_header_ = true;
  return Status::Ok();
}

Status ClipReceiver::AcceptBatch(const pb::FrameBatch& batch) {
  const std::string where = "frames (batch " + std::to_string(batches_) + ")";
  if (!has_header_) {
    return InvalidArgumentError(where +
                                " arrived before the header; the first message must "
                                "be the header")
        .WithReason(ErrorReason::kBadStream)
        .WithField("header");
  }
  if (from_text_) {
    return InvalidArgumentError(where +
                                ": the header carried bvh_text, so no frame batches "
                                "may follow")
        .WithReason(ErrorReason::kBadStream)
        .WithField("frames");
  }
  if (batch.first_frame() != raw_->num_frames) {
    return InvalidArgumentError(where + ": first_frame is " + std::to_string(batch.first_frame()) +
                                ", expected " + std::to_string(raw_->num_frames) +
                                " (batches must be consecutive and in order)")
        .WithReason(ErrorReason::kBadStream)
        .WithField("frames.first_frame");
  }
  const int channels = raw_->skeleton.num_channels();
  const int n = batch.values_size();
  if (n == 0) return InvalidArgumentError(where + ".values is empty").WithField("frames.values");
  if (n % channels != 0) {
    return InvalidArgumentError(where + ".values has " + std::to_string(n) +
                                " values, not a whole number of frames of " +
                                std::to_string(channels) + " channels")
        .WithField("frames.values");
  }
  const int frames = n / channels;
  if (frames > expected_frames_ - raw_->num_frames) {
    return InvalidArgumentError(where + " carries frames " + std::to_string(raw_->num_frames) +
                                ".." + std::to_string(raw_->num_frames + frames - 1) +
                                ", but the header declared num_frames " +
                                std::to_string(expected_frames_))
        .WithReason(ErrorReason::kBadStream)
        .WithField("frames.values");
  }
  for (int i = 0; i < n; ++i) {
    const double v = batch.values(i);
    if (!std::isfinite(v) || std::abs(v) > kMaxAbsChannelValue) {
      return InvalidArgumentError(where + ".values: frame " +
                                  std::to_string(raw_->num_frames + i / channels) + " (" +
                                  DescribeChannel(raw_->skeleton, i % channels) + ") is " + Num(v) +
                                  (std::isfinite(v) ? ", beyond +-1e7" : "; values must be finite"))
          .WithField("frames.values");
    }
  }
  raw_->values.insert(raw_->values.end(), batch.values().begin(), batch.values().end());
  raw_->num_frames += frames;
  ++batches_;
  return Status::Ok();
}

Result<ReceivedClip> ClipReceiver::Finish() {
  if (!has_header_) {
    return InvalidArgumentError(
               "the stream ended without a header; the first message must be "
               "the header")
        .WithReason(ErrorReason::kBadStream)
        .WithField("header");
  }
  if (raw_->num_frames != expected_frames_) {
    return InvalidArgumentError("the stream ended after " + std::to_string(raw_->num_frames) +
                                " of the " + std::to_string(expected_frames_) +
                                " frames the header declared (num_frames)")
        .WithReason(ErrorReason::kBadStream)
        .WithField("frames");
  }
  Result<Clip> clip = BuildClip(*raw_);
  if (!clip.ok()) return clip.status().WithContext("clip");
  has_header_ = false;
  ReceivedClip out{std::move(clip_id_), std::move(*raw_), std::move(clip).value()};
  raw_.reset();
  return out;
}

namespace {

// A header option's field as the request names it.
std::string HeaderField(std::string_view field) { return "header." + std::string(field); }

}  // namespace

Result<AnalyzeOptions> AnalyzeOptionsFromProto(const pb::AnalyzeHeader& header) {
  AnalyzeOptions options;
  options.window_stride = header.window_stride() == 0 ? 1 : header.window_stride();
  CIRCUMPLEX_RETURN_IF_ERROR(options.Validate(HeaderField));
  return options;
}

namespace {

// The fields of a coefficient range that are set, over the defaults in
// *range (StylizeOptions::Validate checks the result).
void RangeFromProto(const pb::CoefficientRange& range, Interval<double>* out) {
  if (range.has_min()) out->min = range.min();
  if (range.has_max()) out->max = range.max();
}

// "header.target_word 'x' is not an emotion word; one of: ..." for `field`.
Status UnknownWord(const std::string& field, const std::string& word) {
  return InvalidArgumentError(field + " '" + word.substr(0, 64) +
                              "' is not an emotion word; one of: " + EmotionWordNames());
}

// The curve's keys, each checked and named by its request field; the
// engine's EmotionCurve::Validate then finds nothing left to refuse.
Result<EmotionCurve> CurveFromProto(const pb::EmotionCurve& curve) {
  const std::string keys = "header.target_curve.keys";
  if (curve.keys_size() == 0) return InvalidArgumentError(keys + " is empty; give 1 to 64 keys");
  if (curve.keys_size() > kMaxCurveKeys) {
    return InvalidArgumentError(keys + " has " + std::to_string(curve.keys_size()) +
                                " keys, more than " + std::to_string(kMaxCurveKeys));
  }
  EmotionCurve out;
  for (int i = 0; i < curve.keys_size(); ++i) {
    const pb::EmotionCurveKey& k = curve.keys(i);
    const std::string where = Index(keys, i);
    if (!std::isfinite(k.time_s()) || k.time_s() < 0) {
      return InvalidArgumentError(where + ".time_s must be finite and >= 0, got " +
                                  Num(k.time_s()));
    }
    if (i > 0 && !(k.time_s() > curve.keys(i - 1).time_s())) {
      return InvalidArgumentError(where + ".time_s must be after the previous key's (" +
                                  Num(curve.keys(i - 1).time_s()) + " s), got " + Num(k.time_s()));
    }
    AffectPoint point;
    switch (k.value_case()) {
      case pb::EmotionCurveKey::VALUE_NOT_SET:
        return InvalidArgumentError(where + ": set point or word");
      case pb::EmotionCurveKey::kPoint:
        point = AffectPoint{k.point().valence(), k.point().arousal()};
        if (!std::isfinite(point.valence) || !std::isfinite(point.arousal) ||
            Radius(point) > 1.0 + 1e-9) {
          return InvalidArgumentError(where + ".point must lie in the unit disk, got (" +
                                      Num(point.valence) + ", " + Num(point.arousal) + ")");
        }
        break;
      case pb::EmotionCurveKey::kWord:
        if (!CurveWordPoint(k.word(), &point)) return UnknownWord(where + ".word", k.word());
        break;
    }
    out.keys.push_back(CurveKey{k.time_s(), point});
  }
  return out;
}

// Server policy caps (StylizeOptionsFromProto).
constexpr Interval<int> kKeyframeStridePolicy{1, 30};
constexpr Interval<int> kSolverIterationsPolicy{1, 200};

}  // namespace

Result<StylizeRequestOptions> StylizeOptionsFromProto(const pb::StylizeHeader& header) {
  StylizeRequestOptions out;
  StylizeOptions& o = out.engine;
  switch (header.target_case()) {
    case pb::StylizeHeader::TARGET_NOT_SET:
      return InvalidArgumentError("header: set target_point, target_word or target_curve");
    case pb::StylizeHeader::kTargetCurve: {
      CIRCUMPLEX_ASSIGN_OR_RETURN(o.curve, CurveFromProto(header.target_curve()));
      break;
    }
    case pb::StylizeHeader::kTargetPoint: {
      const pb::AffectPoint& p = header.target_point();
      CIRCUMPLEX_RETURN_IF_ERROR(CheckIn("header.target_point.valence", p.valence(), {-1.0, 1.0}));
      CIRCUMPLEX_RETURN_IF_ERROR(CheckIn("header.target_point.arousal", p.arousal(), {-1.0, 1.0}));
      o.target = AffectPoint{p.valence(), p.arousal()};
      if (Radius(o.target) > 1.0 + 1e-9) {
        return InvalidArgumentError("header.target_point must lie in the unit disk; (" +
                                    Num(p.valence()) + ", " + Num(p.arousal()) + ") has radius " +
                                    Num(Radius(o.target)));
      }
      break;
    }
    case pb::StylizeHeader::kTargetWord: {
      const EmotionWord* word = FindWord(header.target_word());
      if (word == nullptr) return UnknownWord("header.target_word", header.target_word());
      o.target = WordPoint(*word);
      out.target_word = word->name;
      break;
    }
  }
  // Server policy, narrower than the engine's limits (stylize.h): fewer
  // keyframes than one a second and more solver iterations than 200 only
  // cost time on a shared server. Every other limit is the engine's,
  // checked by Validate below with the field's name.
  if (header.has_keyframe_stride()) {
    CIRCUMPLEX_RETURN_IF_ERROR(
        CheckIn("header.keyframe_stride", header.keyframe_stride(), kKeyframeStridePolicy));
    o.keyframe_stride = header.keyframe_stride();
  }
  if (header.has_max_solver_iterations()) {
    CIRCUMPLEX_RETURN_IF_ERROR(CheckIn("header.max_solver_iterations",
                                       header.max_solver_iterations(), kSolverIterationsPolicy));
    o.max_solver_iterations = header.max_solver_iterations();
  }
  if (header.has_strength()) o.strength = header.strength();
  if (header.has_pin_feet()) o.pin_feet = header.pin_feet();
  if (header.has_max_passes()) o.max_passes = header.max_passes();
  if (header.has_pass_tolerance()) o.pass_tolerance = header.pass_tolerance();
  if (header.has_edit_tempo()) o.edit_tempo = header.edit_tempo();
  if (header.has_exemplar_guidance()) o.exemplar_guidance = header.exemplar_guidance();
  if (header.has_cue_guard()) o.cue_guard = header.cue_guard();
  RangeFromProto(header.pelvis_range(), &o.pelvis_range);
  RangeFromProto(header.torso_range(), &o.torso_range);
  RangeFromProto(header.hand_range(), &o.hand_range);
  RangeFromProto(header.tempo_range(), &o.tempo_range);
  if (header.has_region()) {
    const pb::EditRegion& r = header.region();
    o.region.start_s = r.start_s();
    o.region.end_s = r.end_s();
    o.region.blend_in_s = r.blend_in_s();
    o.region.blend_out_s = r.blend_out_s();
    for (int i = 0; i < r.body_parts_size(); ++i) {
      const int v = r.body_parts(i);
      if (v < pb::BODY_REGION_UPPER || v > pb::BODY_REGION_ROOT) {
        return InvalidArgumentError(Index("header.region.body_parts", i) + " is " +
                                    std::to_string(v) +
                                    "; expected BODY_REGION_UPPER .. BODY_REGION_ROOT (1..5)");
      }
      o.region.Add(static_cast<BodyRegion>(v - 1));
    }
  }
  if (header.output_frames_per_batch() < 0) {
    return InvalidArgumentError(
        "header.output_frames_per_batch must be >= 0 (0: server's "
        "choice), got " +
        std::to_string(header.output_frames_per_batch()));
  }
  out.return_bvh_text = header.return_bvh_text();
  out.output_frames_per_batch = header.output_frames_per_batch();
  CIRCUMPLEX_RETURN_IF_ERROR(o.Validate(HeaderField));
  return out;
}

pb::Quadrant QuadrantToProto(Quadrant q) {
  // The proto's numbers are the paper's quadrant numbers, as the engine's.
  return static_cast<pb::Quadrant>(static_cast<int>(q));
}

pb::Stage StageToProto(StylizeStage stage) {
  switch (stage) {
    case StylizeStage::kAnalysis: return pb::STAGE_ANALYSIS;
    case StylizeStage::kRules: return pb::STAGE_RULES;
    case StylizeStage::kIk: return pb::STAGE_IK;
    case StylizeStage::kInterpolation: return pb::STAGE_INTERPOLATION;
    case StylizeStage::kValidation: return pb::STAGE_VALIDATION;
  }
  return pb::STAGE_UNSPECIFIED;
}

void PointToProto(const AffectPoint& p, pb::AffectPoint* out) {
  out->set_valence(p.valence);
  out->set_arousal(p.arousal);
}

void ReportToProto(const AnalysisReport& report, const std::string& clip_id,
                   pb::AnalyzeEmotionResponse* out) {
  out->Clear();
  out->set_clip_id(clip_id);
  PointToProto(report.point, out->mutable_point());
  out->set_quadrant(QuadrantToProto(report.quadrant));
  out->set_quadrant_name(QuadrantName(report.quadrant));
  out->set_nearest_word(report.nearest_word);
  out->set_radius(Radius(report.point));
  out->set_angle_deg(AngleDeg(report.point));
  for (const double o : report.cluster_occupancy) out->add_cluster_occupancy(o);
  out->mutable_timeline()->Reserve(static_cast<int>(report.timeline.size()));
  for (const WindowPrediction& w : report.timeline) {
    pb::WindowEmotion* e = out->add_timeline();
    e->set_time_s(w.time_s);
    PointToProto(w.point, e->mutable_point());
    e->set_cluster(w.cluster);
  }
  out->set_source_rate_hz(report.source_rate_hz);
  out->set_source_frames(report.source_frames);
  out->set_analyzed_frames(report.analysed_frames);
  out->set_duration_s(report.duration_s);
  out->set_unit_name(report.body.unit_name);
  out->set_body_height_m(report.body.height_m);
  if (std::isfinite(report.novelty)) {
    out->set_novelty(report.novelty);
    out->set_confidence(report.confidence);
  }
}

void OutputHeaderToProto(const RawBvh& raw, const std::string& clip_id, std::string* bvh_text,
                         pb::OutputHeader* out) {
  out->Clear();
  pb::ClipHeader* clip = out->mutable_clip();
  clip->set_clip_id(clip_id);
  if (bvh_text != nullptr) {
    clip->set_bvh_text(std::move(*bvh_text));
  } else {
    SkeletonToProto(raw.skeleton, clip->mutable_skeleton());
    clip->set_frame_time_s(raw.frame_time_s);
    clip->set_num_frames(raw.num_frames);
  }
  for (const auto& [part, joint] : raw.skeleton.humanoid_overrides().entries) {
    pb::HumanoidOverride* o = clip->add_humanoid_overrides();
    o->set_body_part(BodyPartName(part));
    o->set_joint(joint);
  }
  out->set_duration_s(raw.num_frames > 1 ? (raw.num_frames - 1) * raw.frame_time_s : 0.0);
}

void FramesToProto(const RawBvh& raw, int first, int count, pb::FrameBatch* out) {
  out->Clear();
  out->set_first_frame(first);
  const size_t channels = static_cast<size_t>(raw.skeleton.num_channels());
  const auto begin = raw.values.begin() + static_cast<std::ptrdiff_t>(first * channels);
  out->mutable_values()->Add(begin, begin + static_cast<std::ptrdiff_t>(count * channels));
}

int OutputFramesPerBatch(int num_channels, int requested, size_t max_message_bytes) {
  const size_t frame_bytes = static_cast<size_t>(std::max(1, num_channels)) * sizeof(double);
  // A little under the limit: tags, lengths and first_frame take a few bytes.
  const size_t budget = max_message_bytes > 1024 ? max_message_bytes - 1024 : max_message_bytes;
  const int cap = static_cast<int>(std::max<size_t>(1, budget / frame_bytes));
  const int preferred =
      requested > 0 ? requested
                    : static_cast<int>(std::max<size_t>(1, kOutputBatchBytes / frame_bytes));
  return std::max(1, std::min(preferred, cap));
}

void SummaryToProto(const StylizeResult& result, const std::string& clip_id,
                    const std::string& target_word, double queue_s, const EmotionCurve& curve,
                    const std::vector<std::string>& feature_names, pb::StylizeSummary* out) {
  out->Clear();
  out->set_clip_id(clip_id);
  PointToProto(result.input, out->mutable_input());
  PointToProto(result.target, out->mutable_target());
  PointToProto(result.achieved, out->mutable_achieved());
  out->set_input_word(DescribeAffect(result.input));
  out->set_target_word(target_word.empty() ? DescribeAffect(result.target) : target_word);
  out->set_achieved_word(DescribeAffect(result.achieved));
  out->set_input_duration_s(result.input_duration_s);
  out->set_output_duration_s(result.output_duration_s);
  pb::StageSeconds* s = out->mutable_seconds();
  s->set_analysis_s(result.timings.analysis_s);
  s->set_rules_s(result.timings.rules_s);
  s->set_ik_s(result.timings.ik_s);
  s->set_interpolation_s(result.timings.interpolation_s);
  s->set_validation_s(result.timings.validation_s);
  s->set_total_s(result.timings.total_s);
  out->set_queue_s(queue_s);
  out->set_keyframes(result.diagnostics.keyframes);
  out->set_edited_keyframes(result.diagnostics.edited_keyframes);
  out->set_tempo(result.diagnostics.tempo);
  out->set_passes(result.diagnostics.passes);
  for (const double t : result.diagnostics.pass_tempos) out->add_pass_tempos(t);
  out->set_guided_passes(result.diagnostics.guided_passes);
  out->set_cue_rejected_passes(result.diagnostics.cue_rejected_passes);
  out->set_reversed_cue(result.diagnostics.reversed_cue);
  out->set_tempo_held(TempoHoldText(result.diagnostics.tempo_held));
  for (const CurveKey& k : curve.keys) {
    pb::EmotionCurveKey* key = out->add_asked_curve();
    key->set_time_s(EmotionCurve::OutputTime(k.time_s, result.diagnostics.tempo));
    PointToProto(k.point, key->mutable_point());
  }
  const auto spread = [](const CoefficientSpread& s, pb::CoefficientSpread* out) {
    out->set_min(s.min);
    out->set_mean(s.mean);
    out->set_max(s.max);
  };
  spread(result.diagnostics.pelvis, out->mutable_pelvis());
  spread(result.diagnostics.torso, out->mutable_torso());
  spread(result.diagnostics.left_hand, out->mutable_left_hand());
  spread(result.diagnostics.right_hand, out->mutable_right_hand());
  const auto change = [&feature_names](const FeatureChange& c, pb::FeatureChange* f) {
    f->set_feature(c.feature < static_cast<int>(feature_names.size())
                       ? feature_names[c.feature]
                       : "feature " + std::to_string(c.feature));
    f->set_desired(c.desired);
    f->set_achieved(c.achieved);
    PointToProto(c.push, f->mutable_push());
    f->set_push_word(c.push_word);
  };
  for (const FeatureChange& c : result.diagnostics.feature_changes) {
    change(c, out->add_feature_changes());
  }
  for (const FeatureChange& c : result.diagnostics.read_feature_changes) {
    change(c, out->add_read_feature_changes());
  }
  // A window every third of a second (10 at 30 Hz): enough to draw.
  constexpr size_t kTimelineStride = 10;
  for (size_t w = 0; w < result.achieved_timeline.size(); w += kTimelineStride) {
    const WindowPrediction& p = result.achieved_timeline[w];
    pb::WindowEmotion* e = out->add_achieved_timeline();
    e->set_time_s(p.time_s);
    PointToProto(p.point, e->mutable_point());
    e->set_cluster(p.cluster);
  }
}

namespace {

void FiguresToProto(const EvaluationFigures& f, pb::EvaluationRow* out) {
  out->set_label(f.label);
  out->set_num_clips(f.num_clips);
  out->set_mean_distance(f.mean_distance);
  out->set_quadrant_accuracy(f.quadrant_accuracy);
  out->set_arousal_sign_accuracy(f.arousal_sign_accuracy);
  out->set_valence_sign_accuracy(f.valence_sign_accuracy);
  PointToProto(f.mean_predicted, out->mutable_mean_predicted());
}

}  // namespace

void ModelInfoToProto(const Model& model, const BundleInfo& bundle, pb::GetModelInfoResponse* out) {
  out->set_bundle_format_version(bundle.format_version);
  out->set_bundle_hash(bundle.hash);
  out->set_bundle_bytes(bundle.bytes);
  out->set_feature_schema_version(model.feature_schema_version);
  pb::TrainingSummary* t = out->mutable_training();
  t->set_num_clips(model.training_data.num_clips);
  t->set_num_windows(model.training_data.num_windows);
  t->set_num_clusters(static_cast<int>(model.cluster_models.size()));
  for (const std::string& g : model.training_data.groups) t->add_groups(g);
  for (const std::string& l : model.training_data.labels) t->add_labels(l);
  t->set_manifest_hash(model.training_data.manifest_hash);
  t->set_clips_hash(model.training_data.clips_hash);
  t->set_analysis_rate_hz(model.analysis_rate_hz);
  t->set_window_frames(model.window_frames);
  for (const EmotionCentre& e : model.emotions) {
    pb::EmotionCenterInfo* c = out->add_emotions();
    c->set_label(e.label);
    PointToProto(e.point, c->mutable_point());
    c->set_num_clips(e.num_clips);
  }
  for (const EmotionWord& w : EmotionWords()) {
    pb::EmotionWordInfo* o = out->add_emotion_words();
    o->set_name(w.name);
    o->set_angle_deg(w.angle_deg);
    PointToProto(WordPoint(w), o->mutable_point());
  }
  if (model.evaluation) {
    pb::EvaluationSummary* e = out->mutable_evaluation();
    e->set_num_folds(model.evaluation->num_folds);
    FiguresToProto(model.evaluation->overall, e->mutable_overall());
    for (const EvaluationFigures& f : model.evaluation->labels) FiguresToProto(f, e->add_labels());
    FiguresToProto(model.evaluation->baseline_overall, e->mutable_baseline_overall());
  }
}

}  // namespace circumplex::server
