#include "tests/support/run_command.h"

#include <sys/wait.h>

#include <array>
#include <cstdio>

#include "tests/support/test_data.h"

namespace circumplex::testing {

CommandResult RunCommand(const std::string& command_line) {
  CommandResult result;
  const std::string full = command_line + " 2>&1";
  FILE* pipe = popen(full.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    result.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::string OfflineTool() { return BinaryDir() + "/client/circumplex-offline"; }

}  // namespace circumplex::testing
