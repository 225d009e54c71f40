// ASCII-only text helpers for names and keywords in files (joint names,
// body part names, override lines): locale-independent on purpose.
#ifndef CIRCUMPLEX_ENGINE_COMMON_ASCII_H_
#define CIRCUMPLEX_ENGINE_COMMON_ASCII_H_

#include <cctype>
#include <string>
#include <string_view>

namespace circumplex {

inline std::string AsciiLower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// `s` without leading and trailing whitespace.
inline std::string_view TrimAsciiSpace(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_COMMON_ASCII_H_
