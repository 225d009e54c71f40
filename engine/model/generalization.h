// Cross-dataset validation: does a model trained on one capture session
// predict clips it has never seen, from another session?
//
// Leave-one-group-out (evaluation.h) holds out a motion of the training
// session, but the held-out clips still share its actors, rig and post-
// processing, so it flatters the model. The checks here run a finished model
// on a sibling dataset that is never trained on (Bandai-Namco dataset-2,
// whose clips carry styles rather than emotion coordinates) and on graded or
// perturbed versions of clips, and ask only what must hold whatever the
// exact coordinates:
//
//  - Ordinal checks (EvaluateDevSet). Per motion and take, the clip of one
//    style must sit above the clip of another on one axis: arousal(active) >
//    arousal(exhausted), arousal(youthful) > arousal(elderly),
//    valence(normal) > valence(exhausted), valence(active) > valence(
//    exhausted) (kOrdinalChecks). Style, motion and take come from the file
//    name, "dataset-2_{motion}_{style}_{take}.bvh" (ParseDevClipName). A file
//    whose name does not match is still analysed (it counts in the style-
//    free figures below) but is ignored by the ordinal checks and the style
//    means, and listed in DevSetReport::unnamed.
//  - Spearman rank correlation of the predicted arousal with the clip's mean
//    root speed (the raw pelvis_speed.mean feature averaged over the
//    windows, body heights per second): arousal should grow with how fast
//    the body travels, across contents the model has not seen.
//  - Timeline snapping: the share of all timeline windows whose point lies
//    within snap_tolerance of a training label's point. An exemplar model
//    that only ever returns the labels it memorised has learnt a lookup,
//    not a continuous space.
//  - Tempo sweep (RunTempoSweep, any clips): the same frames played faster
//    (PlayedAtSpeed) must read as strictly more aroused at every step.
//  - Perturbations (RunPerturbationChecks, any clips): 1 mm of Gaussian noise
//    on every translation channel value, and dropping the first frame, must
//    barely move the clip's point; reported as the median and maximum
//    displacement (distance in the disk).
//
// Failures. A file that cannot be read or parsed, or that reads but fails
// analysis for any reason but length, is an error naming the file. A clip
// too short to analyse (fewer than kMinFeatureFrames frames at 30 Hz; for
// the sweep, at any of its speeds) is skipped and listed as skipped, so one
// stub file does not hide the figures of the rest.
//
// Determinism. Clips are analysed in parallel (ParallelFor), each into its
// own slot, and the slots are read in input order; the noise of a clip is
// drawn from std::mt19937_64 seeded by noise_seed and the clip's file name.
// So the reports depend on neither thread count nor scheduling, and the same
// inputs always give the same figures.
#ifndef CIRCUMPLEX_ENGINE_MODEL_GENERALIZATION_H_
#define CIRCUMPLEX_ENGINE_MODEL_GENERALIZATION_H_

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/common/status.h"
#include "engine/model/analyzer.h"
#include "engine/model/emotion_space.h"
#include "engine/model/model.h"
#include "engine/motion/clip.h"
#include "engine/motion/humanoid.h"

namespace circumplex {

struct GeneralizationOptions {
  AnalyzeOptions analyze;       // timeline window stride
  HumanoidOverrides overrides;  // set on every clip read
  // Playback speeds of the tempo sweep, strictly increasing, each in
  // [0.1, 10]; arousal must increase strictly along them.
  std::vector<double> tempo_speeds = {0.8, 0.9, 1.0, 1.1, 1.25};
  double noise_std_mm = 1.0;  // translation noise, millimetres, > 0
  uint64_t noise_seed = 1;
  int trim_frames = 1;  // frames dropped from the start, >= 1
  // A timeline point this close to a training label's point has "snapped".
  double snap_tolerance = 1e-3;
  int num_threads = 0;  // 0: hardware concurrency (never changes results)

