// Motion -> emotion regression (paper section 3.3, Eq. 1-2; ALGORITHM.md 5).
//
//   e = w0 + sum_i w_i f_i + sum_k lambda_k phi(||f - f_k||),
//   phi(r) = exp(-r^2 / (2 sigma^2)),
//
// fitted for valence and arousal together (two output columns). Centres f_k
// are given by the trainer (the mean feature vector per emotion label); sigma
// is the mean pairwise distance between the centres, or 1 when there are
// fewer than 2 centres or they coincide (mean distance < 1e-9). The weights
// minimise ||A w - y||^2 + ridge * ||w without w0||^2 (w0 is not shrunk, so
// the mean is free), solved as a stacked least-squares problem with
// column-pivoting QR, which avoids squaring the condition number of the
// Gaussian kernel columns. Predict clamps into the unit disk, as the paper
// does for out-of-range predictions.
#ifndef CIRCUMPLEX_ENGINE_MODEL_RBF_REGRESSION_H_
#define CIRCUMPLEX_ENGINE_MODEL_RBF_REGRESSION_H_

#include <Eigen/Core>

#include "engine/common/status.h"
#include "engine/model/emotion_space.h"

namespace circumplex {

struct RbfRegressionOptions {
  double ridge = 1e-3;  // >= 0; on all weights but w0
};

struct RbfRegression {
  Eigen::MatrixXd centers;                         // K x d
  double sigma = 1.0;                              // > 0, feature units
  Eigen::Vector2d bias = Eigen::Vector2d::Zero();  // w0 (valence, arousal)
  Eigen::MatrixXd linear;                          // d x 2, w_i
  Eigen::MatrixXd rbf;                             // K x 2, lambda_k

  int input_dim() const { return static_cast<int>(linear.rows()); }
  int num_centers() const { return static_cast<int>(centers.rows()); }
  // d >= 1; centers K x d, linear d x 2, rbf K x 2; sigma > 0; all finite.
  Status Validate() const;
  // Unclamped model output (valence, arousal); `f` has input_dim() entries.
  Eigen::Vector2d Evaluate(const Eigen::VectorXd& f) const;
  // Evaluate clamped into the unit disk.
  AffectPoint Predict(const Eigen::VectorXd& f) const;
};

// `features`: N x d training rows; `targets`: N x 2 (valence, arousal);
// `centers`: K x d (K may be 0: a linear model). Fails on size mismatches,
// non-finite values, no rows, or a negative ridge.
Result<RbfRegression> FitRbfRegression(const Eigen::MatrixXd& features,
                                       const Eigen::MatrixXd& targets,
                                       const Eigen::MatrixXd& centers,
                                       const RbfRegressionOptions& options = {});

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MODEL_RBF_REGRESSION_H_
