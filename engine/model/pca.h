// Principal component analysis of the selected features (ALGORITHM.md 5).
//
// The paper reduced 31 selected features to the 20 components covering 95%
// of the variance and gained 15% accuracy. Fit centres the rows, takes the
// covariance (divided by rows - 1) and its eigen-decomposition
// (SelfAdjointEigenSolver), and keeps the fewest leading components whose
// variance reaches variance_fraction of the total. Eigenvectors are defined
// up to sign, so each component is flipped to make its largest-magnitude
// loading positive (ties: the lower feature index): refits on the same data
// give the same projection.
//
// Disabled, the model is the identity (mean 0, components = I), so callers
// need no special case.
#ifndef CIRCUMPLEX_ENGINE_MODEL_PCA_H_
#define CIRCUMPLEX_ENGINE_MODEL_PCA_H_

#include <Eigen/Core>

#include "engine/common/status.h"

namespace circumplex {

struct PcaOptions {
  bool enabled = true;
  double variance_fraction = 0.95;  // in (0, 1]
  int max_components = 0;           // 0: no cap
};

struct Pca {
  Eigen::VectorXd mean;         // input dimension d
  Eigen::MatrixXd components;   // d x k, orthonormal columns, leading first
  Eigen::VectorXd variances;    // k, variance along each component
  double total_variance = 0.0;  // trace of the covariance

  int input_dim() const { return static_cast<int>(mean.size()); }
  int output_dim() const { return static_cast<int>(components.cols()); }
  // Sizes consistent (d >= 1, 1 <= k <= d), values finite.
  Status Validate() const;
  // (rows - mean) * components: rows x k.
  Eigen::MatrixXd Project(const Eigen::MatrixXd& rows) const;
  Eigen::VectorXd ProjectRow(const Eigen::VectorXd& row) const;
};

// Fails on non-finite values, no columns, or (enabled) fewer than 2 rows,
// or bad options. Data with zero variance keeps one component.
Result<Pca> FitPca(const Eigen::MatrixXd& rows, const PcaOptions& options = {});

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MODEL_PCA_H_
