#include "engine/model/trainer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <thread>

#include "engine/features/features.h"
#include "engine/model/evaluation.h"
#include "engine/model/parallel_for.h"
#include "engine/motion/bvh.h"

namespace circumplex {
namespace {

// Windows of the fitting clips, stacked in clip order, with where each
// clip's rows start.
struct StackedWindows {
  std::vector<int> clips;      // indices into set.clips, increasing
  std::vector<int> offsets;    // clips.size() + 1 row offsets
  Eigen::MatrixXd raw;         // N x 121
  Eigen::MatrixXd normalized;  // N x 121, [0, 1]
  std::vector<int> cluster;    // N, nearest medoid of the centre pose
};

// Per-emotion means of one cluster's windows (or all windows), built the
// way ALGORITHM.md section 3 asks: clip mean -> mean over the clips of a
// (group, emotion) cell -> mean over groups.
struct CellMeans {
  std::vector<Eigen::VectorXd> clip_means;  // per fitting clip (zero if none)
  std::vector<int> clip_windows;            // per fitting clip
  GroupEmotionTable table;                  // f(p, e)
  Eigen::MatrixXd label_centres;            // labels x 121
  std::vector<int> label_windows;           // labels
  std::vector<bool> label_present;
  int num_windows = 0;
  int num_clips = 0;
  int num_labels_present = 0;
};

CellMeans ComputeCellMeans(const TrainingSet& set, const StackedWindows& stack,
                           const Eigen::MatrixXd& rows, int cluster) {
  const int num_groups = static_cast<int>(set.manifest.groups.size());
  const int num_labels = static_cast<int>(set.manifest.labels.size());
  const int num_features = static_cast<int>(rows.cols());
  CellMeans m;
  m.clip_means.assign(stack.clips.size(), Eigen::VectorXd::Zero(num_features));
  m.clip_windows.assign(stack.clips.size(), 0);
  m.table.num_groups = num_groups;
  m.table.num_emotions = num_labels;
  m.table.means = Eigen::MatrixXd::Zero(num_groups * num_labels, num_features);
  m.table.present.assign(num_groups * num_labels, 0);
  std::vector<int> cell_clips(num_groups * num_labels, 0);
  m.label_windows.assign(num_labels, 0);

  for (size_t i = 0; i < stack.clips.size(); ++i) {
    for (int r = stack.offsets[i]; r < stack.offsets[i + 1]; ++r) {
      if (cluster >= 0 && stack.cluster[r] != cluster) continue;
      m.clip_means[i] += rows.row(r).transpose();
      ++m.clip_windows[i];
    }
    if (m.clip_windows[i] == 0) continue;
    m.clip_means[i] /= m.clip_windows[i];
    const TrainingClip& clip = set.clips[stack.clips[i]];
    const int cell = m.table.Row(clip.group, clip.label);
    m.table.means.row(cell) += m.clip_means[i].transpose();
    ++cell_clips[cell];
    m.label_windows[clip.label] += m.clip_windows[i];
    m.num_windows += m.clip_windows[i];
    ++m.num_clips;
  }
  m.label_centres = Eigen::MatrixXd::Zero(num_labels, num_features);
  std::vector<int> label_groups(num_labels, 0);
  for (int g = 0; g < num_groups; ++g) {
    for (int e = 0; e < num_labels; ++e) {
      const int cell = m.table.Row(g, e);
      if (cell_clips[cell] == 0) continue;
      m.table.means.row(cell) /= cell_clips[cell];
      m.table.present[cell] = 1;
      m.label_centres.row(e) += m.table.means.row(cell);
      ++label_groups[e];
    }
  }
  m.label_present.assign(num_labels, false);
  for (int e = 0; e < num_labels; ++e) {
    if (label_groups[e] == 0) continue;
    m.label_centres.row(e) /= label_groups[e];
    m.label_present[e] = true;
    ++m.num_labels_present;
  }
  return m;
}

// Mean distance from a row to its nearest other row: the exemplars' typical
// spacing, which scales the kernel width. At most ~512 evenly spaced rows are
// queried (against all rows) to bound the O(n^2) cost; 0 for one row.
double MeanNearestNeighbourDistance(const Eigen::MatrixXd& rows) {
  const Eigen::Index n = rows.rows();
  if (n < 2) return 0.0;
  const Eigen::Index step = std::max<Eigen::Index>(1, n / 512);
  double sum = 0.0;
  int count = 0;
  for (Eigen::Index i = 0; i < n; i += step) {
    Eigen::VectorXd d2 = (rows.rowwise() - rows.row(i)).rowwise().squaredNorm();
    d2[i] = std::numeric_limits<double>::infinity();
    sum += std::sqrt(d2.minCoeff());
    ++count;
  }
  return sum / count;
}

// Selection, PCA and regression of one cluster (cluster < 0: global).
Status FitClusterModel(const TrainingSet& set, const StackedWindows& stack, const CellMeans& cells,
                       int cluster, const TrainingOptions& options, ClusterModel* out) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(out->selection, SelectFeatures(cells.table, options.selection));
  const std::vector<int>& sel = out->selection.selected;
  if (sel.empty()) return FailedPreconditionError("no features selected");

