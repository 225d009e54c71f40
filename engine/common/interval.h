// A closed interval [min, max]: the one type for every range an option may
// take (the engine's limits, e.g. stylize.h) and for option values that are
// ranges themselves (a rule coefficient's bounds).
#ifndef CIRCUMPLEX_ENGINE_COMMON_INTERVAL_H_
#define CIRCUMPLEX_ENGINE_COMMON_INTERVAL_H_

#include <functional>
#include <string>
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

// How a caller names an option in errors: its field ("strength",
// "pelvis_range.min") to what the user wrote ("header.strength" on the wire,
// "--strength" on a CLI). Options' Validate methods take one.
using OptionNamer = std::function<std::string(std::string_view field)>;

// `field` as `namer` names it; without a namer, "<owner>.<field>".
std::string NameOption(const OptionNamer& namer, std::string_view owner, std::string_view field);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_COMMON_INTERVAL_H_
