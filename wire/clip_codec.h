// Proto <-> engine types, and the one check of every untrusted request field.
//
// Everything a client sends passes through here exactly once and comes out
// as engine types (RawBvh, Clip, AnalyzeOptions, StylizeOptions); the
// service and the engine past this point trust what they hold. Messages
// name the field as a path from the request ("header.clip.skeleton.joints[3]
// .channels[1]", "frames.values"), the frame and the reason, so a client
// can fix its request from the message alone.
//
// Codes: malformed or out-of-order input is kInvalidArgument; input that is
// well-formed but over a server limit (frames, joints, values, clip seconds,
// BVH text bytes) is kResourceExhausted.
//
// Frames arrive as BVH channel values (see stylizer.proto): ClipReceiver
// appends each batch to a RawBvh and BuildClip turns the whole into a Clip,
// so a streamed clip is bit-for-bit the clip LoadBvhClip reads from the
// same file, and analysis equals the offline engine's.
//
// Part of circumplex_wire, which the server and the circumplex client both
// link, so both ends encode and check clips the same way. The namespace is
// still circumplex::server: the code moved here from server/convert.h as is.
#ifndef CIRCUMPLEX_WIRE_CLIP_CODEC_H_
#define CIRCUMPLEX_WIRE_CLIP_CODEC_H_

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "circumplex/v1/stylizer.pb.h"
#include "engine/common/status.h"
#include "engine/model/analyzer.h"
#include "engine/model/model.h"
#include "engine/motion/bvh.h"
#include "engine/motion/clip.h"
#include "engine/motion/humanoid.h"
#include "engine/synthesis/stylize.h"

namespace circumplex::server {

namespace pb = ::circumplex::v1;

// Per-clip limits the server enforces (flags; GetModelInfo reports them).
struct RequestLimits {
  int max_frames = 200'000;
  int max_joints = Skeleton::kMaxJoints;
  int64_t max_values = 30'000'000;   // frames x channels: 240 MB of doubles
  double max_clip_seconds = 1800.0;  // 30 minutes
  size_t max_bvh_text_bytes = size_t{4} << 20;

  Status Validate() const;  // every field positive, joints <= kMaxJoints
};

// Bound on any channel value (file units or degrees): far beyond real
// motion, small enough that forward kinematics cannot overflow.
constexpr double kMaxAbsChannelValue = 1e7;
constexpr size_t kMaxClipIdBytes = 256;
constexpr size_t kMaxJointNameBytes = 256;

// A clip as received, converted and checked.
struct ReceivedClip {
  std::string clip_id;
  // The values as sent (the Euler-branch hint for output). Its skeleton,
  // like the clip's, carries the humanoid overrides.
  RawBvh raw;
  Clip clip;
};

// Collects one clip from a header and its frame batches. Not thread-safe:
// one reactor's reads drive it in order.
class ClipReceiver final {
 public:
  explicit ClipReceiver(const RequestLimits& limits) : limits_(limits) {}

  // Checks and converts the header. `field` is its path for messages
  // ("header.clip"). Only once.
  Status AcceptHeader(const pb::ClipHeader& header, const std::string& field);
  // Checks one batch (order, size, finite values) and appends it.
  Status AcceptBatch(const pb::FrameBatch& batch);
  // At the end of the stream: every declared frame arrived; builds the Clip.
  // Leaves the receiver empty.
  Result<ReceivedClip> Finish();

  bool has_header() const { return has_header_; }
  int frames_received() const { return raw_ ? raw_->num_frames : 0; }
  int frames_expected() const { return expected_frames_; }
  // Channel values the whole clip holds, known from the header on (its
  // declared frames times the skeleton's channels); 0 before it.
  int64_t declared_values() const {
    return raw_ ? static_cast<int64_t>(expected_frames_) * raw_->skeleton.num_channels() : 0;
  }
  const std::string& clip_id() const { return clip_id_; }

 private:
  Status CheckDuration(int num_frames, double frame_time_s, const std::string& field) const;

  RequestLimits limits_;
  bool has_header_ = false;
  bool from_text_ = false;  // the header carried bvh_text: no batches follow
  int expected_frames_ = 0;
  int batches_ = 0;
  std::string clip_id_;
  std::optional<RawBvh> raw_;  // set by the header
};

// Skeleton from the proto: joint count against limits, names, channel enum
// values, finite offsets, then Skeleton::Create for the hierarchy.
Result<Skeleton> SkeletonFromProto(const pb::Skeleton& skeleton, int max_joints,
                                   const std::string& field);
void SkeletonToProto(const Skeleton& skeleton, pb::Skeleton* out);

// Overrides checked against the skeleton: known body part names, each part
// at most once, joints that exist.
Result<HumanoidOverrides> OverridesFromProto(
    const google::protobuf::RepeatedPtrField<pb::HumanoidOverride>& overrides,
    const Skeleton& skeleton, const std::string& field);

Result<AnalyzeOptions> AnalyzeOptionsFromProto(const pb::AnalyzeHeader& header);

// What a StylizeHeader asks for: the engine options and the reply's shape.
struct StylizeRequestOptions {
  StylizeOptions engine;
  std::string target_word;  // as canonically named, when a word was given
  bool return_bvh_text = false;
  int output_frames_per_batch = 0;  // 0: server's choice
};
Result<StylizeRequestOptions> StylizeOptionsFromProto(const pb::StylizeHeader& header);

pb::Quadrant QuadrantToProto(Quadrant q);
pb::Stage StageToProto(StylizeStage stage);
void PointToProto(const AffectPoint& p, pb::AffectPoint* out);

void ReportToProto(const AnalysisReport& report, const std::string& clip_id,
                   pb::AnalyzeEmotionResponse* out);

// Output header for an edited clip in `raw`'s layout (skeleton, frame time,
// frame count, humanoid overrides), echoing the input's clip id. With `bvh_text`
// (FormatBvh(raw), moved from), the header carries it instead of the
// skeleton.
void OutputHeaderToProto(const RawBvh& raw, const std::string& clip_id, std::string* bvh_text,
                         pb::OutputHeader* out);

// Frames [first, first + count) of `raw` into one batch.
void FramesToProto(const RawBvh& raw, int first, int count, pb::FrameBatch* out);

// Frames per output batch: `requested` (0: about kOutputBatchBytes), capped
// so a batch's values stay under max_message_bytes with room for framing;
// at least 1.
constexpr size_t kOutputBatchBytes = size_t{1} << 20;
int OutputFramesPerBatch(int num_channels, int requested, size_t max_message_bytes);

// `curve`: the request's target curve (empty: none), reported in output
// time; `feature_names`: the model's (Model::feature_names), to name the
// feature changes.
void SummaryToProto(const StylizeResult& result, const std::string& clip_id,
                    const std::string& target_word, double queue_s, const EmotionCurve& curve,
                    const std::vector<std::string>& feature_names, pb::StylizeSummary* out);

// The bundle's own description for GetModelInfo (limits are the caller's).
struct BundleInfo {
  int format_version = 0;
  std::string hash;  // FormatHash(Fnv1a64(bytes))
  int64_t bytes = 0;
};
void ModelInfoToProto(const Model& model, const BundleInfo& bundle, pb::GetModelInfoResponse* out);

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_WIRE_CLIP_CODEC_H_
