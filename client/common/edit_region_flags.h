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

// Adds --range, --blend and --parts to `cmd`, into `flags`.
void AddEditRegionFlags(CLI::App* cmd, EditRegionFlags* flags);

// The flags into an engine region (whole when none is given); errors name
// the flag. The values themselves are checked by EditRegion::Validate.
Result<EditRegion> EditRegionFromFlags(const EditRegionFlags& flags);

}  // namespace circumplex::client

#endif  // CIRCUMPLEX_CLIENT_COMMON_EDIT_REGION_FLAGS_H_
