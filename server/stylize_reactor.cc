#include "server/stylize_reactor.h"

#include <algorithm>
#include <utility>

#include "engine/motion/bvh.h"
#include "server/request_id.h"
#include "server/status.h"

namespace circumplex::server {

StylizeReactor::StylizeReactor(grpc::CallbackServerContext* context, CallEnv env)
    : context_(context),
      env_(std::move(env)),
      start_(std::chrono::steady_clock::now()),
      upload_(env_.options->limits) {
  record_.id = RequestIdFor(context_->client_metadata());
  record_.peer = context_->peer();
  client_ = ClientKey(record_.peer);
  record_.method = "Stylize";
  if (env_.model == nullptr) {
    FinishNow(ModelLoadingError());
    return;
  }
  if (env_.watchdog != nullptr) watch_ = env_.watchdog->Watch([this] { OnIdle(); });
  std::lock_guard<std::mutex> lock(mu_);
  StartRead(&request_);
}

void StylizeReactor::OnIdle() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!uploading_ || finish_called_) return;
    uploading_ = false;
    finish_called_ = true;
  }
  // The pending read completes with ok == false and finds finish_called_.
  FinishWith(
      StreamIdleError(env_.options->stream_idle_timeout_ms, upload_.receiver().frames_received()));
}

Status StylizeReactor::HandleMessage() {
  return AcceptUploadMessage(request_, env_, CallKind::kStylize, client_, &upload_, &record_,
                             &admission_);
}

void StylizeReactor::OnReadDone(bool ok) {
  if (watch_ != nullptr) watch_->Touch();
  std::unique_lock<std::mutex> lock(mu_);
  if (finish_called_) return;  // the idle limit already ended the call
  if (!ok) {
    uploading_ = false;
    lock.unlock();
    if (cancel_ || context_->IsCancelled()) {
      FinishNow(CancelledError("cancelled by the client"));
      return;
    }
    StartJob();
    return;
  }
  const Status status = HandleMessage();
  if (!status.ok()) {
    uploading_ = false;
    lock.unlock();
    FinishNow(status);
    return;
  }
  // Under mu_, so OnIdle cannot finish the call between the check above and
  // this read; gRPC never runs OnReadDone inline from StartRead.
  StartRead(&request_);
}

void StylizeReactor::StartJob() {
  Result<ReceivedClip> clip = upload_.Finish();
  if (!clip.ok()) {
    FinishNow(clip.status());
    return;
  }
  record_.frames_in = clip->raw.num_frames;
  options_ = upload_.options();
  clip_id_ = clip->clip_id;
  input_.emplace(std::move(clip).value());
  deadline_ = EngineDeadline(*context_, env_.options->default_deadline_ms);
  posted_ = std::chrono::steady_clock::now();
  {
    std::lock_guard<std::mutex> lock(mu_);
    job_pending_ = true;
  }
  env_.pool->Post(std::move(admission_.slot), [this] { RunJob(); });
}

void StylizeReactor::RunJob() {
  queue_s_ = MillisecondsSince(posted_) / 1000.0;
  record_.queue_ms = queue_s_ * 1000.0;
  record_.stages.emplace_back("queue", queue_s_);
  const Status status = RunEngine();
  input_.reset();  // free the input clip before the slot
  Action action;
  {
    std::lock_guard<std::mutex> lock(mu_);
    job_pending_ = false;
    result_ready_ = true;
    final_status_ = status;
    action = DecideLocked();
  }
  Perform(action);
}

Status StylizeReactor::RunEngine() {
  if (cancel_) return CancelledError("cancelled by the client before the work started");
  if (std::chrono::steady_clock::now() >= deadline_) {
    return DeadlineExceededError("the deadline passed while the call waited for a worker");
  }
  StylizeControl control;
  control.stop = {&cancel_, deadline_};
  control.progress = [this](StylizeStage stage, double fraction) { OnProgress(stage, fraction); };
  Result<StylizeResult> result =
      Stylize(*env_.model->model, input_->clip, options_.engine, control);
  if (!result.ok()) {
    return ClientStatusForEngineError(result.status(), cancel_,
                                      std::chrono::steady_clock::now() >= deadline_);
  }
  // On the input's Euler branch, so unchanged joints keep their values (and
  // a partial edit's unedited ones are the input's, bit for bit).
  CIRCUMPLEX_ASSIGN_OR_RETURN(RawBvh output,
                              EditedRawBvh(result->clip, input_->raw, options_.engine.region));
  output_raw_.emplace(std::move(output));
  if (options_.return_bvh_text) {
    output_text_ = FormatBvh(*output_raw_);
    const size_t limit = env_.options->max_message_bytes;
    if (output_text_.size() + 4096 > limit) {
      return OutOfRangeError("the edited clip's BVH text is " +
                             std::to_string(output_text_.size()) +
                             " bytes, too large for one message (limit " + std::to_string(limit) +
                             " bytes); ask for frame batches (return_bvh_text false)")
          .WithReason(ErrorReason::kBvhTextTooLarge)
          .WithField("header.return_bvh_text");
    }
  }
  frames_per_batch_ =
      OutputFramesPerBatch(output_raw_->skeleton.num_channels(), options_.output_frames_per_batch,
                           env_.options->max_message_bytes);
  SummaryToProto(*result, clip_id_, options_.target_word, queue_s_, options_.engine.curve,
                 env_.model->model->feature_names, &summary_);
  const StylizeTimings& t = result->timings;
  record_.stages.insert(record_.stages.end(), {{"analysis", t.analysis_s},
                                               {"rules", t.rules_s},
                                               {"ik", t.ik_s},
                                               {"interpolation", t.interpolation_s},
                                               {"validation", t.validation_s}});
  record_.frames_out = output_raw_->num_frames;
  return Status::Ok();
}

