#include "engine/features/window_stats.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

namespace circumplex::features_internal {
namespace {

// Sliding maximum (or minimum, with `better` = less) over windows of
// `length` frames by van Herk / Gil-Werman: running extremes from each
// block start forwards (ahead) and from each block end backwards (behind),
// blocks being `length` frames; a window [s, s + length - 1] spans at most
// two blocks, so its extreme is better(behind[s], ahead[s + length - 1]).
// Three passes over the series whatever the window length.
template <typename Better>
void SlidingExtreme(const SeriesSpan& x, const WindowLayout& layout, WindowRange range,
                    Better better, double* ahead, double* behind, double* out) {
  const int n = layout.num_frames;
  const int length = layout.length;
  // The blocks that hold the range's frames, as the whole clip's blocks
  // (from frame 0) cut them: the same running extremes, so the same
  // selection among equal values (0.0 and -0.0). ahead and behind are
  // indexed from the first of them.
  const int last = range.first + range.count - 1;
  const int origin = layout.start(range.first) / length * length;
  const int frames_end = layout.start(last) + length;
  for (int begin = origin; begin < frames_end; begin += length) {
    const int end = std::min(n, begin + length);
    ahead[begin - origin] = x[begin];
    for (int i = begin + 1; i < end; ++i) {
      const double a = ahead[i - 1 - origin];
      ahead[i - origin] = better(x[i], a) ? x[i] : a;
    }
    behind[end - 1 - origin] = x[end - 1];
    for (int i = end - 2; i >= begin; --i) {
      const double b = behind[i + 1 - origin];
      behind[i - origin] = better(x[i], b) ? x[i] : b;
    }
  }
  for (int k = range.first; k <= last; ++k) {
    const int s = layout.start(k) - origin;
    const double a = behind[s], b = ahead[s + length - 1];
    out[k - range.first] = better(b, a) ? b : a;
  }
}

// Windows per block in the stride-1 squared-deviation loop. Window k of a
// block starts at x[k], so offset j of the block's windows is the contiguous
// run x[k0 + j .. k0 + j + kBlock - 1]: the block's accumulators are a
// fixed-size Eigen array that lives in vector registers while j runs over
// the window (a plain loop over all windows is bound by storing every
// accumulator back after each element; larger blocks spill registers).
constexpr int kBlock = 4;
using Block = Eigen::Array<double, kBlock, 1>;
using BlockMap = Eigen::Map<const Block>;

// Sum of squared deviations from each window's mean (stride 1).
inline void BlockSquaredDeviations(const double* x, int length, const double* mean, double* out) {
  const Block m = BlockMap(mean);
  Block acc = Block::Zero();
  for (int j = 0; j < length; ++j) acc += (BlockMap(x + j) - m).square();
  Eigen::Map<Block> out_map(out);
  out_map = acc;
}

double WindowSquaredDeviations(const double* x, int length, double mean) {
  double acc = 0.0;
  for (int j = 0; j < length; ++j) acc += (x[j] - mean) * (x[j] - mean);
  return acc;
}

}  // namespace

WindowLayout MakeWindowLayout(int num_frames, int window_frames, int stride) {
  WindowLayout layout;
  layout.num_frames = num_frames;
  layout.length = std::min(window_frames, num_frames);
  layout.stride = stride;
  layout.count = (num_frames - layout.length) / stride + 1;
  return layout;
}

void WindowSums(const double* x, const WindowLayout& layout, int offset, int length,
                double* sum_out) {
  WindowSums(x, layout, WindowRange{0, layout.count}, offset, length, sum_out);
}

void WindowSums(const double* x, const WindowLayout& layout, WindowRange range, int offset,
                int length, double* sum_out) {
  WindowSums(SeriesSpan::Whole(x, layout.num_frames), layout, range, offset, length, sum_out);
}

void WindowSums(const SeriesSpan& x, const WindowLayout& layout, WindowRange range, int offset,
                int length, double* sum_out) {
  for (int k = range.first; k < range.first + range.count; ++k) {
    const double* xk = x.at(layout.start(k) + offset);
    double sum = 0.0;
    for (int j = 0; j < length; ++j) sum += xk[j];
    sum_out[k - range.first] = sum;
  }
}

void WindowStats(const double* x, const WindowLayout& layout, double* max_out, double* min_out,
                 double* std_out, double* mean_out) {
  MeanCarry carry;
  WindowStats(x, layout, WindowRange{0, layout.count}, &carry, max_out, min_out, std_out, mean_out);
}

WindowRange FramesRead(const WindowLayout& layout, WindowRange range) {
  if (range.count <= 0) return WindowRange{layout.start(range.first), 0};
  const int length = layout.length;
  const int f0 = layout.start(range.first);
  const int f1 = layout.start(range.first + range.count - 1) + length;
  // The means' carry from the previous range in order ends where that
  // range's windows do, which is before f0 when windows leave frames
  // between them (stride > length).
  const int carried = range.first == 0 ? 0 : std::min(layout.start(range.first - 1) + length, f0);
  const int first = std::min(carried, f0 / length * length);
  return WindowRange{first, std::min(layout.num_frames, f1 + length) - first};
}

void WindowStats(const double* x, const WindowLayout& layout, WindowRange range, MeanCarry* carry,
                 double* max_out, double* min_out, double* std_out, double* mean_out) {
  WindowStats(SeriesSpan::Whole(x, layout.num_frames), layout, range, carry, max_out, min_out,
              std_out, mean_out);
}

void WindowStats(const SeriesSpan& x, const WindowLayout& layout, WindowRange range,
                 MeanCarry* carry, double* max_out, double* min_out, double* std_out,
                 double* mean_out) {
  const int n = layout.num_frames;
  const int count = range.count;
  const int length = layout.length;
  if (count <= 0) return;
  // Frames [f0, f1) hold the range's windows; the extremes' blocks start
  // up to a window earlier and end up to one later (never past n).
  const int f0 = layout.start(range.first);
  const int f1 = layout.start(range.first + count - 1) + length;
  const int held = std::min(n, f1 + length) - f0 / length * length;
  std::vector<double> scratch(2 * static_cast<size_t>(held) + 1);
  double* ahead = scratch.data();
  double* behind = ahead + held;
  if (max_out != nullptr) {
    SlidingExtreme(
        x, layout, range, [](double a, double b) { return a > b; }, ahead, behind, max_out);
  }
  if (min_out != nullptr) {
    SlidingExtreme(
        x, layout, range, [](double a, double b) { return a < b; }, ahead, behind, min_out);
  }
  if (std_out == nullptr && mean_out == nullptr) return;

  // Means from prefix sums of x - x[0]: the error is eps times the prefix
  // magnitude (never the difference of two large squares), the offset keeps
  // that magnitude down to the series' variation, and a constant series gets
  // its exact value. The sums run from frame 0 (through the carry), so a
  // span's means do not depend on where the span starts.
  const double offset = x.at_frame0;
  if (carry->frame > f0) *carry = MeanCarry{};
  for (int i = carry->frame; i < f0; ++i) carry->prefix += x[i] - offset;
  double* prefix = scratch.data();  // prefix[i - f0], frames f0 .. f1: f1 - f0 + 1 values
  prefix[0] = carry->prefix;
  for (int i = f0; i < f1; ++i) prefix[i + 1 - f0] = prefix[i - f0] + (x[i] - offset);
  // Where the next span in order starts (or the last frame summed).
  const int next = std::min(f1, layout.start(range.first + count));
  *carry = MeanCarry{next, prefix[next - f0]};
  std::vector<double> mean_scratch;
  double* mean = mean_out;
  if (mean == nullptr) {
    mean_scratch.resize(count);
    mean = mean_scratch.data();
  }
  const double inv_length = 1.0 / length;
  for (int k = 0; k < count; ++k) {
    const int s = layout.start(range.first + k) - f0;
    mean[k] = offset + (prefix[s + length] - prefix[s]) * inv_length;
  }
  if (std_out == nullptr) return;

  // Second pass about each window's own mean, never a running sum of
  // squares: a constant series then has a std of 0 up to the mean's rounding.
  // (Blocks of windows and single windows sum in the same order, so the
  // split between them does not change a value.)
  const double* xs = x.at(f0);
  int k = 0;
  if (layout.stride == 1) {
    for (; k + kBlock <= count; k += kBlock) {
      BlockSquaredDeviations(xs + k, length, mean + k, std_out + k);
    }
  }
  for (; k < count; ++k) {
    std_out[k] = WindowSquaredDeviations(xs + layout.start(k), length, mean[k]);
  }
  for (k = 0; k < count; ++k) std_out[k] = std::sqrt(std_out[k] * inv_length);
}

}  // namespace circumplex::features_internal
