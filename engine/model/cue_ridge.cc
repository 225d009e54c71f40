#include "engine/model/cue_ridge.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include "engine/features/features.h"

namespace circumplex {
namespace {

// The cues, by schema name (ALGORITHM.md section 2): kinematic ones, then
// posture means.
// Accelerations, jerk and deceleration peaks are left out: they are second
// and third differences of positions, and 1 mm of noise on the input moved
// the clip's point by 0.12 (median over the dev set) with them in.
constexpr const char* kKinematicCues[] = {
    "pelvis_speed.max",     "pelvis_speed.mean",     "hand_speed_left.max",  "hand_speed_left.mean",
    "hand_speed_right.max", "hand_speed_right.mean", "foot_speed_left.max",  "foot_speed_left.mean",
    "foot_speed_right.max", "foot_speed_right.mean", "total_distance.value", "area_per_second.mean",
};
constexpr const char* kPostureCues[] = {
    "hand_hand_distance.mean",
    "hand_head_distance_left.mean",
    "hand_head_distance_right.mean",
    "hand_hip_distance_left.mean",
    "hand_hip_distance_right.mean",
    "hip_ground_distance.mean",
    "hand_chest_distance_left.mean",
    "hand_chest_distance_right.mean",
    "volume_5_joints.mean",
    "torso_height.mean",
    "hands_level.up",
    "hands_level.middle",
    "hands_level.down",
    "volume_upper_body.mean",
};

// Basic features (ALGORITHM.md section 2) that scale with tempo: 15
// deceleration peaks, 16-20 speeds, 21-25 accelerations, 26 jerk, 35
// distance travelled, 36 area per second.
bool IsKinematicBasic(int basic) {
  return (basic >= 15 && basic <= 26) || basic == 35 || basic == 36;
}

struct CueTable {
  std::vector<int> columns;
  std::vector<bool> kinematic;  // per schema column
};

const CueTable& Cues() {
  static const CueTable table = [] {
    CueTable t;
    t.kinematic.assign(kNumDerivedFeatures, false);
    for (int c = 0; c < kNumDerivedFeatures; ++c) {
      t.kinematic[c] = IsKinematicBasic(FeatureSchema()[c].basic);
    }
    for (const char* name : kKinematicCues) t.columns.push_back(FindFeature(name));
    for (const char* name : kPostureCues) t.columns.push_back(FindFeature(name));
    std::sort(t.columns.begin(), t.columns.end());
    return t;
  }();
  return table;
}

double Median(Eigen::VectorXd v) {
  const Eigen::Index n = v.size();
  std::sort(v.data(), v.data() + n);
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Transform(double x, double log_offset) {
  return log_offset > 0.0 ? std::log(std::max(x, 0.0) + log_offset) : x;
}

double NearestDistance(const Eigen::MatrixXd& rows, const Eigen::VectorXd& z,
                       Eigen::Index skip = -1) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    if (r == skip) continue;
    best = std::min(best, (rows.row(r).transpose() - z).squaredNorm());
  }
  return std::sqrt(best);
}

}  // namespace

const std::vector<int>& CueColumns() { return Cues().columns; }

bool IsKinematicFeature(int column) {
  return column >= 0 && column < kNumDerivedFeatures && Cues().kinematic[column];
}

Status CueRidge::Validate() const {
  const Eigen::Index k = static_cast<Eigen::Index>(columns.size());
  if (k == 0) return InvalidArgumentError("no cue columns");
  for (size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] < 0 || columns[i] >= kNumDerivedFeatures ||
        (i > 0 && columns[i] <= columns[i - 1])) {
      return InvalidArgumentError("cue columns must be increasing schema indices");
    }
  }
  if (log_offset.size() != k || mean.size() != k || scale.size() != k || weights.rows() != k ||
      weights.cols() != 2 || training_rows.cols() != k || training_rows.rows() < 1) {
    return InvalidArgumentError("cue ridge sizes disagree with its " + std::to_string(k) +
                                " columns");
  }
  if (!log_offset.allFinite() || !mean.allFinite() || !scale.allFinite() || !weights.allFinite() ||
      !training_rows.allFinite() || !bias.allFinite() || !std::isfinite(novelty_reference)) {
    return InvalidArgumentError("cue ridge values must be finite");
  }
  if (log_offset.minCoeff() < 0 || scale.minCoeff() <= 0 || !(novelty_reference > 0)) {
    return InvalidArgumentError("cue ridge offsets must be >= 0, scales and novelty reference > 0");
  }
  return Status::Ok();
}

Eigen::VectorXd CueRidge::Standardize(const Eigen::VectorXd& raw_features) const {
  Eigen::VectorXd z(static_cast<Eigen::Index>(columns.size()));
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    const double x = raw_features[columns[i]];
    // A non-finite input (callers validate) reads as the training mean.
    z[i] = std::isfinite(x) ? (Transform(x, log_offset[i]) - mean[i]) / scale[i] : 0.0;
  }
  return z;
}

