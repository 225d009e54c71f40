// circumplex-offline inspect, run as a user runs it: humanoids (the CMU
// sample, a Bandai-Namco clip) and skeletons that are not (a two-bone
// chain), each also written in the ways valid BVH varies (CRLF, tabs and
// blank lines, one frame, XYZ channel order, a long frame time).
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::OfflineTool;
using testing::RunCommand;

using testing::SampleClip;
std::string ChainClip() { return testing::SourceDir() + "/samples/two_bone_chain.bvh"; }

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(OfflineInspectValidity, RefusesBadInputWithOneLineReasons) {
  auto missing = RunCommand(OfflineTool() + " inspect /nonexistent/clip.bvh");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.out.find("error: cannot open /nonexistent/clip.bvh"), std::string::npos)
      << missing.out;

  const std::string bad = ::testing::TempDir() + "/bad.bvh";
  std::ofstream(bad) << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n";
  auto parse = RunCommand(OfflineTool() + " inspect " + bad);
  EXPECT_EQ(parse.exit_code, 1);
  EXPECT_NE(parse.out.find(bad + ":4:"), std::string::npos) << parse.out;

  auto limit = RunCommand(OfflineTool() + " inspect --max-frames 10 " + testing::SourceDir() +
                          "/samples/131_01.bvh");
  EXPECT_EQ(limit.exit_code, 1);
  EXPECT_NE(limit.out.find("994"), std::string::npos) << limit.out;

  auto usage = RunCommand(OfflineTool() + " inspect");
  EXPECT_EQ(usage.exit_code, 2) << usage.out;
}

TEST(OfflineInspect, SampleClipAsJson) {
  auto r =
      RunCommand(OfflineTool() + " inspect --json " + testing::SourceDir() + "/samples/131_01.bvh");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["joints"], 31);
  EXPECT_EQ(j["frames"], 994);
  EXPECT_NEAR(j["frame_rate_hz"].get<double>(), 120.0, 0.01);
  EXPECT_EQ(j["unit"], "cmu");
  EXPECT_EQ(j["up_axis"], "+Y");
  EXPECT_GT(j["body_height_m"].get<double>(), 1.4);
  EXPECT_LT(j["body_height_m"].get<double>(), 2.1);
  EXPECT_EQ(j["humanoid_map"]["left_hand"], "LeftWrist");
  EXPECT_EQ(j["humanoid_map"]["pelvis"], "Hips");
}

TEST(OfflineInspect, OverrideFileChangesTheMap) {
  const std::string map = ::testing::TempDir() + "/map.txt";
  std::ofstream(map)
      << "# use the hand joints below the wrists\nleft_hand = lhand\nright_hand = rhand\n";
  auto r = RunCommand(OfflineTool() + " inspect --json --map " + map + " " + testing::SourceDir() +
                      "/samples/131_01.bvh");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["humanoid_map"]["left_hand"], "lhand");
  EXPECT_EQ(j["humanoid_map"]["right_hand"], "rhand");
}

TEST(OfflineInspect, RealBandaiClip) {
  CIRCUMPLEX_REQUIRE_DATA();
  auto r = RunCommand(OfflineTool() + " inspect " + testing::DataDir() +
                      "/bandai-namco-1/bvh/dataset-1_walk_happy_001.bvh");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("units         cm"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("left_shoulder   UpperArm_L"), std::string::npos) << r.out;
}

TEST(OfflineInspect, SampleClipIsAMappedHumanoidInJson) {
  auto r = RunCommand(OfflineTool() + " inspect --json " + SampleClip());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["humanoid"]["mapped"], true);
  EXPECT_TRUE(j["humanoid"]["error"].is_null());
  EXPECT_EQ(j["humanoid"]["measured"], true);
  ASSERT_EQ(j["hierarchy"].size(), 31u);
  EXPECT_EQ(j["hierarchy"][0]["name"], "Hips");
  EXPECT_TRUE(j["hierarchy"][0]["parent"].is_null());
  EXPECT_EQ(j["hierarchy"][0]["channels"].size(), 6u);
  EXPECT_EQ(j["hierarchy"][1]["parent"], "Hips");
  EXPECT_GT(j["extent_units"]["rest"]["size"][1].get<double>(), 20.0);  // CMU units, ~1.6 m tall

  auto text = RunCommand(OfflineTool() + " inspect " + SampleClip());
  ASSERT_EQ(text.exit_code, 0) << text.out;
  EXPECT_NE(text.out.find("units         cmu"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("\n  Hips "), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("\n    LHipJoint "), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("humanoid map\n  pelvis          Hips"), std::string::npos) << text.out;
}

