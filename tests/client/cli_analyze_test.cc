// `circumplex analyze` against a real circumplex-server (port 0, loopback),
// run as a user runs it; results compared with the offline engine's.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "client/plot/svg_plot.h"
#include "engine/model/analyzer.h"
#include "engine/model/bundle.h"
#include "engine/motion/bvh.h"
#include "tests/client/server_process.h"
#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::ClientTool;
using testing::RunCommand;
using testing::SampleClip;

class CliAnalyze : public testing::SharedServerTest<CliAnalyze> {
 public:
  static std::vector<std::string> ServerFlags() { return {"--workers", "2"}; }
};

AnalysisReport OfflineReport(const std::string& path) {
  const auto model = LoadBundle(testing::TestBundlePath());
  EXPECT_TRUE(model.ok()) << model.status().ToString();
  const auto clip = LoadBvhClip(path);
  EXPECT_TRUE(clip.ok()) << clip.status().ToString();
  auto report = AnalyzeClip(**model, *clip);
  EXPECT_TRUE(report.ok()) << report.status().ToString();
  return std::move(report).value();
}

// Every number of the reply equals the engine's run in this process.
void ExpectSameAsOffline(const nlohmann::json& j, const AnalysisReport& r) {
  EXPECT_DOUBLE_EQ(j["point"]["valence"].get<double>(), r.point.valence);
  EXPECT_DOUBLE_EQ(j["point"]["arousal"].get<double>(), r.point.arousal);
  EXPECT_EQ(j["nearest_word"], r.nearest_word);
  EXPECT_EQ(j["quadrant_name"], QuadrantName(r.quadrant));
  EXPECT_EQ(j["source_frames"], r.source_frames);
  EXPECT_EQ(j["analyzed_frames"], r.analysed_frames);
  ASSERT_EQ(j["cluster_occupancy"].size(), r.cluster_occupancy.size());
  for (size_t c = 0; c < r.cluster_occupancy.size(); ++c) {
    EXPECT_DOUBLE_EQ(j["cluster_occupancy"][c].get<double>(), r.cluster_occupancy[c]);
  }
  ASSERT_EQ(j["timeline"].size(), r.timeline.size());
  for (size_t w = 0; w < r.timeline.size(); ++w) {
    const auto& t = j["timeline"][w];
    EXPECT_DOUBLE_EQ(t["time_s"].get<double>(), r.timeline[w].time_s) << w;
    EXPECT_DOUBLE_EQ(t["point"]["valence"].get<double>(), r.timeline[w].point.valence) << w;
    EXPECT_DOUBLE_EQ(t["point"]["arousal"].get<double>(), r.timeline[w].point.arousal) << w;
    EXPECT_EQ(t["cluster"], r.timeline[w].cluster) << w;
  }
}

TEST_F(CliAnalyze, Validity_EachFailureIsOneLineWithItsReason) {
  // Unreachable server.
  const auto down = RunCommand(ClientTool() + " analyze " + SampleClip() +
                               " --server 127.0.0.1:" + std::to_string(testing::UnusedPort()));
  EXPECT_EQ(down.exit_code, 75) << down.out;  // EX_TEMPFAIL: worth retrying
  EXPECT_EQ(testing::CountNewlines(down.out), 1) << down.out;
  EXPECT_NE(down.out.find("error: cannot reach the circumplex server at 127.0.0.1:"),
            std::string::npos)
      << down.out;
  EXPECT_NE(down.out.find("Connection refused"), std::string::npos) << down.out;

  // Missing and malformed files: refused before anything is sent.
  const auto missing = RunCommand(Client("analyze /nonexistent/clip.bvh"));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_EQ(missing.out, "error: cannot open /nonexistent/clip.bvh: No such file or directory\n");
  const std::string bad = ::testing::TempDir() + "/cli_bad.bvh";
  std::ofstream(bad) << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n";
  const auto parse = RunCommand(Client("analyze " + bad));
  EXPECT_EQ(parse.exit_code, 1);
  EXPECT_EQ(testing::CountNewlines(parse.out), 1) << parse.out;
  EXPECT_NE(parse.out.find("error: " + bad + ":4:"), std::string::npos) << parse.out;

  // Server refusals carry the code and the server's reason.
  const auto joint = RunCommand(Client("analyze " + SampleClip() + " --override left_hand=Nope"));
  EXPECT_EQ(joint.exit_code, 1);
  EXPECT_EQ(testing::CountNewlines(joint.out), 1) << joint.out;
  EXPECT_NE(joint.out.find("error: the server refused AnalyzeEmotion: INVALID_ARGUMENT: "
                           "header.clip.humanoid_overrides[0].joint"),
            std::string::npos)
      << joint.out;
  EXPECT_NE(joint.out.find("'Nope'"), std::string::npos) << joint.out;
  // ...and the stable reason and field of the error details, at the end.
  EXPECT_NE(joint.out.find(" [INVALID_FIELD: header.clip.humanoid_overrides[0].joint]\n"),
            std::string::npos)
      << joint.out;
  const auto stride = RunCommand(Client("analyze " + SampleClip() + " --window-stride 5000"));
  EXPECT_EQ(stride.exit_code, 1);
  EXPECT_NE(stride.out.find("INVALID_ARGUMENT: header.window_stride"), std::string::npos)
      << stride.out;
  const auto part = RunCommand(Client("analyze " + SampleClip() + " --override lefthand"));
  EXPECT_EQ(part.exit_code, 1);
  EXPECT_NE(part.out.find("expected body_part=JointName"), std::string::npos) << part.out;

  // A deadline too short for the call.
  const auto late = RunCommand(Client("analyze " + SampleClip() + " --deadline 0.000001"));
  EXPECT_EQ(late.exit_code, 75) << late.out;
  EXPECT_NE(late.out.find("DEADLINE_EXCEEDED"), std::string::npos) << late.out;

  const auto usage = RunCommand(Client("analyze"));
  EXPECT_EQ(usage.exit_code, 2) << usage.out;
}

