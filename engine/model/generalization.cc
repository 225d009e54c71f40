#include "engine/model/generalization.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <random>
#include <thread>
#include <tuple>
#include <utility>

#include "engine/features/features.h"
#include "engine/model/emotion_space.h"
#include "engine/model/manifest.h"
#include "engine/model/parallel_for.h"
#include "engine/motion/bvh.h"
#include "engine/motion/resample.h"

namespace circumplex {
namespace {

constexpr double kMinTempoSpeed = 0.1;
constexpr double kMaxTempoSpeed = 10.0;
constexpr double kMaxNoiseStdMm = 1000.0;
constexpr char kRootSpeedFeature[] = "pelvis_speed.mean";

double AxisValue(const AffectPoint& p, AffectAxis axis) {
  return axis == AffectAxis::kArousal ? p.arousal : p.valence;
}

int ThreadsFor(const GeneralizationOptions& options) {
  if (options.num_threads > 0) return options.num_threads;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

// What happened to one clip: a value, or the reason it was skipped (too
// short). Errors travel as the Result around it.
template <typename T>
struct ClipOutcome {
  std::optional<T> value;
  std::string skip_reason;
};

// Runs fn(i) (returning Result<ClipOutcome<T>>) for every file in parallel,
// each into its own slot, and returns the slots in input order, or the
// first error in input order (so which error is reported does not depend on
// scheduling either).
template <typename T, typename Fn>
Result<std::vector<ClipOutcome<T>>> ForEachFile(size_t num_files, int threads, const Fn& fn) {
  std::vector<std::optional<Result<ClipOutcome<T>>>> slots(num_files);
  ParallelFor(static_cast<int>(num_files), threads, [&](int i) { slots[i].emplace(fn(i)); });
  std::vector<ClipOutcome<T>> out;
  out.reserve(num_files);
  for (auto& slot : slots) {
    if (!slot->ok()) return slot->status();
    out.push_back(std::move(*slot).value());
  }
  return out;
}

// LoadBvhClip with the file named in every error (parse errors already
// start with "<file>:<line>") and the options' humanoid overrides.
Result<Clip> LoadClip(const std::string& file, const GeneralizationOptions& options) {
  auto clip = LoadBvhClip(file);
  if (!clip.ok() && clip.status().message().rfind(file, 0) != 0) {
    return clip.status().WithContext(file);
  }
  if (clip.ok()) clip->set_humanoid_overrides(options.overrides);
  return clip;
}

// Whether a clip that failed analysis failed for its length: it covers
// fewer than kMinFeatureFrames frame intervals at the analysis rate. This
// only classifies failures (whether a clip fits is the analyser's call), so
// a frame of slack for resampling's rounding is harmless.
bool TooShortToAnalyse(const Clip& clip) {
  return clip.duration_s() * kAnalysisRateHz < kMinFeatureFrames;
}

// AnalyzeClip; a clip too short to analyse gives nullopt and its reason,
// any other failure an error naming `file`.
Result<std::optional<AnalysisReport>> AnalyzeOrSkip(const Model& model, const Clip& clip,
                                                    const std::string& file,
                                                    const GeneralizationOptions& options,
                                                    std::string* skip_reason) {
  auto report = AnalyzeClip(model, clip, options.analyze);
  if (report.ok()) return std::optional<AnalysisReport>(std::move(report).value());
  if (report.status().code() == StatusCode::kInvalidArgument && TooShortToAnalyse(clip)) {
    *skip_reason = report.status().message();
    return std::optional<AnalysisReport>();
  }
  return report.status().WithContext(file);
}

// Mean over the clip's windows of the raw root speed (body heights / s),
// with the analysis's windows.
Result<double> MeanRootSpeed(const Clip& clip, const std::string& file,
                             const GeneralizationOptions& options) {
  const int column = FindFeature(kRootSpeedFeature);
  if (column < 0) return InternalError(std::string("no feature ") + kRootSpeedFeature);
  ClipExtractionOptions extraction;
  extraction.window_stride = options.analyze.window_stride;
  auto features = ExtractClipFeatures(clip, extraction);
  if (!features.ok()) return features.status().WithContext(file);
  return features->windows.values.col(column).mean();
}

bool NearAnyLabel(const AffectPoint& p, const std::vector<AffectPoint>& labels, double tolerance) {
  for (const AffectPoint& label : labels) {
    if (Distance(p, label) <= tolerance) return true;
  }
  return false;
}

std::vector<AffectPoint> LabelPoints(const Model& model) {
  std::vector<AffectPoint> points;
  for (const EmotionCentre& e : model.emotions) points.push_back(e.point);
  return points;
}

Result<ClipOutcome<DevClipResult>> AnalyzeDevClip(const Model& model, const std::string& file,
                                                  const std::vector<AffectPoint>& labels,
                                                  const GeneralizationOptions& options) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(const Clip clip, LoadClip(file, options));
  ClipOutcome<DevClipResult> outcome;
  CIRCUMPLEX_ASSIGN_OR_RETURN(const std::optional<AnalysisReport> report,
                              AnalyzeOrSkip(model, clip, file, options, &outcome.skip_reason));
  if (!report) return outcome;
  DevClipResult r;
  r.file = file;
  r.name = ParseDevClipName(file);
  r.point = report->point;
  CIRCUMPLEX_ASSIGN_OR_RETURN(r.mean_root_speed, MeanRootSpeed(clip, file, options));
  r.num_windows = static_cast<int>(report->timeline.size());
  for (const WindowPrediction& w : report->timeline) {
    r.snapped_windows += NearAnyLabel(w.point, labels, options.snap_tolerance);
  }
  outcome.value = std::move(r);
  return outcome;
}

using StyleKey = std::tuple<std::string, std::string, std::string>;  // motion, take, style

// Index into `clips` of every named clip by (motion, take, style); two
// clips with the same key would make a check ambiguous, so that is an error.
Result<std::map<StyleKey, int>> IndexByStyle(const std::vector<DevClipResult>& clips) {
  std::map<StyleKey, int> index;
  for (size_t i = 0; i < clips.size(); ++i) {
    if (!clips[i].name) continue;
    const DevClipName& n = *clips[i].name;
    const auto [it, inserted] =
        index.emplace(StyleKey{n.motion, n.take, n.style}, static_cast<int>(i));
    if (!inserted) {
      return InvalidArgumentError(clips[i].file + ": same motion, style and take as " +
                                  clips[it->second].file);
    }
  }
  return index;
}

OrdinalCheckResult RunOrdinalCheck(const OrdinalCheckSpec& spec,
                                   const std::vector<DevClipResult>& clips,
                                   const std::map<StyleKey, int>& index) {
  OrdinalCheckResult check;
  check.spec = spec;
  // The map is ordered by (motion, take, style), so pairs come out sorted.
  for (const auto& [key, higher] : index) {
    const auto& [motion, take, style] = key;
    if (style != spec.higher_style) continue;
    const auto lower = index.find(StyleKey{motion, take, spec.lower_style});
    if (lower == index.end()) continue;
    OrdinalPair pair;
    pair.motion = motion;
    pair.take = take;
    pair.higher_clip = higher;
    pair.lower_clip = lower->second;
    pair.higher_value = AxisValue(clips[higher].point, spec.axis);
    pair.lower_value = AxisValue(clips[lower->second].point, spec.axis);
    pair.correct = pair.higher_value > pair.lower_value;
    check.num_correct += pair.correct;
    check.pairs.push_back(std::move(pair));
  }
  return check;
}

std::vector<StyleMean> MeanPointPerStyle(const std::vector<DevClipResult>& clips) {
  std::map<std::string, StyleMean> by_style;
  for (const DevClipResult& c : clips) {
    if (!c.name) continue;
    StyleMean& m = by_style[c.name->style];
    m.style = c.name->style;
    ++m.num_clips;
    m.mean_point.valence += c.point.valence;
    m.mean_point.arousal += c.point.arousal;
  }
  std::vector<StyleMean> out;
  for (auto& [style, m] : by_style) {
    m.mean_point.valence /= m.num_clips;
    m.mean_point.arousal /= m.num_clips;
    out.push_back(m);
  }
  return out;
}

// `text` cut at every `separator`; empty pieces are kept.
std::vector<std::string> Split(const std::string& text, char separator) {
  std::vector<std::string> parts(1);
  for (const char c : text) {
    if (c == separator) {
      parts.emplace_back();
    } else {
      parts.back() += c;
    }
  }
  return parts;
}

bool ArousalStrictlyIncreasing(const std::vector<AffectPoint>& points) {
  for (size_t i = 1; i < points.size(); ++i) {
    if (!(points[i].arousal > points[i - 1].arousal)) return false;
  }
  return true;
}

Result<ClipOutcome<TempoSweepClip>> SweepClip(const Model& model, const std::string& file,
                                              const GeneralizationOptions& options) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(const Clip clip, LoadClip(file, options));
  ClipOutcome<TempoSweepClip> outcome;
  TempoSweepClip sweep;
  sweep.file = file;
  for (const double speed : options.tempo_speeds) {
    auto played = PlayedAtSpeed(clip, speed);
    if (!played.ok()) return played.status().WithContext(file);
    std::string reason;
    CIRCUMPLEX_ASSIGN_OR_RETURN(const std::optional<AnalysisReport> report,
                                AnalyzeOrSkip(model, *played, file, options, &reason));
    if (!report) {
      outcome.skip_reason = "at speed " + MessageNumber(speed) + ": " + reason;
      return outcome;
    }
    sweep.points.push_back(report->point);
  }
  sweep.strictly_increasing = ArousalStrictlyIncreasing(sweep.points);
  outcome.value = std::move(sweep);
  return outcome;
}

// A clip's point displacements under noise and trimming.
struct ClipDisplacements {
  double noise = 0.0;
  double trim = 0.0;
};

// The noise seed of a file: its name, not its folder or list position, so a
// clip gets the same noise however it is listed.
uint64_t NoiseSeedFor(const std::string& file, uint64_t seed) {
  return Fnv1a64(std::filesystem::path(file).filename().string(), seed);
}

Result<ClipOutcome<ClipDisplacements>> PerturbClip(const Model& model, const std::string& file,
                                                   const GeneralizationOptions& options) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(const Clip clip, LoadClip(file, options));
  ClipOutcome<ClipDisplacements> outcome;
  CIRCUMPLEX_ASSIGN_OR_RETURN(const std::optional<AnalysisReport> base,
                              AnalyzeOrSkip(model, clip, file, options, &outcome.skip_reason));
  if (!base) return outcome;