// A valid file that is not a humanoid is described, with the humanoid map
// as a section saying what is missing, and exit code 0.
TEST(OfflineInspectNonHumanoid, TwoBoneChainIsDescribed) {
  auto r = RunCommand(OfflineTool() + " inspect " + ChainClip());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const std::string& want : {
           std::string("joints        3 (12 channels per frame)\n"),
           std::string("frames        10 at 30.000 Hz, 0.300 s\n"),
           std::string("rest extent   0 x 18 x 0 (joint positions, X x Y x Z, file units)\n"),
           std::string("motion extent "),
           std::string("units         not measured (needs a humanoid)"),
           std::string("up axis       not measured (needs a humanoid)\n"),
           std::string("body height   not measured (needs a humanoid)\n"),
           std::string(
               "\n  Base     Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"),
           std::string("\n    Mid    Zrotation Xrotation Yrotation\n"),
           std::string("\n      Tip  Zrotation Xrotation Yrotation\n"),
           std::string("humanoid map  none: cannot find left_hand"),
       }) {
    EXPECT_NE(r.out.find(want), std::string::npos) << "missing '" << want << "' in\n" << r.out;
  }
  EXPECT_EQ(r.out.find("error"), std::string::npos) << r.out;
}

TEST(OfflineInspectNonHumanoid, TwoBoneChainAsJson) {
  auto r = RunCommand(OfflineTool() + " inspect --json " + ChainClip());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["joints"], 3);
  EXPECT_EQ(j["channels"], 12);
  EXPECT_EQ(j["frames"], 10);
  EXPECT_NEAR(j["frame_rate_hz"].get<double>(), 30.0, 1e-3);
  EXPECT_NEAR(j["duration_s"].get<double>(), 0.3, 1e-5);
  // Nothing a humanoid is needed for is invented.
  for (const char* key :
       {"unit", "metres_per_unit", "up_axis", "body_height_m", "floor_height_units"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    EXPECT_TRUE(j[key].is_null()) << key << ": " << j[key];
  }
  EXPECT_EQ(j["humanoid"]["mapped"], false);
  EXPECT_EQ(j["humanoid"]["measured"], false);
  EXPECT_NE(j["humanoid"]["error"].get<std::string>().find("cannot find left_hand"),
            std::string::npos);
  EXPECT_TRUE(j["humanoid_map"].is_null());
  EXPECT_EQ(j["joint_names"], nlohmann::json::array({"Base", "Mid", "Tip"}));
  const auto& h = j["hierarchy"];
  ASSERT_EQ(h.size(), 3u);
  EXPECT_TRUE(h[0]["parent"].is_null());
  EXPECT_EQ(h[1]["parent"], "Base");
  EXPECT_EQ(h[2]["parent"], "Mid");
  EXPECT_EQ(h[0]["channels"], nlohmann::json::array({"Xposition", "Yposition", "Zposition",
                                                     "Zrotation", "Xrotation", "Yrotation"}));
  EXPECT_EQ(h[2]["channels"], nlohmann::json::array({"Zrotation", "Xrotation", "Yrotation"}));
  EXPECT_EQ(h[1]["offset"], nlohmann::json::array({0.0, 10.0, 0.0}));
  EXPECT_TRUE(h[1]["end_site"].is_null());
  EXPECT_EQ(h[2]["end_site"], nlohmann::json::array({0.0, 2.0, 0.0}));
  EXPECT_EQ(j["extent_units"]["rest"]["size"], nlohmann::json::array({0.0, 18.0, 0.0}));
  // The chain bends about Z: the tip swings out along X, stays in the XY plane.
  const auto& frames = j["extent_units"]["frames"]["size"];
  EXPECT_GT(frames[0].get<double>(), 1.0);
  EXPECT_NEAR(frames[2].get<double>(), 0.0, 1e-9);
}

TEST(OfflineInspectNonHumanoid, RequireHumanoidKeepsTheError) {
  auto chain = RunCommand(OfflineTool() + " inspect --require-humanoid " + ChainClip());
  EXPECT_EQ(chain.exit_code, 1) << chain.out;
  EXPECT_NE(chain.out.find("error: " + ChainClip() + ": cannot find left_hand"), std::string::npos)
      << chain.out;
  EXPECT_EQ(chain.out.find("joints"), std::string::npos) << chain.out;  // nothing else printed
  auto json = RunCommand(OfflineTool() + " inspect --json --require-humanoid " + ChainClip());
  EXPECT_EQ(json.exit_code, 1) << json.out;

  auto humanoid = RunCommand(OfflineTool() + " inspect --json --require-humanoid " + SampleClip());
  ASSERT_EQ(humanoid.exit_code, 0) << humanoid.out;
  EXPECT_EQ(nlohmann::json::parse(humanoid.out)["unit"], "cmu");
}

