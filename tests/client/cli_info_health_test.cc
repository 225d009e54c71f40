// `circumplex info` and `circumplex health` against a real server.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/model/emotion_space.h"
#include "tests/client/server_process.h"
#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::ClientTool;
using testing::RunCommand;

std::string Down() { return " --server 127.0.0.1:" + std::to_string(testing::UnusedPort()); }

TEST(CliInfoHealthValidity, UnreachableServerIsOneLineAndRetryable) {
  for (const char* command : {"info", "health"}) {
    const auto r = RunCommand(ClientTool() + " " + command + Down());
    EXPECT_EQ(r.exit_code, 75) << command << ": " << r.out;
    EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << r.out;
    EXPECT_EQ(r.out.rfind("error: cannot reach the circumplex server at 127.0.0.1:", 0), 0u)
        << r.out;
  }
  const auto usage = RunCommand(ClientTool());
  EXPECT_EQ(usage.exit_code, 2) << usage.out;
  const auto bad_flag = RunCommand(ClientTool() + " info --deadline -3");
  EXPECT_EQ(bad_flag.exit_code, 2) << bad_flag.out;
}

class CliInfoHealth : public testing::SharedServerTest<CliInfoHealth> {
 public:
  static std::vector<std::string> ServerFlags() {
    return {"--workers", "1", "--queue-length", "3"};
  }
};

TEST_F(CliInfoHealth, InfoAsJsonDescribesTheBundleWordsAndLimits) {
  const auto r = RunCommand(Client("info --json"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["bundle_format_version"], 1);
  EXPECT_EQ(j["bundle_hash"].get<std::string>().rfind("fnv1a64:", 0), 0u) << j["bundle_hash"];
  ASSERT_EQ(j["emotion_words"].size(), EmotionWords().size());
  for (size_t i = 0; i < EmotionWords().size(); ++i) {
    EXPECT_EQ(j["emotion_words"][i]["name"], EmotionWords()[i].name);
    EXPECT_DOUBLE_EQ(j["emotion_words"][i]["angle_deg"].get<double>(), EmotionWords()[i].angle_deg);
  }
  EXPECT_EQ(j["limits"]["workers"], 1);
  EXPECT_EQ(j["limits"]["queue_length"], 3);
  // int64 fields are strings in Protobuf's JSON mapping.
  EXPECT_EQ(j["limits"]["max_message_bytes"], std::to_string(4 << 20));
}

TEST_F(CliInfoHealth, InfoAsText) {
  const auto r = RunCommand(Client("info"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("bundle     fnv1a64:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("words      happy, delighted, excited"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("workers    1 engine threads, 3 queue slots"), std::string::npos) << r.out;
}

TEST_F(CliInfoHealth, HealthSaysServing) {
  const auto r = RunCommand(Client("health"));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out, "circumplex.v1.StylizerService SERVING\n");
  const auto whole = RunCommand(Client("health --service '' --json"));
  EXPECT_EQ(whole.exit_code, 0) << whole.out;
  const auto j = nlohmann::json::parse(whole.out);
  EXPECT_EQ(j["service"], "");
  EXPECT_EQ(j["status"], "SERVING");
  // A service the server does not know: NOT_FOUND from the health service.
  const auto unknown = RunCommand(Client("health --service no.such.Service"));
  EXPECT_EQ(unknown.exit_code, 1) << unknown.out;
  EXPECT_NE(unknown.out.find("NOT_FOUND"), std::string::npos) << unknown.out;
}

TEST_F(CliInfoHealth, HealthOfAStoppedServerIsUnreachable) {
  std::string error;
  auto server = testing::ServerProcess::Start({"--workers", "1"}, &error);
  ASSERT_NE(server, nullptr) << error;
  const std::string address = server->address();
  EXPECT_EQ(RunCommand(ClientTool() + " health --server " + address).exit_code, 0);
  EXPECT_EQ(server->Stop(), 0) << server->Log();
  const auto r = RunCommand(ClientTool() + " health --server " + address);
  EXPECT_EQ(r.exit_code, 75) << r.out;
}

}  // namespace
}  // namespace circumplex