  const double std_units = MillimetresInFileUnits(options.noise_std_mm, base->body);
  auto noisy = WithTranslationNoise(clip, std_units, NoiseSeedFor(file, options.noise_seed));
  if (!noisy.ok()) return noisy.status().WithContext(file);
  std::string reason;
  CIRCUMPLEX_ASSIGN_OR_RETURN(const std::optional<AnalysisReport> noisy_report,
                              AnalyzeOrSkip(model, *noisy, file, options, &reason));
  if (!noisy_report) return InternalError(file + ": noise made the clip too short: " + reason);

  if (clip.num_frames() <= options.trim_frames) {
    outcome.skip_reason = "no frames left after trimming " + std::to_string(options.trim_frames);
    return outcome;
  }
  auto trimmed = WithoutFirstFrames(clip, options.trim_frames);
  if (!trimmed.ok()) return trimmed.status().WithContext(file);
  CIRCUMPLEX_ASSIGN_OR_RETURN(const std::optional<AnalysisReport> trimmed_report,
                              AnalyzeOrSkip(model, *trimmed, file, options, &reason));
  if (!trimmed_report) {
    outcome.skip_reason = "after trimming: " + reason;
    return outcome;
  }
  outcome.value = ClipDisplacements{Distance(noisy_report->point, base->point),
                                    Distance(trimmed_report->point, base->point)};
  return outcome;
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t mid = values.size() / 2;
  return values.size() % 2 == 1 ? values[mid] : 0.5 * (values[mid - 1] + values[mid]);
}

