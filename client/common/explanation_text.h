// What an edit changed, as the text summaries of both stylize commands
// print it (from the StylizeSummary both fill the same way):
//   rules      pelvis 0.97 [0.94, 1.00]  torso 1.02 [1.00, 1.05]  ...
//   features   asked -> achieved: hand_speed_left.mean +0.120 -> +0.080, ...
//   pushes     (valence, arousal) towards: hand_speed_left.mean (+0.012, +0.045) excited, ...
//   analysis   saw: pelvis_speed.mean -0.052 (-0.010, -0.061) tired, ...
// Coefficients are 1 for no change; feature changes are in normalized
// units (the training range of a feature is [0, 1]); a push is the change
// of (valence, arousal) the achieved change alone makes, with its
// direction's word ("none": too small to have one). The analysis line is
// the features the analysis model reads, by push: their achieved change
// and its push.
#ifndef CIRCUMPLEX_CLIENT_COMMON_EXPLANATION_TEXT_H_
#define CIRCUMPLEX_CLIENT_COMMON_EXPLANATION_TEXT_H_

#include <cstdio>
#include <string>

#include "circumplex/v1/stylizer.pb.h"

namespace circumplex::client {

// The rules line, the features line (the three most asked), their pushes,
// and the three read features that pushed most, each starting with
// `indent` and ending in a newline.
inline std::string ExplanationText(const circumplex::v1::StylizeSummary& s,
                                   const std::string& indent) {
  char buf[96];
  const auto spread = [&buf](const char* name, const circumplex::v1::CoefficientSpread& c) {
    std::snprintf(buf, sizeof(buf), "  %s %.2f [%.2f, %.2f]", name, c.mean(), c.min(), c.max());
    return std::string(buf);
  };
  std::string out = indent + "rules    " + spread("pelvis", s.pelvis()) +
                    spread("torso", s.torso()) + spread("left hand", s.left_hand()) +
                    spread("right hand", s.right_hand()) + "\n";
  if (s.feature_changes_size() > 0) {
    out += indent + "features   asked -> achieved:";
    for (int i = 0; i < s.feature_changes_size() && i < 3; ++i) {
      const auto& f = s.feature_changes(i);
      std::snprintf(buf, sizeof(buf), " %+.3f -> %+.3f", f.desired(), f.achieved());
      out += std::string(i == 0 ? " " : ", ") + f.feature() + buf;
    }
    out += "\n" + indent + "pushes     (valence, arousal) towards:";
    for (int i = 0; i < s.feature_changes_size() && i < 3; ++i) {
      const auto& f = s.feature_changes(i);
      std::snprintf(buf, sizeof(buf), " (%+.3f, %+.3f) ", f.push().valence(), f.push().arousal());
      out += std::string(i == 0 ? " " : ", ") + f.feature() + buf + f.push_word();
    }
    out += "\n";
  }
  if (s.read_feature_changes_size() > 0) {
    out += indent + "analysis   saw:";
    for (int i = 0; i < s.read_feature_changes_size() && i < 3; ++i) {
      const auto& f = s.read_feature_changes(i);
      std::snprintf(buf, sizeof(buf), " %+.3f (%+.3f, %+.3f) ", f.achieved(), f.push().valence(),
                    f.push().arousal());
      out += std::string(i == 0 ? " " : ", ") + f.feature() + buf + f.push_word();
    }
    out += "\n";
  }
  return out;
}

}  // namespace circumplex::client

#endif  // CIRCUMPLEX_CLIENT_COMMON_EXPLANATION_TEXT_H_
