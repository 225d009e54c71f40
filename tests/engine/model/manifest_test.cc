#include "engine/model/manifest.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/support/test_data.h"

namespace circumplex {
namespace {

constexpr char kHeader[] = "file,group,label,valence,arousal\n";

// Four clips, two groups, two labels: the smallest manifest that passes.
std::string Valid() {
  return std::string(kHeader) +
         "a.bvh,walk,happy,0.9,0.1\n"
         "b.bvh,walk,sad,-0.8,-0.4\n"
         "c.bvh,bow,happy,0.9,0.1\n"
         "d.bvh,bow,sad,-0.8,-0.4\n";
}

std::string ErrorOf(const std::string& text, const ManifestRequirements& req = {}) {
  auto m = ParseManifest(text, "m.csv", "", req);
  return m.ok() ? "" : m.status().message();
}

TEST(ManifestValidity, RefusesBadManifests) {
  EXPECT_EQ(ErrorOf(""), "m.csv: empty manifest (no header line)");
  EXPECT_EQ(ErrorOf(kHeader), "m.csv: no clips listed");
  EXPECT_EQ(ErrorOf("file,group,label,valence,arousal,mood\n"),
            "m.csv:1: unknown column 'mood' (expected file,group,label,valence,arousal)");
  EXPECT_EQ(ErrorOf("file,group,label,valence\n"), "m.csv:1: missing column 'arousal'");
  EXPECT_EQ(ErrorOf("file,group,group,label,valence,arousal\n"),
            "m.csv:1: column 'group' appears twice");
  EXPECT_EQ(ErrorOf(std::string(kHeader) + "a.bvh,walk,happy,0.9\n"),
            "m.csv:2: expected 5 fields, got 4");
  EXPECT_EQ(ErrorOf(std::string(kHeader) + "a.bvh,walk,happy,x,0.1\n"),
            "m.csv:2: valence 'x' is not a number");
  EXPECT_EQ(ErrorOf(std::string(kHeader) + "a.bvh,walk,happy,0.9,nan\n"),
            "m.csv:2: arousal 'nan' is not a number");
  EXPECT_EQ(ErrorOf(std::string(kHeader) + "a.bvh,walk,happy,0.9,0.9\n"),
            "m.csv:2: point (0.9, 0.9) lies outside the unit disk");
  EXPECT_EQ(ErrorOf(std::string(kHeader) + "a.bvh,,happy,0.9,0.1\n"), "m.csv:2: empty group");
  EXPECT_EQ(ErrorOf(Valid() + "a.bvh,run,happy,0.9,0.1\n"),
            "m.csv:6: file 'a.bvh' already listed at line 2");
  EXPECT_EQ(ErrorOf(Valid() + "e.bvh,run,happy,0.5,0.1\n"),
            "m.csv:6: label 'happy' has point (0.5, 0.1) here but (0.9, 0.1) at line 2");
  // Too few clips in a group or label, reported at its first line.
  EXPECT_EQ(ErrorOf(Valid() + "e.bvh,run,happy,0.9,0.1\n"),
            "m.csv:6: group 'run' has 1 clip(s), at least 2 needed");
  EXPECT_EQ(ErrorOf(Valid() + "e.bvh,walk,calm,0.7,-0.7\n"),
            "m.csv:6: label 'calm' has 1 clip(s), at least 2 needed");
  EXPECT_EQ(ErrorOf(std::string(kHeader) + "a.bvh,walk,happy,0.9,0.1\n"
                                           "b.bvh,walk,sad,-0.8,-0.4\n"),
            "m.csv: 1 group(s); leave-one-group-out needs at least 2");
  ManifestRequirements req;
  req.max_entries = 3;
  EXPECT_EQ(ErrorOf(Valid(), req), "m.csv:5: more than 3 clips");
}

TEST(ManifestTest, ParsesColumnsInAnyOrderWithCommentsAndCrlf) {
  const std::string text =
      "# made by hand\r\n"
      "label, valence ,arousal,group,file\r\n"
      "happy,0.9,0.1,walk,a.bvh\r\n"
      "\r\n"
      "sad,-0.8,-0.4,walk,b.bvh\r\n"
      "happy,0.9,0.1,bow,sub/c.bvh\r\n"
      "sad,-0.8,-0.4,bow,d.bvh";  // no final newline
  auto m = ParseManifest(text, "m.csv", "/data");
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ASSERT_EQ(m->entries.size(), 4u);
  EXPECT_EQ(m->entries[2].file, "sub/c.bvh");
  EXPECT_EQ(m->entries[2].path, "/data/sub/c.bvh");
  EXPECT_EQ(m->entries[2].line, 6);
  EXPECT_EQ(m->entries[1].valence, -0.8);
  EXPECT_EQ(m->entries[1].arousal, -0.4);
  EXPECT_EQ(m->groups, (std::vector<std::string>{"walk", "bow"}));
  EXPECT_EQ(m->labels, (std::vector<std::string>{"happy", "sad"}));
  EXPECT_EQ(m->GroupIndex("bow"), 1);
  EXPECT_EQ(m->LabelIndex("angry"), -1);
}

TEST(ManifestTest, HashIsFnv1aOfTheText) {
  // Reference values of FNV-1a-64.
  EXPECT_EQ(Fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(Fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(FormatHash(0xaf63dc4c8601ec8cULL), "fnv1a64:af63dc4c8601ec8c");
  auto a = ParseManifest(Valid(), "m.csv", "");
  auto b = ParseManifest(Valid() + "# comment\n", "m.csv", "");
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->text_hash, Fnv1a64(Valid()));
  EXPECT_NE(a->text_hash, b->text_hash);
}

TEST(ManifestTest, LoadRefusesMissingFiles) {
  const auto dir = std::filesystem::temp_directory_path() / "circumplex_manifest_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "m.csv").string();
  for (const char* f : {"a.bvh", "b.bvh", "c.bvh"}) std::ofstream(dir / f) << "x";
  std::ofstream(path) << Valid();
  auto m = LoadManifest(path);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(m.status().message(),
            path + ":5: no such file d.bvh (looked for " + (dir / "d.bvh").string() + ")");
  std::ofstream(dir / "d.bvh") << "x";
  m = LoadManifest(path);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->entries[3].path, (dir / "d.bvh").string());
  EXPECT_FALSE(LoadManifest((dir / "none.csv").string()).ok());
  std::filesystem::remove_all(dir);
}

TEST(ManifestTest, LoadsTheSharedManifest) {
  CIRCUMPLEX_REQUIRE_DATA();
  auto m = LoadManifest(testing::DataDir() + "/bandai-namco-1/emotions.csv");
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->entries.size(), 88u);
  EXPECT_EQ(m->groups.size(), 10u);
  EXPECT_EQ(m->labels.size(), 8u);
}

}  // namespace
}  // namespace circumplex
