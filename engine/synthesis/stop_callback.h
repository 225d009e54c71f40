// Ends a Ceres solve at the next iteration once a StopToken says stop.
// Ceres runs iteration callbacks after the initial evaluation and after
// every iteration, so a stopped solve ends within one iteration. Lives here
// rather than beside StopToken because engine/common does not depend on
// Ceres.
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_STOP_CALLBACK_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_STOP_CALLBACK_H_

#include <ceres/iteration_callback.h>

#include <string>
#include <utility>

#include "engine/common/status.h"
#include "engine/common/stop_token.h"

namespace circumplex {

class StopCallback final : public ceres::IterationCallback {
 public:
  // `token` must outlive the callback; `what` names the work in the status
  // (StopToken::Check).
  StopCallback(const StopToken& token, std::string what) : token_(token), what_(std::move(what)) {}

  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    stop_ = token_.Check(what_);
    return stop_.ok() ? ceres::SOLVER_CONTINUE : ceres::SOLVER_ABORT;
  }

  // The token's status at the last call: OK until the callback aborted.
  const Status& stop() const { return stop_; }

 private:
  const StopToken& token_;
  std::string what_;
  Status stop_;
};

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_STOP_CALLBACK_H_
