// The stylize commands' bounds on the rule coefficients, shared by
// circumplex-offline (into StylizeOptions) and circumplex (into the
// request header): "--tempo-range 0.8 1.25" and the like. Only the shape
// (two numbers) is checked here; the engine's StylizeOptions::Validate
// checks the values against its limits (option_limits.h), naming the flag
// offline and the header field through the server. The help texts quote
// those limits and the defaults.
#ifndef CIRCUMPLEX_CLIENT_COMMON_COEFFICIENT_RANGE_FLAGS_H_
#define CIRCUMPLEX_CLIENT_COMMON_COEFFICIENT_RANGE_FLAGS_H_

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "engine/common/interval.h"
#include "engine/common/status.h"
#include "engine/synthesis/option_limits.h"

namespace circumplex::client {

// Each empty (not given) or {min, max}.
struct CoefficientRangeFlags {
  std::vector<double> pelvis, torso, hand, tempo;
};

inline void AddCoefficientRangeFlags(CLI::App* cmd, CoefficientRangeFlags* flags) {
  auto add = [cmd](const char* name, std::vector<double>* range, const std::string& what,
                   const Interval<double>& limits, const Interval<double>& defaults) {
    const std::string help = what + ": MIN in [" + MessageNumber(limits.min) + ", 1], MAX in [1, " +
                             MessageNumber(limits.max) + "]; default " +
                             MessageNumber(defaults.min) + " " + MessageNumber(defaults.max);
    cmd->add_option(name, *range, help)->expected(2)->allow_extra_args(false)->type_name("MIN MAX");
  };
  add("--pelvis-range", &flags->pelvis,
      "Bounds of the pelvis-height coefficient (above 1 lowers it)", kRuleCoefficientLimits,
      kDefaultPelvisRange);
  add("--torso-range", &flags->torso, "Bounds of the torso coefficient (above 1 straightens it)",
      kRuleCoefficientLimits, kDefaultTorsoRange);
  add("--hand-range", &flags->hand, "Bounds of each of the eight hand coefficients",
      kRuleCoefficientLimits, kDefaultHandRange);
  add("--tempo-range", &flags->tempo,
      "Bounds of the playback rate (the output lasts 1/rate of the input)", kTempoLimits,
      kDefaultTempoRange);
}

}  // namespace circumplex::client

#endif  // CIRCUMPLEX_CLIENT_COMMON_COEFFICIENT_RANGE_FLAGS_H_
