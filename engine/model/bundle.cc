#include "engine/model/bundle.h"

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>
#include <utility>

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/stubs/logging.h>
#include <google/protobuf/util/json_util.h>

#include "circumplex/v1/bundle.pb.h"
#include "engine/features/features.h"

namespace circumplex {
namespace {

namespace pb = ::circumplex::v1;

// ---------------------------------------------------------------------------
// Model -> proto. The model is validated first, so sizes are trusted here.

void ToProto(const Eigen::MatrixXd& m, pb::Matrix* out) {
  out->set_rows(static_cast<uint32_t>(m.rows()));
  out->set_cols(static_cast<uint32_t>(m.cols()));
  auto* values = out->mutable_values();
  values->Reserve(static_cast<int>(m.size()));
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) values->Add(m(r, c));
  }
}

template <typename Vec>
void ToProto(const Vec& v, google::protobuf::RepeatedField<double>* out) {
  out->Reserve(static_cast<int>(v.size()));
  for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(v.size()); ++i) out->Add(v[i]);
}

void ToProto(const PoseDescriptor& pose, pb::PoseDescriptor* out) {
  out->set_height(pose.height);
  for (const Eigen::Quaterniond& q : pose.bones) {
    for (int k = 0; k < 4; ++k) out->add_bone_rotations(q.coeffs()[k]);  // x y z w
  }
}

void ToProto(const ClusterModel& m, pb::ClusterModel* out) {
  out->set_training_windows(static_cast<uint32_t>(m.training_windows));
  out->set_training_clips(static_cast<uint32_t>(m.training_clips));
  out->set_uses_global(m.uses_global);
  if (m.uses_global) return;
  for (const int f : m.selection.selected) out->add_selected_features(static_cast<uint32_t>(f));
  out->set_used_fallback(m.selection.used_fallback);
  for (const FeatureSelectionRow& r : m.selection.rows) {
    pb::FeatureSelectionRow* p = out->add_selection();
    p->set_effective_groups(static_cast<uint32_t>(r.effective_groups));
    p->set_evaluable_groups(static_cast<uint32_t>(r.evaluable_groups));
    p->set_consistent_emotions(static_cast<uint32_t>(r.consistent_emotions));
    p->set_evaluable_emotions(static_cast<uint32_t>(r.evaluable_emotions));
    p->set_mean_effective_std(r.mean_effective_std);
    p->set_mean_consistent_std(r.mean_consistent_std);
    p->set_score(r.score);
    p->set_effective(r.effective);
    p->set_consistent(r.consistent);
    p->set_kept(r.kept);
    p->set_reason(static_cast<uint32_t>(r.reason));
  }
  pb::Pca* pca = out->mutable_pca();
  ToProto(m.pca.mean, pca->mutable_mean());
  ToProto(m.pca.components, pca->mutable_components());
  ToProto(m.pca.variances, pca->mutable_variances());
  pca->set_total_variance(m.pca.total_variance);
  pb::RbfRegression* reg = out->mutable_regression();
  ToProto(m.regression.centers, reg->mutable_centers());
  reg->set_sigma(m.regression.sigma);
  reg->set_bias_valence(m.regression.bias[0]);
  reg->set_bias_arousal(m.regression.bias[1]);
  ToProto(m.regression.linear, reg->mutable_linear());
  ToProto(m.regression.rbf, reg->mutable_rbf());
  ToProto(m.exemplars, out->mutable_exemplars());
  ToProto(m.exemplar_points, out->mutable_exemplar_points());
  out->set_exemplar_bandwidth(m.exemplar_bandwidth);
  ToProto(m.exemplar_scale, out->mutable_exemplar_scale());
}

