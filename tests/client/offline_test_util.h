// Helpers of the tests that run circumplex-offline: stdout and stderr apart,
// the checkout's bundle and sample clip.
#ifndef CIRCUMPLEX_TESTS_CLIENT_OFFLINE_TEST_UTIL_H_
#define CIRCUMPLEX_TESTS_CLIENT_OFFLINE_TEST_UTIL_H_

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex::testing {

// stdout alone, and stderr alone (RunCommand merges them).
inline CommandResult RunStdout(const std::string& command_line) {
  return RunCommand("{ " + command_line + " 2>/dev/null; }");
}
inline CommandResult RunStderr(const std::string& command_line) {
  return RunCommand("{ " + command_line + " 2>&1 >/dev/null; }");
}

inline std::string BundlePath() { return SourceDir() + "/models/default.bundle"; }

}  // namespace circumplex::testing

// Skips the test, saying so, when the checkout has no default bundle.
#define REQUIRE_BUNDLE()                                                 \
  do {                                                                   \
    if (!std::filesystem::exists(::circumplex::testing::BundlePath())) { \
      GTEST_SKIP() << "no " << ::circumplex::testing::BundlePath();      \
    }                                                                    \
  } while (0)

#endif  // CIRCUMPLEX_TESTS_CLIENT_OFFLINE_TEST_UTIL_H_
