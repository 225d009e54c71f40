// The exit codes of `circumplex` and `circumplex-offline`, in one place so
// both binaries, their --help footers and the README say the same thing, and
// so a script can tell "fix the input" from "fix the command line" from "try
// again later":
//
//   0   success
//   1   bad input (a file, a flag value) or a call that failed for good:
//       retrying the same command gives the same answer
//   2   usage: the command line could not be parsed (unknown flag, missing
//       argument, a value of the wrong type, flags that clash)
//   75  EX_TEMPFAIL (sysexits.h), circumplex only: the server could not be
//       reached, was busy (RESOURCE_EXHAUSTED) or did not answer within the
//       deadline; the same command may succeed later
//
// CLI11 reports parse errors with its own codes (105..114); ParseErrorExit
// turns all of them into 2, keeping CLI11's message, while --help and
// --version (CLI11's "success" errors) still print and exit 0.
#ifndef CIRCUMPLEX_CLIENT_COMMON_EXIT_CODES_H_
#define CIRCUMPLEX_CLIENT_COMMON_EXIT_CODES_H_

#include <CLI/CLI.hpp>

namespace circumplex::client {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;
constexpr int kExitTempFail = 75;  // EX_TEMPFAIL

// The exit codes as --help footers print them (one line each).
inline const char* ExitCodesHelp(bool with_tempfail) {
  return with_tempfail
             ? "Exit codes: 0 ok; 1 bad input or a failed call; 2 usage error; 75 try again "
               "later\n(server unreachable or busy, deadline passed)"
             : "Exit codes: 0 ok; 1 bad input or a failure; 2 usage error";
}

// For main's `catch (const CLI::ParseError& e)`: prints what CLI11 prints
// (help, version, or the error and "Run with --help ...") and returns the
// exit code: CLI11's own for --help/--version (0), else kExitUsage.
inline int ParseErrorExit(const CLI::App& app, const CLI::ParseError& e) {
  const int cli11_code = app.exit(e);
  return cli11_code == static_cast<int>(CLI::ExitCodes::Success) ? kExitOk : kExitUsage;
}

}  // namespace circumplex::client

#endif  // CIRCUMPLEX_CLIENT_COMMON_EXIT_CODES_H_
