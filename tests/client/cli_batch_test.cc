// `circumplex analyze|stylize` over a folder (client/cli/batch.h) against a
// real circumplex-server on a loopback port: a library of six real clips
// (copied from the shared Bandai-Namco data) beside one file that does not
// parse and one the server refuses (a skeleton with no hands, feet or
// head). Every good clip gets its output, the bad ones are reported in
// their rows without stopping the batch, the exit code says some failed,
// and a rerun makes no call for an output already written.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/motion/bvh.h"
#include "tests/client/server_process.h"
#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

namespace fs = std::filesystem;
using testing::ClientTool;
using testing::RunCommand;

// Six of the shortest Bandai-Namco clips (fast calls), in name order.
const std::vector<std::string> kClips = {
    "dataset-1_byebye_angry_001.bvh",     "dataset-1_dash_normal_001.bvh",
    "dataset-1_run_masculinity_001.bvh",  "dataset-1_run_normal_001.bvh",
    "dataset-1_walk-back_normal_001.bvh", "dataset-1_walk_normal_002.bvh",
};

// Parses fine, but the server's humanoid map finds no hands, feet or head:
// FAILED_PRECONDITION (MISSING_BODY_PART).
std::string NoHandsBvh() {
  std::string text =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n"
      "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "  JOINT Tail\n  {\n    OFFSET 0 10 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "    End Site\n    {\n      OFFSET 0 10 0\n    }\n  }\n}\n"
      "MOTION\nFrames: 60\nFrame Time: 0.0333333\n";
  for (int f = 0; f < 60; ++f)
    text += std::to_string(f) + " 90 0 0 0 0 " + std::to_string(f) + " 0 0\n";
  return text;
}

std::string Stem(const std::string& name) { return fs::path(name).stem().string(); }

// As the batch names paths (TempDir() ends in '/': no "//" inside).
std::string Normal(const std::string& path) { return fs::path(path).lexically_normal().string(); }

class CliBatch : public testing::SharedServerTest<CliBatch> {
 public:
  static std::vector<std::string> ServerFlags() { return {"--workers", "2"}; }

 protected:
  // The library folder: the six clips, broken.bvh (line 4 does not parse),
  // nohands.bvh, a notes.txt and a sub/ folder a batch without --recursive
  // leaves alone.
  static std::string MakeLibrary() {
    const std::string dir = Normal(testing::MakeTempDir("batch_lib"));
    for (const std::string& name : kClips) {
      fs::copy_file(testing::DataDir() + "/bandai-namco-1/bvh/" + name, dir + "/" + name);
    }
    testing::WriteWholeFile(dir + "/broken.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n");
    testing::WriteWholeFile(dir + "/nohands.bvh", NoHandsBvh());
    testing::WriteWholeFile(dir + "/notes.txt", "not a clip\n");
    fs::create_directories(dir + "/sub");
    fs::copy_file(dir + "/" + kClips[1], dir + "/sub/extra.bvh");
    return dir;
  }

  // Lines of the server's log for `method` calls (any status), once at
  // least `at_least` are there (a server logs a call just after its reply)
  // or 5 s have passed.
  static int Calls(const std::string& method, int at_least = 0) {
    int n = 0;
    for (int tries = 0; tries < 50; ++tries) {
      n = testing::CountLines(server_->Log(), {"method=" + method, "status="});
      if (n >= at_least) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return n;
  }

  static std::map<std::string, fs::file_time_type> MTimes(const std::string& dir) {
    std::map<std::string, fs::file_time_type> out;
    for (const auto& e : fs::directory_iterator(dir)) {
      out[e.path().filename().string()] = e.last_write_time();
    }
    return out;
  }

  // The rows of a --json table by file name.
  static std::map<std::string, nlohmann::json> Rows(const nlohmann::json& table) {
    std::map<std::string, nlohmann::json> out;
    for (const nlohmann::json& row : table["files"]) {
      out[fs::path(row["file"].get<std::string>()).filename().string()] = row;
    }
    return out;
  }

  // The bad files' rows: broken.bvh failed before any call (file:line),
  // nohands.bvh was refused by the server.
  static void ExpectBadRows(const std::map<std::string, nlohmann::json>& rows,
                            const std::string& rpc) {
    const nlohmann::json& broken = rows.at("broken.bvh");
    EXPECT_EQ(broken["result"], "failed");
    EXPECT_EQ(broken["attempts"], 0);
    EXPECT_TRUE(broken["code"].is_null());
    EXPECT_NE(broken["error"].get<std::string>().find("broken.bvh:4: "), std::string::npos)
        << broken;
    EXPECT_TRUE(broken["before"].is_null());
    const nlohmann::json& nohands = rows.at("nohands.bvh");
    EXPECT_EQ(nohands["result"], "failed");
    EXPECT_EQ(nohands["attempts"], 1);  // a refusal is not retried
    EXPECT_EQ(nohands["code"], "FAILED_PRECONDITION");
    EXPECT_EQ(nohands["reason"], "MISSING_BODY_PART");
    EXPECT_NE(nohands["error"].get<std::string>().find("the server refused " + rpc +
                                                       ": FAILED_PRECONDITION"),
              std::string::npos)
        << nohands;
    EXPECT_NE(nohands["error"].get<std::string>().find("[MISSING_BODY_PART]"), std::string::npos)
        << nohands;
  }
};

TEST_F(CliBatch, AnalyzeFolderReportsEachFileAndARerunSkipsFinishedOnes) {
  CIRCUMPLEX_REQUIRE_DATA();
  const std::string lib = MakeLibrary();
  const std::string out = Normal(testing::UniqueTempPath("batch_reports"));
  const int calls_before = Calls("AnalyzeEmotion");

  const auto first = RunCommand(Client("analyze --json -j 3 " + lib + " --out-dir " + out));
  EXPECT_EQ(first.exit_code, 1) << first.out;  // some failed for good
  const nlohmann::json table = nlohmann::json::parse(first.out);
  // The folder's *.bvh, sorted: not notes.txt, not sub/.
  ASSERT_EQ(table["files"].size(), kClips.size() + 2) << first.out;
  EXPECT_EQ(fs::path(table["files"][0]["file"].get<std::string>()).filename(), "broken.bvh");
  for (size_t i = 0; i < kClips.size(); ++i) {
    EXPECT_EQ(fs::path(table["files"][i + 1]["file"].get<std::string>()).filename(), kClips[i]);
  }
  EXPECT_EQ(fs::path(table["files"][7]["file"].get<std::string>()).filename(), "nohands.bvh");
  const nlohmann::json& summary = table["summary"];
  EXPECT_EQ(summary["files"], 8);
  EXPECT_EQ(summary["ok"], 6);
  EXPECT_EQ(summary["failed"], 2);
  EXPECT_EQ(summary["skipped"], 0);
  EXPECT_EQ(summary["retryable"], 0);
  EXPECT_EQ(summary["exit_code"], 1);
  EXPECT_EQ(summary["jobs"], 3);

  const auto rows = Rows(table);
  ExpectBadRows(rows, "AnalyzeEmotion");
  for (const std::string& name : kClips) {
    SCOPED_TRACE(name);
    const nlohmann::json& row = rows.at(name);
    EXPECT_EQ(row["result"], "ok");
    EXPECT_EQ(row["attempts"], 1);
    EXPECT_TRUE(row["error"].is_null());
    EXPECT_TRUE(row["after"].is_null());  // analyze has no "after"
    EXPECT_GE(row["seconds"].get<double>(), 0.0);
    const std::string report_path = out + "/" + Stem(name) + ".json";
    EXPECT_EQ(row["output"], report_path);
    // The report written is what `analyze --json` of the one file prints,
    // and the row's "before" is its point and nearest word.
    const auto single = RunCommand(Client("analyze --json " + lib + "/" + name));
    ASSERT_EQ(single.exit_code, 0) << single.out;
    const std::string report = testing::ReadWholeFile(report_path);
    EXPECT_EQ(report, single.out);
    const nlohmann::json j = nlohmann::json::parse(single.out);
    EXPECT_DOUBLE_EQ(row["before"]["valence"].get<double>(), j["point"]["valence"].get<double>());
    EXPECT_DOUBLE_EQ(row["before"]["arousal"].get<double>(), j["point"]["arousal"].get<double>());
    EXPECT_EQ(row["before"]["word"], j["nearest_word"]);
  }
  EXPECT_FALSE(testing::FileExists(out + "/broken.json"));
  EXPECT_FALSE(testing::FileExists(out + "/nohands.json"));
  // The batch's calls: six clips and nohands.bvh (broken.bvh never left
  // the client), then the six single-file checks.
  EXPECT_EQ(Calls("AnalyzeEmotion", calls_before + 13), calls_before + 13);

  // A rerun: the six reports exist and are whole, so no call for them; one
  // cut short (as a killed writer would leave it, were it not renamed into
  // place) is redone, and a stray temporary file counts for nothing.
  const std::string cut = out + "/" + Stem(kClips[2]) + ".json";
  const std::string whole = testing::ReadWholeFile(cut);
  testing::WriteWholeFile(cut, whole.substr(0, whole.size() / 2));
  testing::WriteWholeFile(out + "/." + Stem(kClips[3]) + ".json.part-1-1", "{\"point\"");
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // mtimes would differ
  const auto mtimes = MTimes(out);
  const int calls_rerun = Calls("AnalyzeEmotion");
  const auto again = RunCommand(Client("analyze -j 2 " + lib + " --out-dir " + out));
  EXPECT_EQ(again.exit_code, 1) << again.out;
  for (size_t i = 0; i < kClips.size(); ++i) {
    SCOPED_TRACE(kClips[i]);
    const std::string report = Stem(kClips[i]) + ".json";
    const int lines = testing::CountLines(again.out, {kClips[i], i == 2 ? "  ok  " : "  skipped"});
    EXPECT_EQ(lines, 1) << again.out;
    if (i != 2) {
      EXPECT_EQ(fs::last_write_time(out + "/" + report), mtimes.at(report));
    }
  }
  EXPECT_EQ(testing::ReadWholeFile(cut), whole);
  EXPECT_EQ(testing::CountLines(again.out, {"broken.bvh", " failed "}), 1) << again.out;
  EXPECT_EQ(testing::CountLines(again.out, {"nohands.bvh", " failed ", "FAILED_PRECONDITION"}), 1)
      << again.out;
  EXPECT_NE(again.out.find("8 files: 1 ok, 5 skipped (done before), 2 failed, 0 retryable"),
            std::string::npos)
      << again.out;
  // The cut report and nohands.bvh: two calls, none for the skipped ones.
  EXPECT_EQ(Calls("AnalyzeEmotion", calls_rerun + 2), calls_rerun + 2);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(Calls("AnalyzeEmotion"), calls_rerun + 2);

  // --force redoes them all; --recursive also takes sub/extra.bvh, whose
  // report goes to OUT/sub/.
  const auto forced =
      RunCommand(Client("analyze --json --force --recursive " + lib + " --out-dir " + out));
  EXPECT_EQ(forced.exit_code, 1) << forced.out;
  const nlohmann::json f = nlohmann::json::parse(forced.out);
  EXPECT_EQ(f["summary"]["ok"], 7) << forced.out;
  EXPECT_EQ(f["summary"]["skipped"], 0) << forced.out;
  EXPECT_TRUE(testing::FileExists(out + "/sub/extra.json"));

  // Analyze without --out-dir: the table alone, nothing written or skipped.
  const auto listed =
      RunCommand(Client("analyze " + lib + "/" + kClips[0] + " " + lib + "/" + kClips[1]));
  EXPECT_EQ(listed.exit_code, 0) << listed.out;
  EXPECT_EQ(listed.out.rfind("file ", 0), 0u) << listed.out;
  EXPECT_EQ(testing::CountLines(listed.out, {kClips[0], " ok "}), 1) << listed.out;
  EXPECT_NE(listed.out.find("2 files: 2 ok, 0 skipped (done before), 0 failed, 0 retryable"),
            std::string::npos)
      << listed.out;
}

TEST_F(CliBatch, StylizeFolderWithThreeJobsWritesEachClipAndARerunSkipsThem) {
  CIRCUMPLEX_REQUIRE_DATA();
  const std::string lib = MakeLibrary();
  const std::string out = Normal(testing::UniqueTempPath("batch_sad"));
  const std::string cheap = " --to sad --keyframe-stride 30 --passes 1 ";
  const int calls_before = Calls("Stylize");

  const auto first = RunCommand(
      Client("stylize --json -j 3 " + lib + cheap + "--out-dir " + out + " --suffix _sad"));
  EXPECT_EQ(first.exit_code, 1) << first.out;
  const nlohmann::json table = nlohmann::json::parse(first.out);
  EXPECT_EQ(table["summary"]["ok"], 6) << first.out;
  EXPECT_EQ(table["summary"]["failed"], 2) << first.out;
  const auto rows = Rows(table);
  ExpectBadRows(rows, "Stylize");
  for (const std::string& name : kClips) {
    SCOPED_TRACE(name);
    const nlohmann::json& row = rows.at(name);
    EXPECT_EQ(row["result"], "ok");
    const std::string output = out + "/" + Stem(name) + "_sad.bvh";
    EXPECT_EQ(row["output"], output);
    for (const char* side : {"before", "after"}) {
      ASSERT_TRUE(row[side].is_object()) << row;
      EXPECT_FALSE(row[side]["word"].get<std::string>().empty()) << row;
    }
    // The output is a clip in the input's skeleton.
    const auto back = ReadBvhFile(output);
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    const auto input = ReadBvhFile(lib + "/" + name);
    ASSERT_TRUE(input.ok());
    EXPECT_EQ(back->skeleton.num_joints(), input->skeleton.num_joints());
    EXPECT_GT(back->num_frames, 0);
  }
  // The same as the single-file form with the same options, byte for byte,
  // and the row's before/after are that call's input and achieved points.
  const std::string single = testing::UniqueTempPath("batch_single") + ".bvh";
  const auto one =
      RunCommand(Client("stylize --json " + lib + "/" + kClips[0] + cheap + "-o " + single));
  ASSERT_EQ(one.exit_code, 0) << one.out;
  EXPECT_TRUE(testing::ReadWholeFile(single) ==
              testing::ReadWholeFile(out + "/" + Stem(kClips[0]) + "_sad.bvh"));
  const nlohmann::json s = nlohmann::json::parse(one.out);
  const nlohmann::json& row0 = rows.at(kClips[0]);
  EXPECT_DOUBLE_EQ(row0["before"]["valence"].get<double>(), s["input"]["valence"].get<double>());
  EXPECT_DOUBLE_EQ(row0["after"]["arousal"].get<double>(), s["achieved"]["arousal"].get<double>());
  EXPECT_EQ(row0["after"]["word"], s["achieved_word"]);
  // Six clips, nohands.bvh, and the single call.
  EXPECT_EQ(Calls("Stylize", calls_before + 8), calls_before + 8);
  std::set<std::string> written;
  for (const auto& e : fs::directory_iterator(out)) written.insert(e.path().filename().string());
  EXPECT_EQ(written.size(), kClips.size()) << "no temporary file left behind";

  // The rerun calls the server for nohands.bvh alone.
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const auto mtimes = MTimes(out);
  const int calls_rerun = Calls("Stylize");
  const auto again =
      RunCommand(Client("stylize -j 3 " + lib + cheap + "--out-dir " + out + " --suffix _sad"));
  EXPECT_EQ(again.exit_code, 1) << again.out;
  for (const std::string& name : kClips) {
    EXPECT_EQ(testing::CountLines(again.out, {name, "  skipped"}), 1) << again.out;
  }
  EXPECT_EQ(MTimes(out), mtimes);
  EXPECT_NE(again.out.find("8 files: 0 ok, 6 skipped (done before), 2 failed, 0 retryable"),
            std::string::npos)
      << again.out;
  EXPECT_EQ(Calls("Stylize", calls_rerun + 1), calls_rerun + 1);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(Calls("Stylize"), calls_rerun + 1);

  // All good: exit 0 (the library without its two bad files).
  fs::remove(lib + "/broken.bvh");
  fs::remove(lib + "/nohands.bvh");
  const auto good =
      RunCommand(Client("stylize -j 3 " + lib + cheap + "--out-dir " + out + " --suffix _sad"));
  EXPECT_EQ(good.exit_code, 0) << good.out;
}

// The usage errors of a batch exit 2 before any call; one file keeps its
// single-file form (-o required).
TEST_F(CliBatch, UsageErrorsExitTwo) {
  const std::string dir = Normal(testing::MakeTempDir("batch_usage"));
  fs::copy_file(testing::SampleClip(), dir + "/a.bvh");
  fs::copy_file(testing::SampleClip(), dir + "/b.bvh");
  const std::string sub = dir + "/other";
  fs::create_directories(sub);
  fs::copy_file(testing::SampleClip(), sub + "/a.bvh");
  const int stylize_before = Calls("Stylize");
  const int analyze_before = Calls("AnalyzeEmotion");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"stylize " + dir + " --to sad", "--out-dir: a batch of stylize writes into --out-dir"},
      {"stylize " + dir + " --to sad -o x.bvh --out-dir " + dir + "/out",
       "--output: names one output"},
      {"stylize " + dir + " --to sad --out-dir " + dir,
       "--out-dir: " + dir + "/a.bvh would overwrite the input"},
      {"analyze " + dir + "/a.bvh " + sub + "/a.bvh --out-dir " + dir + "/out", "would both write"},
      {"analyze " + dir + " -", "file: '-' (stdin) takes one file, not a batch"},
      {"analyze " + dir + " --plot x.svg", "--plot: draws one clip, not a batch"},
      {"analyze " + dir + " -j 0", "not in range"},
      {"stylize " + dir + "/a.bvh --to sad", "--output is required"},
  };
  for (const auto& [args, message] : cases) {
    SCOPED_TRACE(args);
    const auto r = RunCommand(Client(args));
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_NE(r.out.find(message), std::string::npos) << r.out;
  }
  EXPECT_FALSE(fs::exists(dir + "/out"));
  // A suffix makes the input folder a valid output folder; on a rerun what
  // the batch wrote there is output, not two more inputs.
  const std::string write_beside =
      "stylize " + dir + " --to sad --passes 1 --out-dir " + dir + " --suffix _sad";
  const auto suffixed = RunCommand(Client(write_beside));
  EXPECT_EQ(suffixed.exit_code, 0) << suffixed.out;
  EXPECT_TRUE(testing::FileExists(dir + "/a_sad.bvh"));
  EXPECT_TRUE(testing::FileExists(dir + "/b_sad.bvh"));
  const auto rerun = RunCommand(Client(write_beside));
  EXPECT_EQ(rerun.exit_code, 0) << rerun.out;
  EXPECT_NE(rerun.out.find("2 files: 0 ok, 2 skipped"), std::string::npos) << rerun.out;
  const auto empty = RunCommand(Client("analyze " + testing::MakeTempDir("batch_empty")));
  EXPECT_EQ(empty.exit_code, 1) << empty.out;
  EXPECT_NE(empty.out.find("error: no .bvh files in "), std::string::npos) << empty.out;
  EXPECT_EQ(Calls("Stylize", stylize_before + 2), stylize_before + 2);
  EXPECT_EQ(Calls("AnalyzeEmotion"), analyze_before);
}

