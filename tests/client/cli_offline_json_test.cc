// `circumplex-offline analyze/stylize --json` print the schema `circumplex
// ... --json` prints (circumplex.v1.AnalyzeEmotionResponse / StylizeSummary in
// Protobuf's JSON mapping), checked against a real circumplex-server with
// the same bundle on the same real clips: the online reply's keys and values
// are all in the offline output (timings aside), which only adds its own
// keys.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/client/offline_test_util.h"
#include "tests/client/server_process.h"
#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::OfflineTool;
using testing::RunCommand;
using testing::RunStdout;

class CliOfflineJson : public testing::SharedServerTest<CliOfflineJson> {
 public:
  static std::vector<std::string> ServerFlags() { return {"--workers", "2"}; }
};

std::string Offline(const std::string& args) {
  return OfflineTool() + " " + args + " --model " + testing::TestBundlePath();
}

nlohmann::json Parse(const testing::CommandResult& r) {
  EXPECT_EQ(r.exit_code, 0) << r.out;
  try {
    return nlohmann::json::parse(r.out);
  } catch (const std::exception&) {
    ADD_FAILURE() << "not JSON: " << r.out;
    return nlohmann::json::object();
  }
}

// The keys of `j` but `skip`.
std::set<std::string> Keys(const nlohmann::json& j, const std::set<std::string>& skip = {}) {
  std::set<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!skip.count(it.key())) keys.insert(it.key());
  }
  return keys;
}

std::vector<std::string> Clips() {
  std::vector<std::string> clips = {testing::SampleClip()};
  if (testing::HaveData()) {
    clips.push_back(testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_walk_happy_001.bvh");
  }
  return clips;
}

TEST_F(CliOfflineJson, AnalyzeClipsAreTheOnlineEmotionReport) {
  for (const std::string& clip : Clips()) {
    SCOPED_TRACE(clip);
    const nlohmann::json online = Parse(RunCommand(Client("analyze --json " + clip)));
    const nlohmann::json offline = Parse(RunStdout(Offline("analyze --json " + clip)));
    ASSERT_EQ(offline["clips"].size(), 1u) << offline.dump(2);
    nlohmann::json entry = offline["clips"][0];
    EXPECT_EQ(entry["file"], clip);
    entry.erase("file");
    // Same keys, same values (the engine is the same, and so is the
    // conversion): the whole report, timeline and all.
    EXPECT_EQ(Keys(entry), Keys(online));
    EXPECT_EQ(entry, online);
    EXPECT_GT(online["timeline"].size(), 10u);
  }
}

TEST_F(CliOfflineJson, StylizeIsTheOnlineStylizeSummaryPlusOfflineFigures) {
  for (const std::string& clip : Clips()) {
    SCOPED_TRACE(clip);
    const std::string online_out = testing::UniqueTempPath("json_online") + ".bvh";
    const std::string offline_out = testing::UniqueTempPath("json_offline") + ".bvh";
    const nlohmann::json online =
        Parse(RunCommand(Client("stylize --json " + clip + " --to Sad -o " + online_out)));
    const nlohmann::json offline =
        Parse(RunStdout(Offline("stylize --json " + clip + " --to Sad -o " + offline_out)));
    const std::set<std::string> offline_only = {
        "bundle",         "input_file",    "output_file",     "distance_before",
        "distance_after", "frame_rate_hz", "rejected_passes", "frames"};
    EXPECT_EQ(Keys(offline, offline_only), Keys(online));
    for (auto it = online.begin(); it != online.end(); ++it) {
      // How long each stage took, and the queue, differ run to run.
      if (it.key() == "seconds") {
        EXPECT_EQ(Keys(offline["seconds"]), Keys(it.value()));
        continue;
      }
      if (it.key() == "queue_s") {
        EXPECT_EQ(offline["queue_s"], 0) << "no queue offline";
        continue;
      }
      EXPECT_EQ(offline[it.key()], it.value()) << it.key();
    }
    EXPECT_EQ(online["target_word"], "sad");  // canonical spelling, both ways
    EXPECT_EQ(offline["input_file"], clip);
    EXPECT_EQ(offline["output_file"], offline_out);
    EXPECT_TRUE(testing::ReadWholeFile(online_out) == testing::ReadWholeFile(offline_out))
        << "the two tools wrote different clips";
  }
}

}  // namespace
}  // namespace circumplex
