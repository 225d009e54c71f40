#include "engine/common/interval.h"

#include <string>

namespace circumplex {

Status CheckIn(std::string_view name, double v, const Interval<double>& range) {
  if (range.Contains(v)) return Status::Ok();
  return InvalidArgumentError(std::string(name) + " must be in [" + MessageNumber(range.min) +
                              ", " + MessageNumber(range.max) + "], got " + MessageNumber(v));
}

Status CheckIn(std::string_view name, int v, const Interval<int>& range) {
  if (range.Contains(v)) return Status::Ok();
  return InvalidArgumentError(std::string(name) + " must be in [" + std::to_string(range.min) +
                              ", " + std::to_string(range.max) + "], got " + std::to_string(v));
}

std::string NameOption(const OptionNamer& namer, std::string_view owner, std::string_view field) {
  if (namer) return namer(field);
  return std::string(owner) + "." + std::string(field);
}

}  // namespace circumplex