  // Ranges of every field; the message names the option.
  Status Validate() const;
};

// --- File names and lists ----------------------------------------------------

// What a dev-set file name says about its clip.
struct DevClipName {
  std::string motion;  // "walk-turn-left"
  std::string style;   // "active"
  std::string take;    // "001"
};

// Parses "<dataset>_{motion}_{style}_{take}.bvh" where <dataset> starts with
// "dataset-", motion and style are non-empty and contain no '_', and take is
// digits. Only the file name part of `path` is looked at; nullopt when it
// does not match.
std::optional<DevClipName> ParseDevClipName(const std::string& path);

// The BVH files at `path`: a file gives itself; a folder gives its *.bvh
// (not recursive), sorted by name. Errors name the path: missing, not a
// file or folder, or a folder without BVH files.
Result<std::vector<std::string>> ListBvhFiles(const std::string& path);

// --- Rank correlation --------------------------------------------------------

// 1-based ranks of `values` in increasing order; tied values share the mean
// of the ranks they span (1, 2.5, 2.5, 4).
std::vector<double> AverageRanks(const std::vector<double>& values);

// Spearman's rho: the Pearson correlation of the average ranks of x and y.
// NaN when the sizes differ, there are fewer than two values, or either side
// is constant (no order to correlate).
double SpearmanRankCorrelation(const std::vector<double>& x, const std::vector<double>& y);

// --- Perturbed clips ---------------------------------------------------------

// `clip` with independent N(0, std_units^2) noise added to every
// translation channel value (only the components a position channel sets;
// offsets stay exact), drawn in frame, joint, channel order from
// std::mt19937_64(seed). std_units is in the clip's file units.
Result<Clip> WithTranslationNoise(const Clip& clip, double std_units, uint64_t seed);

// `mm` millimetres in the file units `body` was measured in (the analyser
// detects cm, m, inches, ...; AnalysisReport::body), so "1 mm of noise"
// means 1 mm whatever unit the clip was written in.
double MillimetresInFileUnits(double mm, const BodyMetrics& body);

// `clip` without its first `frames` frames; fails when none would remain.
Result<Clip> WithoutFirstFrames(const Clip& clip, int frames);

// --- Reports -----------------------------------------------------------------

// A clip that was not analysed because it is too short; `reason` is the
// analyser's message.
struct SkippedClip {
  std::string file;
  std::string reason;
};

struct DevClipResult {
  std::string file;                 // as given
  std::optional<DevClipName> name;  // nullopt: not a dev-set name
  AffectPoint point;
  double mean_root_speed = 0.0;  // mean pelvis_speed.mean, body heights / s
  int num_windows = 0;           // timeline windows
  int snapped_windows = 0;       // within snap_tolerance of a label point
};

enum class AffectAxis : int { kValence = 0, kArousal = 1 };
// "valence" / "arousal".
const char* AffectAxisName(AffectAxis axis);

// One ordinal expectation: on `axis`, `higher_style` > `lower_style`.
struct OrdinalCheckSpec {
  AffectAxis axis;
  const char* higher_style;
  const char* lower_style;
};

// The expectations of the dev set's README, arousal first.
constexpr std::array<OrdinalCheckSpec, 4> kOrdinalChecks = {{
    {AffectAxis::kArousal, "active", "exhausted"},
    {AffectAxis::kArousal, "youthful", "elderly"},
    {AffectAxis::kValence, "normal", "exhausted"},
    {AffectAxis::kValence, "active", "exhausted"},
}};

// One (motion, take) that has both styles of a check.
struct OrdinalPair {
  std::string motion;
  std::string take;
  int higher_clip = 0;  // indices into DevSetReport::clips
  int lower_clip = 0;
  double higher_value = 0.0;  // on the check's axis
  double lower_value = 0.0;
  bool correct = false;  // higher_value > lower_value, strictly
};

struct OrdinalCheckResult {
  OrdinalCheckSpec spec;
  std::vector<OrdinalPair> pairs;  // sorted by (motion, take)
  int num_correct = 0;
};

// Counts pooled over the checks of one axis.
struct AxisAccuracy {
  int num_pairs = 0;
  int num_correct = 0;
  // num_correct / num_pairs; NaN without pairs.
  double accuracy() const;
};

struct StyleMean {
  std::string style;
  int num_clips = 0;
  AffectPoint mean_point;
};

struct DevSetReport {
  std::vector<DevClipResult> clips;        // analysed, input order
  std::vector<SkippedClip> skipped;        // too short, input order
  std::vector<std::string> unnamed;        // analysed, name not parsed
  std::vector<OrdinalCheckResult> checks;  // kOrdinalChecks order
  AxisAccuracy arousal;
  AxisAccuracy valence;
  std::vector<StyleMean> styles;     // sorted by style name
  double root_speed_spearman = 0.0;  // arousal vs mean root speed; may be NaN
  int timeline_windows = 0;          // over every analysed clip
  int snapped_windows = 0;
  // snapped_windows / timeline_windows; 0 without windows.
  double snapped_fraction() const;
};

struct TempoSweepClip {
  std::string file;
  std::vector<AffectPoint> points;   // one per GeneralizationOptions::tempo_speeds
  bool strictly_increasing = false;  // arousal, along the speeds
};

struct TempoSweepReport {
  std::vector<double> speeds;
  std::vector<TempoSweepClip> clips;  // input order
  int num_strictly_increasing = 0;
  std::vector<std::string> failing;  // not strictly increasing, input order
  std::vector<SkippedClip> skipped;  // too short at some speed
};

// Displacements of the clip point under one perturbation.
struct DisplacementFigures {
  std::vector<double> displacements;  // per PerturbationReport::files entry
  double median = 0.0;                // mean of the middle two for an even count; 0 if none
  double max = 0.0;
};

struct PerturbationReport {
  std::vector<std::string> files;  // analysed, input order
  DisplacementFigures noise;
  DisplacementFigures trim;
  std::vector<SkippedClip> skipped;  // too short, before or after trimming
};

struct GeneralizationReport {
  DevSetReport dev;
  TempoSweepReport tempo;
  PerturbationReport perturbation;
};

// --- The checks --------------------------------------------------------------

// Analyses every dev-set file: the ordinal checks, style means, the
// root-speed correlation and timeline snapping. `model` must be valid
// (LoadBundle or FitModel).
Result<DevSetReport> EvaluateDevSet(const Model& model, const std::vector<std::string>& files,
                                    const GeneralizationOptions& options);

// Plays each clip at every tempo speed and checks arousal increases.
Result<TempoSweepReport> RunTempoSweep(const Model& model, const std::vector<std::string>& files,
                                       const GeneralizationOptions& options);

// Point displacement of each clip under translation noise and trimming.
Result<PerturbationReport> RunPerturbationChecks(const Model& model,
                                                 const std::vector<std::string>& files,
                                                 const GeneralizationOptions& options);

// The three above: the dev-set checks on `dev_files`, the sweep and the
// perturbations on `sweep_files`.
Result<GeneralizationReport> EvaluateGeneralization(const Model& model,
                                                    const std::vector<std::string>& dev_files,
                                                    const std::vector<std::string>& sweep_files,
                                                    const GeneralizationOptions& options);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MODEL_GENERALIZATION_H_