DisplacementFigures SummarizeDisplacements(std::vector<double> displacements) {
  DisplacementFigures f;
  f.median = Median(displacements);
  for (const double d : displacements) f.max = std::max(f.max, d);
  f.displacements = std::move(displacements);
  return f;
}

}  // namespace

Status GeneralizationOptions::Validate() const {
  CIRCUMPLEX_RETURN_IF_ERROR(analyze.Validate());
  if (tempo_speeds.size() < 2) {
    return InvalidArgumentError("tempo speeds: at least two are needed to see an increase");
  }
  for (size_t i = 0; i < tempo_speeds.size(); ++i) {
    const double s = tempo_speeds[i];
    if (!std::isfinite(s) || s < kMinTempoSpeed || s > kMaxTempoSpeed) {
      return InvalidArgumentError("tempo speeds must lie in [" + MessageNumber(kMinTempoSpeed) +
                                  ", " + MessageNumber(kMaxTempoSpeed) + "], got " +
                                  MessageNumber(s));
    }
    if (i > 0 && !(s > tempo_speeds[i - 1])) {
      return InvalidArgumentError("tempo speeds must be strictly increasing, got " +
                                  MessageNumber(tempo_speeds[i - 1]) + " then " + MessageNumber(s));
    }
  }
  if (!std::isfinite(noise_std_mm) || noise_std_mm <= 0.0 || noise_std_mm > kMaxNoiseStdMm) {
    return InvalidArgumentError("noise std must lie in (0, " + MessageNumber(kMaxNoiseStdMm) +
                                "] mm, got " + MessageNumber(noise_std_mm));
  }
  if (trim_frames < 1) {
    return InvalidArgumentError("trim frames must be >= 1, got " + std::to_string(trim_frames));
  }
  if (!std::isfinite(snap_tolerance) || snap_tolerance < 0.0) {
    return InvalidArgumentError("snap tolerance must be a finite number >= 0, got " +
                                MessageNumber(snap_tolerance));
  }
  if (num_threads < 0) {
    return InvalidArgumentError("threads must be >= 0, got " + std::to_string(num_threads));
  }
  return Status::Ok();
}