  // Regression rows: the cluster's windows, or one mean per clip.
  const int d = static_cast<int>(sel.size());
  Eigen::MatrixXd x;
  Eigen::MatrixXd y;
  if (options.fit_target == FitTarget::kWindows) {
    x.resize(cells.num_windows, d);
    y.resize(cells.num_windows, 2);
    int n = 0;
    for (size_t i = 0; i < stack.clips.size(); ++i) {
      const TrainingClip& clip = set.clips[stack.clips[i]];
      for (int r = stack.offsets[i]; r < stack.offsets[i + 1]; ++r) {
        if (cluster >= 0 && stack.cluster[r] != cluster) continue;
        for (int k = 0; k < d; ++k) x(n, k) = stack.normalized(r, sel[k]);
        y(n, 0) = clip.target.valence;
        y(n, 1) = clip.target.arousal;
        ++n;
      }
    }
  } else {
    x.resize(cells.num_clips, d);
    y.resize(cells.num_clips, 2);
    int n = 0;
    for (size_t i = 0; i < stack.clips.size(); ++i) {
      if (cells.clip_windows[i] == 0) continue;
      const TrainingClip& clip = set.clips[stack.clips[i]];
      for (int k = 0; k < d; ++k) x(n, k) = cells.clip_means[i][sel[k]];
      y(n, 0) = clip.target.valence;
      y(n, 1) = clip.target.arousal;
      ++n;
    }
  }
  CIRCUMPLEX_ASSIGN_OR_RETURN(out->pca, FitPca(x, options.pca));
  const Eigen::MatrixXd projected = out->pca.Project(x);

  Eigen::MatrixXd centres(cells.num_labels_present, d);
  int k = 0;
  for (size_t e = 0; e < cells.label_present.size(); ++e) {
    if (!cells.label_present[e]) continue;
    for (int j = 0; j < d; ++j) centres(k, j) = cells.label_centres(e, sel[j]);
    ++k;
  }
  CIRCUMPLEX_ASSIGN_OR_RETURN(
      out->regression,
      FitRbfRegression(projected, y, out->pca.Project(centres), options.regression));
  out->exemplar_scale = Eigen::VectorXd::Ones(projected.cols());
  if (options.exemplar_standardize && projected.rows() > 1) {
    const Eigen::RowVectorXd mean = projected.colwise().mean();
    const Eigen::RowVectorXd var =
        (projected.rowwise() - mean).colwise().squaredNorm() / projected.rows();
    for (Eigen::Index j = 0; j < projected.cols(); ++j) {
      // A constant column carries no distance information; leave it unscaled.
      if (var[j] > 1e-18) out->exemplar_scale[j] = 1.0 / std::sqrt(var[j]);
    }
  }
  out->exemplars = projected * out->exemplar_scale.asDiagonal();
  out->exemplar_points = y;
  out->exemplar_bandwidth =
      options.exemplar_bandwidth_scale * MeanNearestNeighbourDistance(out->exemplars);
  return Status::Ok();
}

Result<ClipFeatures> ExtractOne(const ManifestEntry& entry, const TrainingOptions& options,
                                const HumanoidOverrides& overrides, uint64_t* hash) {
  std::ifstream in(entry.path, std::ios::binary);
  if (!in) return NotFoundError(entry.path + ": cannot open");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  *hash = Fnv1a64(text);
  CIRCUMPLEX_ASSIGN_OR_RETURN(const RawBvh raw, ParseBvh(text, entry.path));
  auto clip = BuildClip(raw);
  if (!clip.ok()) return clip.status().WithContext(entry.path);
  clip->set_humanoid_overrides(overrides);
  ClipExtractionOptions extraction;
  extraction.window_stride = options.window_stride;
  extraction.pose_stride = options.pose_stride;
  auto features = ExtractClipFeatures(*clip, extraction);
  if (!features.ok()) return features.status().WithContext(entry.path);
  return features;
}

}  // namespace

