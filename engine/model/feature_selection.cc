#include "engine/model/feature_selection.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

namespace circumplex {
namespace {

// Standard deviation of values; N - 1 or N in the denominator. Needs >= 2.
double StdDev(const std::vector<double>& v, bool sample) {
  const double n = static_cast<double>(v.size());
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / n;
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / (sample ? n - 1.0 : n));
}

Status CheckOptions(const FeatureSelectionOptions& o) {
  const auto bad_fraction = [](double f) { return !(f >= 0.0 && f <= 1.0); };
  if (!std::isfinite(o.effective_threshold) || o.effective_threshold < 0.0 ||
      !std::isfinite(o.consistent_threshold) || o.consistent_threshold < 0.0) {
    return InvalidArgumentError("feature selection: thresholds must be finite and >= 0");
  }
  if (bad_fraction(o.effective_fraction) || bad_fraction(o.consistent_fraction)) {
    return InvalidArgumentError("feature selection: fractions must lie in [0, 1]");
  }
  if (o.min_features < 0) return InvalidArgumentError("feature selection: min_features < 0");
  return Status::Ok();
}

// Fractions are compared with a little slack so "7 of 9 >= 0.75 * 9"-style
// decisions are not lost to rounding.
bool MeetsFraction(int count, int total, double fraction) {
  return total > 0 && count + 1e-9 >= fraction * total;
}

}  // namespace

const char* SelectionReasonName(SelectionReason reason) {
  switch (reason) {
    case SelectionReason::kEffectiveAndConsistent: return "effective and consistent";
    case SelectionReason::kFallback: return "fallback (top score)";
    case SelectionReason::kNotEffective: return "not effective";
    case SelectionReason::kNotConsistent: return "not consistent";
    case SelectionReason::kNeither: return "neither effective nor consistent";
    case SelectionReason::kNotEvaluable: return "not evaluable";
  }
  return "unknown";
}

Status GroupEmotionTable::Validate() const {
  if (num_groups < 0 || num_emotions < 0) {
    return InvalidArgumentError("feature table: negative group or emotion count");
  }
  const size_t cells = static_cast<size_t>(num_groups) * num_emotions;
  if (static_cast<size_t>(means.rows()) != cells || present.size() != cells) {
    return InvalidArgumentError("feature table: " + std::to_string(means.rows()) + " rows and " +
                                std::to_string(present.size()) + " mask entries for " +
                                std::to_string(num_groups) + " groups x " +
                                std::to_string(num_emotions) + " emotions");
  }
  for (size_t r = 0; r < cells; ++r) {
    if (present[r] != 0 && !means.row(r).allFinite()) {
      return InvalidArgumentError("feature table: group " + std::to_string(r / num_emotions) +
                                  ", emotion " + std::to_string(r % num_emotions) +
                                  " has a non-finite mean");
    }
  }
  return Status::Ok();
}

Result<FeatureSelection> SelectFeatures(const GroupEmotionTable& table,
                                        const FeatureSelectionOptions& options) {
  CIRCUMPLEX_RETURN_IF_ERROR(table.Validate());
  CIRCUMPLEX_RETURN_IF_ERROR(CheckOptions(options));
  const int num_features = table.num_features();
  FeatureSelection out;
  out.rows.resize(num_features);
  std::vector<double> values;
  for (int f = 0; f < num_features; ++f) {
    FeatureSelectionRow& row = out.rows[f];
    double effective_sum = 0.0;
    for (int g = 0; g < table.num_groups; ++g) {
      values.clear();
      for (int e = 0; e < table.num_emotions; ++e) {
        if (table.Present(g, e)) values.push_back(table.means(table.Row(g, e), f));
      }
      if (values.size() < 2) continue;
      const double s = StdDev(values, options.sample_std);
      ++row.evaluable_groups;
      effective_sum += s;
      if (s >= options.effective_threshold) ++row.effective_groups;
    }
    double consistent_sum = 0.0;
    for (int e = 0; e < table.num_emotions; ++e) {
      values.clear();
      for (int g = 0; g < table.num_groups; ++g) {
        if (table.Present(g, e)) values.push_back(table.means(table.Row(g, e), f));
      }
      if (values.size() < 2) continue;
      const double s = StdDev(values, options.sample_std);
      ++row.evaluable_emotions;
      consistent_sum += s;
      if (s <= options.consistent_threshold) ++row.consistent_emotions;
    }
    if (row.evaluable_groups > 0) row.mean_effective_std = effective_sum / row.evaluable_groups;
    if (row.evaluable_emotions > 0) {
      row.mean_consistent_std = consistent_sum / row.evaluable_emotions;
    }
    row.score = row.mean_effective_std / std::max(row.mean_consistent_std, 1e-9);
    row.effective =
        MeetsFraction(row.effective_groups, row.evaluable_groups, options.effective_fraction);
    row.consistent =
        MeetsFraction(row.consistent_emotions, row.evaluable_emotions, options.consistent_fraction);
    if (row.evaluable_groups == 0 || row.evaluable_emotions == 0) {
      row.reason = SelectionReason::kNotEvaluable;
      row.score = 0.0;  // nothing measured: never preferred by the fallback
    } else if (row.effective && row.consistent) {
      row.reason = SelectionReason::kEffectiveAndConsistent;
      row.kept = true;
    } else if (row.effective) {
      row.reason = SelectionReason::kNotConsistent;
    } else if (row.consistent) {
      row.reason = SelectionReason::kNotEffective;
    } else {
      row.reason = SelectionReason::kNeither;
    }
    if (row.kept) out.selected.push_back(f);
  }

  // Fallback: add the best-scoring remaining evaluable features (ties: lower
  // column) until min_features are kept.
  if (static_cast<int>(out.selected.size()) < options.min_features) {
    out.used_fallback = true;
    std::vector<int> candidates;
    for (int f = 0; f < num_features; ++f) {
      if (!out.rows[f].kept && out.rows[f].reason != SelectionReason::kNotEvaluable) {
        candidates.push_back(f);
      }
    }
    std::stable_sort(candidates.begin(), candidates.end(),
                     [&out](int a, int b) { return out.rows[a].score > out.rows[b].score; });
    for (int f : candidates) {
      if (static_cast<int>(out.selected.size()) >= options.min_features) break;
      out.rows[f].kept = true;
      out.rows[f].reason = SelectionReason::kFallback;
      out.selected.push_back(f);
    }
    std::sort(out.selected.begin(), out.selected.end());
  }
  return out;
}

}  // namespace circumplex
