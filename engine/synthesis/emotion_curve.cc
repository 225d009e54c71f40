#include "engine/synthesis/emotion_curve.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace circumplex {
namespace {

AffectPoint Lerp(const AffectPoint& a, const AffectPoint& b, double w) {
  return AffectPoint{a.valence + w * (b.valence - a.valence),
                     a.arousal + w * (b.arousal - a.arousal)};
}

// The curve at input time t.
AffectPoint AtInput(const std::vector<CurveKey>& keys, double t) {
  if (t <= keys.front().time_s) return keys.front().point;
  if (t >= keys.back().time_s) return keys.back().point;
  const auto next = std::upper_bound(keys.begin(), keys.end(), t,
                                     [](double v, const CurveKey& k) { return v < k.time_s; });
  const CurveKey& b = *next;
  const CurveKey& a = *(next - 1);
  return Lerp(a.point, b.point, (t - a.time_s) / (b.time_s - a.time_s));
}

}  // namespace

bool CurveWordPoint(std::string_view word, AffectPoint* point) {
  if (word == "neutral" || word == "normal") {
    *point = AffectPoint{};
    return true;
  }
  const EmotionWord* w = FindWord(word);
  if (w == nullptr) return false;
  *point = WordPoint(*w);
  return true;
}

AffectPoint EmotionCurve::At(double clip_time_s) const {
  if (keys.empty()) return AffectPoint{};
  return AtInput(keys, clip_time_s * input_seconds_per_second);
}

AffectPoint EmotionCurve::Mean(double duration_s) const {
  if (keys.empty()) return AffectPoint{};
  if (!(duration_s > 0)) return AtInput(keys, 0.0);
  // Piecewise linear: the trapezoid rule is exact between breakpoints.
  std::vector<double> cuts{0.0, duration_s};
  for (const CurveKey& k : keys) {
    if (k.time_s > 0 && k.time_s < duration_s) cuts.push_back(k.time_s);
  }
  std::sort(cuts.begin(), cuts.end());
  AffectPoint sum;
  for (size_t i = 1; i < cuts.size(); ++i) {
    const double dt = cuts[i] - cuts[i - 1];
    const AffectPoint a = AtInput(keys, cuts[i - 1]), b = AtInput(keys, cuts[i]);
    sum.valence += 0.5 * dt * (a.valence + b.valence);
    sum.arousal += 0.5 * dt * (a.arousal + b.arousal);
  }
  return AffectPoint{sum.valence / duration_s, sum.arousal / duration_s};
}

Status EmotionCurve::Validate(const OptionNamer& name) const {
  const auto field = [&name](size_t i, const char* f) {
    return NameOption(name, "StylizeOptions", "curve[" + std::to_string(i) + "]." + f);
  };
  if (keys.size() > static_cast<size_t>(kMaxCurveKeys)) {
    return InvalidArgumentError(NameOption(name, "StylizeOptions", "curve") + " has " +
                                std::to_string(keys.size()) + " keys, more than " +
                                std::to_string(kMaxCurveKeys));
  }
  for (size_t i = 0; i < keys.size(); ++i) {
    const CurveKey& k = keys[i];
    if (!std::isfinite(k.time_s) || k.time_s < 0) {
      return InvalidArgumentError(field(i, "time_s") + " must be finite and >= 0, got " +
                                  MessageNumber(k.time_s));
    }
    if (i > 0 && !(k.time_s > keys[i - 1].time_s)) {
      return InvalidArgumentError(field(i, "time_s") + " must be after the previous key's (" +
                                  MessageNumber(keys[i - 1].time_s) + " s), got " +
                                  MessageNumber(k.time_s));
    }
    if (!std::isfinite(k.point.valence) || !std::isfinite(k.point.arousal) ||
        Radius(k.point) > 1.0 + 1e-9) {
      return InvalidArgumentError(field(i, "point") + " must lie in the unit disk, got (" +
                                  MessageNumber(k.point.valence) + ", " +
                                  MessageNumber(k.point.arousal) + ")");
    }
  }
  return Status::Ok();
}

}  // namespace circumplex
