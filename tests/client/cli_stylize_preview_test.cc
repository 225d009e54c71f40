// `circumplex stylize --preview` against a real circumplex-server (port 0,
// loopback): the page `circumplex-offline preview` writes, made from the
// server's replies. One curve edit writes it, and one headless Chromium run
// (tests/client/preview_page_view.h, the offline test's checks) opens it: it
// loads with nothing logged, plays both clips, puts each cursor on its
// clip's timeline (the input's from `circumplex analyze`, the output's from
// the summary) and draws the asked curve. Skips, saying why, without
// Chromium or with a circumplex built without the page; its screenshot is
// kept at <build>/tests/cli_preview_t1.png.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/client/offline_test_util.h"
#include "tests/client/preview_page_view.h"
#include "tests/client/server_process.h"
#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::ClientTool;
using testing::RunCommand;
using testing::SampleClip;
using testing::TimelinePoint;

class CliStylizePreview : public testing::SharedServerTest<CliStylizePreview> {
 public:
  static std::vector<std::string> ServerFlags() { return {"--workers", "1"}; }
};

// A --json reply's timeline: [{time_s, point: {valence, arousal}}, ...].
std::vector<TimelinePoint> JsonTimeline(const nlohmann::json& windows) {
  std::vector<TimelinePoint> out;
  for (const auto& w : windows) {
    const nlohmann::json& p = w["point"];
    out.push_back({w.value("time_s", 0.0), p.value("valence", 0.0), p.value("arousal", 0.0)});
  }
  return out;
}

TEST_F(CliStylizePreview, ACurveEditsPageShowsBothClipsAndTheCurveInChromium) {
  const std::string dir = ::testing::TempDir() + "/cli_preview_" + std::to_string(getpid());
  ASSERT_EQ(RunCommand("rm -rf " + dir + " && mkdir -p " + dir).exit_code, 0);
  const std::string out = dir + "/curve.bvh";
  const std::string page = dir + "/page.html";
  const std::string stderr_path = dir + "/stderr.txt";
  const auto r =
      RunCommand(Client("stylize --json " + SampleClip() + " --curve 0:calm,3:happy,6:sad -o " +
                        out + " --preview " + page) +
                 " 2>" + stderr_path);
  const std::string errors = testing::ReadWholeFile(stderr_path);
  if (errors.find("built without the preview page") != std::string::npos) {
    // Said before anything was sent: no edit, no page.
    EXPECT_EQ(r.exit_code, 1) << errors;
    EXPECT_FALSE(testing::FileExists(out));
    GTEST_SKIP() << "circumplex has no preview page: " << errors;
  }
  ASSERT_EQ(r.exit_code, 0) << r.out << errors;
  const auto summary = nlohmann::json::parse(r.out);
  const std::string html = testing::ReadWholeFile(page);
  testing::ExpectSelfContainedPage(html);
  EXPECT_NE(html.find("\"generator\":\"circumplex "), std::string::npos);
  EXPECT_NE(html.find("\"server\":\"" + server_->address() + "\""), std::string::npos);
  EXPECT_NE(html.find("\"file\":\"" + out + "\""), std::string::npos);
  EXPECT_NE(html.find("\"asked_curve\":[["), std::string::npos);

  const std::string chromium = testing::FindChromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium not installed (scripts/setup-deps installs it)";
  const std::string png = testing::BinaryDir() + "/tests/cli_preview_t1.png";
  const testing::PageView view = testing::OpenPreviewPage(chromium, page, "t=1&paused", png, dir);
  // The input's timeline as the server analyses it (the call --preview
  // makes), the output's as the summary gives it.
  const auto analyzed = testing::RunStdout(Client("analyze --json " + SampleClip()));
  ASSERT_EQ(analyzed.exit_code, 0) << analyzed.out;
  const std::array<testing::ClipTruth, 2> clips = {
      testing::ClipTruth{"input", testing::BvhDuration(SampleClip()),
                         JsonTimeline(nlohmann::json::parse(analyzed.out)["timeline"])},
      testing::ClipTruth{"output", testing::BvhDuration(out),
                         JsonTimeline(summary["achieved_timeline"])}};
  testing::ExpectBothClipsPlaying(view, 1.0, clips, png);
  const auto curve = testing::Attributes(view.dom, "asked-curve");
  EXPECT_EQ(testing::Number(curve, "data-keys"), summary["asked_curve"].size());
}

// Refused as usage errors, before any clip is read or the server called.
TEST(CliStylizePreviewUsage, NeedsOneClipAndAFile) {
  const std::string nowhere = " --server 127.0.0.1:" + std::to_string(testing::UnusedPort());
  const std::string dir = ::testing::TempDir();
  const auto to_stdout = RunCommand(ClientTool() + " stylize " + SampleClip() + " --to happy -o " +
                                    dir + "/never.bvh --preview -" + nowhere);
  EXPECT_EQ(to_stdout.exit_code, 2) << to_stdout.out;
  EXPECT_NE(to_stdout.out.find("--preview"), std::string::npos) << to_stdout.out;
  const auto batch =
      RunCommand(ClientTool() + " stylize " + SampleClip() + " " + SampleClip() +
                 " --to happy --out-dir " + dir + " --preview " + dir + "/never.html" + nowhere);
  EXPECT_EQ(batch.exit_code, 2) << batch.out;
  EXPECT_NE(batch.out.find("shows one clip, not a batch"), std::string::npos) << batch.out;
}

}  // namespace
}  // namespace circumplex