void ToProto(const CueRidge& m, pb::CueRidge* out) {
  for (const int c : m.columns) out->add_columns(static_cast<uint32_t>(c));
  ToProto(m.log_offset, out->mutable_log_offset());
  ToProto(m.mean, out->mutable_mean());
  ToProto(m.scale, out->mutable_scale());
  out->set_bias_valence(m.bias[0]);
  out->set_bias_arousal(m.bias[1]);
  ToProto(m.weights, out->mutable_weights());
  ToProto(m.training_rows, out->mutable_training_rows());
  out->set_novelty_reference(m.novelty_reference);
}

void ToProto(const EvaluationFigures& f, pb::EvaluationFigures* out) {
  out->set_label(f.label);
  out->set_valence(f.point.valence);
  out->set_arousal(f.point.arousal);
  out->set_num_clips(static_cast<uint32_t>(f.num_clips));
  out->set_mean_predicted_valence(f.mean_predicted.valence);
  out->set_mean_predicted_arousal(f.mean_predicted.arousal);
  out->set_mean_distance(f.mean_distance);
  out->set_quadrant_accuracy(f.quadrant_accuracy);
  out->set_arousal_sign_accuracy(f.arousal_sign_accuracy);
  out->set_valence_sign_accuracy(f.valence_sign_accuracy);
  out->set_neutral(f.neutral);
}

void ToProto(const Model& model, pb::ModelBundle* b) {
  b->set_magic(kBundleMagic);
  b->set_format_version(kBundleFormatVersion);
  b->set_feature_schema_version(static_cast<uint32_t>(model.feature_schema_version));
  for (const std::string& n : model.feature_names) b->add_feature_names(n);
  b->set_analysis_rate_hz(model.analysis_rate_hz);
  b->set_window_frames(static_cast<uint32_t>(model.window_frames));
  ToProto(model.normalization.min, b->mutable_normalization()->mutable_min());
  ToProto(model.normalization.max, b->mutable_normalization()->mutable_max());

  pb::PoseClusters* pc = b->mutable_pose_clusters();
  pc->set_height_weight(model.clusters.height_weight);
  for (const double w : model.clusters.bone_weights) pc->add_bone_weights(w);
  for (const PoseDescriptor& m : model.clusters.medoids) ToProto(m, pc->add_medoids());
  for (const int s : model.clusters.sizes) pc->add_sizes(static_cast<uint32_t>(s));

  for (const ClusterModel& m : model.cluster_models) ToProto(m, b->add_cluster_models());
  ToProto(model.global, b->mutable_global_model());

  for (const EmotionCentre& e : model.emotions) {
    pb::EmotionCenter* p = b->add_emotions();
    p->set_label(e.label);
    p->set_valence(e.point.valence);
    p->set_arousal(e.point.arousal);
    p->set_num_clips(static_cast<uint32_t>(e.num_clips));
    ToProto(e.mean_raw_features, p->mutable_mean_raw_features());
    ToProto(e.mean_normalized_features, p->mutable_mean_normalized_features());
    ToProto(e.cluster_mean_normalized, p->mutable_cluster_mean_normalized_features());
    for (const int n : e.cluster_windows) p->add_cluster_windows(static_cast<uint32_t>(n));
  }

  const TrainingOptions& o = model.options;
  pb::TrainingOptions* po = b->mutable_training_options();
  po->set_window_stride(static_cast<uint32_t>(o.window_stride));
  po->set_pose_stride(static_cast<uint32_t>(o.pose_stride));
  po->set_num_clusters(static_cast<uint32_t>(o.clustering.num_clusters));
  po->set_max_cluster_poses(static_cast<uint32_t>(o.clustering.max_poses));
  po->set_min_cluster_clips(static_cast<uint32_t>(o.min_cluster_clips));
  po->set_effective_threshold(o.selection.effective_threshold);
  po->set_effective_fraction(o.selection.effective_fraction);
  po->set_consistent_threshold(o.selection.consistent_threshold);
  po->set_consistent_fraction(o.selection.consistent_fraction);
  po->set_min_features(static_cast<uint32_t>(o.selection.min_features));
  po->set_pca_enabled(o.pca.enabled);
  po->set_pca_variance(o.pca.variance_fraction);
  po->set_ridge(o.regression.ridge);
  po->set_fit_target(static_cast<uint32_t>(o.fit_target));
  po->set_predictor(static_cast<uint32_t>(o.predictor));
  po->set_exemplar_bandwidth_scale(o.exemplar_bandwidth_scale);
  po->set_exemplar_standardize(o.exemplar_standardize);
  po->set_cue_ridge(o.cue.ridge);
  po->set_cue_log_offset_fraction(o.cue.log_offset_fraction);
  if (!model.cue_ridge.empty()) ToProto(model.cue_ridge, b->mutable_cue_ridge());

  const TrainingDataInfo& d = model.training_data;
  pb::TrainingData* pd = b->mutable_training_data();
  pd->set_manifest_hash(d.manifest_hash);
  pd->set_clips_hash(d.clips_hash);
  pd->set_num_clips(static_cast<uint32_t>(d.num_clips));
  pd->set_num_windows(static_cast<uint32_t>(d.num_windows));
  for (const std::string& g : d.groups) pd->add_groups(g);
  for (const std::string& l : d.labels) pd->add_labels(l);

  if (model.evaluation) {
    const Evaluation& ev = *model.evaluation;
    pb::Evaluation* pe = b->mutable_evaluation();
    pe->set_num_folds(static_cast<uint32_t>(ev.num_folds));
    for (const auto& f : ev.labels) ToProto(f, pe->add_labels());
    ToProto(ev.overall, pe->mutable_overall());
    for (const auto& f : ev.baseline_labels) ToProto(f, pe->add_baseline_labels());
    ToProto(ev.baseline_overall, pe->mutable_baseline_overall());
    for (const EvaluationClip& c : ev.clips) {
      pb::EvaluationClip* pcl = pe->add_clips();
      pcl->set_file(c.file);
      pcl->set_group(c.group);
      pcl->set_label(c.label);
      pcl->set_predicted_valence(c.predicted.valence);
      pcl->set_predicted_arousal(c.predicted.arousal);
    }
  }
}

