// StylizeReactor: one Stylize call (bidirectional streaming).
//
// Three phases, each with one owner of the call's state:
//   1. upload: gRPC's read callbacks check and append frames, as in
//      AnalyzeReactor; the half-close posts the job to the WorkPool;
//   2. work: the engine runs on a worker; its progress callback leaves the
//      latest Progress in a mailbox and starts a write when none is in
//      flight (one write in flight, always; older progress is overwritten,
//      which is the backpressure: a slow client sees fewer updates, the
//      engine never waits);
//   3. output: the finished job hands its result over and the write chain
//      (OnWriteDone -> next message) sends the OutputHeader, the frame
//      batches (built one at a time from the output's channel values, so
//      the output is never held twice) and the summary, then Finish.
// The mutex guards only the hand-over flags and the mailbox; it is never
// held while calling StartWrite or Finish. Finish waits for both the job
// and the write in flight, so neither the worker nor a callback can touch
// the reactor after OnDone deletes it. Cancellation (OnCancel, or a failed
// write) sets the engine's cancel flag; the engine stops within
// milliseconds and the job frees its worker.
//
// The upload has an idle limit (idle_watchdog.h): the read callbacks hold
// mu_ while they decide, and the watchdog's OnIdle ends the call only if it
// is still uploading and not yet finished, so no read starts after it.
#ifndef CIRCUMPLEX_SERVER_STYLIZE_REACTOR_H_
#define CIRCUMPLEX_SERVER_STYLIZE_REACTOR_H_

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <grpcpp/grpcpp.h>

#include "circumplex/v1/stylizer.grpc.pb.h"
#include "engine/synthesis/stylize.h"
#include "server/call_env.h"
#include "server/request_log.h"
#include "server/request_stream.h"
#include "wire/clip_codec.h"

namespace circumplex::server {

class StylizeReactor final
    : public grpc::ServerBidiReactor<pb::StylizeRequest, pb::StylizeResponse> {
 public:
  StylizeReactor(grpc::CallbackServerContext* context, CallEnv env);

  void OnReadDone(bool ok) override;
  void OnWriteDone(bool ok) override;
  void OnCancel() override;
  void OnDone() override;

  // Least time between two progress messages (a stage change or the end of
  // the work always goes out).
  static constexpr std::chrono::milliseconds kProgressInterval{100};

 private:
  enum class OutputPhase { kHeader, kFrames, kSummary, kDone };

  enum class Action { kNone, kWrite, kFinish };

  Status HandleMessage();
  void OnIdle();  // on the watchdog's thread
  void StartJob();
  void RunJob();       // on a worker
  Status RunEngine();  // on a worker: fills output_raw_, output_text_, summary_
  void OnProgress(StylizeStage stage, double fraction);  // on the worker
  // With mu_ held, after a state change: what to do next (a write when none
  // is in flight, or Finish once the job and the writes are over), claiming
  // it (write_in_flight_ or finish_called_). The caller performs it with
  // Perform after unlocking; kNone means the call is someone else's now.
  Action DecideLocked();
  void Perform(Action action);
  // Fills write_ with the next output message and advances the phase.
  void NextOutput();
  void FinishWith(const Status& status);
  void FinishNow(const Status& status);  // before the job was posted only

  grpc::CallbackServerContext* const context_;
  const CallEnv env_;
  const std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point posted_;
  std::chrono::steady_clock::time_point deadline_;
  std::atomic<bool> cancel_{false};  // the engine's flag

  // Upload phase (read callbacks only). The slot is claimed by the header
  // and declared before the clip's buffers, so they are freed before it.
  Admission admission_;  // the worker place and the bytes of the budget
  std::string client_;   // ClientKey of the peer
  pb::StylizeRequest request_;
  StylizeUpload upload_;  // the stream's checks (request_stream.h)
  StylizeRequestOptions options_;

  // Job phase (the worker only), then output phase (the write owner only).
  std::optional<ReceivedClip> input_;  // freed when the engine is done
  std::string clip_id_;
  std::optional<RawBvh> output_raw_;
  std::string output_text_;  // FormatBvh(output_raw_) when asked for text
  pb::StylizeSummary summary_;
  int frames_per_batch_ = 1;
  int next_frame_ = 0;
  OutputPhase phase_ = OutputPhase::kHeader;
  double queue_s_ = 0;
  StylizeStage last_stage_ = StylizeStage::kAnalysis;
  std::chrono::steady_clock::time_point last_progress_;
  bool sent_progress_ = false;

  // Hand-over state.
  std::mutex mu_;
  bool write_in_flight_ = false;         // guarded by mu_; its holder owns write_
  bool job_pending_ = false;             // guarded by mu_: posted and not finished
  bool result_ready_ = false;            // guarded by mu_
  bool write_failed_ = false;            // guarded by mu_
  bool finish_called_ = false;           // guarded by mu_
  bool uploading_ = true;                // guarded by mu_: until the half-close
  Status final_status_;                  // guarded by mu_: the job's outcome
  Status finish_status_;                 // guarded by mu_: what Finish will send
  std::optional<pb::Progress> mailbox_;  // guarded by mu_
  pb::StylizeResponse write_;            // owned by the write_in_flight_ claimant

  RequestRecord record_;
  std::shared_ptr<IdleWatch> watch_;
};

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_SERVER_STYLIZE_REACTOR_H_
