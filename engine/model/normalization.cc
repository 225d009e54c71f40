#include "engine/model/normalization.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace circumplex {

Status FeatureNormalization::Validate() const {
  if (min.size() == 0 || min.size() != max.size()) {
    return InvalidArgumentError("normalization: " + std::to_string(min.size()) + " minima and " +
                                std::to_string(max.size()) + " maxima");
  }
  for (Eigen::Index f = 0; f < min.size(); ++f) {
    if (!std::isfinite(min[f]) || !std::isfinite(max[f]) || min[f] > max[f]) {
      return InvalidArgumentError("normalization: feature " + std::to_string(f) +
                                  " has a bad range");
    }
  }
  return Status::Ok();
}

Eigen::VectorXd FeatureNormalization::ApplyRow(const Eigen::VectorXd& row) const {
  Eigen::VectorXd out(row.size());
  for (Eigen::Index f = 0; f < row.size(); ++f) {
    const double range = max[f] - min[f];
    if (!(range > 0.0) || !std::isfinite(row[f])) {
      out[f] = 0.5;
    } else {
      out[f] = std::clamp((row[f] - min[f]) / range, 0.0, 1.0);
    }
  }
  return out;
}

Eigen::VectorXd FeatureNormalization::ApplyRowUnclamped(const Eigen::VectorXd& row) const {
  Eigen::VectorXd out(row.size());
  for (Eigen::Index f = 0; f < row.size(); ++f) {
    const double range = max[f] - min[f];
    out[f] = range > 0.0 ? (row[f] - min[f]) / range : 0.5;
  }
  return out;
}

Eigen::MatrixXd FeatureNormalization::Apply(const Eigen::MatrixXd& rows) const {
  Eigen::MatrixXd out(rows.rows(), rows.cols());
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    out.row(r) = ApplyRow(rows.row(r).transpose()).transpose();
  }
  return out;
}

Result<FeatureNormalization> FitNormalization(const Eigen::MatrixXd& rows) {
  if (rows.rows() == 0 || rows.cols() == 0) {
    return InvalidArgumentError("normalization: no training rows or no features");
  }
  if (!rows.allFinite()) {
    return InvalidArgumentError("normalization: training rows contain a non-finite value");
  }
  FeatureNormalization out;
  out.min = rows.colwise().minCoeff().transpose();
  out.max = rows.colwise().maxCoeff().transpose();
  return out;
}

}  // namespace circumplex