// ---------------------------------------------------------------------------
// Proto -> model. Every count read from the file is hostile: each is checked
// against the data actually present before it sizes anything.

constexpr uint32_t kMaxCount = 1u << 24;

Status ToModel(const pb::Matrix& p, Eigen::MatrixXd* out) {
  const uint64_t n = uint64_t{p.rows()} * p.cols();
  if (p.rows() > kMaxCount || p.cols() > kMaxCount || n != static_cast<uint64_t>(p.values_size())) {
    return InvalidArgumentError("matrix of " + std::to_string(p.rows()) + " x " +
                                std::to_string(p.cols()) + " holds " +
                                std::to_string(p.values_size()) + " values");
  }
  out->resize(p.rows(), p.cols());
  for (uint32_t r = 0; r < p.rows(); ++r) {
    for (uint32_t c = 0; c < p.cols(); ++c) (*out)(r, c) = p.values(r * p.cols() + c);
  }
  return Status::Ok();
}

Eigen::VectorXd ToVector(const google::protobuf::RepeatedField<double>& v) {
  Eigen::VectorXd out(v.size());
  for (int i = 0; i < v.size(); ++i) out[i] = v.Get(i);
  return out;
}

Status CheckCount(uint32_t value, const char* what, int* out) {
  if (value > kMaxCount) {
    return InvalidArgumentError(std::string(what) + " " + std::to_string(value) +
                                " is implausibly large");
  }
  *out = static_cast<int>(value);
  return Status::Ok();
}

Status ToModel(const pb::PoseDescriptor& p, PoseDescriptor* out) {
  if (p.bone_rotations_size() != 4 * kNumPoseBones) {
    return InvalidArgumentError("pose has " + std::to_string(p.bone_rotations_size()) +
                                " rotation values, expected " + std::to_string(4 * kNumPoseBones));
  }
  out->height = p.height();
  for (int b = 0; b < kNumPoseBones; ++b) {
    const double* q = p.bone_rotations().data() + 4 * b;
    out->bones[b] = Eigen::Quaterniond(q[3], q[0], q[1], q[2]);  // stored x y z w
  }
  return ValidatePoseDescriptor(*out);
}

