#include "client/offline/commands.h"

namespace circumplex::offline {
namespace {
int g_exit_code = 0;
}  // namespace

void SetExitCode(int code) { g_exit_code = code; }
int ExitCode() { return g_exit_code; }

}  // namespace circumplex::offline
