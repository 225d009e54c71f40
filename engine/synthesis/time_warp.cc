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

namespace {

// An input frame set aside before its slot was overwritten.
struct SetAsideFrame {
  int frame = 0;
  std::vector<Eigen::Quaterniond> rotations;
  std::vector<Eigen::Vector3d> translations;
};

// Output frames in the order ApplyTimeWarpInPlace writes them, and what
// each reads. Output frame k goes to slot k, where input frame k was. A
// warp that ends no longer than its input runs forwards (a faster one reads
// at or past the slot it writes), a longer one backwards (a slower one reads
// at or before it); a slot is set aside first when an output frame still to
// come may read it, which a uniform warp needs for a frame or two at most.
class InPlaceWarp {
 public:
  InPlaceWarp(const TimeWarp& warp, const WarpTiming& timing, Clip* clip)
      : warp_(warp),
        timing_(timing),
        clip_(*clip),
        inputs_(clip->num_frames()),
        forward_(timing.frames <= clip->num_frames()),
        last_(Blend(timing.frames - 1)) {}

  Status Run() {
    const int outputs = timing_.frames;
    if (!forward_) CIRCUMPLEX_RETURN_IF_ERROR(clip_.ResizeWithinCapacity(outputs));
    const int joints = clip_.num_joints();
    const int slots = clip_.skeleton().num_translated_joints();
    for (int i = 0; i < outputs; ++i) {
      const int k = forward_ ? i : outputs - 1 - i;
      const FrameBlend b = Blend(k);
      DropSetAside(b);
      if (k < inputs_ && ReadLater(k)) SetAside(k);
      const Source first = SourceOf(b.first);
      const Source second = SourceOf(b.second);
      BlendFrames(joints, slots, first.rotations, second.rotations, first.translations,
                  second.translations, b.weight, clip_.mutable_frame_rotations(k),
                  clip_.mutable_frame_translations(k));
      CIRCUMPLEX_RETURN_IF_ERROR(clip_.NormalizeFrame(k));
    }
    if (forward_) CIRCUMPLEX_RETURN_IF_ERROR(clip_.ResizeWithinCapacity(outputs));
    return Status::Ok();
  }

 private:
  struct Source {
    const Eigen::Quaterniond* rotations;
    const Eigen::Vector3d* translations;
  };

  FrameBlend Blend(int k) const {
    return BlendAt(timing_.InputTime(warp_, k), clip_.frame_time_s(), inputs_);
  }

  // Whether an output frame written after k may read input frame k. The
  // frames read only move one way as k does, so the next output frame's
  // blend, and the last one's, bound them.
  bool ReadLater(int k) const {
    if (forward_) {
      if (k + 1 >= timing_.frames) return false;
      return Blend(k + 1).first <= k && last_.second >= k;
    }
    if (k == 0) return false;
    return Blend(k - 1).second >= k;
  }

  void SetAside(int k) {
    const int joints = clip_.num_joints();
    const int slots = clip_.skeleton().num_translated_joints();
    SetAsideFrame f;
    f.frame = k;
    f.rotations.assign(clip_.mutable_frame_rotations(k), clip_.mutable_frame_rotations(k) + joints);
    f.translations.assign(clip_.mutable_frame_translations(k),
                          clip_.mutable_frame_translations(k) + slots);
    set_aside_.push_back(std::move(f));
  }

  // Frames set aside that no output frame from the one blending `b` on reads.
  void DropSetAside(const FrameBlend& b) {
    set_aside_.erase(std::remove_if(set_aside_.begin(), set_aside_.end(),
                                    [&](const SetAsideFrame& f) {
                                      return forward_ ? f.frame < b.first : f.frame > b.second;
                                    }),
                     set_aside_.end());
  }

  Source SourceOf(int frame) {
    for (const SetAsideFrame& f : set_aside_) {
      if (f.frame == frame) return Source{f.rotations.data(), f.translations.data()};
    }
    return Source{clip_.mutable_frame_rotations(frame), clip_.mutable_frame_translations(frame)};
  }

  const TimeWarp& warp_;
  const WarpTiming& timing_;
  Clip& clip_;
  const int inputs_;
  const bool forward_;
  const FrameBlend last_;  // the last output frame's
  std::vector<SetAsideFrame> set_aside_;
};

}  // namespace

Status ApplyTimeWarpInPlace(const TimeWarp& warp, Clip* clip, int max_frames) {
  if (clip == nullptr) return InvalidArgumentError("time warp: no clip");
  if (warp.IsIdentity()) return Status::Ok();
  CIRCUMPLEX_ASSIGN_OR_RETURN(
      const WarpTiming timing,
      PlanTimeWarp(clip->duration_s(), clip->frame_time_s(), warp, max_frames));
  if (timing.frames > clip->frame_capacity()) {
    CIRCUMPLEX_ASSIGN_OR_RETURN(*clip, ApplyTimeWarp(*clip, warp, max_frames));
    return Status::Ok();
  }
  return InPlaceWarp(warp, timing, clip).Run();
}

}  // namespace circumplex