// Nothing listens: every file is retried (--retries) and still fails with a
// retryable error, so the batch exits 75; a file that failed for good as
// well makes it 1.
TEST_F(CliBatch, UnreachableServerIsRetriedThenExitsSeventyFive) {
  const std::string down = " --server 127.0.0.1:" + std::to_string(testing::UnusedPort());
  const std::string clip = testing::SampleClip();
  const auto r =
      RunCommand(ClientTool() + " analyze --json --retries 2 -j 2 " + clip + " " + clip + down);
  EXPECT_EQ(r.exit_code, 75) << r.out;
  const nlohmann::json table = nlohmann::json::parse(r.out);
  EXPECT_EQ(table["summary"]["retryable"], 2);
  EXPECT_EQ(table["summary"]["exit_code"], 75);
  for (const nlohmann::json& row : table["files"]) {
    EXPECT_EQ(row["result"], "retryable");
    EXPECT_EQ(row["code"], "UNAVAILABLE");
    EXPECT_EQ(row["attempts"], 3);
    // Backoff 0.2 s then 0.4 s, each within +-25 %.
    EXPECT_GE(row["seconds"].get<double>(), 0.45);
    EXPECT_NE(row["error"].get<std::string>().find("cannot reach the circumplex server"),
              std::string::npos)
        << row;
  }
  const std::string bad = testing::UniqueTempPath("batch_bad") + ".bvh";
  testing::WriteWholeFile(bad, "HIERARCHY\n");
  const auto mixed = RunCommand(ClientTool() + " analyze --retries 0 " + clip + " " + bad + down);
  EXPECT_EQ(mixed.exit_code, 1) << mixed.out;
  EXPECT_NE(mixed.out.find("2 files: 0 ok, 0 skipped (done before), 1 failed, 1 retryable"),
            std::string::npos)
      << mixed.out;
}