// The ways a valid file varies, each applied to a humanoid and to a file
// that is not one.
struct Variant {
  const char* name;
  std::string (*apply)(const std::string& text);
  int frames;            // -1: as in the original file
  double frame_rate_hz;  // 0: as in the original file
};

std::string WithCrlf(const std::string& t) {
  return std::regex_replace(t, std::regex("\n"), "\r\n");
}

// Every run of spaces a tab (plus stray spaces and tabs at the line ends),
// and blank or whitespace-only lines before, between and after.
std::string WithTabsAndBlankLines(const std::string& t) {
  std::string out = "\n\n";
  size_t start = 0;
  while (start < t.size()) {
    size_t end = t.find('\n', start);
    if (end == std::string::npos) end = t.size();
    const std::string line = t.substr(start, end - start);
    out += "\t " + std::regex_replace(line, std::regex("[ \t]+"), "\t") + " \t\n\n \t\n";
    start = end + 1;
  }
  return out + "\n\n";
}

std::string WithOneFrame(const std::string& t) {
  const size_t motion = t.find("MOTION");
  const size_t frames = t.find("Frames:", motion);
  const size_t time = t.find("Frame Time:", frames);
  const size_t first = t.find('\n', time) + 1;
  const size_t second = t.find('\n', first) + 1;
  return t.substr(0, frames) + "Frames: 1\n" + t.substr(time, second - time);
}

std::string WithXyzOrder(const std::string& t) {
  return std::regex_replace(t, std::regex("[XYZ]rotation [XYZ]rotation [XYZ]rotation"),
                            "Xrotation Yrotation Zrotation");
}

std::string WithLongFrameTime(const std::string& t) {
  return std::regex_replace(t, std::regex("Frame Time:[^\n]*"),
                            "Frame Time: 0.0083333333333333333");
}

TEST(OfflineInspectFormats, ValidVariantsPassForHumanoidsAndOthers) {
  const std::vector<Variant> variants = {
      {"crlf", WithCrlf, -1, 0},
      {"tabs_blank_lines", WithTabsAndBlankLines, -1, 0},
      {"one_frame", WithOneFrame, 1, 0},
      {"xyz_order", WithXyzOrder, -1, 0},
      {"long_frame_time", WithLongFrameTime, -1, 120.0},
  };
  struct Source {
    std::string name, path;
    int joints, frames;
    double rate_hz;
    bool humanoid;
  };
  const std::vector<Source> sources = {{"cmu", SampleClip(), 31, 994, 120.0, true},
                                       {"chain", ChainClip(), 3, 10, 30.0, false}};
  for (const Source& src : sources) {
    const std::string original = testing::ReadFileOrDie(src.path);
    for (const Variant& v : variants) {
      SCOPED_TRACE(src.name + " " + v.name);
      const std::string text = v.apply(original);
      ASSERT_NE(text, original);
      const std::string path = WriteTemp(src.name + "_" + v.name + ".bvh", text);
      const auto r = RunCommand(OfflineTool() + " inspect --json " + path);
      ASSERT_EQ(r.exit_code, 0) << r.out;
      const auto j = nlohmann::json::parse(r.out);
      EXPECT_EQ(j["joints"], src.joints);
      EXPECT_EQ(j["frames"], v.frames < 0 ? src.frames : v.frames);
      EXPECT_NEAR(j["frame_rate_hz"].get<double>(),
                  v.frame_rate_hz > 0 ? v.frame_rate_hz : src.rate_hz,
                  v.frame_rate_hz > 0 ? 1e-9 : 1e-2);
      EXPECT_EQ(j["humanoid"]["mapped"], src.humanoid) << j["humanoid"];
      EXPECT_EQ(j["humanoid"]["measured"], src.humanoid) << j["humanoid"];
      EXPECT_EQ(j["unit"], src.humanoid ? nlohmann::json("cmu") : nlohmann::json(nullptr));
      if (v.frames == 1) {
        EXPECT_EQ(j["duration_s"], 0.0);
      }
      if (std::string(v.name) == "xyz_order") {
        EXPECT_EQ(j["hierarchy"][1]["channels"],
                  nlohmann::json::array({"Xrotation", "Yrotation", "Zrotation"}));
      }
      const auto text_run = RunCommand(OfflineTool() + " inspect " + path);
      EXPECT_EQ(text_run.exit_code, 0) << text_run.out;
      EXPECT_EQ(text_run.out.find("error"), std::string::npos) << text_run.out;
    }
  }
}

}  // namespace
}  // namespace circumplex
