// Interop: tests/interop/reflection_client.js (Node.js @grpc/grpc-js with
// grpc-reflection-js, pinned in package-lock.json) against a real
// circumplex-server on port 0. The script finds the service through
// reflection alone, calls GetModelInfo and AnalyzeEmotion with the BVH text
// in the header, and prints what it got; this test checks that against the
// offline engine. The packages come from the InteropSetup.npm_ci ctest fixture
// (npm ci into <build>/interop); the test skips, saying so, without node.
#include <gtest/gtest.h>

#include <algorithm>

#include <string>

#include <nlohmann/json.hpp>

#include "engine/model/analyzer.h"
#include "engine/model/bundle.h"
#include "engine/motion/bvh.h"
#include "tests/client/server_process.h"
#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

TEST(InteropReflection, NodeClientDiscoversTheServiceAndGetsTheEngineAnswer) {
  if (testing::RunCommand("command -v node").exit_code != 0) {
    GTEST_SKIP() << "node not installed (scripts/setup-deps installs nodejs and npm)";
  }
  const std::string modules = testing::BinaryDir() + "/interop/node_modules";
  ASSERT_TRUE(testing::FileExists(modules + "/grpc-reflection-js/package.json"))
      << "no Node packages in " << modules
      << "; the InteropSetup.npm_ci fixture installs them (ctest -R Interop)";

  std::string error;
  auto server = testing::ServerProcess::Start({"--workers", "1"}, &error);
  ASSERT_NE(server, nullptr) << error;
  const std::string script = testing::SourceDir() + "/tests/interop/reflection_client.js";
  const auto r =
      testing::RunCommand("NODE_PATH=" + modules + " timeout 120 node " + script + " --server " +
                          server->address() + " --bvh " + testing::SampleClip());
  ASSERT_EQ(r.exit_code, 0) << r.out << "\nserver log:\n" << server->Log();
  const auto j = nlohmann::json::parse(r.out);

  // Reflection showed the service and the standard ones beside it.
  const auto& services = j["services"];
  for (const char* s : {"circumplex.v1.StylizerService", "grpc.health.v1.Health",
                        "grpc.reflection.v1alpha.ServerReflection"}) {
    EXPECT_NE(std::find(services.begin(), services.end(), s), services.end()) << s;
  }
  EXPECT_EQ(j["methods"], nlohmann::json::array({"AnalyzeEmotion", "Stylize", "GetModelInfo"}));
  EXPECT_EQ(j["model_info"]["emotion_words"], 28);
  EXPECT_EQ(j["model_info"]["max_message_bytes"], 4 << 20);

  // AnalyzeEmotion over bvh_text equals the engine on the same file.
  const auto model = LoadBundle(testing::TestBundlePath());
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  const auto clip = LoadBvhClip(testing::SampleClip());
  ASSERT_TRUE(clip.ok());
  const auto offline = AnalyzeClip(**model, *clip);
  ASSERT_TRUE(offline.ok());
  const auto& report = j["report"];
  EXPECT_EQ(report["clip_id"], "131_01.bvh");
  EXPECT_DOUBLE_EQ(report["valence"].get<double>(), offline->point.valence);
  EXPECT_DOUBLE_EQ(report["arousal"].get<double>(), offline->point.arousal);
  EXPECT_EQ(report["nearest_word"], offline->nearest_word);
  EXPECT_EQ(report["source_frames"], 994);
  EXPECT_EQ(report["timeline_windows"], offline->timeline.size());

  // The malformed file came back INVALID_ARGUMENT (3) naming its line.
  EXPECT_EQ(j["refusal"]["code"], 3);
  EXPECT_NE(j["refusal"]["details"].get<std::string>().find("bvh_text:4:"), std::string::npos)
      << j["refusal"];
  // The google.rpc details, decoded by a client that has only reflection.
  EXPECT_EQ(j["refusal"]["status_code"], 3) << j["refusal"];
  EXPECT_EQ(j["refusal"]["reason"], "BAD_BVH") << j["refusal"];
  EXPECT_EQ(j["refusal"]["domain"], "circumplex.v1") << j["refusal"];
  EXPECT_EQ(j["refusal"]["fields"], nlohmann::json::array({"header.clip.bvh_text"}))
      << j["refusal"];
  EXPECT_EQ(j["bad_option"]["code"], 3) << j["bad_option"];
  EXPECT_EQ(j["bad_option"]["reason"], "INVALID_FIELD") << j["bad_option"];
  EXPECT_EQ(j["bad_option"]["fields"], nlohmann::json::array({"header.window_stride"}))
      << j["bad_option"];
}

}  // namespace
}  // namespace circumplex
