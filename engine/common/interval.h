// A closed interval [min, max]: the one type for every range an option may
// take (the engine's limits, e.g. stylize.h) and for option values that are
// ranges themselves (a rule coefficient's bounds).
#ifndef CIRCUMPLEX_ENGINE_COMMON_INTERVAL_H_
#define CIRCUMPLEX_ENGINE_COMMON_INTERVAL_H_

#include <string_view>

#include "engine/common/status.h"

namespace circumplex {

template <typename T>
struct Interval {
  T min{};
  T max{};

  // min <= v <= max; false for NaN.
  constexpr bool Contains(T v) const { return v >= min && v <= max; }
  friend constexpr bool operator==(const Interval& a, const Interval& b) {
    return a.min == b.min && a.max == b.max;
  }
};

// OK when `range` contains v; else INVALID_ARGUMENT
// "<name> must be in [min, max], got v" (numbers as MessageNumber prints them).
Status CheckIn(std::string_view name, double v, const Interval<double>& range);
Status CheckIn(std::string_view name, int v, const Interval<int>& range);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_COMMON_INTERVAL_H_
