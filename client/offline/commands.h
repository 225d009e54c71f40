// The subcommands of circumplex-offline. Each lives in <name>_command.cc and
// registers itself on the app with its options and callback. Callbacks
// report failure through SetExitCode (CLI11 callbacks return nothing):
// 0 success, 1 bad input or data, 2 internal error.
#ifndef CIRCUMPLEX_CLIENT_OFFLINE_COMMANDS_H_
#define CIRCUMPLEX_CLIENT_OFFLINE_COMMANDS_H_

#include <CLI/CLI.hpp>

namespace circumplex::offline {

void SetExitCode(int code);
int ExitCode();

void AddInspectCommand(CLI::App& app);
// Emotion analysis (issue 3): train_command.cc, evaluate_command.cc,
// analyze_command.cc, model_info_command.cc.
void AddTrainCommand(CLI::App& app);
void AddEvaluateCommand(CLI::App& app);
void AddAnalyzeCommand(CLI::App& app);
void AddModelInfoCommand(CLI::App& app);
void AddFeaturesCommand(CLI::App& app);
// Synthesis: stylize_command.cc.
void AddStylizeCommand(CLI::App& app);

}  // namespace circumplex::offline

#endif  // CIRCUMPLEX_CLIENT_OFFLINE_COMMANDS_H_