std::optional<DevClipName> ParseDevClipName(const std::string& path) {
  const std::filesystem::path p(path);
  if (p.extension() != ".bvh") return std::nullopt;
  const std::vector<std::string> parts = Split(p.stem().string(), '_');
  if (parts.size() != 4 || parts[0].rfind("dataset-", 0) != 0) return std::nullopt;
  for (const std::string& part : parts) {
    if (part.empty()) return std::nullopt;
  }
  const std::string& take = parts[3];
  if (!std::all_of(take.begin(), take.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  return DevClipName{parts[1], parts[2], take};
}

Result<std::vector<std::string>> ListBvhFiles(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    return NotFoundError(path + ": no such file or folder");
  }
  if (std::filesystem::is_regular_file(status)) return std::vector<std::string>{path};
  if (!std::filesystem::is_directory(status)) {
    return InvalidArgumentError(path + ": not a file or folder");
  }
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(path, ec)) {
    if (entry.path().extension() == ".bvh" && entry.is_regular_file(ec)) {
      files.push_back(entry.path().string());
    }
  }
  if (ec) return InvalidArgumentError(path + ": cannot list: " + ec.message());
  if (files.empty()) return InvalidArgumentError(path + ": no .bvh files in the folder");
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<double> AverageRanks(const std::vector<double>& values) {
  std::vector<size_t> order(values.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return values[a] < values[b]; });
  std::vector<double> ranks(values.size());
  for (size_t first = 0; first < order.size();) {
    size_t last = first + 1;  // one past the run of values equal to order[first]'s
    while (last < order.size() && values[order[last]] == values[order[first]]) ++last;
    // Ranks first+1 .. last, averaged.
    const double rank = 0.5 * static_cast<double>(first + 1 + last);
    for (size_t k = first; k < last; ++k) ranks[order[k]] = rank;
    first = last;
  }
  return ranks;
}

