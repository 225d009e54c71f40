#include "engine/synthesis/stop_callback.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>

namespace circumplex {
namespace {

using Clock = std::chrono::steady_clock;

TEST(StopCallback, ContinuesWhileNotStopped) {
  std::atomic<bool> cancel{false};
  const StopToken token{&cancel, Clock::now() + std::chrono::hours(1)};
  StopCallback callback(token, "solve");
  EXPECT_EQ(callback(ceres::IterationSummary()), ceres::SOLVER_CONTINUE);
  EXPECT_TRUE(callback.stop().ok());
}

TEST(StopCallback, AbortsOnceCancelled) {
  std::atomic<bool> cancel{false};
  const StopToken token{&cancel, std::nullopt};
  StopCallback callback(token, "solve");
  EXPECT_EQ(callback(ceres::IterationSummary()), ceres::SOLVER_CONTINUE);
  cancel = true;
  EXPECT_EQ(callback(ceres::IterationSummary()), ceres::SOLVER_ABORT);
  EXPECT_EQ(callback.stop().code(), StatusCode::kCancelled);
  EXPECT_EQ(callback.stop().message(), "solve cancelled");
}

TEST(StopCallback, AbortsAfterTheDeadline) {
  const StopToken token{nullptr, Clock::now() - std::chrono::milliseconds(1)};
  StopCallback callback(token, "solve");
  EXPECT_EQ(callback(ceres::IterationSummary()), ceres::SOLVER_ABORT);
  EXPECT_EQ(callback.stop().code(), StatusCode::kDeadlineExceeded);
  EXPECT_EQ(callback.stop().message(), "solve deadline passed");
}

}  // namespace
}  // namespace circumplex
