// The subcommands of `circumplex`, the gRPC client. Each lives in
// <name>_command.cc and registers itself on the app with its options and
// callback; they share the connection flags (connection.h). Callbacks report
// failure through SetExitCode (CLI11 callbacks return nothing).
//
// Exit codes (client/common/exit_codes.h): 0 success; 1 bad input (file,
// flag values) or a call that failed for good: refused (INVALID_ARGUMENT,
// FAILED_PRECONDITION, OUT_OF_RANGE, UNAUTHENTICATED, ...) or broken inside
// the server or the transport (INTERNAL, UNKNOWN, DATA_LOSS, UNIMPLEMENTED),
// where the same call would fail the same way again; 2 a command line CLI11
// cannot parse, or flags that clash; 75 (EX_TEMPFAIL) worth retrying: the
// server could not be reached or was still loading (UNAVAILABLE), was busy
// (RESOURCE_EXHAUSTED: a full queue or memory budget), or the deadline
// passed (DEADLINE_EXCEEDED). `health` exits 1 when the server answers
// anything but SERVING.
#ifndef CIRCUMPLEX_CLIENT_CLI_COMMANDS_H_
#define CIRCUMPLEX_CLIENT_CLI_COMMANDS_H_

#include <string>

#include <CLI/CLI.hpp>

#include "client/cli/connection.h"
#include "client/common/exit_codes.h"

namespace circumplex::cli {

constexpr int kExitOk = client::kExitOk;
constexpr int kExitFailure = client::kExitFailure;
constexpr int kExitUsage = client::kExitUsage;
constexpr int kExitRetryable = client::kExitTempFail;

// The exit code of a call that ended with `code` (OK included).
constexpr int RpcExitCode(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK: return kExitOk;
    case grpc::StatusCode::UNAVAILABLE:
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
    case grpc::StatusCode::DEADLINE_EXCEEDED: return kExitRetryable;
    default: return kExitFailure;
  }
}

// The end of a subcommand's --help: the connection flags it takes, the exit
// codes and `example` (without the leading "circumplex ").
void SetCommandHelpFooter(CLI::App* cmd, const std::string& example);

void SetExitCode(int code);
int ExitCode();

void AddAnalyzeCommand(CLI::App& app, const ConnectionFlags& connection);
void AddStylizeCommand(CLI::App& app, const ConnectionFlags& connection);
void AddInfoCommand(CLI::App& app, const ConnectionFlags& connection);
void AddHealthCommand(CLI::App& app, const ConnectionFlags& connection);
void AddBenchCommand(CLI::App& app, const ConnectionFlags& connection);

}  // namespace circumplex::cli

#endif  // CIRCUMPLEX_CLIENT_CLI_COMMANDS_H_
