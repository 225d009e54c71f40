#include "engine/synthesis/rules.h"

#include <ceres/problem.h>
#include <ceres/solver.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "engine/features/features.h"
#include "engine/synthesis/costs/rule_tempo_cost.h"
#include "engine/synthesis/costs/rule_window_cost.h"
#include "engine/synthesis/stop_callback.h"

namespace circumplex {
namespace {

using P = BodyPart;

// Basic-feature rows (ALGORITHM.md section 2) each spatial rule changes.
// g1 shifts the upper body and hips with the pelvis and keeps the feet:
// leg extension, pelvis height, and every box holding both a foot and a
// moved part (the upper body's own box only translates). g2 moves the head
// and, by their share, neck, chest and arms: torso height, the hands
// against the head, chest and hips, and the boxes around the upper body.
// g3 moves the hands: every hand distance and the boxes holding a hand.
// Hands level (30) is piecewise constant (no gradient) and stays out.
constexpr int kPelvisRows[] = {1, 2, 10, 11, 27, 28, 32, 33, 34, 37};
constexpr int kTorsoRows[] = {6, 7, 8, 9, 13, 14, 27, 28, 29, 31, 33, 34, 37};
constexpr int kHandRows[] = {3, 4, 5, 6, 7, 8, 9, 13, 14, 27, 28, 31, 33, 34, 37};

template <size_t N>
bool Contains(const int (&rows)[N], int row) {
  return std::find(rows, rows + N, row) != rows + N;
}

// Features whose value is constant over c within these bounds need no
// solve; also the threshold below which a keyframe's residuals count as
// already met (strength 0, or a target equal to the input's point).
constexpr double kNoChange = 1e-12;

// The work the rule solves' stop statuses name: they run inside a stylize
// call, and its callers see "stylize cancelled".
constexpr const char* kStopWhat = "stylize";

ceres::Solver::Options SolverOptions(const RuleSolveOptions& options) {
  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.linear_solver_type = ceres::DENSE_QR;
  o.num_threads = 1;
  o.max_num_iterations = options.max_iterations;
  // Coefficients are O(1) and features are read to ~1e-3: tighter
  // tolerances only buy iterations.
  o.function_tolerance = 1e-3;
  o.parameter_tolerance = 1e-3;
  o.gradient_tolerance = 1e-10;
  // Bounded problems run Ceres' projected Armijo line search on every
  // trust-region step, each trial an evaluation of the whole window; 0
  // trials turns it off, and the step is then only projected onto the
  // bounds, with the trust region alone deciding its length. On the
  // 680-frame bench the rules get twice as cheap (17.5 against 35 ms a
  // pass, Release, 2 cores) and the 44 manifest edits end as close
  // (37 closer, mean reduction 42.7% against 42.3%).
  o.max_num_line_search_step_size_iterations = 0;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  return o;
}

// Runs one solve; on a usable result leaves the solution in the parameter
// block, otherwise restores `start`.
Status RunSolve(const RuleSolveOptions& options, ceres::Problem* problem, double* parameters,
                int size, RuleStats* stats) {
  std::array<double, kNumHandCoefficients> start{};
  std::copy_n(parameters, size, start.begin());
  ceres::Solver::Options o = SolverOptions(options);
  StopCallback stop(options.stop, kStopWhat);
  o.callbacks.push_back(&stop);
  ceres::Solver::Summary summary;
  ceres::Solve(o, problem, &summary);
  CIRCUMPLEX_RETURN_IF_ERROR(stop.stop());
  ++stats->solves;
  stats->iterations += static_cast<int>(summary.iterations.size()) - 1;
  if (!summary.IsSolutionUsable() || !(summary.final_cost <= summary.initial_cost)) {
    ++stats->unusable;
    std::copy_n(start.begin(), size, parameters);
    stats->initial_cost += summary.initial_cost;
    stats->final_cost += summary.initial_cost;
    return Status::Ok();
  }
  for (int i = 0; i < size; ++i) {
    if (!std::isfinite(parameters[i])) {
      ++stats->unusable;
      std::copy_n(start.begin(), size, parameters);
      return Status::Ok();
    }
  }
  stats->initial_cost += summary.initial_cost;
  stats->final_cost += summary.final_cost;
  return Status::Ok();
}

// The residual columns of one spatial rule at one keyframe: the cluster's
// selected columns the rule changes and the training set saw vary.
// Empty when none of them asks for a change (strength 0, or a target
// equal to the input's point): the rule is then not solved and c stays 1
// exactly, so the output equals the input.
RuleResidualColumns SpatialColumns(RuleId rule, const RuleKeyframe& keyframe,
                                   const FeatureNormalization& normalization) {
  RuleResidualColumns out;
  if (keyframe.selected == nullptr) return out;
  double requested = 0.0;
  for (int column : *keyframe.selected) {
    if (!RuleAffectsColumn(rule, column)) continue;
    const double range = normalization.max[column] - normalization.min[column];
    if (!(range > 0.0)) continue;
    out.columns.push_back(column);
    out.desired.push_back(keyframe.desired[column]);
    out.min.push_back(normalization.min[column]);
    out.inv_range.push_back(1.0 / range);
    requested = std::max(requested, std::abs(keyframe.desired[column] - keyframe.current[column]));
  }
  if (!(requested > kNoChange)) return {};
  return out;
}

// Solves one spatial rule on `base` (the window after its predecessors);
// c (size kRule's coefficient count) holds 1 and receives the result. The
// solve starts from `warm` (may be null: from 1) unless the residuals at 1
// are already zero, which keeps c = 1 exactly.
template <RuleId kRule>
Status SolveRule(const RuleBody& body, const WindowTrack& base, RuleResidualColumns columns,
                 double lower, double upper, const RuleSolveOptions& options, const double* warm,
                 double* c, RuleStats* stats) {
  using Cost = RuleWindowCost<kRule>;
  constexpr int kN = Cost::kNumCoefficients;
  const int m = columns.size();
  if (m == 0) return Status::Ok();
  auto functor = std::make_unique<Cost>(&body, &base, std::move(columns));
  if (warm != nullptr) {
    for (int i = 0; i < kN; ++i) c[i] = std::clamp(warm[i], lower, upper);
  }

  ceres::Problem problem;
  problem.AddResidualBlock(
      new ceres::AutoDiffCostFunction<Cost, ceres::DYNAMIC, kN>(functor.release(), m + kN), nullptr,
      c);
  for (int i = 0; i < kN; ++i) {
    problem.SetParameterLowerBound(c, i, lower);
    problem.SetParameterUpperBound(c, i, upper);
  }
  return RunSolve(options, &problem, c, kN, stats);
}

// Applies coefficients to every frame of a window.
void ApplyToWindow(const RuleBody& body, const KeyframeCoefficients& c, WindowTrack* w) {
  for (int f = 0; f < w->num_frames; ++f) {
    ApplySpatialRules(body, c, w->positions.data() + static_cast<size_t>(f) * kNumBodyParts);
  }
}

// Median of a non-empty vector (reordered).
double Median(std::vector<double>* v) {
  const size_t mid = v->size() / 2;
  std::nth_element(v->begin(), v->begin() + mid, v->end());
  return (*v)[mid];
}

}  // namespace

bool KeyframeCoefficients::IsIdentity() const {
  if (pelvis != 1.0 || torso != 1.0) return false;
  for (double h : hands) {
    if (h != 1.0) return false;
  }
  return true;
}

Result<RuleBody> MeasureRuleBody(const Clip& clip, const HumanoidMap& map, const BodyMetrics& body,
                                 const BodyTrack& track) {
  if (track.num_frames < 1) return InvalidArgumentError("rule body: empty track");
  if (track.first_frame != 0 || track.held_frames() != track.num_frames) {
    return InvalidArgumentError("rule body: the track holds " +
                                std::to_string(track.held_frames()) + " of its " +
                                std::to_string(track.num_frames) + " frames");
  }
  RuleBodyMeter meter;
  for (int f = 0; f < track.num_frames; ++f) meter.Add(track.frame_parts(f));
  return meter.Finish(clip, map, body);
}

void RuleBodyMeter::Add(const Eigen::Vector3d* parts) {
  const auto at = [parts](P part) -> const Eigen::Vector3d& {
    return parts[static_cast<int>(part)];
  };
  torso_reach_ = std::max(torso_reach_, (at(P::kHead) - at(P::kPelvis)).norm());
  const P arm_parts[2][3] = {{P::kLeftShoulder, P::kLeftElbow, P::kLeftHand},
                             {P::kRightShoulder, P::kRightElbow, P::kRightHand}};
  for (int side = 0; side < 2; ++side) {
    const auto& [shoulder, elbow, hand] = arm_parts[side];
    arms_[side].push_back((at(shoulder) - at(elbow)).norm() + (at(elbow) - at(hand)).norm());
  }
  for (const auto& [hip, knee, foot] :
       {std::array<P, 3>{P::kLeftHip, P::kLeftKnee, P::kLeftFoot},
        std::array<P, 3>{P::kRightHip, P::kRightKnee, P::kRightFoot}}) {
    legs_.push_back((at(hip) - at(knee)).norm() + (at(knee) - at(foot)).norm());
  }
  pelvis_above_hips_.push_back(at(P::kPelvis).z() -
                               0.5 * (at(P::kLeftHip).z() + at(P::kRightHip).z()));
  ankles_.push_back(std::min(at(P::kLeftFoot).z(), at(P::kRightFoot).z()));
}

Result<RuleBody> RuleBodyMeter::Finish(const Clip& clip, const HumanoidMap& map,
                                       const BodyMetrics& body) {
  if (ankles_.empty()) return InvalidArgumentError("rule body: empty track");
  RuleBody out;
  out.pelvis_tpose_height = Median(&legs_) + Median(&pelvis_above_hips_) + Median(&ankles_);
  out.torso_reach = torso_reach_;
  // Just short of straight, like the IK's max_limb_extension.
  for (int side = 0; side < 2; ++side) out.arm_reach[side] = 0.995 * Median(&arms_[side]);

  const Skeleton& skeleton = clip.skeleton();
  const int pelvis = map[P::kPelvis];
  double chain = 0.0;
  int j = map[P::kHead];
  for (; j > 0 && j != pelvis; j = skeleton.parent(j)) chain += skeleton.bone_length(j);
  if (j != pelvis)
    return InvalidArgumentError("rule body: the head does not hang below the pelvis");
  out.torso_tpose_length = chain / body.height_units;
  if (!(out.pelvis_tpose_height > 0.0) || !(out.torso_tpose_length > 0.0) ||
      !(out.torso_reach > 0.0) || !(out.arm_reach[0] > 0.0) || !(out.arm_reach[1] > 0.0) ||
      !std::isfinite(out.pelvis_tpose_height) || !std::isfinite(out.torso_tpose_length)) {
    return InvalidArgumentError("rule body: the legs or the torso have no length");
  }
  return out;
}

bool RuleAffectsColumn(RuleId rule, int column) {
  if (column < 0 || column >= kNumDerivedFeatures) return false;
  const int row = FeatureSchema()[column].basic;
  switch (rule) {
    case RuleId::kPelvis: return Contains(kPelvisRows, row);
    case RuleId::kTorso: return Contains(kTorsoRows, row);
    case RuleId::kHands: return Contains(kHandRows, row);
    case RuleId::kTempo: return TempoOrder(column) > 0;
  }
  return false;
}

std::array<bool, kNumBodyParts> RuleDisplacedParts(RuleId rule) {
  std::array<bool, kNumBodyParts> out{};
  auto set = [&](std::initializer_list<P> parts) {
    for (P p : parts) out[static_cast<int>(p)] = true;
  };
  switch (rule) {
    case RuleId::kPelvis:
      set({P::kPelvis, P::kChest, P::kNeck, P::kHead, P::kLeftShoulder, P::kLeftElbow, P::kLeftHand,
           P::kRightShoulder, P::kRightElbow, P::kRightHand, P::kLeftHip, P::kRightHip,
           P::kLeftKnee, P::kRightKnee});
      break;
    case RuleId::kTorso:
      set({P::kHead, P::kNeck, P::kChest, P::kLeftShoulder, P::kLeftElbow, P::kLeftHand,
           P::kRightShoulder, P::kRightElbow, P::kRightHand});
      break;
    case RuleId::kHands: set({P::kLeftHand, P::kLeftElbow, P::kRightHand, P::kRightElbow}); break;
    case RuleId::kTempo: break;
  }
  return out;
}

int TempoOrder(int column) {
  if (column < 0 || column >= kNumDerivedFeatures) return 0;
  const int row = FeatureSchema()[column].basic;
  if (row == 15 || (row >= 16 && row <= 20) || row == 36) return 1;
  if (row >= 21 && row <= 25) return 2;
  if (row == 26) return 3;
  return 0;
}

Result<KeyframeCoefficients> SolveSpatialRules(const BodyTrack& track, const RuleBody& body,
                                               const FeatureNormalization& normalization,
                                               const RuleKeyframe& keyframe,
                                               const RuleSolveOptions& options,
                                               const KeyframeCoefficients* warm_start,
                                               RuleStats* stats) {
  CIRCUMPLEX_RETURN_IF_ERROR(options.stop.Check(kStopWhat));
  if (keyframe.frame < 0 || keyframe.frame >= track.num_frames) {
    return InvalidArgumentError("keyframe " + std::to_string(keyframe.frame) + " is outside the " +
                                std::to_string(track.num_frames) + "-frame track");
  }
  if (keyframe.desired.size() != kNumDerivedFeatures ||
      keyframe.current.size() != kNumDerivedFeatures) {
    return InvalidArgumentError("keyframe desired and current features must have " +
                                std::to_string(kNumDerivedFeatures) + " values");
  }
  RuleStats local;
  RuleStats* s = stats != nullptr ? stats : &local;
  const RuleBounds& b = options.bounds;
  KeyframeCoefficients c;

  // Spatial columns need no context frames (distances and volumes).
  CIRCUMPLEX_ASSIGN_OR_RETURN(
      WindowTrack window, MakeWindowTrack(track, keyframe.window_begin, keyframe.window_end, 0));
  auto frame = [&](int f) {
    return window.positions.data() + static_cast<size_t>(f) * kNumBodyParts;
  };

  CIRCUMPLEX_RETURN_IF_ERROR(SolveRule<RuleId::kPelvis>(
      body, window, SpatialColumns(RuleId::kPelvis, keyframe, normalization), b.pelvis.min,
      b.pelvis.max, options, warm_start ? &warm_start->pelvis : nullptr, &c.pelvis, s));
  if (c.pelvis != 1.0) {
    for (int f = 0; f < window.num_frames; ++f) ApplyPelvisRule(body, c.pelvis, frame(f));
  }
  CIRCUMPLEX_RETURN_IF_ERROR(SolveRule<RuleId::kTorso>(
      body, window, SpatialColumns(RuleId::kTorso, keyframe, normalization), b.torso.min,
      b.torso.max, options, warm_start ? &warm_start->torso : nullptr, &c.torso, s));
  if (c.torso != 1.0) {
    for (int f = 0; f < window.num_frames; ++f) ApplyTorsoRule(body, c.torso, frame(f));
  }
  CIRCUMPLEX_RETURN_IF_ERROR(SolveRule<RuleId::kHands>(
      body, window, SpatialColumns(RuleId::kHands, keyframe, normalization), b.hand.min, b.hand.max,
      options, warm_start ? warm_start->hands.data() : nullptr, c.hands.data(), s));
  return c;
}

void SmoothCoefficients(double sigma_keyframes, Span<KeyframeCoefficients> coefficients) {
  const int n = static_cast<int>(coefficients.size());
  if (!(sigma_keyframes > 0.0) || n < 2) return;
  const int radius = static_cast<int>(std::ceil(3.0 * sigma_keyframes));
  std::vector<double> weights(radius + 1);
  for (int i = 0; i <= radius; ++i) {
    weights[i] = std::exp(-0.5 * (i * i) / (sigma_keyframes * sigma_keyframes));
  }
  // The coefficients as rows of offsets from 1.
  constexpr int kWidth = 2 + kNumHandCoefficients;
  std::vector<std::array<double, kWidth>> offsets(n);
  for (int k = 0; k < n; ++k) {
    offsets[k][0] = coefficients[k].pelvis - 1.0;
    offsets[k][1] = coefficients[k].torso - 1.0;
    for (int h = 0; h < kNumHandCoefficients; ++h)
      offsets[k][2 + h] = coefficients[k].hands[h] - 1.0;
  }
  for (int k = 0; k < n; ++k) {
    std::array<double, kWidth> sum{};
    double total = 0.0;
    for (int j = std::max(0, k - radius); j <= std::min(n - 1, k + radius); ++j) {
      const double w = weights[std::abs(j - k)];
      total += w;
      for (int i = 0; i < kWidth; ++i) sum[i] += w * offsets[j][i];
    }
    KeyframeCoefficients& c = coefficients[k];
    c.pelvis = 1.0 + sum[0] / total;
    c.torso = 1.0 + sum[1] / total;
    for (int h = 0; h < kNumHandCoefficients; ++h) c.hands[h] = 1.0 + sum[2 + h] / total;
  }
}

std::array<Eigen::Vector3d, kNumBodyParts> EditFrame(const BodyTrack& track, const RuleBody& body,
                                                     int frame, const KeyframeCoefficients& c) {
  std::array<Eigen::Vector3d, kNumBodyParts> out;
  for (int p = 0; p < kNumBodyParts; ++p) out[p] = track.at(frame, static_cast<P>(p));
  if (!c.IsIdentity()) ApplySpatialRules(body, c, out.data());
  return out;
}

Result<double> SolveTempoRule(const BodyTrack& track, const RuleBody& body,
                              Span<const KeyframeCoefficients> coefficients,
                              Span<const RuleKeyframe> targets,
                              const FeatureNormalization& normalization,
                              const RuleSolveOptions& options, RuleStats* stats) {
  if (coefficients.size() != targets.size()) {
    return InvalidArgumentError("tempo rule: " + std::to_string(coefficients.size()) +
                                " keyframe coefficients for " + std::to_string(targets.size()) +
                                " keyframes");
  }
  return SolveTempoRule(
      track, body, coefficients, [&targets](int k, RuleKeyframe* out) { *out = targets[k]; },
      normalization, options, stats);
}

Result<double> SolveTempoRule(const BodyTrack& track, const RuleBody& body,
                              Span<const KeyframeCoefficients> coefficients,
                              const RuleKeyframeSource& targets,
                              const FeatureNormalization& normalization,
                              const RuleSolveOptions& options, RuleStats* stats) {
  return SolveTempoRule([&track](int) -> Result<const BodyTrack*> { return &track; }, body,
                        coefficients, targets, normalization, options, stats);
}

Result<double> SolveTempoRule(const RuleTrackSource& tracks, const RuleBody& body,
                              Span<const KeyframeCoefficients> coefficients,
                              const RuleKeyframeSource& targets,
                              const FeatureNormalization& normalization,
                              const RuleSolveOptions& options, RuleStats* stats) {
  const int num_keyframes = static_cast<int>(coefficients.size());
  if (!options.tempo || num_keyframes == 0) return 1.0;
  CIRCUMPLEX_RETURN_IF_ERROR(options.stop.Check(kStopWhat));
  std::vector<int> columns;
  for (int column = 0; column < kNumDerivedFeatures; ++column) {
    const double range = normalization.max[column] - normalization.min[column];
    if (TempoOrder(column) > 0 && range > 0.0) columns.push_back(column);
  }
  if (columns.empty()) return 1.0;
  CIRCUMPLEX_ASSIGN_OR_RETURN(const BodyTrack* first_track, tracks(0));
  const int context = WindowContextFrames(Span<const int>(columns), first_track->frame_time_s);

  TempoSums sums;
  std::vector<double> values(columns.size());
  double worst = 0.0;
  RuleKeyframe target;
  for (int k = 0; k < num_keyframes; ++k) {
    if (k % 16 == 0) CIRCUMPLEX_RETURN_IF_ERROR(options.stop.Check(kStopWhat));
    targets(k, &target);
    if (target.desired.size() != kNumDerivedFeatures ||
        target.current.size() != kNumDerivedFeatures) {
      return InvalidArgumentError("tempo rule: keyframe " + std::to_string(k) +
                                  "'s desired and current features must have " +
                                  std::to_string(kNumDerivedFeatures) + " values");
    }
    // The keyframe's window after its spatial rules, with the tempo
    // columns' context frames.
    CIRCUMPLEX_ASSIGN_OR_RETURN(const BodyTrack* track, tracks(k));
    CIRCUMPLEX_ASSIGN_OR_RETURN(
        WindowTrack w, MakeWindowTrack(*track, target.window_begin, target.window_end, context));
    if (!coefficients[k].IsIdentity()) ApplyToWindow(body, coefficients[k], &w);
    EvaluateWindowFeatures(w, Span<const int>(columns), values.data());
    for (size_t i = 0; i < columns.size(); ++i) {
      const int column = columns[i];
      const double desired = target.desired[column];
      sums.Add(values[i], TempoOrder(column), desired, normalization.min[column],
               1.0 / (normalization.max[column] - normalization.min[column]));
      worst = std::max(worst, std::abs(desired - target.current[column]));
    }
  }
  if (!(worst > kNoChange)) return 1.0;

  double c4 = 1.0;
  RuleStats local;
  // The prior as strong per keyframe as the spatial rules' is.
  const double prior = std::sqrt(kCoefficientPrior * static_cast<double>(num_keyframes));
  ceres::Problem problem;
  problem.AddResidualBlock(RuleTempoCost::Create(sums, prior), nullptr, &c4);
  problem.SetParameterLowerBound(&c4, 0, options.bounds.tempo.min);
  problem.SetParameterUpperBound(&c4, 0, options.bounds.tempo.max);
  CIRCUMPLEX_RETURN_IF_ERROR(
      RunSolve(options, &problem, &c4, 1, stats != nullptr ? stats : &local));
  return c4;
}

Eigen::Vector3d BodyToWorldDelta(const BodyMetrics& body, const Eigen::Vector3d& delta_body) {
  // body_track.cc: x = world[(up + 1) % 3], y = world[(up + 2) % 3], h =
  // up_sign * world[up] - floor, all divided by the height.
  Eigen::Vector3d out;
  const int up = body.up_axis;
  out[(up + 1) % 3] = delta_body.x() * body.height_units;
  out[(up + 2) % 3] = delta_body.y() * body.height_units;
  out[up] = body.up_sign * delta_body.z() * body.height_units;
  return out;
}

}  // namespace circumplex
