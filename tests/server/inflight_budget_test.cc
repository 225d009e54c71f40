#include "server/inflight_budget.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

namespace circumplex::server {
namespace {

constexpr int64_t kMiB = int64_t{1} << 20;

InflightBudget::Options Budget(int64_t bytes, double share = 1.0, int calls = 8) {
  InflightBudget::Options o;
  o.max_bytes = bytes;
  o.max_client_share = share;
  o.max_calls = calls;
  return o;
}

TEST(InflightBudget, LeasesAddUpAndGiveBackWhenDestroyed) {
  InflightBudget budget(Budget(100 * kMiB));
  {
    auto a = budget.TryAcquire("ipv4:10.0.0.1", 60 * kMiB);
    ASSERT_TRUE(a.ok()) << a.status().ToString();
    EXPECT_EQ(budget.in_flight_bytes(), 60 * kMiB);
    InflightBudget::Refusal why;
    auto b = budget.TryAcquire("ipv4:10.0.0.2", 50 * kMiB, &why);
    ASSERT_FALSE(b.ok());
    EXPECT_EQ(why, InflightBudget::Refusal::kBudgetFull);
    EXPECT_EQ(b.status().code(), StatusCode::kResourceExhausted);
    EXPECT_EQ(b.status().reason(), ErrorReason::kMemoryBudgetFull);
    EXPECT_NE(b.status().message().find("in-flight budget is full: this clip needs 50.0 MiB, "
                                        "60.0 MiB of 100.0 MiB are in use"),
              std::string::npos)
        << b.status().message();
    auto c = budget.TryAcquire("ipv4:10.0.0.2", 40 * kMiB);
    ASSERT_TRUE(c.ok());
    EXPECT_EQ(budget.in_flight_bytes(), 100 * kMiB);
    EXPECT_EQ(budget.in_flight_calls(), 2);
    // Moving a lease keeps one claim.
    InflightBudget::Lease moved = std::move(a).value();
    EXPECT_EQ(budget.in_flight_bytes(), 100 * kMiB);
  }
  EXPECT_EQ(budget.in_flight_bytes(), 0);
  EXPECT_EQ(budget.in_flight_calls(), 0);
  EXPECT_EQ(budget.refusals(InflightBudget::Refusal::kBudgetFull), 1u);
}

TEST(InflightBudget, AClipLargerThanTheBudgetIsRefusedAsNeverFitting) {
  InflightBudget budget(Budget(10 * kMiB));
  InflightBudget::Refusal why;
  auto r = budget.TryAcquire("c", 11 * kMiB, &why);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(why, InflightBudget::Refusal::kNeverFits);
  // Permanent, unlike a full budget: the same clip never fits.
  EXPECT_EQ(r.status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(r.status().reason(), ErrorReason::kClipTooLarge);
  EXPECT_NE(r.status().message().find("send a shorter clip"), std::string::npos);
  EXPECT_EQ(budget.in_flight_bytes(), 0);
}

TEST(InflightBudget, OneClientCannotHoldMoreThanItsShare) {
  // Half of 100 MiB and of 8 places: 50 MiB and 4 calls per client.
  InflightBudget budget(Budget(100 * kMiB, 0.5, 8));
  EXPECT_EQ(budget.client_max_bytes(), 50 * kMiB);
  EXPECT_EQ(budget.client_max_calls(), 4);
  std::vector<InflightBudget::Lease> held;
  for (int i = 0; i < 4; ++i) {
    auto l = budget.TryAcquire("greedy", kMiB);
    ASSERT_TRUE(l.ok()) << i;
    held.push_back(std::move(l).value());
  }
  InflightBudget::Refusal why;
  auto fifth = budget.TryAcquire("greedy", kMiB, &why);
  ASSERT_FALSE(fifth.ok());
  EXPECT_EQ(why, InflightBudget::Refusal::kClientShare);
  EXPECT_EQ(fifth.status().reason(), ErrorReason::kClientShareFull);
  EXPECT_NE(fifth.status().message().find("already holds 4 call(s)"), std::string::npos)
      << fifth.status().message();
  // Bytes too: 47 MiB more would pass the client's 50.
  held.pop_back();
  auto big = budget.TryAcquire("greedy", 48 * kMiB, &why);
  EXPECT_FALSE(big.ok());
  EXPECT_EQ(why, InflightBudget::Refusal::kClientShare);
  // Another client still gets through.
  auto other = budget.TryAcquire("polite", 40 * kMiB);
  EXPECT_TRUE(other.ok()) << other.status().ToString();
  held.clear();
  auto again = budget.TryAcquire("greedy", 4 * kMiB);
  EXPECT_TRUE(again.ok());
}

// With the whole share, only the budget counts: a client whose previous
// call still holds its lease while the reply streams out is not refused
// for its number of calls (the pool limits the places).
TEST(InflightBudget, TheWholeShareCountsNoCallsPerClient) {
  InflightBudget budget(Budget(100 * kMiB, 1.0, 1));
  auto finishing = budget.TryAcquire("one", kMiB);
  ASSERT_TRUE(finishing.ok());
  auto next = budget.TryAcquire("one", kMiB);
  EXPECT_TRUE(next.ok()) << next.status().ToString();
}

TEST(InflightBudget, ChargesEstimateResidentMemory) {
  EXPECT_EQ(ChargedBytes(CallKind::kAnalyze, 0), kBytesPerCall);
  EXPECT_EQ(ChargedBytes(CallKind::kAnalyze, 1000), kBytesPerCall + 1000 * kAnalyzeBytesPerValue);
  EXPECT_EQ(ChargedBytes(CallKind::kStylize, 1000), kBytesPerCall + 1000 * kStylizeBytesPerValue);
  EXPECT_GT(kStylizeBytesPerValue, kAnalyzeBytesPerValue);
}

TEST(InflightBudget, ClientKeyDropsThePort) {
  EXPECT_EQ(ClientKey("ipv4:127.0.0.1:54321"), "ipv4:127.0.0.1");
  EXPECT_EQ(ClientKey("ipv6:[::1]:54321"), "ipv6:[::1]");
  EXPECT_EQ(ClientKey("unix:/tmp/sock"), "unix:/tmp/sock");
  EXPECT_EQ(ClientKey(""), "");
}

TEST(InflightBudget, DefaultComesFromMemoryAndSaysFromWhere) {
  std::string source;
  const int64_t bytes = DefaultInflightBudget(&source);
  EXPECT_GE(bytes, 64 * kMiB);
  EXPECT_NE(source.find("half the"), std::string::npos) << source;
}

}  // namespace
}  // namespace circumplex::server
