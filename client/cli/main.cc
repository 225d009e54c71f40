// circumplex: the command-line client of circumplex-server.
//
//   circumplex analyze FILE.bvh [--plot FILE.svg]
//   circumplex stylize FILE.bvh --to happy -o OUT.bvh [--plot FILE.svg]
//   circumplex stylize - --to sad -o - < in.bvh > out.bvh   ("-": stdin/stdout)
//   circumplex info | health | bench FILE.bvh -c 2 -d 10
//   (any of them with --server host:port, --deadline S, --json, and for a
//   secured server --tls / --tls-ca FILE [--tls-cert FILE --tls-key FILE]
//   and --token-file FILE or CIRCUMPLEX_TOKEN)
//
// Each subcommand lives in its own *_command.cc and registers itself here.
// Exit codes: commands.h.
#include <CLI/CLI.hpp>

#include "circumplex/build_info.h"

#include "client/cli/commands.h"
#include "client/cli/connection.h"
#include "client/common/exit_codes.h"
#include "client/common/help_footer.h"

namespace circumplex::cli {
namespace {
int exit_code = kExitOk;
}  // namespace
void SetExitCode(int code) { exit_code = code; }
int ExitCode() { return exit_code; }

void SetCommandHelpFooter(CLI::App* cmd, const std::string& example) {
  client::SetHelpFooter(cmd,
                        {/*global_options=*/true, client::ExitCodesHelp(/*with_tempfail=*/true),
                         "circumplex " + example});
}
}  // namespace circumplex::cli

int main(int argc, char** argv) {
  namespace cli = circumplex::cli;
  CLI::App app{
      "circumplex: analyse and edit the emotion of motion-capture clips on a "
      "circumplex-server"};
  app.set_version_flag("--version", CIRCUMPLEX_VERSION_TEXT("circumplex"));
  app.require_subcommand(1);
  app.footer(std::string("A BVH path of '-' reads stdin (and with -o, writes stdout).\n") +
             circumplex::client::ExitCodesHelp(/*with_tempfail=*/true));
  // Connection flags are accepted before or after the subcommand.
  app.fallthrough();
  cli::ConnectionFlags connection;
  cli::AddConnectionFlags(app, &connection);
  cli::AddAnalyzeCommand(app, connection);
  cli::AddStylizeCommand(app, connection);
  cli::AddInfoCommand(app, connection);
  cli::AddHealthCommand(app, connection);
  cli::AddBenchCommand(app, connection);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Usage errors exit 2 (not CLI11's 105..114); --help and --version 0.
    return circumplex::client::ParseErrorExit(app, e);
  }
  return cli::ExitCode();
}