int TrainingThreads(const TrainingOptions& options) {
  if (options.num_threads > 0) return options.num_threads;
  return std::max(1u, std::thread::hardware_concurrency());
}

Result<TrainingSet> ExtractTrainingSet(const Manifest& manifest, const TrainingOptions& options,
                                       const HumanoidOverrides& overrides) {
  CIRCUMPLEX_RETURN_IF_ERROR(options.Validate());
  const int n = static_cast<int>(manifest.entries.size());
  std::vector<std::optional<Result<ClipFeatures>>> slots(n);
  std::vector<uint64_t> hashes(n, 0);
  ParallelFor(n, TrainingThreads(options), [&](int i) {
    slots[i].emplace(ExtractOne(manifest.entries[i], options, overrides, &hashes[i]));
  });

  TrainingSet set;
  set.manifest = manifest;
  set.clips.reserve(n);
  uint64_t combined = Fnv1a64("");
  for (int i = 0; i < n; ++i) {
    Result<ClipFeatures>& r = *slots[i];
    if (!r.ok()) return r.status();  // the first failing clip in manifest order
    const ManifestEntry& e = manifest.entries[i];
    TrainingClip clip;
    clip.entry = i;
    clip.group = manifest.GroupIndex(e.group);
    clip.label = manifest.LabelIndex(e.label);
    clip.target = AffectPoint{e.valence, e.arousal};
    clip.features = std::move(r).value();
    set.clips.push_back(std::move(clip));
    char bytes[8];
    for (int b = 0; b < 8; ++b) bytes[b] = static_cast<char>((hashes[i] >> (8 * b)) & 0xff);
    combined = Fnv1a64(std::string_view(bytes, 8), combined);
  }
  set.clips_hash = FormatHash(combined);
  return set;
}