Status ToModel(const pb::ClusterModel& p, ClusterModel* out) {
  CIRCUMPLEX_RETURN_IF_ERROR(
      CheckCount(p.training_windows(), "training windows", &out->training_windows));
  CIRCUMPLEX_RETURN_IF_ERROR(
      CheckCount(p.training_clips(), "training clips", &out->training_clips));
  out->uses_global = p.uses_global();
  if (out->uses_global) return Status::Ok();
  if (p.selected_features_size() > kNumDerivedFeatures) {
    return InvalidArgumentError("more selected features than the schema has");
  }
  for (const uint32_t f : p.selected_features()) {
    if (f >= static_cast<uint32_t>(kNumDerivedFeatures)) {
      return InvalidArgumentError("selected feature " + std::to_string(f) + " out of range");
    }
    out->selection.selected.push_back(static_cast<int>(f));
  }
  out->selection.used_fallback = p.used_fallback();
  if (p.selection_size() > kNumDerivedFeatures) {
    return InvalidArgumentError("selection table longer than the schema");
  }
  for (const pb::FeatureSelectionRow& r : p.selection()) {
    FeatureSelectionRow row;
    CIRCUMPLEX_RETURN_IF_ERROR(CheckCount(r.effective_groups(), "count", &row.effective_groups));
    CIRCUMPLEX_RETURN_IF_ERROR(CheckCount(r.evaluable_groups(), "count", &row.evaluable_groups));
    CIRCUMPLEX_RETURN_IF_ERROR(
        CheckCount(r.consistent_emotions(), "count", &row.consistent_emotions));
    CIRCUMPLEX_RETURN_IF_ERROR(
        CheckCount(r.evaluable_emotions(), "count", &row.evaluable_emotions));
    row.mean_effective_std = r.mean_effective_std();
    row.mean_consistent_std = r.mean_consistent_std();
    row.score = r.score();
    row.effective = r.effective();
    row.consistent = r.consistent();
    row.kept = r.kept();
    if (r.reason() > static_cast<uint32_t>(SelectionReason::kNotEvaluable)) {
      return InvalidArgumentError("unknown selection reason " + std::to_string(r.reason()));
    }
    row.reason = static_cast<SelectionReason>(r.reason());
    out->selection.rows.push_back(row);
  }
  out->pca.mean = ToVector(p.pca().mean());
  CIRCUMPLEX_RETURN_IF_ERROR(
      ToModel(p.pca().components(), &out->pca.components).WithContext("pca components"));
  out->pca.variances = ToVector(p.pca().variances());
  out->pca.total_variance = p.pca().total_variance();
  const pb::RbfRegression& r = p.regression();
  CIRCUMPLEX_RETURN_IF_ERROR(
      ToModel(r.centers(), &out->regression.centers).WithContext("regression centres"));
  out->regression.sigma = r.sigma();
  out->regression.bias = Eigen::Vector2d(r.bias_valence(), r.bias_arousal());
  CIRCUMPLEX_RETURN_IF_ERROR(
      ToModel(r.linear(), &out->regression.linear).WithContext("regression linear weights"));
  CIRCUMPLEX_RETURN_IF_ERROR(
      ToModel(r.rbf(), &out->regression.rbf).WithContext("regression kernel weights"));
  CIRCUMPLEX_RETURN_IF_ERROR(ToModel(p.exemplars(), &out->exemplars).WithContext("exemplars"));
  CIRCUMPLEX_RETURN_IF_ERROR(
      ToModel(p.exemplar_points(), &out->exemplar_points).WithContext("exemplar points"));
  out->exemplar_bandwidth = p.exemplar_bandwidth();
  out->exemplar_scale = ToVector(p.exemplar_scale());
  return Status::Ok();
}

