#include "engine/synthesis/time_warp.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "engine/motion/resample.h"

namespace circumplex {
namespace {

// Below this relative rate change over a piece, the rate counts as
// constant there (the logarithm's series would lose digits).
constexpr double kFlatRate = 1e-10;

bool Positive(double x) { return std::isfinite(x) && x > 0.0; }

}  // namespace

TimeWarp::TimeWarp(std::vector<double> times, std::vector<double> rates)
    : times_(std::move(times)), rates_(std::move(rates)) {
  outputs_.resize(times_.size());
  outputs_[0] = times_[0] / rates_[0];  // the first rate holds from t = 0
  for (size_t i = 0; i + 1 < times_.size(); ++i) {
    const double dt = times_[i + 1] - times_[i];
    const double ratio = rates_[i + 1] / rates_[i];
    const double slope = (rates_[i + 1] - rates_[i]) / dt;
    outputs_[i + 1] = outputs_[i] + (std::abs(ratio - 1.0) < kFlatRate ? dt / rates_[i]
                                                                       : std::log(ratio) / slope);
  }
}

Result<TimeWarp> TimeWarp::Uniform(double rate) {
  if (!Positive(rate)) {
    return InvalidArgumentError("time warp rate must be finite and > 0, got " +
                                std::to_string(rate));
  }
  return TimeWarp(std::vector<double>{0.0}, std::vector<double>{rate});
}

Result<TimeWarp> TimeWarp::FromKnots(std::vector<double> knot_times_s, std::vector<double> rates) {
  if (knot_times_s.empty() || knot_times_s.size() != rates.size()) {
    return InvalidArgumentError("time warp needs one rate per knot and at least one knot");
  }
  for (size_t i = 0; i < rates.size(); ++i) {
    if (!Positive(rates[i])) {
      return InvalidArgumentError("time warp rate " + std::to_string(i) +
                                  " must be finite and > 0");
    }
    if (!std::isfinite(knot_times_s[i]) || (i > 0 && !(knot_times_s[i] > knot_times_s[i - 1]))) {
      return InvalidArgumentError("time warp knot times must be finite and increasing");
    }
  }
  return TimeWarp(std::move(knot_times_s), std::move(rates));
}

bool TimeWarp::IsIdentity() const {
  return std::all_of(rates_.begin(), rates_.end(), [](double r) { return r == 1.0; });
}

double TimeWarp::RateAt(double input_s) const {
  if (input_s <= times_.front()) return rates_.front();
  if (input_s >= times_.back()) return rates_.back();
  const size_t i = std::upper_bound(times_.begin(), times_.end(), input_s) - times_.begin() - 1;
  const double a = (input_s - times_[i]) / (times_[i + 1] - times_[i]);
  return rates_[i] + a * (rates_[i + 1] - rates_[i]);
}

double TimeWarp::OutputTime(double input_s) const {
  if (input_s <= times_.front())
    return outputs_.front() + (input_s - times_.front()) / rates_.front();
  if (input_s >= times_.back()) return outputs_.back() + (input_s - times_.back()) / rates_.back();
  const size_t i = std::upper_bound(times_.begin(), times_.end(), input_s) - times_.begin() - 1;
  const double dt = input_s - times_[i];
  const double slope = (rates_[i + 1] - rates_[i]) / (times_[i + 1] - times_[i]);
  const double x = slope * dt / rates_[i];  // r(t) / r_i - 1
  if (std::abs(x) < kFlatRate) return outputs_[i] + dt / rates_[i];
  return outputs_[i] + std::log1p(x) / slope;
}

double TimeWarp::InputTime(double output_s) const {
  if (output_s <= outputs_.front())
    return times_.front() + (output_s - outputs_.front()) * rates_.front();
  if (output_s >= outputs_.back())
    return times_.back() + (output_s - outputs_.back()) * rates_.back();
  const size_t i =
      std::upper_bound(outputs_.begin(), outputs_.end(), output_s) - outputs_.begin() - 1;
  const double du = output_s - outputs_[i];
  const double slope = (rates_[i + 1] - rates_[i]) / (times_[i + 1] - times_[i]);
  if (std::abs(slope * du) < kFlatRate) return times_[i] + rates_[i] * du;
  // r(t) = r_i exp(slope du), so t = t_i + r_i (exp(slope du) - 1) / slope.
  const double t = times_[i] + rates_[i] * std::expm1(slope * du) / slope;
  return std::clamp(t, times_[i], times_[i + 1]);
}

double WarpTiming::InputTime(const TimeWarp& warp, int k) const {
  return std::clamp(warp.InputTime(output_start_s + k * frame_time_s), 0.0, input_duration_s);
}

Result<WarpTiming> PlanTimeWarp(double duration_s, double frame_time_s, const TimeWarp& warp,
                                int max_frames) {
  WarpTiming out;
  out.frame_time_s = frame_time_s;
  out.input_duration_s = duration_s;
  const double output_duration = warp.OutputTime(duration_s) - warp.OutputTime(0.0);
  // Frames at output times k dt while they show a time within the clip
  // (the tolerance keeps a last frame that lands on the end by rounding).
  const double frames_d = std::floor(output_duration / frame_time_s + 1e-9) + 1.0;
  if (!(frames_d >= 1.0) || frames_d > max_frames) {
    return OutOfRangeError("time warp would give " + std::to_string(frames_d) +
                           " frames, more than " + std::to_string(max_frames))
        .WithReason(ErrorReason::kClipTooLong);
  }
  out.frames = static_cast<int>(frames_d);
  out.output_start_s = warp.OutputTime(0.0);
  return out;
}

Result<Clip> ApplyTimeWarp(const Clip& clip, const TimeWarp& warp, int max_frames) {
  if (warp.IsIdentity()) return clip.Copy();
  const double dt = clip.frame_time_s();
  CIRCUMPLEX_ASSIGN_OR_RETURN(const WarpTiming timing,
                              PlanTimeWarp(clip.duration_s(), dt, warp, max_frames));
  const int frames = timing.frames;
  const int joints = clip.num_joints();
  const int slots = clip.skeleton().num_translated_joints();
  std::vector<Eigen::Quaterniond> rotations(static_cast<size_t>(frames) * joints);
  std::vector<Eigen::Vector3d> translations(static_cast<size_t>(frames) * slots);
  for (int k = 0; k < frames; ++k) {
    SampleClipAt(clip, timing.InputTime(warp, k),
                 rotations.data() + static_cast<size_t>(k) * joints,
                 translations.data() + static_cast<size_t>(k) * slots);
  }
  return Clip::Create(clip.skeleton(), dt, frames, std::move(rotations), std::move(translations));
}

}  // namespace circumplex
