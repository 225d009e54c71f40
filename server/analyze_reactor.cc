#include "server/analyze_reactor.h"

#include <utility>

#include "server/status.h"

namespace circumplex::server {

AnalyzeReactor::AnalyzeReactor(grpc::CallbackServerContext* context, pb::EmotionReport* reply,
                               CallEnv env)
    : context_(context),
      reply_(reply),
      env_(std::move(env)),
      start_(std::chrono::steady_clock::now()),
      receiver_(env_.options->limits) {
  record_.id = NextRequestId();
  record_.peer = context_->peer();
  record_.method = "AnalyzeEmotion";
  if (env_.model == nullptr) {
    FinishWith(ModelLoadingError());
    return;
  }
  StartRead(&request_);
}

Status AnalyzeReactor::HandleMessage() {
  if (!receiver_.has_header()) {
    if (request_.kind_case() != pb::AnalyzeRequest::kHeader) {
      return InvalidArgumentError(
          request_.kind_case() == pb::AnalyzeRequest::kFrames
              ? "the first message must be the header (AnalyzeRequest.header), got frames"
              : "the first message must be the header (AnalyzeRequest.header), got an empty "
                "message");
    }
    const pb::AnalyzeHeader& header = request_.header();
    CIRCUMPLEX_RETURN_IF_ERROR(receiver_.AcceptHeader(header.clip(), "header.clip"));
    record_.clip_id = receiver_.clip_id();
    // Options need the overrides, which the receiver checked against the
    // skeleton; it hands them over with the clip, so check the rest now.
    CIRCUMPLEX_ASSIGN_OR_RETURN(options_, AnalyzeOptionsFromProto(header, {}));
    // Claim the worker place now, before the clip is uploaded, so a busy
    // server refuses at once and never buffers clips it cannot serve.
    slot_ = env_.pool->TryReserve();
    if (!slot_.valid()) return PoolFullError(*env_.pool);
    return Status::Ok();
  }
  switch (request_.kind_case()) {
    case pb::AnalyzeRequest::kFrames:
      CIRCUMPLEX_RETURN_IF_ERROR(receiver_.AcceptBatch(request_.frames()));
      record_.frames_in = receiver_.frames_received();
      return Status::Ok();
    case pb::AnalyzeRequest::kHeader:
      return InvalidArgumentError("a second header after " +
                                  std::to_string(receiver_.frames_received()) +
                                  " frames; send the header only first");
    default:
      return InvalidArgumentError("a message with neither header nor frames after " +
                                  std::to_string(receiver_.frames_received()) + " frames");
  }
}

void AnalyzeReactor::OnReadDone(bool ok) {
  if (!ok) {
    // Half-close (or a broken call): the clip is complete or never will be.
    if (cancelled_ || context_->IsCancelled()) {
      FinishWith(CancelledError("cancelled by the client"));
      return;
    }
    StartJob();
    return;
  }
  const Status status = HandleMessage();
  if (!status.ok()) {
    FinishWith(status);
    return;
  }
  StartRead(&request_);
}

void AnalyzeReactor::StartJob() {
  Result<ReceivedClip> clip = receiver_.Finish();
  if (!clip.ok()) {
    FinishWith(clip.status());
    return;
  }
  record_.frames_in = clip->raw.num_frames;
  options_.overrides = clip->overrides;
  clip_.emplace(std::move(clip).value());
  posted_ = std::chrono::steady_clock::now();
  env_.pool->Post(std::move(slot_), [this] { RunJob(); });
}

void AnalyzeReactor::RunJob() {
  record_.queue_ms = MillisecondsSince(posted_);
  const auto deadline = EngineDeadline(*context_, env_.options->default_deadline_ms);
  Status status;
  if (cancelled_) {
    status = CancelledError("cancelled by the client");
  } else if (std::chrono::steady_clock::now() >= deadline) {
    status = DeadlineExceededError("the deadline passed while the call waited for a worker");
  } else {
    Result<AnalysisReport> report = AnalyzeClip(*env_.model->model, clip_->clip, options_);
    if (report.ok()) {
      ReportToProto(*report, clip_->clip_id, reply_);
    } else {
      status = ClientStatusForEngineError(report.status(), cancelled_,
                                          std::chrono::steady_clock::now() >= deadline);
    }
  }
  clip_.reset();  // free the clip before the slot
  FinishWith(status);
}

void AnalyzeReactor::FinishWith(const Status& status) {
  if (finished_.exchange(true)) return;
  const grpc::Status grpc_status = ToGrpcStatus(status);
  record_.code = grpc_status.error_code();
  record_.message = grpc_status.error_message();
  context_->AddTrailingMetadata(kRequestIdMetadataKey, record_.id);
  Finish(grpc_status);
}

void AnalyzeReactor::OnCancel() { cancelled_ = true; }

void AnalyzeReactor::OnDone() {
  record_.duration_ms = MillisecondsSince(start_);
  LogRequest(record_);
  delete this;
}

}  // namespace circumplex::server
