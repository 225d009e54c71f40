// Per-feature min-max normalisation into [0, 1] (ALGORITHM.md section 2).
//
// The ranges are learned from the training rows and stored in the bundle, so
// analysis of new clips uses exactly the training scale (the paper's
// thresholds 0.21 / 0.2 in section 3 are on this scale). New input outside
// the training range is clamped to [0, 1]. A feature that was constant in
// training (max == min) carries no information; it maps to 0.5, the middle,
// so it neither looks extreme nor breaks a division.
#ifndef CIRCUMPLEX_ENGINE_MODEL_NORMALIZATION_H_
#define CIRCUMPLEX_ENGINE_MODEL_NORMALIZATION_H_

#include <Eigen/Core>

#include "engine/common/status.h"

namespace circumplex {

struct FeatureNormalization {
  Eigen::VectorXd min;  // per feature (column), raw units
  Eigen::VectorXd max;  // per feature, >= min

  int num_features() const { return static_cast<int>(min.size()); }
  // Equal non-zero sizes, finite values, min <= max.
  Status Validate() const;
  // Maps each column of `rows` (rows x num_features) into [0, 1] with
  // clamping; constant features give 0.5. Non-finite inputs give 0.5 too
  // (callers validate; this keeps the output in range).
  Eigen::MatrixXd Apply(const Eigen::MatrixXd& rows) const;
  Eigen::VectorXd ApplyRow(const Eigen::VectorXd& row) const;
  // The same map of one row without the clamp, so that a value outside
  // [0, 1] says how far past the training range the feature lies (what an
  // edit aims from, what an explanation shows). Constant features give 0.5;
  // a non-finite input stays non-finite.
  Eigen::VectorXd ApplyRowUnclamped(const Eigen::VectorXd& row) const;
};

// Learns min and max per column. Fails on no rows, no columns or a
// non-finite value.
Result<FeatureNormalization> FitNormalization(const Eigen::MatrixXd& rows);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MODEL_NORMALIZATION_H_