double SpearmanRankCorrelation(const std::vector<double>& x, const std::vector<double>& y) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (x.size() != y.size() || x.size() < 2) return nan;
  const std::vector<double> rx = AverageRanks(x);
  const std::vector<double> ry = AverageRanks(y);
  const double n = static_cast<double>(x.size());
  const double mean = (n + 1.0) / 2.0;  // of any full set of ranks, ties or not
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (size_t i = 0; i < rx.size(); ++i) {
    sxy += (rx[i] - mean) * (ry[i] - mean);
    sxx += (rx[i] - mean) * (rx[i] - mean);
    syy += (ry[i] - mean) * (ry[i] - mean);
  }
  if (sxx == 0.0 || syy == 0.0) return nan;
  return sxy / std::sqrt(sxx * syy);
}

Result<Clip> WithTranslationNoise(const Clip& clip, double std_units, uint64_t seed) {
  if (!std::isfinite(std_units) || std_units < 0.0) {
    return InvalidArgumentError("noise std must be a finite number >= 0, got " +
                                MessageNumber(std_units));
  }
  const Skeleton& skeleton = clip.skeleton();
  const int translated = skeleton.num_translated_joints();
  std::vector<Eigen::Vector3d> translations = clip.translations();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, std_units);
  for (int f = 0; f < clip.num_frames(); ++f) {
    for (int j = 0; j < skeleton.num_joints(); ++j) {
      const int slot = skeleton.translation_slot(j);
      if (slot < 0) continue;
      Eigen::Vector3d& t = translations[static_cast<size_t>(f) * translated + slot];
      for (const ChannelType c : skeleton.joint(j).channels) {
        if (IsPositionChannel(c)) t[static_cast<int>(ChannelAxis(c))] += noise(rng);
      }
    }
  }
  return Clip::Create(skeleton, clip.frame_time_s(), clip.num_frames(), clip.local_rotations(),
                      std::move(translations));
}

double MillimetresInFileUnits(double mm, const BodyMetrics& body) {
  return mm * 1e-3 / body.metres_per_unit;
}

Result<Clip> WithoutFirstFrames(const Clip& clip, int frames) {
  if (frames < 0 || frames >= clip.num_frames()) {
    return InvalidArgumentError("cannot drop " + std::to_string(frames) + " of " +
                                std::to_string(clip.num_frames()) + " frames");
  }
  const size_t joints = static_cast<size_t>(clip.num_joints());
  const size_t translated = static_cast<size_t>(clip.skeleton().num_translated_joints());
  const std::vector<Eigen::Quaterniond>& r = clip.local_rotations();
  const std::vector<Eigen::Vector3d>& t = clip.translations();
  return Clip::Create(clip.skeleton(), clip.frame_time_s(), clip.num_frames() - frames,
                      std::vector<Eigen::Quaterniond>(r.begin() + frames * joints, r.end()),
                      std::vector<Eigen::Vector3d>(t.begin() + frames * translated, t.end()));
}

const char* AffectAxisName(AffectAxis axis) {
  return axis == AffectAxis::kArousal ? "arousal" : "valence";
}

double AxisAccuracy::accuracy() const {
  if (num_pairs == 0) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(num_correct) / num_pairs;
}

double DevSetReport::snapped_fraction() const {
  return timeline_windows > 0 ? static_cast<double>(snapped_windows) / timeline_windows : 0.0;
}