// A server with one worker and no queue refuses all but one call at a time
// (RESOURCE_EXHAUSTED, QUEUE_FULL, with a RetryInfo of 0.2 s): the batch
// waits at least that long and sends them again until all are done.
TEST(CliBatchBusy, QueueFullCallsAreRetriedAfterTheServersDelay) {
  std::string error;
  auto server = testing::ServerProcess::Start({"--workers", "1", "--queue-length", "0"}, &error);
  ASSERT_NE(server, nullptr) << error;
  const std::string dir = testing::MakeTempDir("batch_busy");
  for (int i = 0; i < 4; ++i)
    fs::copy_file(testing::SampleClip(), dir + "/clip" + std::to_string(i) + ".bvh");
  const auto r = RunCommand(ClientTool() + " stylize --json -j 3 --retries 30 " + dir +
                            " --to sad --passes 1 --keyframe-stride 1 --out-dir " + dir +
                            "/out --server " + server->address());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json table = nlohmann::json::parse(r.out);
  EXPECT_EQ(table["summary"]["ok"], 4);
  int retried = 0;
  for (const nlohmann::json& row : table["files"]) {
    EXPECT_EQ(row["result"], "ok") << row;
    const int attempts = row["attempts"].get<int>();
    if (attempts > 1) ++retried;
    // Each wait lasted at least the server's RetryInfo delay (0.2 s).
    EXPECT_GE(row["seconds"].get<double>(), 0.2 * (attempts - 1)) << row;
  }
  const std::string log = server->Log();
  const int refused = testing::CountLines(log, {"method=Stylize", "status=RESOURCE_EXHAUSTED"});
  std::printf(
      "4 stylize calls at -j 3 on one worker without a queue: %d refusals retried, "
      "%d files needed more than one attempt\n",
      refused, retried);
  EXPECT_GE(retried, 1);
  EXPECT_GE(refused, 1);
  EXPECT_EQ(testing::CountLines(log, {"method=Stylize", "status=OK"}), 4);
}

}  // namespace
}  // namespace circumplex
