// The ranges of the stylize options and the rules' default coefficient
// bounds, as constants only: the CLIs quote them in their help texts
// without pulling in the solver's headers.
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_OPTION_LIMITS_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_OPTION_LIMITS_H_

#include "engine/common/interval.h"

namespace circumplex {

// The limits of StylizeOptions (stylize.h), each defined here once and
// checked once, in StylizeOptions::Validate. The server narrows some by
// policy and names the proto field (wire/clip_codec.cc); the CLIs name their
// flags (StylizeOptions::Validate's `name`).
inline constexpr Interval<double> kStrengthLimits{0.0, 2.0};
inline constexpr Interval<int> kKeyframeStrideLimits{1, 1000};
// A spatial rule's bounds lie in this and hold 1 (min <= 1 <= max).
inline constexpr Interval<double> kRuleCoefficientLimits{0.1, 10.0};
// The tempo's bounds lie in this and hold 1: the output lasts 1 / c4 of the
// input, so the floor also bounds how many frames an edit can add.
inline constexpr Interval<double> kTempoLimits{0.25, 4.0};
inline constexpr Interval<int> kSolverIterationsLimits{1, 1000};
inline constexpr Interval<double> kCoefficientSmoothingLimits{0.0, 100.0};
inline constexpr Interval<int> kMaxPassesLimits{1, 10};
inline constexpr Interval<double> kPassToleranceLimits{0.0, 2.0};
// Excluding 0: (0, 180].
inline constexpr Interval<double> kMaxNewStepDegLimits{0.0, 180.0};

// The default bounds of each rule's coefficients (c = 1 is the identity);
// StylizeOptions starts from them too (rules.h, RuleBounds).
inline constexpr Interval<double> kDefaultPelvisRange{0.7, 1.5};  // g1
inline constexpr Interval<double> kDefaultTorsoRange{0.7, 1.5};   // g2
inline constexpr Interval<double> kDefaultHandRange{0.5, 1.5};    // g3, each of the 8
inline constexpr Interval<double> kDefaultTempoRange{0.6, 1.6};   // g4

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_OPTION_LIMITS_H_
