#include "engine/model/emotion_space.h"

#include <array>
#include <cctype>
#include <cmath>

namespace circumplex {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Russell (1980), copied from shared/data/emotion-words.csv so the engine
// needs no data file at run time. Increasing angle.
constexpr std::array<EmotionWord, 28> kWords = {{
    {"happy", 7.8},       {"delighted", 24.9}, {"excited", 48.6},     {"astonished", 69.8},
    {"aroused", 73.8},    {"tense", 92.8},     {"alarmed", 96.5},     {"angry", 99.0},
    {"afraid", 116.8},    {"annoyed", 123.0},  {"distressed", 137.6}, {"frustrated", 141.0},
    {"miserable", 188.7}, {"sad", 207.5},      {"gloomy", 209.3},     {"depressed", 211.0},
    {"bored", 241.4},     {"droopy", 256.7},   {"tired", 267.7},      {"sleepy", 271.9},
    {"calm", 316.2},      {"relaxed", 318.0},  {"satisfied", 319.2},  {"at ease", 321.2},
    {"content", 323.0},   {"serene", 328.6},   {"glad", 349.3},       {"pleased", 353.2},
}};

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}

}  // namespace

Quadrant QuadrantOf(const AffectPoint& p) {
  const bool pleasant = p.valence >= 0.0;
  const bool intense = p.arousal >= 0.0;
  if (intense) return pleasant ? Quadrant::kIntensePleasant : Quadrant::kIntenseUnpleasant;
  return pleasant ? Quadrant::kMildPleasant : Quadrant::kMildUnpleasant;
}

const char* QuadrantName(Quadrant q) {
  switch (q) {
    case Quadrant::kIntenseUnpleasant: return "intense-unpleasant";
    case Quadrant::kIntensePleasant: return "intense-pleasant";
    case Quadrant::kMildPleasant: return "mild-pleasant";
    case Quadrant::kMildUnpleasant: return "mild-unpleasant";
  }
  return "unknown";
}

double Radius(const AffectPoint& p) { return std::hypot(p.valence, p.arousal); }

double Distance(const AffectPoint& a, const AffectPoint& b) {
  return std::hypot(a.valence - b.valence, a.arousal - b.arousal);
}

double AngleDeg(const AffectPoint& p) {
  if (p.valence == 0.0 && p.arousal == 0.0) return 0.0;
  double deg = std::atan2(p.arousal, p.valence) * 180.0 / kPi;
  if (deg < 0.0) deg += 360.0;
  // atan2 of a tiny negative arousal can round to exactly 360 after the add.
  if (deg >= 360.0) deg -= 360.0;
  return deg;
}

double AngularDistanceDeg(double a_deg, double b_deg) {
  double d = std::fmod(std::fabs(a_deg - b_deg), 360.0);
  return d > 180.0 ? 360.0 - d : d;
}

AffectPoint ClampToDisk(const AffectPoint& p) {
  if (!std::isfinite(p.valence) || !std::isfinite(p.arousal)) return AffectPoint{};
  const double r = Radius(p);
  if (r <= 1.0) return p;
  return AffectPoint{p.valence / r, p.arousal / r};
}

AffectPoint PointAtAngle(double angle_deg) {
  const double rad = angle_deg * kPi / 180.0;
  return AffectPoint{std::cos(rad), std::sin(rad)};
}

Span<const EmotionWord> EmotionWords() {
  return Span<const EmotionWord>(kWords.data(), kWords.size());
}

const EmotionWord* FindWord(std::string_view name) {
  for (const EmotionWord& w : kWords) {
    if (EqualsIgnoreCase(name, w.name)) return &w;
  }
  return nullptr;
}

std::string EmotionWordNames() {
  std::string names;
  for (const EmotionWord& w : kWords) names += std::string(names.empty() ? "" : ", ") + w.name;
  return names;
}

const EmotionWord* NearestWord(const AffectPoint& p, double neutral_radius) {
  const double r = Radius(p);
  if (!std::isfinite(r) || r < neutral_radius) return nullptr;
  const double angle = AngleDeg(p);
  const EmotionWord* best = nullptr;
  double best_distance = 0.0;
  for (const EmotionWord& w : kWords) {
    const double d = AngularDistanceDeg(angle, w.angle_deg);
    if (best == nullptr || d < best_distance) {
      best = &w;
      best_distance = d;
    }
  }
  return best;
}

const char* DescribeAffect(const AffectPoint& p, double neutral_radius) {
  const EmotionWord* w = NearestWord(p, neutral_radius);
  return w != nullptr ? w->name : "neutral";
}

}  // namespace circumplex
