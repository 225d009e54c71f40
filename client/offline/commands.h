// The subcommands of circumplex-offline. Each lives in <name>_command.cc and
// registers itself on the app with its options and callback. Callbacks
// report failure through SetExitCode (CLI11 callbacks return nothing).
// Exit codes (client/common/exit_codes.h): 0 success; 1 bad input or data,
// or any other failure (ReportError); 2 usage: a command line CLI11 cannot
// parse, or flags that clash (main.cc turns CLI11's 105..114 into 2).
#ifndef CIRCUMPLEX_CLIENT_OFFLINE_COMMANDS_H_
#define CIRCUMPLEX_CLIENT_OFFLINE_COMMANDS_H_

#include <string>

#include <CLI/CLI.hpp>

namespace circumplex::offline {

void SetExitCode(int code);
int ExitCode();

// The end of a subcommand's --help: the exit codes and `example` (without
// the leading "circumplex-offline ") as the last line.
void SetCommandHelpFooter(CLI::App* cmd, const std::string& example);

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
// A browser page of a clip and its edit: preview_command.cc.
void AddPreviewCommand(CLI::App& app);

}  // namespace circumplex::offline

#endif  // CIRCUMPLEX_CLIENT_OFFLINE_COMMANDS_H_
