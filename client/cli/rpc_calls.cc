#include "client/cli/rpc_calls.h"

#include <limits>
#include <string>

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/wire_format_lite.h>
#include <grpcpp/generic/generic_stub.h>

#include "wire/clip_codec.h"

namespace circumplex::cli {
namespace {

grpc::Status BadReply(const std::string& why) {
  return grpc::Status(grpc::StatusCode::INTERNAL, "malformed reply from the server: " + why);
}

grpc::Status BadReply(const Status& why) { return BadReply(why.message()); }

// The client takes whatever output the server produced for a clip it
// accepted; only the encoding is checked, not the server's own limits.
server::RequestLimits OutputLimits() {
  server::RequestLimits limits;
  limits.max_frames = std::numeric_limits<int>::max();
  limits.max_values = std::numeric_limits<int64_t>::max();
  limits.max_clip_seconds = std::numeric_limits<double>::infinity();
  limits.max_bvh_text_bytes = static_cast<size_t>(std::numeric_limits<int>::max());
  return limits;
}

}  // namespace

grpc::Status CallAnalyze(pb::StylizerService::Stub& stub, grpc::ClientContext* context,
                         const std::vector<pb::AnalyzeEmotionRequest>& requests,
                         pb::AnalyzeEmotionResponse* report) {
  std::unique_ptr<grpc::ClientWriter<pb::AnalyzeEmotionRequest>> writer =
      stub.AnalyzeEmotion(context, report);
  for (const pb::AnalyzeEmotionRequest& r : requests) {
    // A failed write means the server already ended the call (a refusal);
    // Finish says why.
    if (!writer->Write(r)) break;
  }
  writer->WritesDone();
  return writer->Finish();
}

grpc::Status CallStylize(pb::StylizerService::Stub& stub, grpc::ClientContext* context,
                         const std::vector<pb::StylizeRequest>& requests,
                         const std::function<void(const pb::Progress&)>& on_progress,
                         StylizeOutcome* outcome) {
  auto stream = stub.Stylize(context);
  for (const pb::StylizeRequest& r : requests) {
    if (!stream->Write(r)) break;
  }
  stream->WritesDone();

  server::ClipReceiver receiver(OutputLimits());
  bool have_summary = false;
  grpc::Status bad;
  pb::StylizeResponse response;
  while (bad.ok() && stream->Read(&response)) {
    Status accepted;
    switch (response.kind_case()) {
      case pb::StylizeResponse::kProgress:
        if (receiver.has_header()) bad = BadReply("progress after the output header");
        ++outcome->progress_messages;
        if (on_progress) on_progress(response.progress());
        break;
      case pb::StylizeResponse::kOutputHeader:
        accepted = receiver.AcceptHeader(response.output_header().clip(), "output_header.clip");
        break;
      case pb::StylizeResponse::kFrames:
        accepted = receiver.AcceptBatch(response.frames());
        ++outcome->output_batches;
        break;
      case pb::StylizeResponse::kSummary:
        if (have_summary) bad = BadReply("a second summary");
        have_summary = true;
        outcome->summary = response.summary();
        break;
      default: bad = BadReply("an empty StylizeResponse");
    }
    if (!accepted.ok()) bad = BadReply(accepted);
    if (have_summary && response.kind_case() != pb::StylizeResponse::kSummary) {
      bad = BadReply("messages after the summary");
    }
    if (!bad.ok()) context->TryCancel();
  }
  const grpc::Status finished = stream->Finish();
  if (!bad.ok()) return bad;  // ours, not the CANCELLED our TryCancel caused
  if (!finished.ok()) return finished;
  if (!have_summary) return BadReply("the stream ended without a StylizeSummary");
  Result<server::ReceivedClip> clip = receiver.Finish();
  if (!clip.ok()) return BadReply(clip.status());
  outcome->output.emplace(std::move(clip->raw));
  return grpc::Status::OK;
}

grpc::Status CallGetModelInfo(pb::StylizerService::Stub& stub, grpc::ClientContext* context,
                              pb::GetModelInfoResponse* info) {
  return stub.GetModelInfo(context, pb::GetModelInfoRequest(), info);
}

grpc::Status CallHealthCheck(const std::shared_ptr<grpc::Channel>& channel,
                             grpc::ClientContext* context, const std::string& service,
                             bool* serving, std::string* status_name) {
  // HealthCheckRequest { string service = 1; }: tag 0x0a, length, bytes.
  std::string request_bytes;
  if (!service.empty()) {
    google::protobuf::io::StringOutputStream raw(&request_bytes);
    google::protobuf::io::CodedOutputStream out(&raw);
    out.WriteTag(0x0a);
    out.WriteVarint32(static_cast<uint32_t>(service.size()));
    out.WriteString(service);
  }
  grpc::Slice slice(request_bytes);
  grpc::ByteBuffer request(&slice, 1), response;
  grpc::GenericStub stub(channel);
  grpc::CompletionQueue cq;
  auto call = stub.PrepareUnaryCall(context, "/grpc.health.v1.Health/Check", request, &cq);
  call->StartCall();
  grpc::Status status;
  call->Finish(&response, &status, reinterpret_cast<void*>(1));
  void* tag = nullptr;
  bool ok = false;
  cq.Next(&tag, &ok);
  cq.Shutdown();
  while (cq.Next(&tag, &ok)) {
  }
  if (!status.ok()) return status;

  // HealthCheckResponse { ServingStatus status = 1; }.
  std::vector<grpc::Slice> slices;
  std::string bytes;
  if (response.Dump(&slices).ok()) {
    for (const grpc::Slice& s : slices)
      bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  }
  google::protobuf::io::CodedInputStream in(reinterpret_cast<const uint8_t*>(bytes.data()),
                                            static_cast<int>(bytes.size()));
  uint32_t value = 0;  // UNKNOWN when absent (proto3 default)
  for (uint32_t t = in.ReadTag(); t != 0; t = in.ReadTag()) {
    if (t == 0x08) {
      if (!in.ReadVarint32(&value)) return BadReply("a truncated HealthCheckResponse");
    } else if (!google::protobuf::internal::WireFormatLite::SkipField(&in, t)) {
      return BadReply("an unreadable HealthCheckResponse");
    }
  }
  static const char* const kNames[] = {"UNKNOWN", "SERVING", "NOT_SERVING", "SERVICE_UNKNOWN"};
  *status_name = value < 4 ? kNames[value] : "UNKNOWN(" + std::to_string(value) + ")";
  *serving = value == 1;
  return grpc::Status::OK;
}

}  // namespace circumplex::cli