Status ToModel(const pb::CueRidge& p, CueRidge* out) {
  if (p.columns_size() > kNumDerivedFeatures) {
    return InvalidArgumentError("more cue columns than the schema has");
  }
  for (const uint32_t c : p.columns()) {
    if (c >= static_cast<uint32_t>(kNumDerivedFeatures)) {
      return InvalidArgumentError("cue column " + std::to_string(c) + " out of range");
    }
    out->columns.push_back(static_cast<int>(c));
  }
  out->log_offset = ToVector(p.log_offset());
  out->mean = ToVector(p.mean());
  out->scale = ToVector(p.scale());
  out->bias = Eigen::Vector2d(p.bias_valence(), p.bias_arousal());
  CIRCUMPLEX_RETURN_IF_ERROR(ToModel(p.weights(), &out->weights).WithContext("weights"));
  CIRCUMPLEX_RETURN_IF_ERROR(
      ToModel(p.training_rows(), &out->training_rows).WithContext("training rows"));
  out->novelty_reference = p.novelty_reference();
  return Status::Ok();
}

Status ToModel(const pb::EvaluationFigures& p, EvaluationFigures* out) {
  out->label = p.label();
  out->point = {p.valence(), p.arousal()};
  CIRCUMPLEX_RETURN_IF_ERROR(CheckCount(p.num_clips(), "clip count", &out->num_clips));
  out->mean_predicted = {p.mean_predicted_valence(), p.mean_predicted_arousal()};
  out->mean_distance = p.mean_distance();
  out->quadrant_accuracy = p.quadrant_accuracy();
  out->arousal_sign_accuracy = p.arousal_sign_accuracy();
  out->valence_sign_accuracy = p.valence_sign_accuracy();
  out->neutral = p.neutral();
  return Status::Ok();
}

// Bundle header fields: the feature schema (which must be this engine's, or
// every feature index below would mean something else), the analysis
// settings and the normalisation.
Status ReadSchemaAndNormalization(const pb::ModelBundle& b, Model* model) {
  int schema_version = 0;
  CIRCUMPLEX_RETURN_IF_ERROR(
      CheckCount(b.feature_schema_version(), "feature schema version", &schema_version));
  model->feature_schema_version = schema_version;
  if (schema_version != kFeatureSchemaVersion) {
    return FailedPreconditionError("bundle uses feature schema version " +
                                   std::to_string(schema_version) +
                                   ", this engine computes version " +
                                   std::to_string(kFeatureSchemaVersion) + " (retrain the model)");
  }
  model->feature_names.assign(b.feature_names().begin(), b.feature_names().end());
  model->analysis_rate_hz = b.analysis_rate_hz();
  CIRCUMPLEX_RETURN_IF_ERROR(CheckCount(b.window_frames(), "window frames", &model->window_frames));
  model->normalization.min = ToVector(b.normalization().min());
  model->normalization.max = ToVector(b.normalization().max());
  return Status::Ok();
}

// Pose clusters: one weight per pose bone, and one size per medoid.
Status ToModel(const pb::PoseClusters& pc, PoseClusters* out) {
  if (pc.bone_weights_size() != kNumPoseBones) {
    return InvalidArgumentError("pose clusters: " + std::to_string(pc.bone_weights_size()) +
                                " bone weights, expected " + std::to_string(kNumPoseBones));
  }
  out->height_weight = pc.height_weight();
  for (int i = 0; i < kNumPoseBones; ++i) out->bone_weights[i] = pc.bone_weights(i);
  if (pc.sizes_size() != pc.medoids_size()) {
    return InvalidArgumentError("pose clusters: " + std::to_string(pc.medoids_size()) +
                                " medoids but " + std::to_string(pc.sizes_size()) + " sizes");
  }
  out->medoids.resize(pc.medoids_size());
  for (int i = 0; i < pc.medoids_size(); ++i) {
    CIRCUMPLEX_RETURN_IF_ERROR(
        ToModel(pc.medoids(i), &out->medoids[i]).WithContext("pose cluster " + std::to_string(i)));
    int size = 0;
    CIRCUMPLEX_RETURN_IF_ERROR(CheckCount(pc.sizes(i), "cluster size", &size));
    out->sizes.push_back(size);
  }
  return Status::Ok();
}