void StylizeReactor::OnProgress(StylizeStage stage, double fraction) {
  const auto now = std::chrono::steady_clock::now();
  const bool stage_changed = !sent_progress_ || stage != last_stage_;
  if (!stage_changed && fraction < 1.0 && now - last_progress_ < kProgressInterval) return;
  sent_progress_ = true;
  last_stage_ = stage;
  last_progress_ = now;
  pb::Progress progress;
  progress.set_stage(StageToProto(stage));
  progress.set_fraction(std::clamp(fraction, 0.0, 1.0));
  Action action;
  {
    std::lock_guard<std::mutex> lock(mu_);
    mailbox_ = progress;
    action = DecideLocked();
  }
  Perform(action);
}

StylizeReactor::Action StylizeReactor::DecideLocked() {
  if (finish_called_ || write_in_flight_) return Action::kNone;
  if (job_pending_) {
    // While the engine works only progress goes out; Finish waits for the
    // job, whose callbacks still reach this reactor.
    if (write_failed_ || !mailbox_) return Action::kNone;
    write_.Clear();
    *write_.mutable_progress() = *mailbox_;
    mailbox_.reset();
    write_in_flight_ = true;
    return Action::kWrite;
  }
  if (!result_ready_) return Action::kNone;  // still uploading
  mailbox_.reset();                          // the result supersedes any progress not yet sent
  if (write_failed_) {
    finish_status_ = CancelledError("the client stopped receiving");
  } else if (!final_status_.ok()) {
    finish_status_ = final_status_;
  } else if (phase_ != OutputPhase::kDone) {
    write_in_flight_ = true;
    write_.Clear();  // NextOutput fills it outside the lock
    return Action::kWrite;
  } else {
    finish_status_ = Status::Ok();
  }
  finish_called_ = true;
  return Action::kFinish;
}

void StylizeReactor::Perform(Action action) {
  switch (action) {
    case Action::kNone: return;
    case Action::kWrite:
      if (!write_.has_progress()) NextOutput();
      StartWrite(&write_);
      return;
    case Action::kFinish: {
      Status status;
      {
        std::lock_guard<std::mutex> lock(mu_);
        status = finish_status_;
      }
      FinishWith(status);
      return;
    }
  }
}

void StylizeReactor::NextOutput() {
  write_.Clear();
  switch (phase_) {
    case OutputPhase::kHeader:
      OutputHeaderToProto(*output_raw_, clip_id_,
                          options_.return_bvh_text ? &output_text_ : nullptr,
                          write_.mutable_output_header());
      phase_ = options_.return_bvh_text || output_raw_->num_frames == 0 ? OutputPhase::kSummary
                                                                        : OutputPhase::kFrames;
      return;
    case OutputPhase::kFrames: {
      const int count = std::min(frames_per_batch_, output_raw_->num_frames - next_frame_);
      FramesToProto(*output_raw_, next_frame_, count, write_.mutable_frames());
      next_frame_ += count;
      if (next_frame_ >= output_raw_->num_frames) phase_ = OutputPhase::kSummary;
      return;
    }
    case OutputPhase::kSummary:
      *write_.mutable_summary() = summary_;
      phase_ = OutputPhase::kDone;
      output_raw_.reset();
      return;
    case OutputPhase::kDone: return;
  }
}

void StylizeReactor::OnWriteDone(bool ok) {
  if (!ok) cancel_ = true;  // the client is gone: stop the engine too
  Action action;
  {
    std::lock_guard<std::mutex> lock(mu_);
    write_in_flight_ = false;
    if (!ok) write_failed_ = true;
    action = DecideLocked();
  }
  Perform(action);
}

void StylizeReactor::FinishWith(const Status& status) {
  const grpc::Status grpc_status = ToGrpcStatus(status);
  record_.code = grpc_status.error_code();
  record_.message = grpc_status.error_message();
  if (!status.ok()) record_.reason = ErrorReasonName(ReasonFor(status));
  AddRequestIdTrailers(context_, record_.id);
  Finish(grpc_status);
}

void StylizeReactor::FinishNow(const Status& status) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (finish_called_) return;
    finish_called_ = true;
  }
  FinishWith(status);
}

void StylizeReactor::OnCancel() { cancel_ = true; }

void StylizeReactor::OnDone() {
  if (watch_ != nullptr) watch_->Stop();  // after this the watchdog never calls OnIdle
  record_.duration_ms = MillisecondsSince(start_);
  ReportCall(env_, record_);
  delete this;
}

}  // namespace circumplex::server
