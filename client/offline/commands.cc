#include "client/offline/commands.h"

#include "client/common/exit_codes.h"
#include "client/common/help_footer.h"

namespace circumplex::offline {
namespace {
int g_exit_code = 0;
}  // namespace

void SetExitCode(int code) { g_exit_code = code; }
int ExitCode() { return g_exit_code; }

void SetCommandHelpFooter(CLI::App* cmd, const std::string& example) {
  // No global options: circumplex-offline has none but --help and --version.
  client::SetHelpFooter(cmd,
                        {/*global_options=*/false, client::ExitCodesHelp(/*with_tempfail=*/false),
                         "circumplex-offline " + example});
}

}  // namespace circumplex::offline
