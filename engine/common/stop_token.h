// A caller's request to stop long work early: a cancel flag the caller owns
// and may set from another thread, and a deadline. Both are optional; an
// empty token never stops. Work polls Check() between steps (and, for
// Ceres solves, after every iteration: engine/synthesis/stop_callback.h).
#ifndef CIRCUMPLEX_ENGINE_COMMON_STOP_TOKEN_H_
#define CIRCUMPLEX_ENGINE_COMMON_STOP_TOKEN_H_

#include <atomic>
#include <chrono>
#include <optional>
#include <string_view>

#include "engine/common/status.h"

namespace circumplex {

struct StopToken {
  using Clock = std::chrono::steady_clock;

  const std::atomic<bool>* cancel = nullptr;  // not owned, may be null
  std::optional<Clock::time_point> deadline;

  // The flag is set (a relaxed load: the flag orders nothing else).
  bool cancelled() const { return cancel != nullptr && cancel->load(std::memory_order_relaxed); }
  // The deadline is set and now is at or past it.
  bool deadline_passed() const { return deadline && Clock::now() >= *deadline; }

  // OK while neither holds; else CANCELLED "<what> cancelled" or, when only
  // the deadline has passed, DEADLINE_EXCEEDED "<what> deadline passed".
  // `what` names the work for the message ("IK solve", "stylize").
  Status Check(std::string_view what) const;
};

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_COMMON_STOP_TOKEN_H_
