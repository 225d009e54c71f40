// Russell's circumplex model (RCM): points, quadrants and emotion words.
//
// An emotion is a point in the unit disk, x = valence (unpleasant -1 ...
// +1 pleasant), y = arousal (mild -1 ... +1 intense). Angles are measured
// from +valence towards +arousal, in degrees in [0, 360), as Russell (1980)
// gives them; a word sits on the unit circle at its angle. The 28 words of
// Russell's table are compiled in (emotion_space.cc), so the engine needs no
// data file at run time.
//
// Quadrants follow the paper's Table 4 (ALGORITHM.md section 0). Boundaries:
// valence == 0 counts as pleasant and arousal == 0 as intense, so the origin
// is in Q2 and every point has exactly one quadrant.
#ifndef CIRCUMPLEX_ENGINE_MODEL_EMOTION_SPACE_H_
#define CIRCUMPLEX_ENGINE_MODEL_EMOTION_SPACE_H_

#include <string>
#include <string_view>

#include "engine/common/span.h"

namespace circumplex {

struct AffectPoint {
  double valence = 0.0;  // x, unpleasant -1 ... +1 pleasant
  double arousal = 0.0;  // y, mild -1 ... +1 intense
};

enum class Quadrant : int {
  kIntenseUnpleasant = 1,  // Q1: valence <  0, arousal >= 0 (angry, afraid)
  kIntensePleasant = 2,    // Q2: valence >= 0, arousal >= 0 (happy, excited)
  kMildPleasant = 3,       // Q3: valence >= 0, arousal <  0 (relaxed, calm)
  kMildUnpleasant = 4,     // Q4: valence <  0, arousal <  0 (sad, bored)
};

Quadrant QuadrantOf(const AffectPoint& p);
// "intense-unpleasant", "intense-pleasant", "mild-pleasant", "mild-unpleasant".
const char* QuadrantName(Quadrant q);

// Distance from the origin.
double Radius(const AffectPoint& p);
// Euclidean distance between two points of the disk.
double Distance(const AffectPoint& a, const AffectPoint& b);
// Angle from +valence towards +arousal, degrees in [0, 360); 0 at the origin.
double AngleDeg(const AffectPoint& p);
// Smallest difference between two angles, degrees in [0, 180].
double AngularDistanceDeg(double a_deg, double b_deg);
// The point itself when inside the unit disk, else its radial projection onto
// the unit circle. Non-finite input gives the origin (callers validate input;
// this only keeps a model's output in range).
AffectPoint ClampToDisk(const AffectPoint& p);
// The point on the unit circle at angle_deg.
AffectPoint PointAtAngle(double angle_deg);

struct EmotionWord {
  const char* name;  // lower case, as in emotion-words.csv ("at ease")
  double angle_deg;  // Russell (1980)
};

// The 28 built-in words, in increasing angle.
Span<const EmotionWord> EmotionWords();
// Case-insensitive exact name match; nullptr when unknown.
const EmotionWord* FindWord(std::string_view name);
// The words' names in EmotionWords() order, ", "-separated: what an error
// about an unknown word lists.
std::string EmotionWordNames();
inline AffectPoint WordPoint(const EmotionWord& w) { return PointAtAngle(w.angle_deg); }

// Below this radius a point has no meaningful direction and reads "neutral".
constexpr double kNeutralRadius = 0.2;
// The word nearest by angular distance (ties: the earlier word of
// EmotionWords()); nullptr when Radius(p) < neutral_radius.
const EmotionWord* NearestWord(const AffectPoint& p, double neutral_radius = kNeutralRadius);
// NearestWord's name, or "neutral".
const char* DescribeAffect(const AffectPoint& p, double neutral_radius = kNeutralRadius);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MODEL_EMOTION_SPACE_H_