Result<DevSetReport> EvaluateDevSet(const Model& model, const std::vector<std::string>& files,
                                    const GeneralizationOptions& options) {
  CIRCUMPLEX_RETURN_IF_ERROR(options.Validate());
  const std::vector<AffectPoint> labels = LabelPoints(model);
  CIRCUMPLEX_ASSIGN_OR_RETURN(
      std::vector<ClipOutcome<DevClipResult>> outcomes,
      ForEachFile<DevClipResult>(files.size(), ThreadsFor(options), [&](int i) {
        return AnalyzeDevClip(model, files[i], labels, options);
      }));
  DevSetReport report;
  for (size_t i = 0; i < outcomes.size(); ++i) {
    if (!outcomes[i].value) {
      report.skipped.push_back(SkippedClip{files[i], outcomes[i].skip_reason});
      continue;
    }
    DevClipResult& clip = *outcomes[i].value;
    if (!clip.name) report.unnamed.push_back(clip.file);
    report.timeline_windows += clip.num_windows;
    report.snapped_windows += clip.snapped_windows;
    report.clips.push_back(std::move(clip));
  }

  CIRCUMPLEX_ASSIGN_OR_RETURN(const auto index, IndexByStyle(report.clips));
  for (const OrdinalCheckSpec& spec : kOrdinalChecks) {
    OrdinalCheckResult check = RunOrdinalCheck(spec, report.clips, index);
    AxisAccuracy& pooled = spec.axis == AffectAxis::kArousal ? report.arousal : report.valence;
    pooled.num_pairs += static_cast<int>(check.pairs.size());
    pooled.num_correct += check.num_correct;
    report.checks.push_back(std::move(check));
  }
  report.styles = MeanPointPerStyle(report.clips);

  std::vector<double> arousal, root_speed;
  for (const DevClipResult& c : report.clips) {
    arousal.push_back(c.point.arousal);
    root_speed.push_back(c.mean_root_speed);
  }
  report.root_speed_spearman = SpearmanRankCorrelation(arousal, root_speed);
  return report;
}

Result<TempoSweepReport> RunTempoSweep(const Model& model, const std::vector<std::string>& files,
                                       const GeneralizationOptions& options) {
  CIRCUMPLEX_RETURN_IF_ERROR(options.Validate());
  CIRCUMPLEX_ASSIGN_OR_RETURN(
      std::vector<ClipOutcome<TempoSweepClip>> outcomes,
      ForEachFile<TempoSweepClip>(files.size(), ThreadsFor(options),
                                  [&](int i) { return SweepClip(model, files[i], options); }));
  TempoSweepReport report;
  report.speeds = options.tempo_speeds;
  for (size_t i = 0; i < outcomes.size(); ++i) {
    if (!outcomes[i].value) {
      report.skipped.push_back(SkippedClip{files[i], outcomes[i].skip_reason});
      continue;
    }
    TempoSweepClip& clip = *outcomes[i].value;
    if (clip.strictly_increasing) {
      ++report.num_strictly_increasing;
    } else {
      report.failing.push_back(clip.file);
    }
    report.clips.push_back(std::move(clip));
  }
  return report;
}

Result<PerturbationReport> RunPerturbationChecks(const Model& model,
                                                 const std::vector<std::string>& files,
                                                 const GeneralizationOptions& options) {
  CIRCUMPLEX_RETURN_IF_ERROR(options.Validate());
  CIRCUMPLEX_ASSIGN_OR_RETURN(
      std::vector<ClipOutcome<ClipDisplacements>> outcomes,
      ForEachFile<ClipDisplacements>(files.size(), ThreadsFor(options),
                                     [&](int i) { return PerturbClip(model, files[i], options); }));
  PerturbationReport report;
  std::vector<double> noise, trim;
  for (size_t i = 0; i < outcomes.size(); ++i) {
    if (!outcomes[i].value) {
      report.skipped.push_back(SkippedClip{files[i], outcomes[i].skip_reason});
      continue;
    }
    report.files.push_back(files[i]);
    noise.push_back(outcomes[i].value->noise);
    trim.push_back(outcomes[i].value->trim);
  }
  report.noise = SummarizeDisplacements(std::move(noise));
  report.trim = SummarizeDisplacements(std::move(trim));
  return report;
}

Result<GeneralizationReport> EvaluateGeneralization(const Model& model,
                                                    const std::vector<std::string>& dev_files,
                                                    const std::vector<std::string>& sweep_files,
                                                    const GeneralizationOptions& options) {
  GeneralizationReport report;
  CIRCUMPLEX_ASSIGN_OR_RETURN(report.dev, EvaluateDevSet(model, dev_files, options));
  CIRCUMPLEX_ASSIGN_OR_RETURN(report.tempo, RunTempoSweep(model, sweep_files, options));
  CIRCUMPLEX_ASSIGN_OR_RETURN(report.perturbation,
                              RunPerturbationChecks(model, sweep_files, options));
  return report;
}

}  // namespace circumplex
