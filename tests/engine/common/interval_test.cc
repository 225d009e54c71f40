#include "engine/common/interval.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace circumplex {
namespace {

TEST(Interval, ContainsItsEndsAndNotNan) {
  constexpr Interval<double> unit{0.0, 1.0};
  EXPECT_TRUE(unit.Contains(0.0));
  EXPECT_TRUE(unit.Contains(1.0));
  EXPECT_FALSE(unit.Contains(1.0 + 1e-12));
  EXPECT_FALSE(unit.Contains(std::nan("")));
  EXPECT_FALSE(unit.Contains(std::numeric_limits<double>::infinity()));
  static_assert(Interval<int>{1, 10}.Contains(10));
  static_assert(!Interval<int>{1, 10}.Contains(0));
}

TEST(Interval, CheckInNamesTheValueAndTheRange) {
  EXPECT_TRUE(CheckIn("x", 0.5, {0.0, 1.0}).ok());
  const Status d = CheckIn("header.strength", 3.0, {0.0, 2.0});
  EXPECT_EQ(d.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(d.message(), "header.strength must be in [0, 2], got 3");
  EXPECT_EQ(CheckIn("f", std::nan(""), {0.25, 1.0}).message(), "f must be in [0.25, 1], got nan");
  EXPECT_EQ(CheckIn("--passes", 0, Interval<int>{1, 10}).message(),
            "--passes must be in [1, 10], got 0");
}

}  // namespace
}  // namespace circumplex
