// --version on the three binaries: the version, the commit the build was
// configured at, the API package, and for the server the --bundle file's
// hash; exit code 0 and nothing else done.
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "tests/support/child_process.h"
#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::RunCommand;

// "<binary> X.Y.Z (commit <hex or unknown>, API circumplex.v1)".
void ExpectVersionLine(const std::string& out, const std::string& binary) {
  const std::regex line(binary +
                        R"( \d+\.\d+\.\d+ \(commit ([0-9a-f]{12}|unknown), API circumplex\.v1\))");
  EXPECT_TRUE(std::regex_search(out, line)) << out;
}

TEST(VersionFlag, ClientsPrintVersionCommitAndApi) {
  const auto offline = RunCommand(testing::OfflineTool() + " --version");
  EXPECT_EQ(offline.exit_code, 0) << offline.out;
  ExpectVersionLine(offline.out, "circumplex-offline");
  const auto client = RunCommand(testing::ClientTool() + " --version");
  EXPECT_EQ(client.exit_code, 0) << client.out;
  ExpectVersionLine(client.out, "circumplex");
}

TEST(VersionFlag, ServerAlsoNamesTheBundleHash) {
  const std::string bundle = testing::SourceDir() + "/models/default.bundle";
  const auto r = RunCommand(testing::ServerTool() + " --version --bundle " + bundle);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  ExpectVersionLine(r.out, "circumplex-server");
  EXPECT_TRUE(
      std::regex_search(r.out, std::regex("bundle .*default\\.bundle: fnv1a64:[0-9a-f]{16}")))
      << r.out;
  EXPECT_EQ(r.out.find("listening"), std::string::npos) << "--version must not start serving";
  const auto missing =
      RunCommand(testing::ServerTool() + " --version --bundle /nonexistent.bundle");
  EXPECT_EQ(missing.exit_code, 0) << missing.out;
  EXPECT_NE(missing.out.find("cannot read it"), std::string::npos) << missing.out;
}

}  // namespace
}  // namespace circumplex
