// The stylize commands' emotion curve, shared by circumplex-offline (into
// StylizeOptions::curve) and circumplex (into the request's target_curve):
//   --curve "0:neutral,2.5:angry,6:0.3:-0.6"   keys TIME:WORD or TIME:V:A
//   --curve-file keys.csv                      lines time_s,word or
//                                              time_s,valence,arousal
// (# comments and a header line starting with "time" are skipped). The
// shape is checked here, naming the flag or file:line; the values (times
// increasing, points in the disk, words known) by the engine offline and
// the server online, naming the key.
#ifndef CIRCUMPLEX_CLIENT_COMMON_CURVE_FLAGS_H_
#define CIRCUMPLEX_CLIENT_COMMON_CURVE_FLAGS_H_

#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "engine/common/status.h"
#include "engine/model/emotion_space.h"

namespace circumplex::client {

// One key as given: a word or a point.
struct CurveKeyFlag {
  double time_s = 0;
  std::string word;                  // set, or
  std::optional<AffectPoint> point;  // this
};

struct CurveFlags {
  std::string inline_keys;  // --curve
  std::string file;         // --curve-file
};

// Adds --curve and --curve-file to `cmd`, into `flags`.
void AddCurveFlags(CLI::App* cmd, CurveFlags* flags);

// The keys the flags give; empty when neither flag is set. Errors name the
// flag and key ("--curve key 2: ...") or the file and line ("keys.csv:3: ...").
Result<std::vector<CurveKeyFlag>> CurveKeysFromFlags(const CurveFlags& flags);

}  // namespace circumplex::client

#endif  // CIRCUMPLEX_CLIENT_COMMON_CURVE_FLAGS_H_
