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
void SlidingExtreme(const double* x, const WindowLayout& layout, Better better, double* ahead,
                    double* behind, double* out) {
  const int n = layout.num_frames;
  const int length = layout.length;
  for (int begin = 0; begin < n; begin += length) {
    const int end = std::min(n, begin + length);
    ahead[begin] = x[begin];
    for (int i = begin + 1; i < end; ++i) {
      ahead[i] = better(x[i], ahead[i - 1]) ? x[i] : ahead[i - 1];
    }
    behind[end - 1] = x[end - 1];
    for (int i = end - 2; i >= begin; --i) {
      behind[i] = better(x[i], behind[i + 1]) ? x[i] : behind[i + 1];
    }
  }
  for (int k = 0; k < layout.count; ++k) {
    const int s = layout.start(k);
    const double a = behind[s], b = ahead[s + length - 1];
    out[k] = better(b, a) ? b : a;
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
  for (int k = 0; k < layout.count; ++k) {
    const double* xk = x + layout.start(k) + offset;
    double sum = 0.0;
    for (int j = 0; j < length; ++j) sum += xk[j];
    sum_out[k] = sum;
  }
}

void WindowStats(const double* x, const WindowLayout& layout, double* max_out, double* min_out,
                 double* std_out, double* mean_out) {
  const int n = layout.num_frames;
  const int count = layout.count;
  const int length = layout.length;
  std::vector<double> scratch(2 * static_cast<size_t>(n) + 1);
  double* ahead = scratch.data();
  double* behind = ahead + n;
  if (max_out != nullptr) {
    SlidingExtreme(
        x, layout, [](double a, double b) { return a > b; }, ahead, behind, max_out);
  }
  if (min_out != nullptr) {
    SlidingExtreme(
        x, layout, [](double a, double b) { return a < b; }, ahead, behind, min_out);
  }
  if (std_out == nullptr && mean_out == nullptr) return;

  // Means from prefix sums of x - x[0]: the error is eps times the prefix
  // magnitude (never the difference of two large squares), the offset keeps
  // that magnitude down to the series' variation, and a constant series gets
  // its exact value.
  const double offset = x[0];
  double* prefix = scratch.data();  // n + 1 values
  prefix[0] = 0.0;
  for (int i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + (x[i] - offset);
  std::vector<double> mean_scratch;
  double* mean = mean_out;
  if (mean == nullptr) {
    mean_scratch.resize(count);
    mean = mean_scratch.data();
  }
  const double inv_length = 1.0 / length;
  for (int k = 0; k < count; ++k) {
    const int s = layout.start(k);
    mean[k] = offset + (prefix[s + length] - prefix[s]) * inv_length;
  }
  if (std_out == nullptr) return;

  // Second pass about each window's own mean, never a running sum of
  // squares: a constant series then has a std of 0 up to the mean's rounding.
  int k = 0;
  if (layout.stride == 1) {
    for (; k + kBlock <= count; k += kBlock) {
      BlockSquaredDeviations(x + k, length, mean + k, std_out + k);
    }
  }
  for (; k < count; ++k) {
    std_out[k] = WindowSquaredDeviations(x + layout.start(k), length, mean[k]);
  }
  for (k = 0; k < count; ++k) std_out[k] = std::sqrt(std_out[k] * inv_length);
}

}  // namespace circumplex::features_internal
