#include "engine/common/stop_token.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>

namespace circumplex {
namespace {

using Clock = std::chrono::steady_clock;

TEST(StopToken, EmptyTokenNeverStops) {
  const StopToken token;
  EXPECT_FALSE(token.cancelled());
  EXPECT_FALSE(token.deadline_passed());
  EXPECT_TRUE(token.Check("work").ok());
}

TEST(StopToken, UnsetFlagDoesNotStop) {
  std::atomic<bool> cancel{false};
  const StopToken token{&cancel, std::nullopt};
  EXPECT_TRUE(token.Check("work").ok());
}

TEST(StopToken, SetFlagCancels) {
  std::atomic<bool> cancel{false};
  const StopToken token{&cancel, std::nullopt};
  cancel = true;  // seen through the pointer, after the token was made
  EXPECT_TRUE(token.cancelled());
  const Status s = token.Check("IK solve");
  EXPECT_EQ(s.code(), StatusCode::kCancelled);
  EXPECT_EQ(s.message(), "IK solve cancelled");
}

TEST(StopToken, PastDeadlineExceeds) {
  const StopToken token{nullptr, Clock::now() - std::chrono::milliseconds(1)};
  EXPECT_TRUE(token.deadline_passed());
  const Status s = token.Check("stylize");
  EXPECT_EQ(s.code(), StatusCode::kDeadlineExceeded);
  EXPECT_EQ(s.message(), "stylize deadline passed");
}

TEST(StopToken, FutureDeadlineDoesNotStop) {
  const StopToken token{nullptr, Clock::now() + std::chrono::hours(1)};
  EXPECT_FALSE(token.deadline_passed());
  EXPECT_TRUE(token.Check("work").ok());
}

TEST(StopToken, CancelWinsOverAPassedDeadline) {
  std::atomic<bool> cancel{true};
  const StopToken token{&cancel, Clock::now() - std::chrono::milliseconds(1)};
  EXPECT_EQ(token.Check("work").code(), StatusCode::kCancelled);
}

}  // namespace
}  // namespace circumplex
