// The end of a subcommand's --help: the options of the app it belongs to
// that it also takes (CLI11 prints only the subcommand's own, though with
// fallthrough the app's are accepted after the subcommand too), the exit
// codes, and an example command line as the last line, so `circumplex
// stylize --help` alone tells a newcomer how to call it.
#ifndef CIRCUMPLEX_CLIENT_COMMON_HELP_FOOTER_H_
#define CIRCUMPLEX_CLIENT_COMMON_HELP_FOOTER_H_

#include <string>

#include <CLI/CLI.hpp>

namespace circumplex::client {

struct HelpFooter {
  // Print the parent app's options (all but --help and --version) under
  // "Global options (before or after the subcommand)".
  bool global_options = false;
  // The exit-code line (exit_codes.h); empty: none.
  std::string exit_codes;
  // "circumplex stylize walk.bvh --to sad -o walk_sad.bvh".
  std::string example;
};

// Sets `cmd`'s footer. The global options are listed when the help is
// printed, so options added to the app later are included and the list
// cannot drift from the flags.
void SetHelpFooter(CLI::App* cmd, HelpFooter footer);

// The parent app's options as CLI11 formats an option group ("" without a
// parent or options).
std::string GlobalOptionsHelp(const CLI::App& cmd);

}  // namespace circumplex::client

#endif  // CIRCUMPLEX_CLIENT_COMMON_HELP_FOOTER_H_
