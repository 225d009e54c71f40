// Runs a built command-line tool and captures what it prints, for tests that
// drive the real binaries the way a user does.
#ifndef CIRCUMPLEX_TESTS_SUPPORT_RUN_COMMAND_H_
#define CIRCUMPLEX_TESTS_SUPPORT_RUN_COMMAND_H_

#include <string>

namespace circumplex::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout and stderr, interleaved
};

// Runs `command_line` through /bin/sh with stderr merged into stdout.
CommandResult RunCommand(const std::string& command_line);

// Path of circumplex-offline in the build tree.
std::string OfflineTool();

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_SUPPORT_RUN_COMMAND_H_
