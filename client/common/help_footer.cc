#include "client/common/help_footer.h"

#include <memory>
#include <utility>
#include <vector>

namespace circumplex::client {

std::string GlobalOptionsHelp(const CLI::App& cmd) {
  const CLI::App* parent = cmd.get_parent();
  if (parent == nullptr) return "";
  const std::vector<const CLI::Option*> options =
      parent->get_options([parent](const CLI::Option* o) {
        return o->nonpositional() && o != parent->get_help_ptr() &&
               o != parent->get_help_all_ptr() && o != parent->get_version_ptr();
      });
  if (options.empty()) return "";
  // The parent's formatter when it is CLI11's own (same columns as the
  // subcommand's option list above the footer), else a default one.
  auto formatter = std::dynamic_pointer_cast<CLI::Formatter>(parent->get_formatter());
  if (formatter == nullptr) formatter = std::make_shared<CLI::Formatter>();
  // make_group starts with a blank line; the footer follows one already.
  std::string text =
      formatter->make_group("Global options (before or after the subcommand)", false, options);
  if (!text.empty() && text.front() == '\n') text.erase(0, 1);
  return text;
}

void SetHelpFooter(CLI::App* cmd, HelpFooter footer) {
  // A subcommand inherits its app's footer text, which CLI11 would print
  // after this one's: the example must stay the last line.
  cmd->footer(std::string());
  cmd->footer([cmd, footer = std::move(footer)]() {
    std::string text;
    if (footer.global_options) text += GlobalOptionsHelp(*cmd);
    if (!footer.exit_codes.empty()) text += (text.empty() ? "" : "\n") + footer.exit_codes + "\n";
    if (!footer.example.empty())
      text += (text.empty() ? "" : "\n") + ("Example: " + footer.example);
    return text;
  });
}

}  // namespace circumplex::client
