#include "client/common/curve_flags.h"

#include <charconv>
#include <fstream>
#include <utility>

namespace circumplex::client {

void AddCurveFlags(CLI::App* cmd, CurveFlags* flags) {
  cmd->add_option("--curve", flags->inline_keys,
                  "A target that changes along the clip: keys TIME:WORD or TIME:VALENCE:AROUSAL "
                  "in input seconds, comma-separated, interpolated linearly in the disk "
                  "(\"0:neutral,2.5:angry,6:sad\"); instead of --to/--valence")
      ->type_name("KEYS");
  cmd->add_option("--curve-file", flags->file,
                  "The curve's keys from a CSV file: time_s,word or time_s,valence,arousal per "
                  "line")
      ->type_name("FILE");
}

namespace {

bool ParseNumber(const std::string& s, double* v) {
  const char* end = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(s.data(), end, *v);
  return ec == std::errc() && ptr == end;
}

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

// "T", "WORD" or "T", "V", "A" (already split) into a key; `where` names it.
Result<CurveKeyFlag> ParseKey(const std::vector<std::string>& parts, const std::string& where) {
  CurveKeyFlag key;
  if (parts.size() != 2 && parts.size() != 3) {
    return InvalidArgumentError(where + ": expected TIME and a word, or TIME, VALENCE, AROUSAL");
  }
  if (!ParseNumber(Trim(parts[0]), &key.time_s)) {
    return InvalidArgumentError(where + ": '" + Trim(parts[0]).substr(0, 32) +
                                "' is not a time in seconds");
  }
  if (parts.size() == 2) {
    key.word = Trim(parts[1]);
    if (key.word.empty()) return InvalidArgumentError(where + ": the word is empty");
    return key;
  }
  AffectPoint p;
  if (!ParseNumber(Trim(parts[1]), &p.valence) || !ParseNumber(Trim(parts[2]), &p.arousal)) {
    return InvalidArgumentError(where + ": valence and arousal must be numbers");
  }
  key.point = p;
  return key;
}

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  size_t at = 0;
  while (true) {
    const size_t next = s.find(sep, at);
    out.push_back(s.substr(at, next == std::string::npos ? std::string::npos : next - at));
    if (next == std::string::npos) return out;
    at = next + 1;
  }
}

}  // namespace

// The keys the flags give; empty when neither flag is set.
Result<std::vector<CurveKeyFlag>> CurveKeysFromFlags(const CurveFlags& flags) {
  if (!flags.inline_keys.empty() && !flags.file.empty()) {
    return InvalidArgumentError("give the curve as --curve or as --curve-file, not both");
  }
  std::vector<CurveKeyFlag> keys;
  if (!flags.inline_keys.empty()) {
    const std::vector<std::string> items = Split(flags.inline_keys, ',');
    for (size_t i = 0; i < items.size(); ++i) {
      CIRCUMPLEX_ASSIGN_OR_RETURN(
          CurveKeyFlag key, ParseKey(Split(items[i], ':'), "--curve key " + std::to_string(i + 1)));
      keys.push_back(std::move(key));
    }
  } else if (!flags.file.empty()) {
    std::ifstream in(flags.file);
    if (!in) return NotFoundError("cannot open the curve file " + flags.file);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      const std::string t = Trim(line);
      if (t.empty() || t[0] == '#' || t.rfind("time", 0) == 0) continue;
      CIRCUMPLEX_ASSIGN_OR_RETURN(CurveKeyFlag key,
                                  ParseKey(Split(t, ','), flags.file + ":" + std::to_string(n)));
      keys.push_back(std::move(key));
    }
    if (keys.empty()) return InvalidArgumentError(flags.file + ": no curve keys");
  }
  return keys;
}

}  // namespace circumplex::client
