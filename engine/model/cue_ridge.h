// Cue ridge: the default motion -> emotion predictor, chosen because it
// transfers to clips, performers and captures it never saw
// (models/README.md has the comparison).
//
// Over 26 of the 121 derived features, the cues the perception literature
// names (ALGORITHM.md section 9): how fast the body moves (pelvis, hand and
// foot speeds, distance and area covered) and posture (torso height, where
// the hands are relative to head, chest and hips, pelvis height, extents).
// Each kinematic cue enters as log(x + offset): playing a clip s times as
// fast multiplies a speed by s, so in log space the tempo moves every clip
// along the same direction and the model's arousal responds to tempo the
// same way whatever the clip. Posture
// means are used as they are. Every column is then standardised (training
// mean and standard deviation, population), and valence and arousal are
// each a ridge regression on the standardised cues:
//
//   e = bias + W^T z,   z_i = (t_i(x) - mean_i) / scale_i,
//   W = (Z^T Z + ridge I)^-1 Z^T (Y - mean(Y)),   bias = mean(Y).
//
// A linear map is continuous (no snapping to training labels) and cannot
// invent structure between 88 clips; the strong ridge keeps it calibrated,
// so a clip that looks like nothing in particular lands near the centre.
//
// Novelty: the distance from the clip's z to the nearest training clip's z,
// in units of the training clips' median leave-one-out nearest-neighbour
// distance. About 1 inside the training data, larger the farther the input
// is from anything the model saw; ConfidenceFromNovelty maps it to (0, 1].
#ifndef CIRCUMPLEX_ENGINE_MODEL_CUE_RIDGE_H_
#define CIRCUMPLEX_ENGINE_MODEL_CUE_RIDGE_H_

#include <vector>

#include <Eigen/Core>

#include "engine/common/status.h"
#include "engine/model/emotion_space.h"

namespace circumplex {

struct CueRidgeOptions {
  double ridge = 100.0;  // >= 0, on the standardised weights of both axes
  // Offset of each logged cue, as a fraction of its training median: keeps
  // the log finite for a cue that is zero (a clip standing still).
  double log_offset_fraction = 0.05;  // > 0
  // Every derived feature instead of the 26 cues, kinematic ones (speeds,
  // accelerations, jerk, deceleration peaks, distance and area) logged: a
  // second model over different inputs, for judging edits the cue ridge
  // steered (tests). Not a training option.
  bool all_features = false;
};

struct CueRidge {
  std::vector<int> columns;                        // schema columns, increasing (CueColumns())
  Eigen::VectorXd log_offset;                      // per column: > 0 logged, 0 used as it is
  Eigen::VectorXd mean;                            // per column, of the transformed training values
  Eigen::VectorXd scale;                           // per column, > 0
  Eigen::Vector2d bias = Eigen::Vector2d::Zero();  // valence, arousal
  Eigen::MatrixXd weights;                         // columns x 2
  Eigen::MatrixXd training_rows;                   // N x columns, standardised, for novelty
  double novelty_reference = 1.0;                  // > 0

  bool empty() const { return columns.empty(); }
  // Sizes agree, columns in range and increasing, finite values, scales and
  // offsets valid, at least one training row.
  Status Validate() const;
  // Raw derived features (121, before any normalisation) -> z.
  Eigen::VectorXd Standardize(const Eigen::VectorXd& raw_features) const;
  // Unclamped (valence, arousal).
  Eigen::Vector2d Evaluate(const Eigen::VectorXd& raw_features) const;
  // Evaluate brought into the unit disk: radii up to 0.8 unchanged, larger
  // ones squashed smoothly towards 1 (monotone, so ordering survives).
  AffectPoint Predict(const Eigen::VectorXd& raw_features) const;
  double Novelty(const Eigen::VectorXd& raw_features) const;
};

// The cue columns (schema indices, increasing), and whether a column is
// kinematic (logged by the cue ridge).
const std::vector<int>& CueColumns();
bool IsKinematicFeature(int column);

// `raw_rows`: N x 121 raw derived features (one row per training clip, its
// mean over windows); `targets`: N x 2. Fails on size mismatches, fewer
// than 2 rows, non-finite values or options out of range.
Result<CueRidge> FitCueRidge(const Eigen::MatrixXd& raw_rows, const Eigen::MatrixXd& targets,
                             const CueRidgeOptions& options = {});

// exp(-max(0, novelty - 1)): 1 within the training data's own spacing,
// about 0.37 at twice it, 0.14 at three times.
double ConfidenceFromNovelty(double novelty);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MODEL_CUE_RIDGE_H_
