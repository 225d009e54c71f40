#include "server/analyze_reactor.h"

#include <utility>
#include <vector>

#include "server/request_id.h"
#include "server/status.h"

namespace circumplex::server {

AnalyzeReactor::AnalyzeReactor(grpc::CallbackServerContext* context,
                               pb::AnalyzeEmotionResponse* reply, CallEnv env)
    : context_(context),
      reply_(reply),
      env_(std::move(env)),
      start_(std::chrono::steady_clock::now()),
      upload_(env_.options->limits) {
  record_.id = RequestIdFor(context_->client_metadata());
  record_.peer = context_->peer();
  client_ = ClientKey(record_.peer);
  record_.method = "AnalyzeEmotion";
  if (env_.model == nullptr) {
    FinishWith(ModelLoadingError());
    return;
  }
  if (env_.watchdog != nullptr) watch_ = env_.watchdog->Watch([this] { OnIdle(); });
  std::lock_guard<std::mutex> lock(mu_);
  StartRead(&request_);
}

void AnalyzeReactor::OnIdle() {
  std::lock_guard<std::mutex> lock(mu_);
  if (!uploading_ || finished_) return;
  uploading_ = false;
  // gRPC runs neither OnReadDone nor OnDone inside Finish, so holding mu_
  // here is safe; the pending read then completes with ok == false.
  FinishWith(
      StreamIdleError(env_.options->stream_idle_timeout_ms, upload_.receiver().frames_received()));
}

Status AnalyzeReactor::HandleMessage() {
  return AcceptUploadMessage(request_, env_, CallKind::kAnalyze, client_, &upload_, &record_,
                             &admission_);
}

void AnalyzeReactor::OnReadDone(bool ok) {
  if (watch_ != nullptr) watch_->Touch();
  // Held across StartRead and Post: gRPC never runs a reaction inline, and
  // the job does not take mu_.
  std::lock_guard<std::mutex> lock(mu_);
  if (!uploading_ || finished_) return;  // the idle limit already ended the call
  if (!ok) {
    uploading_ = false;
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
    uploading_ = false;
    FinishWith(status);
    return;
  }
  StartRead(&request_);
}

void AnalyzeReactor::StartJob() {
  Result<ReceivedClip> clip = upload_.Finish();
  if (!clip.ok()) {
    FinishWith(clip.status());
    return;
  }
  record_.frames_in = clip->raw.num_frames;
  // Analysis reads the clip only: the values as sent go before the engine
  // runs, lowering the call's peak by 8 bytes per value.
  std::vector<double>().swap(clip->raw.values);
  options_ = upload_.options();
  clip_.emplace(std::move(clip).value());
  posted_ = std::chrono::steady_clock::now();
  env_.pool->Post(std::move(admission_.slot), [this] { RunJob(); });
}

void AnalyzeReactor::RunJob() {
  record_.queue_ms = MillisecondsSince(posted_);
  record_.stages.emplace_back("queue", record_.queue_ms / 1000.0);
  const auto engine_start = std::chrono::steady_clock::now();
  const auto deadline = EngineDeadline(*context_, env_.options->default_deadline_ms);
  Status status;
  if (cancelled_) {
    status = CancelledError("cancelled by the client");
  } else if (std::chrono::steady_clock::now() >= deadline) {
    status = DeadlineExceededError("the deadline passed while the call waited for a worker");
  } else {
    Result<AnalysisReport> report = AnalyzeClip(*env_.model->model, clip_->clip, options_);
    record_.stages.emplace_back("analysis", MillisecondsSince(engine_start) / 1000.0);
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
  if (!status.ok()) record_.reason = ErrorReasonName(ReasonFor(status));
  AddRequestIdTrailers(context_, record_.id);
  Finish(grpc_status);
}

void AnalyzeReactor::OnCancel() { cancelled_ = true; }

void AnalyzeReactor::OnDone() {
  if (watch_ != nullptr) watch_->Stop();  // after this the watchdog never calls OnIdle
  record_.duration_ms = MillisecondsSince(start_);
  ReportCall(env_, record_);
  delete this;
}

}  // namespace circumplex::server
