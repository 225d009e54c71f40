// The stylize commands' partial-edit flags, shared by circumplex-offline
// (into StylizeOptions::region) and circumplex (into the request header's
// region): "--range 2 6 --blend 0.5 0.5 --parts upper,arms". The shape is
// checked here, naming the flag; the values by EditRegion::Validate
// (offline, naming the flag) or the server (naming header.region.*).
#ifndef CIRCUMPLEX_CLIENT_COMMON_EDIT_REGION_FLAGS_H_
#define CIRCUMPLEX_CLIENT_COMMON_EDIT_REGION_FLAGS_H_

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "engine/common/status.h"
#include "engine/synthesis/edit_region.h"

namespace circumplex::client {

struct EditRegionFlags {
  std::vector<double> range;  // empty or {start, end}
  std::vector<double> blend;  // empty or {in, out}
  std::string parts;          // "upper,arms"; empty: the whole body
};

inline void AddEditRegionFlags(CLI::App* cmd, EditRegionFlags* flags) {
  cmd->add_option("--range", flags->range,
                  "Edit only input seconds START..END (END 0: the clip's end); outside, the "
                  "output is the input bit for bit, and the timing is kept (no tempo edit)")
      ->expected(2)
      ->allow_extra_args(false)
      ->type_name("START END");
  cmd->add_option("--blend", flags->blend,
                  "Seconds over which the edit ramps in after START and out before END "
                  "(default 0 0)")
      ->expected(2)
      ->allow_extra_args(false)
      ->type_name("IN OUT");
  cmd->add_option("--parts", flags->parts,
                  "Edit only these body parts, comma-separated: upper, lower, arms, head, root "
                  "(others keep their input rotations; the timing is kept)")
      ->type_name("PART,...");
}

// The flags into an engine region (whole when none is given).
inline Result<EditRegion> EditRegionFromFlags(const EditRegionFlags& flags) {
  EditRegion region;
  if (flags.range.size() == 2) {
    region.start_s = flags.range[0];
    region.end_s = flags.range[1];
  }
  if (flags.blend.size() == 2) {
    if (flags.range.size() != 2) return InvalidArgumentError("--blend needs --range");
    region.blend_in_s = flags.blend[0];
    region.blend_out_s = flags.blend[1];
  }
  size_t at = 0;
  while (at < flags.parts.size()) {
    size_t comma = flags.parts.find(',', at);
    if (comma == std::string::npos) comma = flags.parts.size();
    const std::string name = flags.parts.substr(at, comma - at);
    BodyRegion part;
    if (!ParseBodyRegion(name, &part)) {
      return InvalidArgumentError("--parts: '" + name.substr(0, 64) +
                                  "' is not a body part (upper, lower, arms, head, root)");
    }
    region.Add(part);
    at = comma + 1;
  }
  return region;
}

}  // namespace circumplex::client

#endif  // CIRCUMPLEX_CLIENT_COMMON_EDIT_REGION_FLAGS_H_