// Per-cluster models, then the global one; errors name the cluster.
Status ReadClusterModels(const pb::ModelBundle& b, Model* model) {
  model->cluster_models.resize(b.cluster_models_size());
  for (int i = 0; i < b.cluster_models_size(); ++i) {
    CIRCUMPLEX_RETURN_IF_ERROR(ToModel(b.cluster_models(i), &model->cluster_models[i])
                                   .WithContext("cluster " + std::to_string(i)));
  }
  return ToModel(b.global_model(), &model->global).WithContext("global model");
}

Status ToModel(const pb::EmotionCenter& p, EmotionCentre* e) {
  e->label = p.label();
  e->point = {p.valence(), p.arousal()};
  CIRCUMPLEX_RETURN_IF_ERROR(CheckCount(p.num_clips(), "clip count", &e->num_clips));
  e->mean_raw_features = ToVector(p.mean_raw_features());
  e->mean_normalized_features = ToVector(p.mean_normalized_features());
  CIRCUMPLEX_RETURN_IF_ERROR(
      ToModel(p.cluster_mean_normalized_features(), &e->cluster_mean_normalized)
          .WithContext("emotion '" + e->label + "'"));
  for (const uint32_t n : p.cluster_windows()) {
    int count = 0;
    CIRCUMPLEX_RETURN_IF_ERROR(CheckCount(n, "window count", &count));
    e->cluster_windows.push_back(count);
  }
  return Status::Ok();
}

// Training options. `clusters` supplies the pose-distance weights, which the
// bundle stores once, with the clusters.
Status ToModel(const pb::TrainingOptions& po, const PoseClusters& clusters, TrainingOptions* o) {
  CIRCUMPLEX_RETURN_IF_ERROR(CheckCount(po.window_stride(), "window stride", &o->window_stride));
  CIRCUMPLEX_RETURN_IF_ERROR(CheckCount(po.pose_stride(), "pose stride", &o->pose_stride));
  CIRCUMPLEX_RETURN_IF_ERROR(
      CheckCount(po.num_clusters(), "cluster count", &o->clustering.num_clusters));
  CIRCUMPLEX_RETURN_IF_ERROR(
      CheckCount(po.max_cluster_poses(), "max cluster poses", &o->clustering.max_poses));
  CIRCUMPLEX_RETURN_IF_ERROR(
      CheckCount(po.min_cluster_clips(), "min cluster clips", &o->min_cluster_clips));
  o->clustering.weights = clusters.weights();
  o->selection.effective_threshold = po.effective_threshold();
  o->selection.effective_fraction = po.effective_fraction();
  o->selection.consistent_threshold = po.consistent_threshold();
  o->selection.consistent_fraction = po.consistent_fraction();
  CIRCUMPLEX_RETURN_IF_ERROR(
      CheckCount(po.min_features(), "min features", &o->selection.min_features));
  o->pca.enabled = po.pca_enabled();
  o->pca.variance_fraction = po.pca_variance();
  o->regression.ridge = po.ridge();
  if (po.fit_target() > static_cast<uint32_t>(FitTarget::kClipMeans)) {
    return InvalidArgumentError("unknown fit target " + std::to_string(po.fit_target()));
  }
  o->fit_target = static_cast<FitTarget>(po.fit_target());
  if (po.predictor() > static_cast<uint32_t>(Predictor::kCueRidge)) {
    return InvalidArgumentError("unknown predictor " + std::to_string(po.predictor()));
  }
  o->predictor = static_cast<Predictor>(po.predictor());
  o->exemplar_bandwidth_scale = po.exemplar_bandwidth_scale();
  o->exemplar_standardize = po.exemplar_standardize();
  // A zero offset marks a bundle older than the cue ridge (no valid bundle
  // has one): its options keep the defaults.
  if (po.cue_log_offset_fraction() != 0.0) {
    o->cue.ridge = po.cue_ridge();
    o->cue.log_offset_fraction = po.cue_log_offset_fraction();
  }
  return Status::Ok();
}

