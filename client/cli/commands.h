// The subcommands of `circumplex`, the gRPC client. Each lives in
// <name>_command.cc and registers itself on the app with its options and
// callback; they share the connection flags (connection.h). Callbacks report
// failure through SetExitCode (CLI11 callbacks return nothing).
//
// Exit codes: 0 success; 1 bad input (file, flags) or a request the server
// refused (INVALID_ARGUMENT, FAILED_PRECONDITION, RESOURCE_EXHAUSTED, ...);
// 2 the server could not be reached, was still loading, the deadline passed,
// or the call failed inside the server or the transport (INTERNAL, ...).
// `health` exits 1 when the server answers anything but SERVING.
#ifndef CIRCUMPLEX_CLIENT_CLI_COMMANDS_H_
#define CIRCUMPLEX_CLIENT_CLI_COMMANDS_H_

#include <CLI/CLI.hpp>

#include "client/cli/connection.h"

namespace circumplex::cli {

constexpr int kExitOk = 0;
constexpr int kExitRefused = 1;
constexpr int kExitUnreachable = 2;  // or failed in transit

void SetExitCode(int code);
int ExitCode();

void AddAnalyzeCommand(CLI::App& app, const ConnectionFlags& connection);
void AddStylizeCommand(CLI::App& app, const ConnectionFlags& connection);
void AddInfoCommand(CLI::App& app, const ConnectionFlags& connection);
void AddHealthCommand(CLI::App& app, const ConnectionFlags& connection);
void AddBenchCommand(CLI::App& app, const ConnectionFlags& connection);

}  // namespace circumplex::cli

#endif  // CIRCUMPLEX_CLIENT_CLI_COMMANDS_H_
