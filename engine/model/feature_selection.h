// Effective and consistent features (paper section 3.2, ALGORITHM.md 3).
//
// Input: for one pose cluster, the clip-level mean f(p, e) of every
// normalised feature per group p (performer in the paper, motion content in
// our manifest) and emotion e, with a mask of which (p, e) cells have data.
//
// - Effective for group p: std over the emotions present for p of f(p, e)
//   >= effective_threshold. Overall effective: for at least
//   effective_fraction of the groups that have >= 2 emotions.
// - Consistent for emotion e: std over the groups present for e of f(p, e)
//   <= consistent_threshold. Overall consistent: for at least
//   consistent_fraction of the emotions that have >= 2 groups.
// - Selected = effective and consistent.
//
// std is the sample standard deviation (N - 1, MATLAB's std, which the paper
// used) unless options say otherwise. If fewer than min_features are
// selected, the best-scoring others are added until min_features are kept,
// score = mean effective std / mean consistent std (effectiveness over
// inconsistency), and `used_fallback` says so. Every feature gets a report
// row so the trainer can print why it was kept or dropped.
#ifndef CIRCUMPLEX_ENGINE_MODEL_FEATURE_SELECTION_H_
#define CIRCUMPLEX_ENGINE_MODEL_FEATURE_SELECTION_H_

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "engine/common/status.h"

namespace circumplex {

// f(p, e) per group, emotion and feature.
struct GroupEmotionTable {
  int num_groups = 0;
  int num_emotions = 0;
  // Row g * num_emotions + e holds f(g, e) over all features (columns).
  Eigen::MatrixXd means;
  // present[g * num_emotions + e] != 0 when group g has clips of emotion e;
  // rows of absent cells are ignored.
  std::vector<uint8_t> present;

  int num_features() const { return static_cast<int>(means.cols()); }
  int Row(int group, int emotion) const { return group * num_emotions + emotion; }
  bool Present(int group, int emotion) const { return present[Row(group, emotion)] != 0; }
  // Sizes consistent (means rows == present size == groups x emotions),
  // present values finite.
  Status Validate() const;
};

struct FeatureSelectionOptions {
  double effective_threshold = 0.21;  // std over emotions, normalised units
  double effective_fraction = 0.75;   // of evaluable groups (paper: 7 of 9)
  double consistent_threshold = 0.2;  // std over groups
  double consistent_fraction = 0.8;   // of evaluable emotions (paper: 10 of 12)
  int min_features = 8;               // fallback below this
  bool sample_std = true;             // N - 1 (MATLAB); false: N
};

enum class SelectionReason : int {
  kEffectiveAndConsistent = 0,  // kept
  kFallback,                    // kept by the top-score fallback
  kNotEffective,
  kNotConsistent,
  kNeither,
  kNotEvaluable,  // no group with 2 emotions or no emotion with 2 groups
};
// "effective and consistent", "fallback (top score)", "not effective", ...
const char* SelectionReasonName(SelectionReason reason);

struct FeatureSelectionRow {
  int effective_groups = 0;          // groups where std over emotions >= threshold
  int evaluable_groups = 0;          // groups with >= 2 emotions present
  int consistent_emotions = 0;       // emotions where std over groups <= threshold
  int evaluable_emotions = 0;        // emotions with >= 2 groups present
  double mean_effective_std = 0.0;   // mean over evaluable groups
  double mean_consistent_std = 0.0;  // mean over evaluable emotions
  double score = 0.0;                // mean_effective_std / max(mean_consistent_std, 1e-9)
  bool effective = false;
  bool consistent = false;
  bool kept = false;
  SelectionReason reason = SelectionReason::kNotEvaluable;
};

struct FeatureSelection {
  std::vector<int> selected;  // kept feature columns, increasing
  // True when fewer than min_features were effective and consistent, so the
  // fallback ran (selected may still be short when too few are evaluable).
  bool used_fallback = false;
  std::vector<FeatureSelectionRow> rows;  // one per feature column
};

// Fails on an invalid table or options (thresholds negative or not finite,
// fractions outside [0, 1], min_features < 0).
Result<FeatureSelection> SelectFeatures(const GroupEmotionTable& table,
                                        const FeatureSelectionOptions& options = {});

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MODEL_FEATURE_SELECTION_H_