Eigen::Vector2d CueRidge::Evaluate(const Eigen::VectorXd& raw_features) const {
  return bias + weights.transpose() * Standardize(raw_features);
}

AffectPoint CueRidge::Predict(const Eigen::VectorXd& raw_features) const {
  const Eigen::Vector2d e = Evaluate(raw_features);
  // Into the disk smoothly: radii up to kSoftClampStart are kept, larger
  // ones approach 1 along a tanh (C1 at the knee). Radial clamping would
  // make a point beyond the rim lose arousal as its valence grows, so a
  // clip far from the training data would stop reading as more aroused
  // when played faster.
  constexpr double kSoftClampStart = 0.8;
  const double r = e.norm();
  if (r <= kSoftClampStart) return AffectPoint{e[0], e[1]};
  const double width = 1.0 - kSoftClampStart;
  const double squashed = kSoftClampStart + width * std::tanh((r - kSoftClampStart) / width);
  return AffectPoint{e[0] * squashed / r, e[1] * squashed / r};
}

double CueRidge::Novelty(const Eigen::VectorXd& raw_features) const {
  return NearestDistance(training_rows, Standardize(raw_features)) / novelty_reference;
}

Result<CueRidge> FitCueRidge(const Eigen::MatrixXd& raw_rows, const Eigen::MatrixXd& targets,
                             const CueRidgeOptions& options) {
  if (raw_rows.cols() != kNumDerivedFeatures || targets.cols() != 2 ||
      raw_rows.rows() != targets.rows()) {
    return InvalidArgumentError("cue ridge: rows and targets of the wrong size");
  }
  if (raw_rows.rows() < 2) return InvalidArgumentError("cue ridge: at least 2 rows needed");
  if (!raw_rows.allFinite() || !targets.allFinite()) {
    return InvalidArgumentError("cue ridge: non-finite training values");
  }
  if (!std::isfinite(options.ridge) || options.ridge < 0 ||
      !std::isfinite(options.log_offset_fraction) || !(options.log_offset_fraction > 0)) {
    return InvalidArgumentError("cue ridge: ridge must be >= 0 and the log offset > 0");
  }
  CueRidge m;
  if (options.all_features) {
    for (int c = 0; c < kNumDerivedFeatures; ++c) m.columns.push_back(c);
  } else {
    m.columns = CueColumns();
  }
  const Eigen::Index n = raw_rows.rows();
  const Eigen::Index k = static_cast<Eigen::Index>(m.columns.size());
  m.log_offset = Eigen::VectorXd::Zero(k);
  m.mean.resize(k);
  m.scale.resize(k);
  Eigen::MatrixXd z(n, k);
  for (Eigen::Index i = 0; i < k; ++i) {
    const Eigen::VectorXd x = raw_rows.col(m.columns[i]);
    if (IsKinematicFeature(m.columns[i])) {
      // The tiny floor keeps the offset positive for a cue that is zero in
      // every training clip.
      m.log_offset[i] = options.log_offset_fraction * std::max(Median(x), 0.0) + 1e-9;
    }
    for (Eigen::Index r = 0; r < n; ++r) z(r, i) = Transform(x[r], m.log_offset[i]);
    m.mean[i] = z.col(i).mean();
    const double sd = std::sqrt((z.col(i).array() - m.mean[i]).square().mean());
    m.scale[i] = sd > 1e-12 ? sd : 1.0;  // a constant cue carries nothing; leave it unscaled
    z.col(i) = (z.col(i).array() - m.mean[i]) / m.scale[i];
  }
  const Eigen::RowVector2d target_mean = targets.colwise().mean();
  const Eigen::MatrixXd centred = targets.rowwise() - target_mean;
  if (options.ridge > 0) {
    const Eigen::MatrixXd gram =
        z.transpose() * z + options.ridge * Eigen::MatrixXd::Identity(k, k);
    m.weights = gram.ldlt().solve(z.transpose() * centred);
  } else {
    m.weights = z.completeOrthogonalDecomposition().solve(centred);
  }
  m.bias = target_mean.transpose();
  m.training_rows = z;
  Eigen::VectorXd nearest(n);
  for (Eigen::Index r = 0; r < n; ++r) nearest[r] = NearestDistance(z, z.row(r).transpose(), r);
  const double reference = Median(nearest);
  m.novelty_reference = reference > 1e-12 ? reference : 1.0;
  CIRCUMPLEX_RETURN_IF_ERROR(m.Validate().WithContext("cue ridge"));
  return m;
}

double ConfidenceFromNovelty(double novelty) {
  if (!std::isfinite(novelty)) return 0.0;
  return std::exp(-std::max(0.0, novelty - 1.0));
}

}  // namespace circumplex
