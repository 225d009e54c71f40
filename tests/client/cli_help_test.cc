// --help of every subcommand of `circumplex` and `circumplex-offline`: the
// client's lists the global flags a subcommand takes (CLI11 alone shows only
// the subcommand's own), both give the exit codes, and the last line is an
// example whose flags the command really has.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "tests/support/child_process.h"
#include "tests/support/run_command.h"

namespace circumplex {
namespace {

using testing::RunCommand;

// The last line that is not blank.
std::string LastLine(const std::string& text) {
  std::istringstream in(text);
  std::string line, last;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t") != std::string::npos) last = line;
  }
  return last;
}

// Every "--flag" of `example` must appear in `help` ("--flag " or "--flag="
// or "--flag," as CLI11 lists it), so the example cannot name a flag that
// was renamed or never existed.
void ExpectExampleFlagsListed(const std::string& example, const std::string& help) {
  std::istringstream words(example);
  std::string word;
  while (words >> word) {
    if (word.rfind("--", 0) != 0) continue;
    const bool listed =
        help.find(word + " ") != std::string::npos || help.find(word + "=") != std::string::npos ||
        help.find(word + "\n") != std::string::npos || help.find("," + word) != std::string::npos;
    EXPECT_TRUE(listed) << "example flag " << word << " is not in the help:\n" << help;
  }
}

TEST(CliHelp, SubcommandsShowTheGlobalFlagsExitCodesAndAnExample) {
  for (const char* sub : {"analyze", "stylize", "info", "health", "bench"}) {
    SCOPED_TRACE(sub);
    const auto r = RunCommand(testing::ClientTool() + " " + sub + " --help");
    ASSERT_EQ(r.exit_code, 0) << r.out;
    const size_t global = r.out.find("Global options (before or after the subcommand):\n");
    ASSERT_NE(global, std::string::npos) << r.out;
    const std::string globals = r.out.substr(global);
    for (const char* flag : {"--server", "--deadline", "--json", "--tls ", "--tls-ca", "--tls-cert",
                             "--tls-key", "--token-file"}) {
      EXPECT_NE(globals.find(std::string("\n  ") + flag), std::string::npos) << flag << r.out;
    }
    EXPECT_EQ(globals.find("--version"), std::string::npos) << "--version is the app's alone";
    EXPECT_NE(r.out.find("Exit codes: 0 ok; 1 bad input or a failed call; 2 usage error; 75 "),
              std::string::npos)
        << r.out;
    const std::string last = LastLine(r.out);
    EXPECT_EQ(last.rfind(std::string("Example: circumplex ") + sub + " ", 0), 0u) << r.out;
    ExpectExampleFlagsListed(last, r.out);
  }
  // The app's own help has the exit codes and says what "-" means.
  const auto top = RunCommand(testing::ClientTool() + " --help");
  EXPECT_EQ(top.exit_code, 0) << top.out;
  EXPECT_NE(top.out.find("A BVH path of '-' reads stdin"), std::string::npos) << top.out;
  EXPECT_NE(top.out.find("75 try again later"), std::string::npos) << top.out;
}

TEST(OfflineHelp, SubcommandsShowExitCodesAndAnExample) {
  for (const char* sub :
       {"inspect", "train", "evaluate", "analyze", "model-info", "features", "stylize"}) {
    SCOPED_TRACE(sub);
    const auto r = RunCommand(testing::OfflineTool() + " " + sub + " --help");
    ASSERT_EQ(r.exit_code, 0) << r.out;
    EXPECT_NE(r.out.find("Exit codes: 0 ok; 1 bad input or a failure; 2 usage error"),
              std::string::npos)
        << r.out;
    EXPECT_EQ(r.out.find("75 try again"), std::string::npos) << "no server, no retrying: " << r.out;
    const std::string last = LastLine(r.out);
    EXPECT_EQ(last.rfind(std::string("Example: circumplex-offline ") + sub + " ", 0), 0u) << r.out;
    ExpectExampleFlagsListed(last, r.out);
  }
}

}  // namespace
}  // namespace circumplex