namespace {

// The clips to fit, sorted and without repeats (rows are stacked in this
// order); an error when none or one out of range.
Result<std::vector<int>> FittingClips(const TrainingSet& set,
                                      const std::vector<int>& clip_indices) {
  std::vector<int> clips = clip_indices;
  std::sort(clips.begin(), clips.end());
  clips.erase(std::unique(clips.begin(), clips.end()), clips.end());
  if (clips.empty()) return InvalidArgumentError("no clips to fit");
  if (clips.front() < 0 || clips.back() >= static_cast<int>(set.clips.size())) {
    return InvalidArgumentError("clip index out of range");
  }
  return clips;
}

// Stacks the raw window features of stack->clips into stack->raw (with the
// row offsets) and returns their sampled poses, for the clustering.
std::vector<PoseDescriptor> StackWindows(const TrainingSet& set, StackedWindows* stack) {
  stack->offsets.push_back(0);
  std::vector<PoseDescriptor> poses;
  for (const int c : stack->clips) {
    const ClipFeatures& f = set.clips[c].features;
    stack->offsets.push_back(stack->offsets.back() + f.windows.num_windows());
    poses.insert(poses.end(), f.sampled_poses.begin(), f.sampled_poses.end());
  }
  stack->raw.resize(stack->offsets.back(), kNumDerivedFeatures);
  for (size_t i = 0; i < stack->clips.size(); ++i) {
    const Eigen::MatrixXd& v = set.clips[stack->clips[i]].features.windows.values;
    stack->raw.middleRows(stack->offsets[i], v.rows()) = v;
  }
  return poses;
}

// Every window's cluster, exactly as analysis finds it: the nearest medoid
// of the window's centre pose.
void AssignWindowClusters(const TrainingSet& set, const PoseClusters& clusters,
                          StackedWindows* stack) {
  stack->cluster.resize(stack->offsets.back());
  for (size_t i = 0; i < stack->clips.size(); ++i) {
    const ClipFeatures& f = set.clips[stack->clips[i]].features;
    for (int w = 0; w < f.windows.num_windows(); ++w) {
      stack->cluster[stack->offsets[i] + w] = AssignCluster(clusters, f.window_poses[w]);
    }
  }
}

// One model per pose cluster, each with the cell means it was fitted on
// (returned, for the emotion centres). A cluster with too few clips or
// emotions, or whose own fit fails, defers to the global model and keeps
// only its counts.
std::vector<CellMeans> FitClusterModels(const TrainingSet& set, const StackedWindows& stack,
                                        const TrainingOptions& options, int num_clusters,
                                        std::vector<ClusterModel>* models) {
  std::vector<CellMeans> cluster_cells;
  cluster_cells.reserve(num_clusters);
  models->resize(num_clusters);
  for (int c = 0; c < num_clusters; ++c) {
    cluster_cells.push_back(ComputeCellMeans(set, stack, stack.normalized, c));
    const CellMeans& cells = cluster_cells.back();
    ClusterModel& m = (*models)[c];
    m.training_windows = cells.num_windows;
    m.training_clips = cells.num_clips;
    m.uses_global = cells.num_clips < options.min_cluster_clips || cells.num_labels_present < 2;
    // A cluster whose own fit is degenerate (e.g. one row) defers too.
    if (!m.uses_global && !FitClusterModel(set, stack, cells, c, options, &m).ok()) {
      m.uses_global = true;
    }
    if (m.uses_global) {
      const int windows = m.training_windows, clips = m.training_clips;
      m = ClusterModel{};
      m.training_windows = windows;
      m.training_clips = clips;
      m.uses_global = true;
    }
  }
  return cluster_cells;
}

// The cue ridge, on each clip's mean raw features (ALGORITHM.md 2: a
// clip's value is its mean over windows).
Result<CueRidge> FitClipCueRidge(const TrainingSet& set, const StackedWindows& stack,
                                 const TrainingOptions& options) {
  Eigen::MatrixXd clip_means(stack.clips.size(), kNumDerivedFeatures);
  Eigen::MatrixXd targets(stack.clips.size(), 2);
  for (size_t i = 0; i < stack.clips.size(); ++i) {
    const TrainingClip& clip = set.clips[stack.clips[i]];
    clip_means.row(i) = clip.features.windows.values.colwise().mean();
    targets(i, 0) = clip.target.valence;
    targets(i, 1) = clip.target.arousal;
  }
  return FitCueRidge(clip_means, targets, options.cue);
}

// Emotion centres for the RCM functions of synthesis, one per manifest
// label: its point, clip count and mean features (raw, normalised, and
// normalised per cluster).
std::vector<EmotionCentre> EmotionCentres(const TrainingSet& set, const StackedWindows& stack,
                                          const CellMeans& global_cells,
                                          const std::vector<CellMeans>& cluster_cells,
                                          int num_clusters) {
  const CellMeans raw_cells = ComputeCellMeans(set, stack, stack.raw, -1);
  const Manifest& manifest = set.manifest;
  std::vector<EmotionCentre> centres;
  for (size_t e = 0; e < manifest.labels.size(); ++e) {
    EmotionCentre centre;
    centre.label = manifest.labels[e];
    for (const ManifestEntry& entry : manifest.entries) {
      if (entry.label == centre.label) {
        centre.point = AffectPoint{entry.valence, entry.arousal};
        break;
      }
    }
    for (const int c : stack.clips) centre.num_clips += set.clips[c].label == static_cast<int>(e);
    centre.mean_raw_features = raw_cells.label_centres.row(e).transpose();
    centre.mean_normalized_features = global_cells.label_centres.row(e).transpose();
    centre.cluster_mean_normalized = Eigen::MatrixXd::Zero(num_clusters, kNumDerivedFeatures);
    centre.cluster_windows.assign(num_clusters, 0);
    for (int c = 0; c < num_clusters; ++c) {
      centre.cluster_mean_normalized.row(c) = cluster_cells[c].label_centres.row(e);
      centre.cluster_windows[c] = cluster_cells[c].label_windows[e];
    }
    centres.push_back(std::move(centre));
  }
  return centres;
}

// What the model records about its schema, options and training data.
void SetModelInfo(const TrainingSet& set, const StackedWindows& stack,
                  const TrainingOptions& options, Model* model) {
  const Manifest& manifest = set.manifest;
  model->feature_schema_version = kFeatureSchemaVersion;
  for (const FeatureInfo& info : FeatureSchema()) model->feature_names.push_back(info.name);
  model->analysis_rate_hz = kAnalysisRateHz;
  model->window_frames = kWindowFrames;
  model->options = options;
  model->options.clustering.weights = model->clusters.weights();
  model->training_data.manifest_hash = FormatHash(manifest.text_hash);
  model->training_data.clips_hash = set.clips_hash;
  model->training_data.num_clips = static_cast<int>(stack.clips.size());
  model->training_data.num_windows = stack.offsets.back();
  model->training_data.groups = manifest.groups;
  model->training_data.labels = manifest.labels;
}

}  // namespace

