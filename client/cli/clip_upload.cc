#include "client/cli/clip_upload.h"

#include <algorithm>

#include "client/common/bvh_stdio.h"
#include "wire/clip_codec.h"

namespace circumplex::cli {
namespace {

// gRPC's (and circumplex-server's default) receive limit: batches stay
// under it even when --frames-per-batch asks for more.
constexpr size_t kServerMessageBytes = size_t{4} << 20;

}  // namespace

void AddUploadFlags(CLI::App* cmd, UploadFlags* flags) {
  cmd->add_option("--frames-per-batch", flags->frames_per_batch,
                  "Frames per streamed batch (0: about 1 MiB each)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--override", flags->overrides,
                  "Humanoid map override 'body_part=JointName' (repeatable)");
}

Result<ClipUpload> LoadClipUpload(const std::string& path, const UploadFlags& flags) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(RawBvh raw, client::ReadBvhInput(path));
  // BuildClip's checks (hierarchy, Euler orders) here too, so a bad file is
  // reported against the file rather than as a server refusal.
  const std::string name = client::InputName(path);
  const Result<Clip> clip = BuildClip(raw);
  if (!clip.ok()) return clip.status().WithContext(name);
  return MakeClipUpload(std::move(raw), name.substr(name.find_last_of('/') + 1), flags);
}

Result<ClipUpload> MakeClipUpload(RawBvh raw, const std::string& clip_id,
                                  const UploadFlags& flags) {
  ClipUpload upload{std::move(raw), {}, {}};
  pb::ClipHeader& h = upload.header;
  h.set_clip_id(clip_id.substr(0, server::kMaxClipIdBytes));
  server::SkeletonToProto(upload.raw.skeleton, h.mutable_skeleton());
  h.set_frame_time_s(upload.raw.frame_time_s);
  h.set_num_frames(upload.raw.num_frames);
  for (const std::string& o : flags.overrides) {
    const size_t eq = o.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == o.size()) {
      return InvalidArgumentError("--override '" + o + "': expected body_part=JointName");
    }
    auto trim = [](std::string s) {
      s.erase(0, s.find_first_not_of(" \t"));
      s.erase(s.find_last_not_of(" \t") + 1);
      return s;
    };
    pb::HumanoidOverride* entry = h.add_humanoid_overrides();
    entry->set_body_part(trim(o.substr(0, eq)));
    entry->set_joint(trim(o.substr(eq + 1)));
  }

  const int frames = upload.raw.num_frames;
  const int per_batch = server::OutputFramesPerBatch(upload.raw.skeleton.num_channels(),
                                                     flags.frames_per_batch, kServerMessageBytes);
  for (int first = 0; first < frames; first += per_batch) {
    server::FramesToProto(upload.raw, first, std::min(per_batch, frames - first),
                          &upload.batches.emplace_back());
  }
  return upload;
}

std::vector<pb::AnalyzeEmotionRequest> AnalyzeRequests(const ClipUpload& upload,
                                                       int window_stride) {
  std::vector<pb::AnalyzeEmotionRequest> requests(1 + upload.batches.size());
  pb::AnalyzeHeader* header = requests[0].mutable_header();
  *header->mutable_clip() = upload.header;
  header->set_window_stride(window_stride);
  for (size_t i = 0; i < upload.batches.size(); ++i) {
    *requests[i + 1].mutable_frames() = upload.batches[i];
  }
  return requests;
}

std::vector<pb::StylizeRequest> StylizeRequests(const ClipUpload& upload,
                                                const pb::StylizeHeader& options) {
  std::vector<pb::StylizeRequest> requests(1 + upload.batches.size());
  pb::StylizeHeader* header = requests[0].mutable_header();
  *header = options;
  *header->mutable_clip() = upload.header;
  for (size_t i = 0; i < upload.batches.size(); ++i) {
    *requests[i + 1].mutable_frames() = upload.batches[i];
  }
  return requests;
}

}  // namespace circumplex::cli
