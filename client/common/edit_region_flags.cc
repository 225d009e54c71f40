#include "client/common/edit_region_flags.h"

namespace circumplex::client {

void AddEditRegionFlags(CLI::App* cmd, EditRegionFlags* flags) {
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

Result<EditRegion> EditRegionFromFlags(const EditRegionFlags& flags) {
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
  // Every comma separates two names, so "arms," names an empty part and is
  // refused like "upper,,arms".
  if (flags.parts.empty()) return region;
  size_t at = 0;
  while (true) {
    const size_t comma = flags.parts.find(',', at);
    const std::string name =
        flags.parts.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    BodyRegion part;
    if (!ParseBodyRegion(name, &part)) {
      return InvalidArgumentError("--parts: '" + name.substr(0, 64) +
                                  "' is not a body part (upper, lower, arms, head, root)");
    }
    region.Add(part);
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  return region;
}

}  // namespace circumplex::client
