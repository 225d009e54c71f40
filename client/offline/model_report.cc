#include "client/offline/model_report.h"

#include <string>

#include "engine/features/features.h"

namespace circumplex::offline {
namespace {

std::string Point(const AffectPoint& p) {
  char buf[48];
  std::snprintf(buf, sizeof(buf), "(%+.2f, %+.2f)", p.valence, p.arousal);
  return buf;
}

nlohmann::ordered_json FiguresToJson(const EvaluationFigures& f) {
  nlohmann::ordered_json j;
  if (!f.label.empty()) {
    j["label"] = f.label;
    j["valence"] = f.point.valence;
    j["arousal"] = f.point.arousal;
    j["neutral"] = f.neutral;
  }
  j["clips"] = f.num_clips;
  j["mean_predicted_valence"] = f.mean_predicted.valence;
  j["mean_predicted_arousal"] = f.mean_predicted.arousal;
  j["mean_distance"] = f.mean_distance;
  j["quadrant_accuracy"] = f.quadrant_accuracy;
  j["arousal_sign_accuracy"] = f.arousal_sign_accuracy;
  j["valence_sign_accuracy"] = f.valence_sign_accuracy;
  return j;
}

double DistanceReduction(const Evaluation& ev) {
  const double base = ev.baseline_overall.mean_distance;
  return base > 0 ? 1.0 - ev.overall.mean_distance / base : 0.0;
}

void PrintModelSelection(const char* name, const ClusterModel& m, SelectionTableMode mode,
                         std::FILE* out) {
  std::fprintf(out, "\n%s: %d windows from %d clips", name, m.training_windows, m.training_clips);
  if (m.uses_global) {
    std::fprintf(out, ": too little data, analysed with the global model\n");
    return;
  }
  std::fprintf(out, ": %zu features selected, PCA %d -> %d\n", m.selection.selected.size(),
               m.pca.input_dim(), m.pca.output_dim());
  if (m.selection.used_fallback) {
    int strict = 0;
    for (const FeatureSelectionRow& r : m.selection.rows) {
      strict += r.reason == SelectionReason::kEffectiveAndConsistent;
    }
    std::fprintf(out,
                 "  NOTE: only %d feature(s) were effective and consistent; the top-k "
                 "fallback added the best-scoring others to reach %zu.\n",
                 strict, m.selection.selected.size());
  }
  if (mode == SelectionTableMode::kNone) return;
  std::fprintf(out, "  %-40s %9s %8s %10s %8s  %s\n", "feature", "effective", "eff.std",
               "consistent", "con.std", "verdict");
  const auto& schema = FeatureSchema();
  for (size_t f = 0; f < m.selection.rows.size() && f < schema.size(); ++f) {
    const FeatureSelectionRow& r = m.selection.rows[f];
    if (mode == SelectionTableMode::kKept && !r.kept) continue;
    char eff[16], con[16];
    std::snprintf(eff, sizeof(eff), "%d/%d", r.effective_groups, r.evaluable_groups);
    std::snprintf(con, sizeof(con), "%d/%d", r.consistent_emotions, r.evaluable_emotions);
    std::fprintf(out, "  %-40s %9s %8.3f %10s %8.3f  %s%s\n", schema[f].name, eff,
                 r.mean_effective_std, con, r.mean_consistent_std,
                 r.kept ? "KEPT: " : "dropped: ", SelectionReasonName(r.reason));
  }
}

nlohmann::ordered_json ClusterSelectionJson(const ClusterModel& m) {
  nlohmann::ordered_json j;
  j["training_windows"] = m.training_windows;
  j["training_clips"] = m.training_clips;
  j["uses_global"] = m.uses_global;
  if (m.uses_global) return j;
  j["used_fallback"] = m.selection.used_fallback;
  j["pca_components"] = m.pca.output_dim();
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  const auto& schema = FeatureSchema();
  for (size_t f = 0; f < m.selection.rows.size() && f < schema.size(); ++f) {
    const FeatureSelectionRow& r = m.selection.rows[f];
    nlohmann::ordered_json row;
    row["feature"] = schema[f].name;
    row["effective_groups"] = r.effective_groups;
    row["evaluable_groups"] = r.evaluable_groups;
    row["mean_effective_std"] = r.mean_effective_std;
    row["consistent_emotions"] = r.consistent_emotions;
    row["evaluable_emotions"] = r.evaluable_emotions;
    row["mean_consistent_std"] = r.mean_consistent_std;
    row["score"] = r.score;
    row["kept"] = r.kept;
    row["reason"] = SelectionReasonName(r.reason);
    rows.push_back(row);
  }
  j["features"] = rows;
  return j;
}

}  // namespace

void PrintEvaluation(const Evaluation& ev, std::FILE* out) {
  std::fprintf(out,
               "leave-one-group-out: %d folds; baseline = always the training folds' mean "
               "point\n",
               ev.num_folds);
  std::fprintf(out, "%-16s %-16s %5s  %-16s %8s %8s %8s | %8s %8s\n", "label", "labelled", "clips",
               "mean predicted", "distance", "quadrant", "arousal", "base.dist", "base.quad");
  for (size_t i = 0; i < ev.labels.size(); ++i) {
    const EvaluationFigures& f = ev.labels[i];
    const EvaluationFigures* b = i < ev.baseline_labels.size() ? &ev.baseline_labels[i] : &f;
    std::string name = f.label + (f.neutral ? " (neutral)" : "");
    std::fprintf(out, "%-16s %-16s %5d  %-16s %8.3f %7.0f%% %7.0f%% | %8.3f %8.0f%%\n",
                 name.c_str(), Point(f.point).c_str(), f.num_clips, Point(f.mean_predicted).c_str(),
                 f.mean_distance, 100 * f.quadrant_accuracy, 100 * f.arousal_sign_accuracy,
                 b->mean_distance, 100 * b->quadrant_accuracy);
  }
  const EvaluationFigures& o = ev.overall;
  const EvaluationFigures& b = ev.baseline_overall;
  std::fprintf(out, "%-16s %-16s %5d  %-16s %8.3f %7.0f%% %7.0f%% | %8.3f %8.0f%%\n", "overall", "",
               o.num_clips, Point(o.mean_predicted).c_str(), o.mean_distance,
               100 * o.quadrant_accuracy, 100 * o.arousal_sign_accuracy, b.mean_distance,
               100 * b.quadrant_accuracy);
  std::fprintf(out,
               "(overall quadrant and sign accuracies count non-neutral labels only; distance "
               "counts every clip)\n");
  const AccuracyGoals goals;
  const double reduction = DistanceReduction(ev);
  auto verdict = [](bool met) { return met ? "met" : "MISSED"; };
  std::fprintf(out, "goal: quadrant accuracy >= %.0f%%: %.1f%% %s\n", 100 * goals.quadrant_accuracy,
               100 * o.quadrant_accuracy, verdict(o.quadrant_accuracy >= goals.quadrant_accuracy));
  std::fprintf(out, "goal: arousal sign >= %.0f%%: %.1f%% %s\n", 100 * goals.arousal_sign_accuracy,
               100 * o.arousal_sign_accuracy,
               verdict(o.arousal_sign_accuracy >= goals.arousal_sign_accuracy));
  std::fprintf(out, "goal: distance >= %.0f%% below baseline: %.3f vs %.3f, %.1f%% below %s\n",
               100 * goals.distance_reduction, o.mean_distance, b.mean_distance, 100 * reduction,
               verdict(reduction >= goals.distance_reduction));
}

nlohmann::ordered_json EvaluationToJson(const Evaluation& ev) {
  nlohmann::ordered_json j;
  j["folds"] = ev.num_folds;
  nlohmann::ordered_json labels = nlohmann::ordered_json::array();
  for (size_t i = 0; i < ev.labels.size(); ++i) {
    nlohmann::ordered_json l = FiguresToJson(ev.labels[i]);
    if (i < ev.baseline_labels.size()) l["baseline"] = FiguresToJson(ev.baseline_labels[i]);
    labels.push_back(l);
  }
  j["labels"] = labels;
  j["overall"] = FiguresToJson(ev.overall);
  j["baseline_overall"] = FiguresToJson(ev.baseline_overall);
  j["distance_reduction"] = DistanceReduction(ev);
  nlohmann::ordered_json clips = nlohmann::ordered_json::array();
  for (const EvaluationClip& c : ev.clips) {
    clips.push_back({{"file", c.file},
                     {"group", c.group},
                     {"label", c.label},
                     {"predicted_valence", c.predicted.valence},
                     {"predicted_arousal", c.predicted.arousal}});
  }
  j["clips"] = clips;
  return j;
}

void PrintSelectionTables(const Model& model, SelectionTableMode mode, std::FILE* out) {
  PrintModelSelection("global model", model.global, mode, out);
  for (size_t c = 0; c < model.cluster_models.size(); ++c) {
    const std::string name = "cluster " + std::to_string(c);
    PrintModelSelection(name.c_str(), model.cluster_models[c], mode, out);
  }
}

nlohmann::ordered_json SelectionToJson(const Model& model) {
  nlohmann::ordered_json j;
  j["global"] = ClusterSelectionJson(model.global);
  nlohmann::ordered_json clusters = nlohmann::ordered_json::array();
  for (const ClusterModel& m : model.cluster_models) clusters.push_back(ClusterSelectionJson(m));
  j["clusters"] = clusters;
  return j;
}

void PrintClusterSummary(const Model& model, std::FILE* out) {
  std::fprintf(out, "%-8s %10s %8s %8s  %-10s %9s %4s %8s\n", "cluster", "poses", "windows",
               "clips", "model", "features", "pca", "fallback");
  auto row = [&](const std::string& name, int poses, const ClusterModel& m) {
    const char* poses_text = poses < 0 ? "-" : nullptr;
    char poses_buf[16];
    if (!poses_text) {
      std::snprintf(poses_buf, sizeof(poses_buf), "%d", poses);
      poses_text = poses_buf;
    }
    if (m.uses_global) {
      std::fprintf(out, "%-8s %10s %8d %8d  %-10s %9s %4s %8s\n", name.c_str(), poses_text,
                   m.training_windows, m.training_clips, "global", "-", "-", "-");
    } else {
      std::fprintf(out, "%-8s %10s %8d %8d  %-10s %9zu %4d %8s\n", name.c_str(), poses_text,
                   m.training_windows, m.training_clips, "own", m.selection.selected.size(),
                   m.pca.output_dim(), m.selection.used_fallback ? "yes" : "no");
    }
  };
  row("global", -1, model.global);
  for (size_t c = 0; c < model.cluster_models.size(); ++c) {
    row(std::to_string(c), model.clusters.sizes[c], model.cluster_models[c]);
  }
}

}  // namespace circumplex::offline