TEST_F(CliAnalyze, SampleClipInManyBatchesEqualsTheOfflineEngine) {
  const AnalysisReport offline = OfflineReport(SampleClip());
  // 994 frames in batches of 37: 27 messages after the header.
  const auto r = RunCommand(Client("analyze --json --frames-per-batch 37 " + SampleClip()));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["clip_id"], "131_01.bvh");
  EXPECT_EQ(j["source_frames"], 994);
  ExpectSameAsOffline(j, offline);

  // One frame per message (994 batches) changes nothing.
  const auto single = RunCommand(Client("analyze --json --frames-per-batch 1 " + SampleClip()));
  ASSERT_EQ(single.exit_code, 0) << single.out;
  EXPECT_EQ(nlohmann::json::parse(single.out), j);
}

TEST_F(CliAnalyze, TextOutputAndPlot) {
  const AnalysisReport offline = OfflineReport(SampleClip());
  const std::string svg_path = ::testing::TempDir() + "/cli_analyze.svg";
  std::remove(svg_path.c_str());
  const auto r = RunCommand(Client("analyze " + SampleClip() + " --plot " + svg_path));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("131_01.bvh\n  source     994 frames at 120.000 Hz"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("nearest word '" + offline.nearest_word + "'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  plot       " + svg_path), std::string::npos) << r.out;

  const std::string svg = testing::ReadFileOrDie(svg_path);
  const plot::CanvasPoint at = plot::ToCanvas(plot::PlotGeometry{}, offline.point);
  char marker[128];
  std::snprintf(marker, sizeof(marker), "class=\"clip\" cx=\"%.2f\" cy=\"%.2f\"", at.x_px, at.y_px);
  EXPECT_NE(svg.find(marker), std::string::npos) << marker;
  EXPECT_NE(svg.find("class=\"timeline\""), std::string::npos);
  EXPECT_NE(svg.find("<title>131_01.bvh</title>"), std::string::npos);

  const auto unwritable =
      RunCommand(Client("analyze " + SampleClip() + " --plot /nonexistent-dir/p.svg"));
  EXPECT_EQ(unwritable.exit_code, 1);
  EXPECT_NE(unwritable.out.find("error: cannot write /nonexistent-dir/p.svg"), std::string::npos)
      << unwritable.out;
}

TEST_F(CliAnalyze, RealBandaiClipsEqualTheOfflineEngine) {
  CIRCUMPLEX_REQUIRE_DATA();
  for (const char* name : {"dataset-1_walk_happy_001.bvh", "dataset-1_run_sad_001.bvh"}) {
    const std::string path = testing::DataDir() + "/bandai-namco-1/bvh/" + name;
    if (!testing::FileExists(path)) {
      ADD_FAILURE() << "missing " << path;
      continue;
    }
    SCOPED_TRACE(name);
    const auto r = RunCommand(Client("analyze --json --frames-per-batch 16 " + path));
    ASSERT_EQ(r.exit_code, 0) << r.out;
    ExpectSameAsOffline(nlohmann::json::parse(r.out), OfflineReport(path));
  }
}

}  // namespace
}  // namespace circumplex
