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

// Windows [first, first + count) of a layout: a span of a clip's windows,
// for statistics made a span at a time (ComputeWindowFeatureSpans).
struct WindowRange {
  int first = 0;
  int count = 0;
};

// What the means of one series carry from span to span: the prefix sum of
// x - x[0] over frames [0, frame). The means' sums then run from the
// clip's first frame whatever the span, so a span's means are the whole
// clip's to the bit. Spans taken in order advance it; a span before
// `frame` restarts it from frame 0.
struct MeanCarry {
  int frame = 0;
  double prefix = 0.0;
};

// A span of a series: its values over frames [first, first + size) of the
// clip, and its value at frame 0 (the means' offset, see MeanCarry). The
// statistics of a range of windows read only the frames FramesRead gives,
// so a span holding those gives the whole series' values.
struct SeriesSpan {
  const double* values = nullptr;  // values[f - first]
  int first = 0;
  int size = 0;
  double at_frame0 = 0.0;

  // The whole series of `num_frames` values.
  static SeriesSpan Whole(const double* x, int num_frames) {
    return SeriesSpan{x, 0, num_frames, num_frames > 0 ? x[0] : 0.0};
  }
  double operator[](int frame) const { return values[frame - first]; }
  const double* at(int frame) const { return values + (frame - first); }
};

// The frames [first, first + count) that the statistics of `range`'s
// windows read, given the carry of the previous range in order: from the
// start of the extremes' block holding the first window (or the end of the
// previous range's windows, if earlier) to a window past the last one
// (never past the clip).
WindowRange FramesRead(const WindowLayout& layout, WindowRange range);

// Max, min, population std and mean of series x (num_frames values) over
// each window; an output may be null to skip it, else it receives
// layout.count values.
void WindowStats(const double* x, const WindowLayout& layout, double* max_out, double* min_out,
                 double* std_out, double* mean_out);
// The same for the windows of `range` only (outputs receive range.count
// values, equal to the whole call's for those windows), reading only the
// frames they cover and `carry` (one per series, advanced here).
void WindowStats(const double* x, const WindowLayout& layout, WindowRange range, MeanCarry* carry,
                 double* max_out, double* min_out, double* std_out, double* mean_out);
// The same from a span of the series holding FramesRead(layout, range);
// `carry` must come from the previous range in order (or be fresh for the
// clip's first windows).
void WindowStats(const SeriesSpan& x, const WindowLayout& layout, WindowRange range,
                 MeanCarry* carry, double* max_out, double* min_out, double* std_out,
                 double* mean_out);

// Sum of x[start(k) + offset .. start(k) + offset + length - 1] for each
// window k (of `range`: sum_out[k - range.first]); the frames read must
// lie inside x.
void WindowSums(const double* x, const WindowLayout& layout, int offset, int length,
                double* sum_out);
void WindowSums(const double* x, const WindowLayout& layout, WindowRange range, int offset,
                int length, double* sum_out);
void WindowSums(const SeriesSpan& x, const WindowLayout& layout, WindowRange range, int offset,
                int length, double* sum_out);

}  // namespace circumplex::features_internal

#endif  // CIRCUMPLEX_ENGINE_FEATURES_WINDOW_STATS_H_
