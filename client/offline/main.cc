// circumplex-offline: the engine on local files, without a server.
//
//   circumplex-offline inspect FILE.bvh [--json]
//   circumplex-offline train / evaluate / analyze / model-info ...
//   circumplex-offline stylize - --to sad -o - < in.bvh > out.bvh   ("-": stdin/stdout)
//
// Each subcommand lives in its own *_command.cc and registers itself here.
// Exit codes: commands.h.
#include <CLI/CLI.hpp>

#include "circumplex/build_info.h"
#include "client/common/exit_codes.h"
#include "client/offline/commands.h"
#include "engine/common/allocator_tuning.h"

int main(int argc, char** argv) {
  circumplex::TuneAllocatorForEngine();
  CLI::App app{"circumplex-offline: analyse and edit the emotion of motion-capture clips locally"};
  app.set_version_flag("--version", CIRCUMPLEX_VERSION_TEXT("circumplex-offline"));
  app.require_subcommand(1);
  app.footer(std::string("For analyze and stylize a BVH path of '-' reads stdin (and with -o, "
                         "writes stdout).\n") +
             circumplex::client::ExitCodesHelp(/*with_tempfail=*/false));
  circumplex::offline::AddInspectCommand(app);
  circumplex::offline::AddTrainCommand(app);
  circumplex::offline::AddEvaluateCommand(app);
  circumplex::offline::AddAnalyzeCommand(app);
  circumplex::offline::AddModelInfoCommand(app);
  circumplex::offline::AddFeaturesCommand(app);
  circumplex::offline::AddStylizeCommand(app);
  circumplex::offline::AddPreviewCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Usage errors exit 2 (not CLI11's 105..114); --help and --version 0.
    return circumplex::client::ParseErrorExit(app, e);
  }
  return circumplex::offline::ExitCode();
}
