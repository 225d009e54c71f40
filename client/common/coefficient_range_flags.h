// The stylize commands' bounds on the rule coefficients, shared by
// circumplex-offline (into StylizeOptions) and circumplex (into the
// request header): "--tempo-range 0.8 1.25" and the like. Only the shape
// (two numbers) is checked here; the engine or the server checks the
// values and names the flag's field when they are out of range.
#ifndef CIRCUMPLEX_CLIENT_COMMON_COEFFICIENT_RANGE_FLAGS_H_
#define CIRCUMPLEX_CLIENT_COMMON_COEFFICIENT_RANGE_FLAGS_H_

#include <vector>

#include <CLI/CLI.hpp>

namespace circumplex::client {

// Each empty (not given) or {min, max}.
struct CoefficientRangeFlags {
  std::vector<double> pelvis, torso, hand, tempo;
};

inline void AddCoefficientRangeFlags(CLI::App* cmd, CoefficientRangeFlags* flags) {
  auto add = [cmd](const char* name, std::vector<double>* range, const char* help) {
    cmd->add_option(name, *range, help)->expected(2)->allow_extra_args(false)->type_name("MIN MAX");
  };
  add("--pelvis-range", &flags->pelvis,
      "Bounds of the pelvis-height coefficient (above 1 lowers it), min <= 1 <= max; "
      "default 0.7 1.5");
  add("--torso-range", &flags->torso,
      "Bounds of the torso coefficient (above 1 straightens it); default 0.7 1.5");
  add("--hand-range", &flags->hand,
      "Bounds of each of the eight hand coefficients; default 0.5 1.5");
  add("--tempo-range", &flags->tempo,
      "Bounds of the playback rate (the output lasts 1/rate of the input), within 0.25 4; "
      "default 0.6 1.6");
}

}  // namespace circumplex::client

#endif  // CIRCUMPLEX_CLIENT_COMMON_COEFFICIENT_RANGE_FLAGS_H_