Status ToModel(const pb::TrainingData& pd, TrainingDataInfo* d) {
  d->manifest_hash = pd.manifest_hash();
  d->clips_hash = pd.clips_hash();
  CIRCUMPLEX_RETURN_IF_ERROR(CheckCount(pd.num_clips(), "clip count", &d->num_clips));
  CIRCUMPLEX_RETURN_IF_ERROR(CheckCount(pd.num_windows(), "window count", &d->num_windows));
  d->groups.assign(pd.groups().begin(), pd.groups().end());
  d->labels.assign(pd.labels().begin(), pd.labels().end());
  return Status::Ok();
}

// The leave-one-group-out evaluation stored with the model.
Status ToModel(const pb::Evaluation& pe, Evaluation* ev) {
  CIRCUMPLEX_RETURN_IF_ERROR(CheckCount(pe.num_folds(), "fold count", &ev->num_folds));
  for (const auto& f : pe.labels()) {
    CIRCUMPLEX_RETURN_IF_ERROR(ToModel(f, &ev->labels.emplace_back()));
  }
  CIRCUMPLEX_RETURN_IF_ERROR(ToModel(pe.overall(), &ev->overall));
  for (const auto& f : pe.baseline_labels()) {
    CIRCUMPLEX_RETURN_IF_ERROR(ToModel(f, &ev->baseline_labels.emplace_back()));
  }
  CIRCUMPLEX_RETURN_IF_ERROR(ToModel(pe.baseline_overall(), &ev->baseline_overall));
  for (const pb::EvaluationClip& c : pe.clips()) {
    ev->clips.push_back(EvaluationClip{c.file(), c.group(), c.label(),
                                       AffectPoint{c.predicted_valence(), c.predicted_arousal()}});
  }
  return Status::Ok();
}

// The whole bundle, section by section in message order; the first error
// wins.
Status ToModel(const pb::ModelBundle& b, Model* model) {
  CIRCUMPLEX_RETURN_IF_ERROR(ReadSchemaAndNormalization(b, model));
  CIRCUMPLEX_RETURN_IF_ERROR(ToModel(b.pose_clusters(), &model->clusters));
  CIRCUMPLEX_RETURN_IF_ERROR(ReadClusterModels(b, model));
  for (const pb::EmotionCenter& p : b.emotions()) {
    EmotionCentre e;
    CIRCUMPLEX_RETURN_IF_ERROR(ToModel(p, &e));
    model->emotions.push_back(std::move(e));
  }
  CIRCUMPLEX_RETURN_IF_ERROR(ToModel(b.training_options(), model->clusters, &model->options));
  if (b.has_cue_ridge()) {
    CIRCUMPLEX_RETURN_IF_ERROR(ToModel(b.cue_ridge(), &model->cue_ridge).WithContext("cue ridge"));
  }
  CIRCUMPLEX_RETURN_IF_ERROR(ToModel(b.training_data(), &model->training_data));
  if (b.has_evaluation()) {
    Evaluation ev;
    CIRCUMPLEX_RETURN_IF_ERROR(ToModel(b.evaluation(), &ev));
    model->evaluation = std::move(ev);
  }
  return Status::Ok();
}

