// Fuzzes the server's validation of untrusted request messages: the bytes
// a client sends become AnalyzeEmotionRequest or StylizeRequest messages and go
// through the same code the reactors run (server/request_stream.h:
// ordering, then wire/clip_codec.h's header, skeleton, overrides, options and
// frame-batch checks, then the clip build at the half-close). Beyond "no
// crash, no leak, no UB" it checks what validation promises: a refused
// stream says why, and an accepted clip is within the limits and holds
// exactly the frames it declared.
//
// Input layout: byte 0 picks the RPC (even: AnalyzeEmotion, odd: Stylize);
// then messages, each a 2-byte little-endian length and that many bytes of
// serialised request (bytes that do not parse are skipped, as gRPC would
// refuse them before the reactor). Seeds: fuzz/corpus/request_validation/.
#include <cstddef>
#include <cstdint>
#include <string>

#include "circumplex/v1/stylizer.pb.h"
#include "server/request_stream.h"
#include "wire/clip_codec.h"

namespace {

namespace pb = ::circumplex::v1;
using circumplex::Status;

void Check(bool ok) {
  if (!ok) __builtin_trap();
}

// Small limits keep each run fast; the checks are the same at any size.
circumplex::server::RequestLimits FuzzLimits() {
  circumplex::server::RequestLimits limits;
  limits.max_frames = 4096;
  limits.max_joints = 128;
  limits.max_values = 1 << 18;
  limits.max_clip_seconds = 600;
  limits.max_bvh_text_bytes = 1 << 16;
  return limits;
}

template <class Upload, class Request>
void RunStream(const uint8_t* data, size_t size) {
  const circumplex::server::RequestLimits limits = FuzzLimits();
  Upload upload(limits);
  size_t at = 0;
  while (at + 2 <= size) {
    const size_t length = data[at] | (static_cast<size_t>(data[at + 1]) << 8);
    at += 2;
    if (length > size - at) break;
    Request request;
    const bool parsed = request.ParseFromArray(data + at, static_cast<int>(length));
    at += length;
    if (!parsed) continue;
    bool was_header = false;
    const Status status = upload.Accept(request, &was_header);
    if (!status.ok()) {
      // The reactor ends the call here, with this message.
      Check(!status.message().empty());
      return;
    }
    Check(upload.receiver().frames_received() <= limits.max_frames);
  }
  const int expected = upload.receiver().frames_expected();
  auto clip = upload.Finish();
  if (!clip.ok()) {
    Check(!clip.status().message().empty());
    return;
  }
  Check(clip->raw.num_frames == expected);
  Check(clip->raw.num_frames <= limits.max_frames);
  Check(clip->clip.num_frames() == clip->raw.num_frames);
  Check(clip->raw.skeleton.num_joints() <= limits.max_joints);
  Check(static_cast<int64_t>(clip->raw.values.size()) <= limits.max_values);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  if (data[0] % 2 == 0) {
    RunStream<circumplex::server::AnalyzeUpload, pb::AnalyzeEmotionRequest>(data + 1, size - 1);
  } else {
    RunStream<circumplex::server::StylizeUpload, pb::StylizeRequest>(data + 1, size - 1);
  }
  return 0;
}
