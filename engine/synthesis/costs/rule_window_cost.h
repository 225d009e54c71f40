// RuleWindowCost: the residual of one spatial rule (g1 pelvis, g2 torso, g3
// hands; rules.h) at one keyframe.
//
// Parameters: the rule's coefficients c (1 for g1 and g2, 8 for g3).
// Residuals, for the m columns the rule may change at this keyframe and then
// one per coefficient:
//
//   r_i     = desired_i - (f_i(c) - min_i) / range_i        i < m
//   r_{m+j} = sqrt(kCoefficientPrior) (c_j - 1)
//
// where f(c) are the raw features (window_evaluator.h) of the keyframe's
// window after every frame of it is displaced by the rule with c, and
// desired_i is the normalised target of rules.h. The normalisation is
// Model::normalization's min/max, applied in T and without its clamp, so
// the derivative survives outside the training range.
//
// Derivatives are automatic (ceres::Jet): the features are selections,
// products and square roots of positions that are themselves smooth in c,
// and writing their Jacobians by hand for 121 columns would be a second
// copy of the feature code to keep in step. Only the parts the rule moves
// carry Jets (WindowTrackT), so series that read none stay in double.
// Not thread-safe (scratch vectors, the last Jet evaluation), like the
// single-threaded solve it serves.
#ifndef CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_RULE_WINDOW_COST_H_
#define CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_RULE_WINDOW_COST_H_

#include <ceres/autodiff_cost_function.h>
#include <ceres/jet.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

#include "engine/features/window_evaluator.h"
#include "engine/synthesis/rules.h"

namespace circumplex {

struct RuleResidualColumns {
  std::vector<int> columns;       // derived-feature columns
  std::vector<double> desired;    // normalised targets
  std::vector<double> min;        // Model::normalization min
  std::vector<double> inv_range;  // 1 / (max - min), > 0
  int size() const { return static_cast<int>(columns.size()); }
};

template <RuleId kRule>
class RuleWindowCost final {
 public:
  static constexpr int kNumCoefficients = kRule == RuleId::kHands ? kNumHandCoefficients : 1;
  static_assert(kRule != RuleId::kTempo, "the tempo rule has its own cost (rule_tempo_cost.h)");

  // `body` and `base` must outlive the cost. `base` is the window before
  // this rule (its predecessors' edits applied).
  RuleWindowCost(const RuleBody* body, const WindowTrack* base, RuleResidualColumns columns)
      : body_(body), base_(base), columns_(std::move(columns)) {
    const std::array<bool, kNumBodyParts> displaced = RuleDisplacedParts(kRule);
    for (int p = 0; p < kNumBodyParts; ++p) {
      if (displaced[p] && base->present[p]) displaced_.push_back(static_cast<BodyPart>(p));
    }
  }

  // The returned cost owns the functor.
  static ceres::CostFunction* Create(const RuleBody* body, const WindowTrack* base,
                                     RuleResidualColumns columns) {
    const int m = columns.size();
    return new ceres::AutoDiffCostFunction<RuleWindowCost, ceres::DYNAMIC, kNumCoefficients>(
        new RuleWindowCost(body, base, std::move(columns)), m + kNumCoefficients);
  }

  int num_feature_residuals() const { return columns_.size(); }

  template <typename T>
  bool operator()(const T* const c, T* residuals) const {
    EvaluateResiduals(c, residuals);
    return true;
  }

 private:
  using Jet = ceres::Jet<double, kNumCoefficients>;

  template <typename T>
  void EvaluateResiduals(const T* const c, T* residuals) const {
    WindowTrackT<T>& w = Scratch<T>();
    std::array<Eigen::Matrix<T, 3, 1>, kNumBodyParts> moved;  // displaced parts only
    T scaled[kNumCoefficients];  // g3: (c - 1) / 4, once per evaluation
    if constexpr (kRule == RuleId::kHands) {
      for (int i = 0; i < kNumCoefficients; ++i) scaled[i] = 0.25 * (c[i] - 1.0);
    }
    for (int f = 0; f < base_->num_frames; ++f) {
      const Eigen::Vector3d* in = base_->positions.data() + static_cast<size_t>(f) * kNumBodyParts;
      if constexpr (kRule == RuleId::kPelvis) {
        PelvisRuleMove(*body_, c[0], in, moved.data());
      } else if constexpr (kRule == RuleId::kTorso) {
        TorsoRuleMove(*body_, c[0], in, moved.data());
      } else {
        HandRuleMoveScaled(*body_, scaled, in, moved.data());
      }
      for (BodyPart p : displaced_) w.displaced(f, p) = moved[static_cast<int>(p)];
    }
    const int m = columns_.size();
    std::vector<T>& values = Values<T>();
    values.resize(m);
    EvaluateWindowFeatures(w, Span<const int>(columns_.columns), values.data());
    for (int i = 0; i < m; ++i) {
      residuals[i] = columns_.desired[i] - (values[i] - columns_.min[i]) * columns_.inv_range[i];
    }
    const double prior = std::sqrt(kCoefficientPrior);
    for (int j = 0; j < kNumCoefficients; ++j) residuals[m + j] = prior * (c[j] - 1.0);
  }

  // The window view with the displaced parts, built once per scalar type
  // (Displace allocates); each evaluation only overwrites their positions.
  template <typename T>
  WindowTrackT<T>& Scratch() const {
    std::optional<WindowTrackT<T>>* slot;
    if constexpr (std::is_same_v<T, double>) {
      slot = &scratch_double_;
    } else {
      static_assert(std::is_same_v<T, Jet>, "RuleWindowCost is evaluated in double or its own Jet");
      slot = &scratch_jet_;
    }
    if (!*slot) {
      slot->emplace(*base_);
      for (BodyPart p : displaced_) (*slot)->Displace(p);
    }
    return **slot;
  }

  template <typename T>
  std::vector<T>& Values() const {
    if constexpr (std::is_same_v<T, double>) {
      return values_double_;
    } else {
      return values_jet_;
    }
  }

  const RuleBody* body_;
  const WindowTrack* base_;
  const RuleResidualColumns columns_;
  std::vector<BodyPart> displaced_;  // present parts the rule moves
  mutable std::optional<WindowTrackT<double>> scratch_double_;
  mutable std::optional<WindowTrackT<Jet>> scratch_jet_;
  mutable std::vector<double> values_double_;
  mutable std::vector<Jet> values_jet_;
};

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_SYNTHESIS_COSTS_RULE_WINDOW_COST_H_
