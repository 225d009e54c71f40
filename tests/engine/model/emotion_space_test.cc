// Tests engine/model/emotion_space.cc: quadrant boundaries, the built-in word
// table (against shared/data/emotion-words.csv when present), nearest word,
// clamping.
#include "engine/model/emotion_space.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/support/test_data.h"

namespace circumplex {
namespace {

TEST(Quadrant, InteriorPoints) {
  EXPECT_EQ(QuadrantOf({-0.5, 0.5}), Quadrant::kIntenseUnpleasant);
  EXPECT_EQ(QuadrantOf({0.5, 0.5}), Quadrant::kIntensePleasant);
  EXPECT_EQ(QuadrantOf({0.5, -0.5}), Quadrant::kMildPleasant);
  EXPECT_EQ(QuadrantOf({-0.5, -0.5}), Quadrant::kMildUnpleasant);
  EXPECT_EQ(static_cast<int>(Quadrant::kIntenseUnpleasant), 1);
  EXPECT_EQ(static_cast<int>(Quadrant::kMildUnpleasant), 4);
}

TEST(Quadrant, BoundariesBelongToPleasantAndIntense) {
  EXPECT_EQ(QuadrantOf({0.0, 0.0}), Quadrant::kIntensePleasant) << "origin";
  EXPECT_EQ(QuadrantOf({0.0, -0.3}), Quadrant::kMildPleasant) << "valence 0 is pleasant";
  EXPECT_EQ(QuadrantOf({0.0, 0.3}), Quadrant::kIntensePleasant);
  EXPECT_EQ(QuadrantOf({-0.3, 0.0}), Quadrant::kIntenseUnpleasant) << "arousal 0 is intense";
  EXPECT_EQ(QuadrantOf({0.3, 0.0}), Quadrant::kIntensePleasant);
  EXPECT_EQ(QuadrantOf({-1e-12, -1e-12}), Quadrant::kMildUnpleasant);
  EXPECT_STREQ(QuadrantName(Quadrant::kIntenseUnpleasant), "intense-unpleasant");
  EXPECT_STREQ(QuadrantName(Quadrant::kIntensePleasant), "intense-pleasant");
  EXPECT_STREQ(QuadrantName(Quadrant::kMildPleasant), "mild-pleasant");
  EXPECT_STREQ(QuadrantName(Quadrant::kMildUnpleasant), "mild-unpleasant");
}

TEST(Quadrant, WordsLandWhereThePaperSays) {
  EXPECT_EQ(QuadrantOf(WordPoint(*FindWord("angry"))), Quadrant::kIntenseUnpleasant);
  EXPECT_EQ(QuadrantOf(WordPoint(*FindWord("afraid"))), Quadrant::kIntenseUnpleasant);
  EXPECT_EQ(QuadrantOf(WordPoint(*FindWord("happy"))), Quadrant::kIntensePleasant);
  EXPECT_EQ(QuadrantOf(WordPoint(*FindWord("excited"))), Quadrant::kIntensePleasant);
  EXPECT_EQ(QuadrantOf(WordPoint(*FindWord("relaxed"))), Quadrant::kMildPleasant);
  EXPECT_EQ(QuadrantOf(WordPoint(*FindWord("pleased"))), Quadrant::kMildPleasant);
  EXPECT_EQ(QuadrantOf(WordPoint(*FindWord("sad"))), Quadrant::kMildUnpleasant);
  EXPECT_EQ(QuadrantOf(WordPoint(*FindWord("bored"))), Quadrant::kMildUnpleasant);
}

TEST(Geometry, AnglesRadiusAndClamp) {
  EXPECT_NEAR(AngleDeg({0, 1}), 90.0, 1e-12);
  EXPECT_NEAR(AngleDeg({-1, 0}), 180.0, 1e-12);
  EXPECT_NEAR(AngleDeg({0, -1}), 270.0, 1e-12);
  EXPECT_NEAR(AngleDeg({1, -1e-300}), 0.0, 1e-9);
  EXPECT_LT(AngleDeg({1, -1e-300}), 360.0);
  EXPECT_EQ(AngleDeg({0, 0}), 0.0);
  EXPECT_NEAR(AngularDistanceDeg(350.0, 10.0), 20.0, 1e-12);
  EXPECT_NEAR(AngularDistanceDeg(10.0, 190.0), 180.0, 1e-12);
  EXPECT_NEAR(AngularDistanceDeg(-90.0, 270.0), 0.0, 1e-12);
  EXPECT_NEAR(Radius({3, 4}), 5.0, 1e-12);

  const AffectPoint out = ClampToDisk({3, 4});
  EXPECT_NEAR(out.valence, 0.6, 1e-12);
  EXPECT_NEAR(out.arousal, 0.8, 1e-12);
  const AffectPoint in = ClampToDisk({0.3, -0.4});
  EXPECT_EQ(in.valence, 0.3);
  EXPECT_EQ(in.arousal, -0.4);
  const AffectPoint nan = ClampToDisk({std::nan(""), 0.5});
  EXPECT_EQ(nan.valence, 0.0);
  EXPECT_EQ(nan.arousal, 0.0);

  const AffectPoint p = PointAtAngle(120.0);
  EXPECT_NEAR(p.valence, -0.5, 1e-12);
  EXPECT_NEAR(p.arousal, std::sqrt(3.0) / 2, 1e-12);
}

TEST(Words, TableHas28SortedUniqueWords) {
  const Span<const EmotionWord> words = EmotionWords();
  ASSERT_EQ(words.size(), 28u);
  for (size_t i = 1; i < words.size(); ++i) {
    EXPECT_LT(words[i - 1].angle_deg, words[i].angle_deg) << words[i].name;
  }
  EXPECT_EQ(FindWord("happy")->angle_deg, 7.8);
  EXPECT_EQ(FindWord("pleased")->angle_deg, 353.2);
}

TEST(Words, MatchesSharedCsv) {
  CIRCUMPLEX_REQUIRE_DATA();
  std::istringstream in(testing::ReadFileOrDie(testing::DataDir() + "/emotion-words.csv"));
  std::string line;
  std::getline(in, line);  // header
  int rows = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::istringstream fields(line);
    std::string name, angle;
    std::getline(fields, name, ',');
    std::getline(fields, angle, ',');
    const EmotionWord* w = FindWord(name);
    ASSERT_NE(w, nullptr) << name;
    EXPECT_DOUBLE_EQ(w->angle_deg, std::stod(angle)) << name;
    ++rows;
  }
  EXPECT_EQ(rows, 28);
}

TEST(Words, FindIsCaseInsensitiveAndExact) {
  ASSERT_NE(FindWord("HAPPY"), nullptr);
  EXPECT_STREQ(FindWord("HAPPY")->name, "happy");
  ASSERT_NE(FindWord("At Ease"), nullptr);
  EXPECT_STREQ(FindWord("At Ease")->name, "at ease");
  EXPECT_EQ(FindWord("hap"), nullptr);
  EXPECT_EQ(FindWord("happy "), nullptr);
  EXPECT_EQ(FindWord(""), nullptr);
  EXPECT_EQ(FindWord("neutral"), nullptr) << "neutral is a description, not a word";
}

TEST(Words, NamesListEveryWordInOrder) {
  const std::string names = EmotionWordNames();
  size_t at = 0;
  for (const EmotionWord& w : EmotionWords()) {
    const size_t found = names.find(w.name, at);
    ASSERT_NE(found, std::string::npos) << w.name << " missing or out of order in " << names;
    at = found + std::string(w.name).size();
  }
  EXPECT_EQ(at, names.size()) << "nothing after the last word";
  EXPECT_EQ(names.rfind(", ", 0), std::string::npos) << "no leading separator";
}

TEST(Words, NearestWordOfEachWordIsItself) {
  for (const EmotionWord& w : EmotionWords()) {
    ASSERT_EQ(NearestWord(WordPoint(w)), &w) << w.name;
    const AffectPoint half{0.5 * WordPoint(w).valence, 0.5 * WordPoint(w).arousal};
    EXPECT_EQ(NearestWord(half), &w) << w.name << " at radius 0.5";
    EXPECT_STREQ(DescribeAffect(WordPoint(w)), w.name);
  }
}

TEST(Words, NearestByAngleAcrossZeroAndNeutralCentre) {
  // 358 deg is 4.8 from pleased (353.2) and 9.8 from happy (7.8) across 0.
  EXPECT_STREQ(NearestWord(PointAtAngle(358.0))->name, "pleased");
  EXPECT_STREQ(NearestWord(PointAtAngle(1.0))->name, "happy");
  // Between relaxed (318.0) and satisfied (319.2).
  EXPECT_STREQ(NearestWord(PointAtAngle(318.5))->name, "relaxed");
  EXPECT_STREQ(NearestWord(PointAtAngle(318.7))->name, "satisfied");

  EXPECT_EQ(NearestWord({0.1, 0.1}), nullptr);
  EXPECT_STREQ(DescribeAffect({0.1, 0.1}), "neutral");
  EXPECT_STREQ(DescribeAffect({0.0, 0.0}), "neutral");
  EXPECT_STREQ(DescribeAffect({0.0, 0.21}), "tense") << "just outside the neutral radius";
  EXPECT_STREQ(DescribeAffect({0.1, 0.1}, 0.1), "excited") << "radius is an option";
}

}  // namespace
}  // namespace circumplex
