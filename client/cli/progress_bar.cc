#include "client/cli/progress_bar.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace circumplex::cli {
namespace {

constexpr int kBarChars = 30;
constexpr auto kRedrawInterval = std::chrono::milliseconds(50);

}  // namespace

ProgressBar::ProgressBar(bool enabled)
    : active_(enabled && isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - kRedrawInterval) {}

std::string ProgressBar::Render(const std::string& stage, double fraction, double elapsed_s,
                                int width_chars) {
  if (!std::isfinite(fraction)) fraction = 0.0;
  fraction = std::clamp(fraction, 0.0, 1.0);
  const int filled = static_cast<int>(std::lround(fraction * width_chars));
  std::string line = "[" + std::string(filled, '#') + std::string(width_chars - filled, '.') + "]";
  char tail[96];
  std::snprintf(tail, sizeof(tail), " %3.0f%%  %-13s %6.1f s", 100.0 * fraction,
                stage.substr(0, 13).c_str(), elapsed_s);
  return line + tail;
}

void ProgressBar::Update(const std::string& stage, double fraction) {
  if (!active_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < kRedrawInterval && fraction < 1.0) return;
  last_draw_ = now;
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  std::fprintf(stderr, "\r%s", Render(stage, fraction, elapsed_s, kBarChars).c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::Finish() {
  if (!active_) return;
  if (drawn_) {
    // Blank the line so what follows starts clean.
    std::fprintf(stderr, "\r%*s\r", kBarChars + 32, "");
    std::fflush(stderr);
  }
  active_ = false;
}

}  // namespace circumplex::cli