// Parses and checks the envelope (size, wire format, magic, version).
Status ParseEnvelope(std::string_view bytes, pb::ModelBundle* bundle) {
  if (bytes.size() > kMaxBundleBytes) {
    return OutOfRangeError("bundle of " + std::to_string(bytes.size()) +
                           " bytes exceeds the limit of " + std::to_string(kMaxBundleBytes));
  }
  if (bytes.empty()) return InvalidArgumentError("empty file, not a model bundle");
  // Protobuf logs invalid UTF-8 in string fields to stderr; the engine does
  // not log, and the failure comes back as a Status anyway.
  const google::protobuf::LogSilencer silence;
  if (!bundle->ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    return DataLossError("not a model bundle (corrupt or truncated protobuf data)");
  }
  if (bundle->magic() != kBundleMagic) {
    return InvalidArgumentError("not a model bundle (magic tag missing)");
  }
  if (bundle->format_version() != static_cast<uint32_t>(kBundleFormatVersion)) {
    return FailedPreconditionError(
        "unsupported bundle format version " + std::to_string(bundle->format_version()) +
        " (this engine reads version " + std::to_string(kBundleFormatVersion) + ")");
  }
  return Status::Ok();
}

}  // namespace

Result<std::string> SerializeBundle(const Model& model) {
  CIRCUMPLEX_RETURN_IF_ERROR(ValidateModel(model).WithContext("refusing to save model"));
  pb::ModelBundle bundle;
  ToProto(model, &bundle);
  std::string out;
  {
    google::protobuf::io::StringOutputStream stream(&out);
    google::protobuf::io::CodedOutputStream coded(&stream);
    coded.SetSerializationDeterministic(true);
    if (!bundle.SerializeToCodedStream(&coded)) {
      return InternalError("protobuf serialisation of the bundle failed");
    }
  }
  return out;
}

Status SaveBundle(const Model& model, const std::string& path) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(const std::string bytes, SerializeBundle(model));
  // Temporary file beside the target so rename stays on one file system.
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return InvalidArgumentError(path + ": cannot write (" + tmp + ")");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      return InvalidArgumentError(path + ": write failed");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    return InvalidArgumentError(path + ": cannot replace: " + ec.message());
  }
  return Status::Ok();
}

Result<std::shared_ptr<const Model>> ParseBundle(std::string_view bytes, std::string_view source) {
  const std::string context(source);
  pb::ModelBundle bundle;
  CIRCUMPLEX_RETURN_IF_ERROR(ParseEnvelope(bytes, &bundle).WithContext(context));
  auto model = std::make_shared<Model>();
  CIRCUMPLEX_RETURN_IF_ERROR(ToModel(bundle, model.get()).WithContext(context));
  CIRCUMPLEX_RETURN_IF_ERROR(ValidateModel(*model).WithContext(context));
  return std::shared_ptr<const Model>(std::move(model));
}

Result<std::string> ReadBundleBytes(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return NotFoundError(path + ": cannot read bundle: " + ec.message());
  if (size > kMaxBundleBytes) {
    return OutOfRangeError(path + ": bundle of " + std::to_string(size) +
                           " bytes exceeds the limit of " + std::to_string(kMaxBundleBytes));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": cannot open bundle");
  std::string bytes(static_cast<size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (in.gcount() != static_cast<std::streamsize>(size)) {
    return DataLossError(path + ": short read");
  }
  return bytes;
}

Result<std::shared_ptr<const Model>> LoadBundle(const std::string& path) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(const std::string bytes, ReadBundleBytes(path));
  return ParseBundle(bytes, path);
}

Result<std::string> BundleToJson(std::string_view bytes, std::string_view source) {
  CIRCUMPLEX_RETURN_IF_ERROR(ParseBundle(bytes, source).status());
  pb::ModelBundle bundle;
  CIRCUMPLEX_RETURN_IF_ERROR(ParseEnvelope(bytes, &bundle).WithContext(std::string(source)));
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = false;
  std::string json;
  const auto status = google::protobuf::util::MessageToJsonString(bundle, &json, options);
  if (!status.ok()) return InternalError("JSON conversion failed: " + status.ToString());
  return json;
}

}  // namespace circumplex
