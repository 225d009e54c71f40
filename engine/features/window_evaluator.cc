// The non-template half of the window evaluator: the column -> series
// table and the dependency table behind ColumnDependencies and the
// evaluator's choice of double or T arithmetic per series.
#include "engine/features/window_evaluator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "engine/features/feature_layout.h"

namespace circumplex {
namespace features_internal {
namespace {

uint32_t Bit(BodyPart p) { return 1u << static_cast<int>(p); }

struct Tables {
  std::array<ColumnPlan, kNumDerivedFeatures> plans;
  std::array<uint32_t, kNumSeriesKeys> parts{};
  std::array<bool, kNumSeriesKeys> uses_time{};
  // Context frames either side, independent of the frame time; area per
  // second's depends on it (see WindowContextFrames).
  std::array<int, kNumSeriesKeys> context{};
};

int SlotOf(const char* stat) {
  if (std::strcmp(stat, "max") == 0) return kSlotMax;
  if (std::strcmp(stat, "min") == 0) return kSlotMin;
  if (std::strcmp(stat, "std") == 0) return kSlotStd;
  if (std::strcmp(stat, "mean") == 0) return kSlotMean;
  return kSlotMax;  // "value"
}

void FillDependencies(Tables* t) {
  for (int key = 0; key < kNumSeries; ++key) {
    const Series s = static_cast<Series>(key);
    const PointFormula formula = PointFormulaOf(s);
    uint32_t parts = 0;
    switch (formula.kind) {
      case PointFormula::kDistance: parts = Bit(formula.a) | Bit(formula.b); break;
      case PointFormula::kSpeed:
      case PointFormula::kAcceleration:
        parts = Bit(formula.a);
        t->uses_time[key] = true;
        t->context[key] = 1;
        break;
      case PointFormula::kHipGround: parts = Bit(BodyPart::kPelvis); break;
      case PointFormula::kHipMinusFootHip:
        parts = Bit(BodyPart::kPelvis) | Bit(BodyPart::kLeftFoot) | Bit(BodyPart::kLeftHip) |
                Bit(BodyPart::kRightFoot) | Bit(BodyPart::kRightHip);
        break;
      case PointFormula::kJerk:
        for (BodyPart p : kKinematicParts) parts |= Bit(p);
        t->uses_time[key] = true;
        t->context[key] = 2;
        break;
      case PointFormula::kNone: break;
    }
    const PartSet set = VolumeParts(s);
    for (int i = 0; i < set.count; ++i) parts |= Bit(set.parts[i]);
    switch (s) {
      case kHandsUp:
      case kHandsMiddle:
      case kHandsDown:
        parts = Bit(BodyPart::kLeftHand) | Bit(BodyPart::kRightHand) | Bit(BodyPart::kHead) |
                Bit(BodyPart::kPelvis);
        break;
      case kDecelerationPeak:
        for (BodyPart p : kBodySpeedParts) parts |= Bit(p);
        t->uses_time[key] = true;
        t->context[key] = 3;
        break;
      case kAreaPerSecond:
        parts = Bit(BodyPart::kPelvis);
        t->uses_time[key] = true;
        break;
      case kPelvisStep: parts = Bit(BodyPart::kPelvis); break;
      default: break;
    }
    t->parts[key] = parts;
  }
  t->parts[kSweptVolumeKey] = (1u << kNumBodyParts) - 1;
}

void FillPlans(Tables* t) {
  const auto& schema = FeatureSchema();
  for (int c = 0; c < kNumDerivedFeatures; ++c) {
    const FeatureInfo& info = schema[c];
    ColumnPlan plan{kSweptVolumeKey, kSlotMax};
    for (const SeriesFeature& sf : kStatSeries) {
      if (sf.basic == info.basic) plan = {sf.series, SlotOf(info.stat)};
    }
    switch (info.basic) {
      case 15: plan = {kDecelerationPeak, kSlotMax}; break;
      case 30: {
        const Series share = std::strcmp(info.stat, "up") == 0     ? kHandsUp
                             : std::strcmp(info.stat, "down") == 0 ? kHandsDown
                                                                   : kHandsMiddle;
        plan = {share, kSlotMean};
        break;
      }
      case 35: plan = {kPelvisStep, kSlotMax}; break;
      case 37: plan = {kSweptVolumeKey, kSlotMax}; break;
      default: break;
    }
    t->plans[c] = plan;
  }
}

// Built once, on first use (thread-safe static initialisation).
const Tables& GetTables() {
  static const Tables* const tables = [] {
    auto* t = new Tables;
    FillDependencies(t);
    FillPlans(t);
    return t;
  }();
  return *tables;
}

bool ColumnInRange(int column) { return column >= 0 && column < kNumDerivedFeatures; }

}  // namespace

const ColumnPlan& PlanOfColumn(int column) { return GetTables().plans[column]; }
uint32_t KeyBodyParts(int key) { return GetTables().parts[key]; }
bool KeyUsesFrameTime(int key) { return GetTables().uses_time[key]; }

const char* WindowTrackProblem(int num_frames, size_t num_positions, size_t num_side_axes,
                               int window_begin, int window_end, double frame_time_s,
                               Span<const int> columns) {
  if (num_frames < kMinFeatureFrames) return "fewer frames than kMinFeatureFrames";
  if (num_positions != static_cast<size_t>(num_frames) * kNumBodyParts) {
    return "positions do not hold num_frames x kNumBodyParts points";
  }
  if (num_side_axes != static_cast<size_t>(num_frames)) {
    return "side_axes do not hold one axis per frame";
  }
  if (window_begin < 0 || window_end > num_frames || window_begin >= window_end) {
    return "window is empty or outside the held frames";
  }
  if (!std::isfinite(frame_time_s) || !(frame_time_s > 0.0)) {
    return "frame time must be positive and finite";
  }
  for (int c : columns) {
    if (!ColumnInRange(c)) return "column outside the feature schema";
  }
  return nullptr;
}

}  // namespace features_internal

FeatureDependencies ColumnDependencies(int column) {
  namespace fi = features_internal;
  FeatureDependencies d;
  if (!fi::ColumnInRange(column)) return d;
  const int key = fi::PlanOfColumn(column).key;
  d.body_parts = fi::KeyBodyParts(key);
  d.frame_time = fi::KeyUsesFrameTime(key);
  d.piecewise_constant = key == fi::kHandsUp || key == fi::kHandsMiddle || key == fi::kHandsDown ||
                         key == fi::kDecelerationPeak;
  return d;
}

std::vector<int> AllFeatureColumns() {
  std::vector<int> columns(kNumDerivedFeatures);
  for (int c = 0; c < kNumDerivedFeatures; ++c) columns[c] = c;
  return columns;
}

Result<WindowTrack> MakeWindowTrack(const BodyTrack& track, int window_begin, int window_end,
                                    int context_frames) {
  const int n = track.num_frames;
  const int held = track.held_frames();
  if (n < 0 || track.first_frame < 0 || track.first_frame + held > n ||
      track.positions.size() != static_cast<size_t>(held) * kNumBodyParts) {
    return InvalidArgumentError("body track arrays do not match its " + std::to_string(held) +
                                " frames held from frame " + std::to_string(track.first_frame) +
                                " of " + std::to_string(n));
  }
  if (window_begin < 0 || window_end > n || window_begin >= window_end) {
    return InvalidArgumentError("window [" + std::to_string(window_begin) + ", " +
                                std::to_string(window_end) + ") is empty or outside the " +
                                std::to_string(n) + "-frame track");
  }
  if (context_frames < 0) {
    return InvalidArgumentError("context frames must be >= 0, got " +
                                std::to_string(context_frames));
  }
  const int begin = std::max(0, window_begin - context_frames);
  const int end = window_end + std::min(context_frames, n - window_end);
  if (end - begin < kMinFeatureFrames) {
    return InvalidArgumentError("a window track needs at least " +
                                std::to_string(kMinFeatureFrames) + " frames, got " +
                                std::to_string(end - begin));
  }
  // A span's track (BodyTrack::first_frame) must hold every frame read.
  if (begin < track.first_frame || end > track.first_frame + held) {
    return InvalidArgumentError("window frames [" + std::to_string(begin) + ", " +
                                std::to_string(end) + ") are not all in the track's frames [" +
                                std::to_string(track.first_frame) + ", " +
                                std::to_string(track.first_frame + held) + ")");
  }
  WindowTrack w;
  w.num_frames = end - begin;
  w.first_frame = begin;
  w.window_begin = window_begin - begin;
  w.window_end = window_end - begin;
  w.frame_time_s = track.frame_time_s;
  w.present = track.present;
  w.positions.assign(track.frame_parts(begin), track.frame_parts(end));
  w.side_axes.assign(&track.side_axis(begin), &track.side_axis(begin) + (end - begin));
  return w;
}

Status CheckWindowTrack(const WindowTrack& w, Span<const int> columns) {
  const char* problem =
      features_internal::WindowTrackProblem(w.num_frames, w.positions.size(), w.side_axes.size(),
                                            w.window_begin, w.window_end, w.frame_time_s, columns);
  if (problem != nullptr) return InvalidArgumentError(std::string("window track: ") + problem);
  return Status::Ok();
}

void EvaluateWindowFeatures(const WindowTrack& w, Span<const int> columns, double* out) {
  EvaluateWindowFeatures(WindowTrackT<double>(w), columns, out);
}

Result<WindowFeatureEvaluator> WindowFeatureEvaluator::Create(const WindowTrack& base,
                                                              Span<const int> columns,
                                                              uint32_t displaced_parts,
                                                              bool frame_time_differentiated) {
  CIRCUMPLEX_RETURN_IF_ERROR(CheckWindowTrack(base, columns));
  WindowFeatureEvaluator e;
  e.base_ = &base;
  e.displaced_parts_ = displaced_parts;
  e.frame_time_differentiated_ = frame_time_differentiated;
  e.columns_.assign(columns.begin(), columns.end());
  e.constants_.resize(columns.size());
  EvaluateWindowFeatures(base, columns, e.constants_.data());
  for (size_t i = 0; i < columns.size(); ++i) {
    const FeatureDependencies d = ColumnDependencies(columns[i]);
    if ((d.body_parts & displaced_parts) != 0 || (d.frame_time && frame_time_differentiated)) {
      e.varying_.push_back(columns[i]);
      e.varying_slot_.push_back(static_cast<int>(i));
      e.constants_[i] = std::numeric_limits<double>::quiet_NaN();
    }
  }
  return e;
}

int WindowContextFrames(Span<const int> columns, double frame_time_s) {
  namespace fi = features_internal;
  int context = 0;
  for (int c : columns) {
    if (!fi::ColumnInRange(c)) continue;
    const int key = fi::PlanOfColumn(c).key;
    int frames = fi::GetTables().context[key];
    if (key == fi::kAreaPerSecond && std::isfinite(frame_time_s) && frame_time_s > 0.0) {
      // Half the span: the span of frame f starts at f - span / 2.
      frames = fi::AreaSpanFrames(std::numeric_limits<int>::max(), frame_time_s) / 2;
    }
    context = std::max(context, frames);
  }
  return context;
}

}  // namespace circumplex
