#include "engine/motion/body_part.h"

#include <map>

#include "engine/common/ascii.h"

namespace circumplex {
namespace {

constexpr const char* kPartNames[kNumBodyParts] = {
    "pelvis",    "chest",          "neck",        "head",       "left_shoulder", "left_elbow",
    "left_hand", "right_shoulder", "right_elbow", "right_hand", "left_hip",      "left_knee",
    "left_foot", "left_toe",       "right_hip",   "right_knee", "right_foot",    "right_toe",
};

}  // namespace

const char* BodyPartName(BodyPart part) {
  const int i = static_cast<int>(part);
  return i >= 0 && i < kNumBodyParts ? kPartNames[i] : "?";
}

bool ParseBodyPart(std::string_view name, BodyPart* part) {
  const std::string lower = AsciiLower(name);
  for (int i = 0; i < kNumBodyParts; ++i) {
    if (lower == kPartNames[i]) {
      *part = static_cast<BodyPart>(i);
      return true;
    }
  }
  return false;
}

Result<HumanoidOverrides> ParseHumanoidOverrides(std::string_view text, std::string_view source) {
  HumanoidOverrides out;
  std::map<BodyPart, int> seen_on_line;
  int line_no = 0;
  while (!text.empty()) {
    ++line_no;
    const size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text.remove_prefix(nl == std::string_view::npos ? text.size() : nl + 1);
    const size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    line = TrimAsciiSpace(line);
    if (line.empty()) continue;
    const std::string where = std::string(source) + ":" + std::to_string(line_no) + ": ";
    const size_t eq = line.find('=');
    if (eq == std::string_view::npos) {
      return InvalidArgumentError(where + "expected 'body_part = JointName', got '" +
                                  std::string(line) + "'");
    }
    const std::string_view key = TrimAsciiSpace(line.substr(0, eq));
    const std::string_view value = TrimAsciiSpace(line.substr(eq + 1));
    BodyPart part;
    if (!ParseBodyPart(key, &part)) {
      std::string known;
      for (int i = 0; i < kNumBodyParts; ++i) {
        known += (i > 0 ? ", " : "") + std::string(kPartNames[i]);
      }
      return InvalidArgumentError(where + "unknown body part '" + std::string(key) +
                                  "' (known: " + known + ")");
    }
    if (value.empty()) {
      return InvalidArgumentError(where + "no joint name after '=' for " + BodyPartName(part));
    }
    if (value.find('=') != std::string_view::npos) {
      return InvalidArgumentError(where + "expected one joint name for " + BodyPartName(part) +
                                  ", got '" + std::string(value) + "'");
    }
    const auto [it, inserted] = seen_on_line.emplace(part, line_no);
    if (!inserted) {
      return InvalidArgumentError(where + BodyPartName(part) +
                                  " is assigned twice (first on line " +
                                  std::to_string(it->second) + ")");
    }
    out.entries.emplace_back(part, std::string(value));
  }
  return out;
}

}  // namespace circumplex
