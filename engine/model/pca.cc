#include "engine/model/pca.h"

#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

namespace circumplex {

Status Pca::Validate() const {
  const Eigen::Index d = mean.size();
  const Eigen::Index k = components.cols();
  if (d < 1 || components.rows() != d || k < 1 || k > d || variances.size() != k) {
    return InvalidArgumentError("pca: inconsistent sizes (mean " + std::to_string(d) +
                                ", components " + std::to_string(components.rows()) + "x" +
                                std::to_string(k) + ", variances " +
                                std::to_string(variances.size()) + ")");
  }
  if (!mean.allFinite() || !components.allFinite() || !variances.allFinite() ||
      !std::isfinite(total_variance)) {
    return InvalidArgumentError("pca: non-finite value");
  }
  return Status::Ok();
}

Eigen::MatrixXd Pca::Project(const Eigen::MatrixXd& rows) const {
  return (rows.rowwise() - mean.transpose()) * components;
}

Eigen::VectorXd Pca::ProjectRow(const Eigen::VectorXd& row) const {
  return components.transpose() * (row - mean);
}

Result<Pca> FitPca(const Eigen::MatrixXd& rows, const PcaOptions& options) {
  const Eigen::Index d = rows.cols();
  const Eigen::Index n = rows.rows();
  if (d < 1) return InvalidArgumentError("pca: no features");
  if (!rows.allFinite()) return InvalidArgumentError("pca: non-finite value in the rows");
  if (!(options.variance_fraction > 0.0 && options.variance_fraction <= 1.0)) {
    return InvalidArgumentError("pca: variance_fraction must lie in (0, 1]");
  }
  if (options.max_components < 0) return InvalidArgumentError("pca: max_components < 0");
  if (options.enabled && n < 2) {
    return InvalidArgumentError("pca: needs at least 2 rows, got " + std::to_string(n));
  }

  Pca out;
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(d, d);
  if (n >= 2) {
    const Eigen::RowVectorXd mean = rows.colwise().mean();
    const Eigen::MatrixXd centred = rows.rowwise() - mean;
    cov = centred.transpose() * centred / static_cast<double>(n - 1);
    out.mean = mean.transpose();
  } else {
    out.mean = Eigen::VectorXd::Zero(d);
  }
  out.total_variance = cov.trace();

  if (!options.enabled) {
    out.mean = Eigen::VectorXd::Zero(d);
    out.components = Eigen::MatrixXd::Identity(d, d);
    out.variances = cov.diagonal();
    return out;
  }

  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(cov);
  if (solver.info() != Eigen::Success) return InternalError("pca: eigen-decomposition failed");
  // Eigen sorts eigenvalues in increasing order; take them from the end.
  // Round-off can make a zero eigenvalue slightly negative.
  const Eigen::VectorXd eigenvalues = solver.eigenvalues().reverse().cwiseMax(0.0);
  const Eigen::MatrixXd eigenvectors = solver.eigenvectors().rowwise().reverse();

  const double total = eigenvalues.sum();
  Eigen::Index k = 1;
  if (total > 0.0) {
    // Fewest components whose variance reaches the fraction; the relative
    // slack keeps exactly-95% data from needing one more component.
    const double target = options.variance_fraction * total * (1.0 - 1e-12);
    double cumulative = 0.0;
    for (k = 0; k < d;) {
      cumulative += eigenvalues[k++];
      if (cumulative >= target) break;
    }
  }
  if (options.max_components > 0 && k > options.max_components) k = options.max_components;

  out.components = eigenvectors.leftCols(k);
  out.variances = eigenvalues.head(k);
  for (Eigen::Index c = 0; c < k; ++c) {
    Eigen::Index largest = 0;
    for (Eigen::Index i = 1; i < d; ++i) {
      // Strictly larger by a margin, so round-off does not flip the choice.
      if (std::fabs(out.components(i, c)) > std::fabs(out.components(largest, c)) + 1e-12) {
        largest = i;
      }
    }
    if (out.components(largest, c) < 0.0) out.components.col(c) *= -1.0;
  }
  return out;
}

}  // namespace circumplex
