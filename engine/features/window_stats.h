// Internal: statistics of per-frame series over sliding windows.
//
// Windows all have the same length and start at 0, stride, 2 * stride, ...
// Max and min take O(frames) whatever the window (van Herk / Gil-Werman),
// means come from prefix sums. The std is a second pass over each window
// about its own mean, never a running sum of squares: that would lose the
// variance of a nearly constant series to cancellation (a constant speed
// would read a std of ~1e-8 instead of 0). The stride-1 pass handles blocks
// of adjacent windows at once, so it vectorises; see window_stats.cc.
#ifndef CIRCUMPLEX_ENGINE_FEATURES_WINDOW_STATS_H_
#define CIRCUMPLEX_ENGINE_FEATURES_WINDOW_STATS_H_

namespace circumplex::features_internal {

struct WindowLayout {
  int num_frames = 0;
  int length = 0;  // frames per window, min(window_frames, num_frames)
  int stride = 1;
  int count = 0;  // number of windows

  int start(int k) const { return k * stride; }
  int center(int k) const { return k * stride + length / 2; }
};

// Windows of `window_frames` over `num_frames` frames (both >= 1, stride >=
// 1): one window over everything when the clip is shorter than a window.
WindowLayout MakeWindowLayout(int num_frames, int window_frames, int stride);

// Max, min, population std and mean of series x (num_frames values) over
// each window; an output may be null to skip it, else it receives
// layout.count values.
void WindowStats(const double* x, const WindowLayout& layout, double* max_out, double* min_out,
                 double* std_out, double* mean_out);

// Sum of x[start(k) + offset .. start(k) + offset + length - 1] for each
// window k; the range must lie inside x.
void WindowSums(const double* x, const WindowLayout& layout, int offset, int length,
                double* sum_out);

}  // namespace circumplex::features_internal

#endif  // CIRCUMPLEX_ENGINE_FEATURES_WINDOW_STATS_H_
