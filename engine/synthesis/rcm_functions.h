// RCM functions (paper section 3.4, ALGORITHM.md section 6): for every
// derived feature, a smooth function over the emotion disk that passes
// through the feature's mean at each trained emotion, so synthesis can ask
// what a feature "should" be at any point, not only at the trained words.
//
//   f(e) = w0 + w1 e_x + w2 e_y + sum_k lambda_k phi(|e - e_k|)
//   phi(r) = sqrt(1 + r^2 / sigma^2),  sigma = mean pairwise distance of the e_k
//
// fitted exactly at the centres with the polynomial side conditions
// sum lambda = 0, sum lambda e_k = 0 (one (K + 3) x (K + 3) solve for all
// features at once, since they share the centres).
//
// Per pose cluster, the centres are the emotions seen in that cluster with
// at least kMinCentreWindows training windows (a cell of three windows is
// noise, not a mean) and the values their cluster means; a cluster that
// analysis routes to the global model (ClusterModel::uses_global), or that
// keeps fewer than three usable centres, uses the global interpolant over
// every emotion's overall mean instead, so the features the stylizer edits
// for a window are always judged on the same model that analyses it.
// Every function covers all 121 columns: the spatial rules edit only the
// cluster's selected ones, the tempo rule all the tempo ones (rules.h).
//
// Fitting is a few microseconds per model, so Stylize fits per call; a
// server may keep one RcmFunctions per loaded bundle.
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_RCM_FUNCTIONS_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_RCM_FUNCTIONS_H_

#include <vector>

#include <Eigen/Core>

#include "engine/common/status.h"
#include "engine/model/emotion_space.h"
#include "engine/model/model.h"

namespace circumplex {

// Fewest training windows of an emotion in a cluster for its cluster mean
// to serve as an RCMF centre.
constexpr int kMinCentreWindows = 10;

// One multiquadric RBF interpolant with linear terms, for F outputs over
// K shared centres.
class RcmInterpolant final {
 public:
  // values: K x F, row k the outputs at centres[k]. Centres closer than 1e-9
  // are merged (values averaged). With fewer than three non-collinear
  // centres the linear terms are dropped (a constant plus RBFs); one centre
  // gives a constant. Errors: no centres, sizes that disagree, non-finite
  // input, or a singular system.
  static Result<RcmInterpolant> Fit(const std::vector<AffectPoint>& centres,
                                    const Eigen::MatrixXd& values);

  int num_outputs() const { return static_cast<int>(weights_.cols()); }
  int num_centres() const { return static_cast<int>(centres_.rows()); }
  double sigma() const { return sigma_; }
  // The F outputs at e.
  Eigen::VectorXd Evaluate(const AffectPoint& e) const;

 private:
  RcmInterpolant() = default;

  Eigen::MatrixX2d centres_;  // K x 2
  // (K + 3) x F: lambda_1..K, then w0, w1, w2 (zero when dropped).
  Eigen::MatrixXd weights_;
  double sigma_ = 1.0;
};

// The RCMFs of one model: one interpolant per pose cluster (or the shared
// global one), over all kNumDerivedFeatures normalised columns.
class RcmFunctions final {
 public:
  // `model` must be valid (ValidateModel).
  static Result<RcmFunctions> Fit(const Model& model);

  int num_clusters() const { return static_cast<int>(cluster_to_function_.size()); }
  // True when `cluster` uses the global interpolant.
  bool UsesGlobal(int cluster) const { return cluster_to_function_[cluster] == 0; }
  // RCMF_cluster(e), all 121 normalised columns.
  Eigen::VectorXd Evaluate(int cluster, const AffectPoint& e) const;
  // RCMF_cluster(to) - RCMF_cluster(from): the relative edit of a window in
  // `cluster` (exactly zero when from == to).
  Eigen::VectorXd Shift(int cluster, const AffectPoint& from, const AffectPoint& to) const;

 private:
  RcmFunctions() = default;

  std::vector<RcmInterpolant> functions_;  // [0] global, then per-cluster ones
  std::vector<int> cluster_to_function_;   // index into functions_
};

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_RCM_FUNCTIONS_H_
