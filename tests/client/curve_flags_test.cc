// The stylize commands' --curve and --curve-file (client/common/curve_flags.h)
// in-process: both spellings of a key, the CSV file's comments and header,
// and every shape error naming the flag and key or the file and line.
#include "client/common/curve_flags.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tests/support/child_process.h"

namespace circumplex::client {
namespace {

Result<std::vector<CurveKeyFlag>> Inline(const std::string& keys) {
  CurveFlags flags;
  flags.inline_keys = keys;
  return CurveKeysFromFlags(flags);
}

Result<std::vector<CurveKeyFlag>> FromFile(const std::string& text) {
  const std::string path = testing::UniqueTempPath("curve_flags") + ".csv";
  testing::WriteWholeFile(path, text);
  CurveFlags flags;
  flags.file = path;
  return CurveKeysFromFlags(flags);
}

TEST(CurveFlags, NoFlagGivesNoKeys) {
  const auto keys = CurveKeysFromFlags(CurveFlags{});
  ASSERT_TRUE(keys.ok()) << keys.status().ToString();
  EXPECT_TRUE(keys->empty());
}

TEST(CurveFlags, InlineKeysAreWordsOrPointsInOrder) {
  const auto keys = Inline("0:neutral, 2.5 : angry,6:0.3:-0.6");
  ASSERT_TRUE(keys.ok()) << keys.status().ToString();
  ASSERT_EQ(keys->size(), 3u);
  EXPECT_EQ((*keys)[0].time_s, 0.0);
  EXPECT_EQ((*keys)[0].word, "neutral");
  EXPECT_FALSE((*keys)[0].point.has_value());
  EXPECT_EQ((*keys)[1].time_s, 2.5);
  EXPECT_EQ((*keys)[1].word, "angry");
  EXPECT_EQ((*keys)[2].time_s, 6.0);
  ASSERT_TRUE((*keys)[2].point.has_value());
  EXPECT_TRUE((*keys)[2].word.empty());
  EXPECT_EQ((*keys)[2].point->valence, 0.3);
  EXPECT_EQ((*keys)[2].point->arousal, -0.6);
}

TEST(CurveFlags, InlineShapeErrorsNameTheKey) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"0:calm,soon:angry", "--curve key 2: 'soon' is not a time in seconds"},
      {"0:calm,1:", "--curve key 2: the word is empty"},
      {"0:calm:happy", "--curve key 1: valence and arousal must be numbers"},
      {"0", "--curve key 1: expected TIME and a word, or TIME, VALENCE, AROUSAL"},
      {"0:1:2:3", "--curve key 1: expected TIME"},
      {"0:calm,,2:sad", "--curve key 2: expected TIME"},
  };
  for (const auto& [keys, message] : cases) {
    const auto r = Inline(keys);
    ASSERT_FALSE(r.ok()) << keys;
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << keys;
    EXPECT_NE(r.status().message().find(message), std::string::npos)
        << keys << ": " << r.status().ToString();
  }
}

TEST(CurveFlags, FileSkipsCommentsBlankLinesAndTheHeader) {
  const auto keys = FromFile("time_s,word\n# the walk warms up\n\n0,calm\r\n2.5,0.5,0.5\n4,sad\n");
  ASSERT_TRUE(keys.ok()) << keys.status().ToString();
  ASSERT_EQ(keys->size(), 3u);
  EXPECT_EQ((*keys)[0].word, "calm");
  ASSERT_TRUE((*keys)[1].point.has_value());
  EXPECT_EQ((*keys)[1].point->arousal, 0.5);
  EXPECT_EQ((*keys)[2].time_s, 4.0);
}

TEST(CurveFlags, FileErrorsNameTheLine) {
  const auto bad = FromFile("time,word\n0,calm\n1;angry\n");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find(".csv:3: expected TIME"), std::string::npos)
      << bad.status().ToString();

  const auto empty = FromFile("# nothing but a comment\n");
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.status().message().find(": no curve keys"), std::string::npos)
      << empty.status().ToString();

  CurveFlags missing;
  missing.file = testing::UniqueTempPath("no_such_curve") + ".csv";
  const auto none = CurveKeysFromFlags(missing);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.status().code(), StatusCode::kNotFound);
  EXPECT_NE(none.status().message().find(missing.file), std::string::npos);
}

TEST(CurveFlags, BothFlagsAreRefused) {
  CurveFlags flags;
  flags.inline_keys = "0:calm";
  flags.file = "keys.csv";
  const auto r = CurveKeysFromFlags(flags);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("not both"), std::string::npos) << r.status().ToString();
}

TEST(CurveFlags, AddCurveFlagsParsesBothOptions) {
  CLI::App app;
  CurveFlags flags;
  AddCurveFlags(&app, &flags);
  app.parse(std::vector<std::string>{"keys.csv", "--curve-file", "0:calm,1:sad", "--curve"});
  EXPECT_EQ(flags.inline_keys, "0:calm,1:sad");
  EXPECT_EQ(flags.file, "keys.csv");
}

}  // namespace
}  // namespace circumplex::client