// Stack the windows and learn the normalisation, cluster the poses, fit the
// global model (every cluster may defer to it) and then each cluster's, the
// cue ridge and the emotion centres.
Result<Model> FitModel(const TrainingSet& set, const std::vector<int>& clip_indices,
                       const TrainingOptions& options) {
  CIRCUMPLEX_RETURN_IF_ERROR(options.Validate());
  StackedWindows stack;
  CIRCUMPLEX_ASSIGN_OR_RETURN(stack.clips, FittingClips(set, clip_indices));
  const std::vector<PoseDescriptor> poses = StackWindows(set, &stack);
  Model model;
  CIRCUMPLEX_ASSIGN_OR_RETURN(model.normalization, FitNormalization(stack.raw));
  stack.normalized = model.normalization.Apply(stack.raw);

  CIRCUMPLEX_ASSIGN_OR_RETURN(model.clusters, ClusterPoses(poses, options.clustering));
  const int num_clusters = model.clusters.num_clusters();
  AssignWindowClusters(set, model.clusters, &stack);

  const CellMeans global_cells = ComputeCellMeans(set, stack, stack.normalized, -1);
  model.global.training_windows = global_cells.num_windows;
  model.global.training_clips = global_cells.num_clips;
  CIRCUMPLEX_RETURN_IF_ERROR(FitClusterModel(set, stack, global_cells, -1, options, &model.global)
                                 .WithContext("global model"));
  const std::vector<CellMeans> cluster_cells =
      FitClusterModels(set, stack, options, num_clusters, &model.cluster_models);

  CIRCUMPLEX_ASSIGN_OR_RETURN(model.cue_ridge, FitClipCueRidge(set, stack, options));
  model.emotions = EmotionCentres(set, stack, global_cells, cluster_cells, num_clusters);
  SetModelInfo(set, stack, options, &model);
  CIRCUMPLEX_RETURN_IF_ERROR(ValidateModel(model).WithContext("trained model"));
  return model;
}

Result<Model> TrainModel(const TrainingSet& set, const TrainingOptions& options) {
  CIRCUMPLEX_RETURN_IF_ERROR(options.Validate());
  std::vector<int> all(set.clips.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  if (!options.evaluate) return FitModel(set, all, options);

  // The final fit and every fold are independent: run them together, the
  // final fit first as it is the longest.
  const int num_folds = static_cast<int>(set.manifest.groups.size());
  std::optional<Result<Model>> final_model;
  std::vector<std::optional<Result<FoldResult>>> folds(num_folds);
  ParallelFor(num_folds + 1, TrainingThreads(options), [&](int task) {
    if (task == 0) {
      final_model.emplace(FitModel(set, all, options));
    } else {
      folds[task - 1].emplace(RunFold(set, task - 1, options));
    }
  });
  if (!final_model->ok()) return final_model->status();
  Model model = std::move(*final_model).value();
  std::vector<FoldResult> results;
  for (auto& f : folds) {
    if (!f->ok()) return f->status();
    results.push_back(std::move(*f).value());
  }
  model.evaluation = SummarizeFolds(set, results);
  return model;
}

Result<Model> TrainModel(const Manifest& manifest, const TrainingOptions& options) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(const TrainingSet set, ExtractTrainingSet(manifest, options));
  return TrainModel(set, options);
}

}  // namespace circumplex
