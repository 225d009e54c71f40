// BVH file -> the messages that carry it to the server, and the server's
// output clip -> a BVH file.
//
// The file is read with the engine's BVH reader (so the client refuses what
// the server would, with the same file:line messages, before sending
// anything) and kept as a RawBvh: the proto's frame encoding *is* the BVH
// channel values, so the header is the skeleton and the batches are runs of
// MOTION lines. The proto <-> engine conversion itself is the wire library
// both ends share (circumplex_wire, wire/clip_codec.h: SkeletonToProto,
// FramesToProto, ClipReceiver), linked, not repeated, so client and server
// cannot disagree on the encoding; the client also checks the server's
// output with the same ClipReceiver.
#ifndef CIRCUMPLEX_CLIENT_CLI_CLIP_UPLOAD_H_
#define CIRCUMPLEX_CLIENT_CLI_CLIP_UPLOAD_H_

#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "circumplex/v1/stylizer.pb.h"
#include "engine/common/status.h"
#include "engine/motion/bvh.h"

namespace circumplex::cli {

namespace pb = ::circumplex::v1;

struct UploadFlags {
  // Frames per FrameBatch; 0: about 1 MiB of values per batch.
  int frames_per_batch = 0;
  // "body_part=JointName" for skeletons automatic matching gets wrong.
  std::vector<std::string> overrides;
};
void AddUploadFlags(CLI::App* cmd, UploadFlags* flags);

struct ClipUpload {
  RawBvh raw;
  pb::ClipHeader header;  // skeleton, frame time, frame count, overrides
  std::vector<pb::FrameBatch> batches;
};

// Reads `path` ("-": stdin, client/common/bvh_stdio.h) and splits it. The
// clip id is the file's name ("<stdin>" for stdin).
Result<ClipUpload> LoadClipUpload(const std::string& path, const UploadFlags& flags);
// The same for a clip already in memory (e.g. a stylised output to
// re-analyse); `raw` must be a valid clip (BuildClip succeeds).
Result<ClipUpload> MakeClipUpload(RawBvh raw, const std::string& clip_id, const UploadFlags& flags);

// The request streams, built once (bench sends the same ones many times).
std::vector<pb::AnalyzeEmotionRequest> AnalyzeRequests(const ClipUpload& upload, int window_stride);
std::vector<pb::StylizeRequest> StylizeRequests(const ClipUpload& upload,
                                                const pb::StylizeHeader& options);

}  // namespace circumplex::cli

#endif  // CIRCUMPLEX_CLIENT_CLI_CLIP_UPLOAD_H_
