#include "engine/model/rbf_regression.h"

#include <cmath>
#include <string>

#include <Eigen/QR>

namespace circumplex {
namespace {

constexpr double kMinSigma = 1e-9;

// Mean pairwise distance between centres; 1 when undefined or ~0.
double MeanCenterDistance(const Eigen::MatrixXd& centers) {
  const Eigen::Index k = centers.rows();
  if (k < 2) return 1.0;
  double sum = 0.0;
  for (Eigen::Index i = 0; i < k; ++i) {
    for (Eigen::Index j = i + 1; j < k; ++j) sum += (centers.row(i) - centers.row(j)).norm();
  }
  const double mean = sum / (0.5 * static_cast<double>(k) * static_cast<double>(k - 1));
  return mean < kMinSigma ? 1.0 : mean;
}

// One design-matrix row: [1, f, phi(||f - c_k||)].
Eigen::RowVectorXd DesignRow(const Eigen::VectorXd& f, const Eigen::MatrixXd& centers,
                             double sigma) {
  const Eigen::Index d = f.size();
  Eigen::RowVectorXd out(1 + d + centers.rows());
  out[0] = 1.0;
  out.segment(1, d) = f.transpose();
  const double inv_two_sigma_sq = 1.0 / (2.0 * sigma * sigma);
  for (Eigen::Index k = 0; k < centers.rows(); ++k) {
    const double r_sq = (f.transpose() - centers.row(k)).squaredNorm();
    out[1 + d + k] = std::exp(-r_sq * inv_two_sigma_sq);
  }
  return out;
}

}  // namespace

Status RbfRegression::Validate() const {
  const Eigen::Index d = linear.rows();
  const Eigen::Index k = centers.rows();
  if (d < 1 || linear.cols() != 2 || (k > 0 && centers.cols() != d) || rbf.rows() != k ||
      rbf.cols() != 2) {
    return InvalidArgumentError("rbf regression: inconsistent sizes (linear " + std::to_string(d) +
                                "x" + std::to_string(linear.cols()) + ", centers " +
                                std::to_string(k) + "x" + std::to_string(centers.cols()) +
                                ", rbf " + std::to_string(rbf.rows()) + "x" +
                                std::to_string(rbf.cols()) + ")");
  }
  if (!std::isfinite(sigma) || sigma <= 0.0) {
    return InvalidArgumentError("rbf regression: sigma must be positive and finite");
  }
  if (!centers.allFinite() || !bias.allFinite() || !linear.allFinite() || !rbf.allFinite()) {
    return InvalidArgumentError("rbf regression: non-finite weight");
  }
  return Status::Ok();
}

Eigen::Vector2d RbfRegression::Evaluate(const Eigen::VectorXd& f) const {
  Eigen::Vector2d e = bias + linear.transpose() * f;
  const double inv_two_sigma_sq = 1.0 / (2.0 * sigma * sigma);
  for (Eigen::Index k = 0; k < centers.rows(); ++k) {
    const double r_sq = (f.transpose() - centers.row(k)).squaredNorm();
    e += std::exp(-r_sq * inv_two_sigma_sq) * rbf.row(k).transpose();
  }
  return e;
}

AffectPoint RbfRegression::Predict(const Eigen::VectorXd& f) const {
  const Eigen::Vector2d e = Evaluate(f);
  return ClampToDisk(AffectPoint{e[0], e[1]});
}

Result<RbfRegression> FitRbfRegression(const Eigen::MatrixXd& features,
                                       const Eigen::MatrixXd& targets,
                                       const Eigen::MatrixXd& centers,
                                       const RbfRegressionOptions& options) {
  const Eigen::Index n = features.rows();
  const Eigen::Index d = features.cols();
  const Eigen::Index k = centers.rows();
  if (n < 1 || d < 1) return InvalidArgumentError("rbf regression: no training rows or features");
  if (targets.rows() != n || targets.cols() != 2) {
    return InvalidArgumentError("rbf regression: targets must be " + std::to_string(n) +
                                "x2, got " + std::to_string(targets.rows()) + "x" +
                                std::to_string(targets.cols()));
  }
  if (k > 0 && centers.cols() != d) {
    return InvalidArgumentError("rbf regression: centers have " + std::to_string(centers.cols()) +
                                " features, rows have " + std::to_string(d));
  }
  if (!features.allFinite() || !targets.allFinite() || !centers.allFinite()) {
    return InvalidArgumentError("rbf regression: non-finite input");
  }
  if (!std::isfinite(options.ridge) || options.ridge < 0.0) {
    return InvalidArgumentError("rbf regression: ridge must be finite and >= 0");
  }

  RbfRegression out;
  out.centers = centers.rows() > 0 ? centers : Eigen::MatrixXd(0, d);
  out.sigma = MeanCenterDistance(centers);

  // Stacked system [A; sqrt(ridge) * [0 I]] w = [y; 0].
  const Eigen::Index p = 1 + d + k;
  const Eigen::Index extra = options.ridge > 0.0 ? p - 1 : 0;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n + extra, p);
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(n + extra, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    a.row(i) = DesignRow(features.row(i).transpose(), out.centers, out.sigma);
  }
  y.topRows(n) = targets;
  if (extra > 0) {
    a.bottomRightCorner(extra, extra).diagonal().setConstant(std::sqrt(options.ridge));
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  const Eigen::MatrixXd w = qr.solve(y);
  if (!w.allFinite()) return InternalError("rbf regression: least-squares solve failed");

  out.bias = w.row(0).transpose();
  out.linear = w.middleRows(1, d);
  out.rbf = w.bottomRows(k);
  return out;
}

}  // namespace circumplex
