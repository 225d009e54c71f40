#include "engine/synthesis/rcm_functions.h"

#include <cmath>
#include <string>

#include <Eigen/LU>
#include <Eigen/QR>

#include "engine/features/features.h"

namespace circumplex {
namespace {

constexpr double kMergeDistance = 1e-9;

double Multiquadric(double r, double sigma) { return std::sqrt(1.0 + (r * r) / (sigma * sigma)); }

}  // namespace

Result<RcmInterpolant> RcmInterpolant::Fit(const std::vector<AffectPoint>& centres,
                                           const Eigen::MatrixXd& values) {
  if (centres.empty()) return InvalidArgumentError("RCM function: no centres");
  if (values.rows() != static_cast<Eigen::Index>(centres.size()) || values.cols() == 0) {
    return InvalidArgumentError("RCM function: " + std::to_string(values.rows()) + " x " +
                                std::to_string(values.cols()) + " values for " +
                                std::to_string(centres.size()) + " centres");
  }
  if (!values.allFinite()) return InvalidArgumentError("RCM function: non-finite values");
  for (const AffectPoint& p : centres) {
    if (!std::isfinite(p.valence) || !std::isfinite(p.arousal)) {
      return InvalidArgumentError("RCM function: non-finite centre");
    }
  }

  // Merge coincident centres (two labels at one point would make the
  // kernel matrix singular).
  std::vector<Eigen::Vector2d> points;
  std::vector<Eigen::VectorXd> sums;
  std::vector<int> counts;
  for (size_t k = 0; k < centres.size(); ++k) {
    const Eigen::Vector2d p(centres[k].valence, centres[k].arousal);
    size_t m = 0;
    while (m < points.size() && (points[m] - p).norm() >= kMergeDistance) ++m;
    if (m == points.size()) {
      points.push_back(p);
      sums.push_back(values.row(k).transpose());
      counts.push_back(1);
    } else {
      sums[m] += values.row(k).transpose();
      ++counts[m];
    }
  }
  const int k_count = static_cast<int>(points.size());
  const int f_count = static_cast<int>(values.cols());

  RcmInterpolant out;
  out.centres_.resize(k_count, 2);
  Eigen::MatrixXd y(k_count, f_count);
  for (int k = 0; k < k_count; ++k) {
    out.centres_.row(k) = points[k].transpose();
    y.row(k) = (sums[k] / counts[k]).transpose();
  }
  out.weights_ = Eigen::MatrixXd::Zero(k_count + 3, f_count);
  if (k_count == 1) {
    out.weights_.row(k_count) = y.row(0);  // w0 alone
    return out;
  }

  double sum_distance = 0.0;
  int pairs = 0;
  for (int a = 0; a < k_count; ++a) {
    for (int b = a + 1; b < k_count; ++b) {
      sum_distance += (points[a] - points[b]).norm();
      ++pairs;
    }
  }
  out.sigma_ = sum_distance / pairs;  // > 0: centres are distinct

  // Linear terms need three non-collinear centres.
  Eigen::MatrixXd poly(k_count, 3);
  for (int k = 0; k < k_count; ++k) poly.row(k) << 1.0, points[k].x(), points[k].y();
  const bool linear = k_count >= 3 && Eigen::ColPivHouseholderQR<Eigen::MatrixXd>(poly).rank() == 3;
  const int p_count = linear ? 3 : 1;

  const int n = k_count + p_count;
  Eigen::MatrixXd system = Eigen::MatrixXd::Zero(n, n);
  for (int a = 0; a < k_count; ++a) {
    for (int b = 0; b < k_count; ++b) {
      system(a, b) = Multiquadric((points[a] - points[b]).norm(), out.sigma_);
    }
  }
  system.topRightCorner(k_count, p_count) = poly.leftCols(p_count);
  system.bottomLeftCorner(p_count, k_count) = poly.leftCols(p_count).transpose();
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, f_count);
  rhs.topRows(k_count) = y;

  const Eigen::FullPivLU<Eigen::MatrixXd> lu(system);
  if (!lu.isInvertible()) return InternalError("RCM function: singular interpolation system");
  const Eigen::MatrixXd solution = lu.solve(rhs);
  if (!solution.allFinite()) return InternalError("RCM function: non-finite weights");
  out.weights_.topRows(n) = solution;
  return out;
}

Eigen::VectorXd RcmInterpolant::Evaluate(const AffectPoint& e) const {
  const int k_count = num_centres();
  Eigen::VectorXd basis = Eigen::VectorXd::Zero(k_count + 3);
  const Eigen::Vector2d p(e.valence, e.arousal);
  if (k_count > 1) {
    for (int k = 0; k < k_count; ++k) {
      basis[k] = Multiquadric((centres_.row(k).transpose() - p).norm(), sigma_);
    }
  }
  basis[k_count] = 1.0;
  basis[k_count + 1] = p.x();
  basis[k_count + 2] = p.y();
  return weights_.transpose() * basis;
}

Result<RcmFunctions> RcmFunctions::Fit(const Model& model) {
  RcmFunctions out;
  // The global function: every emotion with training clips, at its
  // overall mean.
  std::vector<AffectPoint> centres;
  std::vector<int> rows;
  for (size_t e = 0; e < model.emotions.size(); ++e) {
    if (model.emotions[e].num_clips > 0) rows.push_back(static_cast<int>(e));
  }
  if (rows.empty()) return FailedPreconditionError("model has no emotion with training clips");
  Eigen::MatrixXd values(rows.size(), kNumDerivedFeatures);
  for (size_t i = 0; i < rows.size(); ++i) {
    centres.push_back(model.emotions[rows[i]].point);
    values.row(i) = model.emotions[rows[i]].mean_normalized_features.transpose();
  }
  CIRCUMPLEX_ASSIGN_OR_RETURN(RcmInterpolant global, RcmInterpolant::Fit(centres, values));
  out.functions_.push_back(std::move(global));

  const int num_clusters = static_cast<int>(model.cluster_models.size());
  out.cluster_to_function_.assign(num_clusters, 0);
  for (int c = 0; c < num_clusters; ++c) {
    if (model.cluster_models[c].uses_global) continue;
    centres.clear();
    rows.clear();
    for (size_t e = 0; e < model.emotions.size(); ++e) {
      if (model.emotions[e].cluster_windows[c] >= kMinCentreWindows) {
        rows.push_back(static_cast<int>(e));
      }
    }
    if (rows.size() < 3) continue;  // too few means to shape a surface: global
    values.resize(rows.size(), kNumDerivedFeatures);
    for (size_t i = 0; i < rows.size(); ++i) {
      centres.push_back(model.emotions[rows[i]].point);
      values.row(i) = model.emotions[rows[i]].cluster_mean_normalized.row(c);
    }
    Result<RcmInterpolant> f = RcmInterpolant::Fit(centres, values);
    if (!f.ok()) return f.status().WithContext("cluster " + std::to_string(c));
    out.cluster_to_function_[c] = static_cast<int>(out.functions_.size());
    out.functions_.push_back(std::move(f).value());
  }
  return out;
}

Eigen::VectorXd RcmFunctions::Evaluate(int cluster, const AffectPoint& e) const {
  return functions_[cluster_to_function_[cluster]].Evaluate(e);
}

Eigen::VectorXd RcmFunctions::Shift(int cluster, const AffectPoint& from,
                                    const AffectPoint& to) const {
  const RcmInterpolant& f = functions_[cluster_to_function_[cluster]];
  return f.Evaluate(to) - f.Evaluate(from);
}

}  // namespace circumplex
