// A one-line progress bar on stderr for Stylize, fed by the server's
// Progress messages ("[#########.........]  45%  ik  12.3 s"). It draws only
// when stderr is a terminal (a pipe or a log file gets nothing, not a
// stream of carriage returns) and redraws at most every 50 ms.
#ifndef CIRCUMPLEX_CLIENT_CLI_PROGRESS_BAR_H_
#define CIRCUMPLEX_CLIENT_CLI_PROGRESS_BAR_H_

#include <chrono>
#include <string>

namespace circumplex::cli {

class ProgressBar final {
 public:
  // Draws only if `enabled` and stderr is a terminal.
  explicit ProgressBar(bool enabled);
  ~ProgressBar() { Finish(); }
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  bool active() const { return active_; }
  // `fraction` of the whole job, [0, 1]; `stage` names what runs now.
  void Update(const std::string& stage, double fraction);
  // Clears the line (once).
  void Finish();

  // The line for a state, without the carriage return (tests call it).
  static std::string Render(const std::string& stage, double fraction, double elapsed_s,
                            int width_chars);

 private:
  bool active_ = false;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace circumplex::cli

#endif  // CIRCUMPLEX_CLIENT_CLI_PROGRESS_BAR_H_
