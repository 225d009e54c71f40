// `circumplex stylize` against a real circumplex-server (port 0, loopback):
// the clip goes up in many frame batches, the edited clip comes back in
// batches, and the file written equals what the offline engine makes of the
// same clip.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "client/plot/svg_plot.h"
#include "engine/model/bundle.h"
#include "engine/model/emotion_space.h"
#include "engine/motion/bvh.h"
#include "engine/synthesis/stylize.h"
#include "tests/client/offline_test_util.h"
#include "tests/client/server_process.h"
#include "tests/support/run_command.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::ClientTool;
using testing::RunCommand;
using testing::SampleClip;

class CliStylize : public testing::SharedServerTest<CliStylize> {
 public:
  static std::vector<std::string> ServerFlags() { return {"--workers", "2"}; }
};

struct Offline {
  StylizeResult result;
  std::string bvh_text;  // as the client writes the output
};

Offline OfflineStylize(const std::string& path, const AffectPoint& target,
                       StylizeOptions options = {}) {
  const auto model = LoadBundle(testing::TestBundlePath());
  EXPECT_TRUE(model.ok()) << model.status().ToString();
  const auto raw = ReadBvhFile(path);
  EXPECT_TRUE(raw.ok()) << raw.status().ToString();
  const auto clip = BuildClip(*raw);
  EXPECT_TRUE(clip.ok());
  options.target = target;
  auto result = Stylize(**model, *clip, options);
  EXPECT_TRUE(result.ok()) << result.status().ToString();
  std::string text = FormatBvh(ClipToRawBvh(result->clip, &*raw));
  return {std::move(result).value(), std::move(text)};
}

TEST_F(CliStylize, Validity_EachFailureIsOneLineWithItsReason) {
  const std::string out = ::testing::TempDir() + "/never.bvh";
  const auto no_target = RunCommand(Client("stylize " + SampleClip() + " -o " + out));
  EXPECT_EQ(no_target.exit_code, 1);
  EXPECT_EQ(no_target.out, "error: give the target as --to WORD or as --valence V --arousal A\n");
  const auto both = RunCommand(
      Client("stylize " + SampleClip() + " --to happy --valence 0.5 --arousal 0 -o " + out));
  EXPECT_EQ(both.exit_code, 1);
  EXPECT_EQ(testing::CountNewlines(both.out), 1) << both.out;
  const auto half = RunCommand(Client("stylize " + SampleClip() + " --valence 0.5 -o " + out));
  EXPECT_EQ(half.exit_code, 1);
  EXPECT_NE(half.out.find("--valence and --arousal go together"), std::string::npos) << half.out;

  const auto word = RunCommand(Client("stylize " + SampleClip() + " --to jolly -o " + out));
  EXPECT_EQ(word.exit_code, 1);
  EXPECT_EQ(testing::CountNewlines(word.out), 1) << word.out;
  EXPECT_NE(word.out.find("error: the server refused Stylize: INVALID_ARGUMENT: "),
            std::string::npos)
      << word.out;
  EXPECT_NE(word.out.find("jolly"), std::string::npos) << word.out;
  const auto far =
      RunCommand(Client("stylize " + SampleClip() + " --valence 0.9 --arousal 0.9 -o " + out));
  EXPECT_EQ(far.exit_code, 1);
  EXPECT_NE(far.out.find("INVALID_ARGUMENT"), std::string::npos) << far.out;
  const auto strength =
      RunCommand(Client("stylize " + SampleClip() + " --to happy --strength 3 -o " + out));
  EXPECT_EQ(strength.exit_code, 1);
  EXPECT_NE(strength.out.find("strength"), std::string::npos) << strength.out;
  EXPECT_FALSE(testing::FileExists(out));

  const auto down = RunCommand(ClientTool() + " stylize " + SampleClip() + " --to happy -o " + out +
                               " --server 127.0.0.1:" + std::to_string(testing::UnusedPort()));
  EXPECT_EQ(down.exit_code, 75) << down.out;
  EXPECT_NE(down.out.find("error: cannot reach the circumplex server"), std::string::npos)
      << down.out;

  const auto usage = RunCommand(Client("stylize " + SampleClip() + " --to happy"));
  EXPECT_EQ(usage.exit_code, 2) << usage.out;  // -o is required
}

// --passes and --keep-tempo reach the engine: the reply is the offline
// engine's with one pass and the tempo kept, frame count and all.
TEST_F(CliStylize, OnePassKeepingTheTempoEqualsTheOfflineEngine) {
  StylizeOptions options;
  options.max_passes = 1;
  options.edit_tempo = false;
  const Offline offline = OfflineStylize(SampleClip(), WordPoint(*FindWord("sad")), options);
  const std::string out = ::testing::TempDir() + "/cli_sad_one_pass.bvh";
  std::remove(out.c_str());
  const auto r = RunCommand(
      Client("stylize --json --passes 1 --keep-tempo " + SampleClip() + " --to sad -o " + out));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["passes"], 1);
  EXPECT_DOUBLE_EQ(j["tempo"].get<double>(), 1.0);
  // The explanation: rule spreads and the features most asked for, named.
  EXPECT_LE(j["pelvis"]["min"].get<double>(), j["pelvis"]["max"].get<double>());
  EXPECT_DOUBLE_EQ(j["left_hand"]["mean"].get<double>(), offline.result.diagnostics.left_hand.mean);
  ASSERT_FALSE(j["feature_changes"].empty()) << j.dump(2);
  EXPECT_FALSE(j["feature_changes"][0]["feature"].get<std::string>().empty());
  // Each change's push, as the engine measured it, and its word.
  const std::vector<FeatureChange>& changes = offline.result.diagnostics.feature_changes;
  ASSERT_EQ(j["feature_changes"].size(), changes.size());
  for (size_t i = 0; i < changes.size(); ++i) {
    const auto& f = j["feature_changes"][i];
    EXPECT_DOUBLE_EQ(f["push"]["valence"].get<double>(), changes[i].push.valence) << f.dump();
    EXPECT_DOUBLE_EQ(f["push"]["arousal"].get<double>(), changes[i].push.arousal) << f.dump();
    EXPECT_EQ(f["push_word"], changes[i].push_word) << f.dump();
  }
  // What the analysis saw: the read features' changes, in the engine's order.
  const std::vector<FeatureChange>& read = offline.result.diagnostics.read_feature_changes;
  ASSERT_FALSE(read.empty());
  ASSERT_EQ(j["read_feature_changes"].size(), read.size()) << j.dump(2);
  for (size_t i = 0; i < read.size(); ++i) {
    const auto& f = j["read_feature_changes"][i];
    EXPECT_DOUBLE_EQ(f["achieved"].get<double>(), read[i].achieved) << f.dump();
    EXPECT_DOUBLE_EQ(f["push"]["arousal"].get<double>(), read[i].push.arousal) << f.dump();
    EXPECT_EQ(f["push_word"], read[i].push_word) << f.dump();
  }
  EXPECT_DOUBLE_EQ(j["achieved"]["valence"].get<double>(), offline.result.achieved.valence);
  EXPECT_DOUBLE_EQ(j["achieved"]["arousal"].get<double>(), offline.result.achieved.arousal);
  EXPECT_TRUE(testing::ReadFileOrDie(out) == offline.bvh_text)
      << "output BVH differs from the offline engine's";
  const auto pass_flag =
      RunCommand(Client("stylize " + SampleClip() + " --to sad --passes 11 -o " + out + ".x"));
  EXPECT_EQ(pass_flag.exit_code, 1);
  EXPECT_NE(pass_flag.out.find("header.max_passes must be in [1, 10], got 11"), std::string::npos)
      << pass_flag.out;
}

// A partial edit (issue 12): both CLIs write the same file, which is the
// input bit for bit outside the time range and on the joints outside the
// body parts; bad regions are refused naming the flag or the field.
TEST_F(CliStylize, APartialEditKeepsTheInputOutsideItsRegionOnBothClis) {
  const std::string online = ::testing::TempDir() + "/cli_partial_online.bvh";
  const std::string offline = ::testing::TempDir() + "/cli_partial_offline.bvh";
  const std::string region = " --to sad --range 2 5 --blend 0.5 0.5 --parts arms,head";
  const auto r = RunCommand(Client("stylize " + SampleClip() + region + " -o " + online));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto o = RunCommand(testing::OfflineTool() + " stylize " + SampleClip() + region +
                            " --model " + testing::TestBundlePath() + " -o " + offline);
  ASSERT_EQ(o.exit_code, 0) << o.out;
  EXPECT_TRUE(testing::ReadFileOrDie(online) == testing::ReadFileOrDie(offline))
      << "the server's partial edit differs from the offline engine's";
  // The tempo the edit may not change is reported as held, not as a 1.00
  // the edit chose.
  const std::string held = std::string("held: ") + TempoHoldText(TempoHold::kByRegion);
  EXPECT_NE(r.out.find(held), std::string::npos) << r.out;
  EXPECT_NE(o.out.find(held), std::string::npos) << o.out;

  const auto in = ReadBvhFile(SampleClip());
  const auto got = ReadBvhFile(online);
  ASSERT_TRUE(in.ok() && got.ok());
  ASSERT_EQ(got->num_frames, in->num_frames) << "a partial edit keeps the timing";
  const Skeleton& s = in->skeleton;
  const size_t row = static_cast<size_t>(s.num_channels());
  // The arm and head joints' channels (CMU names), as [first, last) spans.
  std::vector<bool> edited_channel(row, false);
  size_t c = 0;
  for (int j = 0; j < s.num_joints(); ++j) {
    const std::string& name = s.name(j);
    const bool arm_or_head =
        name.find("Shoulder") != std::string::npos || name.find("Elbow") != std::string::npos ||
        name.find("Wrist") != std::string::npos || name.find("hand") != std::string::npos ||
        name.find("Finger") != std::string::npos || name.find("Thumb") != std::string::npos ||
        name == "Neck" || name == "Head";
    for (size_t k = 0; k < s.joint(j).channels.size(); ++k) edited_channel[c++] = arm_or_head;
  }
  int changed = 0;
  for (int f = 0; f < in->num_frames; ++f) {
    const double t = f * in->frame_time_s;
    for (size_t k = 0; k < row; ++k) {
      const double a = in->values[f * row + k], b = got->values[f * row + k];
      if (t < 2.0 - 1e-9 || t > 5.0 + 1e-9 || !edited_channel[k]) {
        ASSERT_EQ(a, b) << "frame " << f << " channel " << k;
      } else {
        changed += a != b;
      }
    }
  }
  EXPECT_GT(changed, 1000);

  const auto part =
      RunCommand(Client("stylize " + SampleClip() + " --to sad --parts tail -o " + online + ".x"));
  EXPECT_EQ(part.exit_code, 1);
  EXPECT_NE(part.out.find("--parts: 'tail' is not a body part"), std::string::npos) << part.out;
  const auto backwards =
      RunCommand(Client("stylize " + SampleClip() + " --to sad --range 3 2 -o " + online + ".x"));
  EXPECT_EQ(backwards.exit_code, 1);
  EXPECT_NE(backwards.out.find("header.region.end_s must be after start_s"), std::string::npos)
      << backwards.out;
  const auto offline_backwards = RunCommand(testing::OfflineTool() + " stylize " + SampleClip() +
                                            " --to sad --range 3 2 --model " +
                                            testing::TestBundlePath() + " -o " + offline + ".x");
  EXPECT_EQ(offline_backwards.exit_code, 1);
  EXPECT_NE(offline_backwards.out.find("--range END must be after start_s"), std::string::npos)
      << offline_backwards.out;
}

// An emotion curve (issue 12): the same edit on both CLIs, inline or from a
// CSV file; the summary has the keys in output time and the achieved
// timeline; a bad file line is named.
TEST_F(CliStylize, AnEmotionCurveReachesTheEngineFromBothClis) {
  const std::string dir = ::testing::TempDir();
  const std::string csv = dir + "/cli_curve.csv";
  std::ofstream(csv) << "time_s,emotion\n# from calm to angry to sad\n0,neutral\n2.5,angry\n"
                        "6,-0.6,-0.5\n";
  const auto online = RunCommand(Client("stylize --json " + SampleClip() + " --curve-file " + csv +
                                        " -o " + dir + "/cli_curve_online.bvh"));
  ASSERT_EQ(online.exit_code, 0) << online.out;
  const auto offline =
      RunCommand(testing::OfflineTool() + " stylize " + SampleClip() +
                 " --curve 0:neutral,2.5:angry,6:-0.6:-0.5 --model " + testing::TestBundlePath() +
                 " -o " + dir + "/cli_curve_offline.bvh");
  ASSERT_EQ(offline.exit_code, 0) << offline.out;
  EXPECT_TRUE(testing::ReadFileOrDie(dir + "/cli_curve_online.bvh") ==
              testing::ReadFileOrDie(dir + "/cli_curve_offline.bvh"))
      << "the server's curve edit differs from the offline engine's";
  const auto j = nlohmann::json::parse(online.out);
  const double tempo = j["tempo"].get<double>();
  ASSERT_EQ(j["asked_curve"].size(), 3u) << j.dump(2);
  EXPECT_DOUBLE_EQ(j["asked_curve"][1]["time_s"].get<double>(), 2.5 / tempo);
  EXPECT_DOUBLE_EQ(j["asked_curve"][2]["point"]["valence"].get<double>(), -0.6);
  EXPECT_GT(j["achieved_timeline"].size(), 10u);
  EXPECT_LE(j["achieved_timeline"].back()["time_s"].get<double>(),
            j["output_duration_s"].get<double>());

  std::ofstream(csv) << "0,neutral\n2.5;angry\n";
  const auto bad_line = RunCommand(
      Client("stylize " + SampleClip() + " --curve-file " + csv + " -o " + dir + "/never.bvh"));
  EXPECT_EQ(bad_line.exit_code, 1);
  EXPECT_NE(bad_line.out.find(csv + ":2: "), std::string::npos) << bad_line.out;
  const auto both = RunCommand(
      Client("stylize " + SampleClip() + " --to sad --curve 0:sad -o " + dir + "/never.bvh"));
  EXPECT_EQ(both.exit_code, 1);
  EXPECT_NE(both.out.find("not several"), std::string::npos) << both.out;
  const auto backwards = RunCommand(
      Client("stylize " + SampleClip() + " --curve 2:sad,1:angry -o " + dir + "/never.bvh"));
  EXPECT_EQ(backwards.exit_code, 1);
  EXPECT_NE(backwards.out.find("header.target_curve.keys[1].time_s must be after"),
            std::string::npos)
      << backwards.out;
}

// The plot of a curve edit (issue 12): the asked curve, a dashed path
// through its keys where the summary puts them, each labelled with its
// output time, beside the achieved timeline, which is the summary's too.
TEST_F(CliStylize, ACurvePlotDrawsTheAskedCurveBesideTheAchievedTimeline) {
  const std::string dir = ::testing::TempDir();
  const std::string svg = dir + "/cli_curve_plot.svg";
  std::remove(svg.c_str());
  const auto r = testing::RunStdout(Client("stylize --json " + SampleClip() +
                                           " --curve 0:neutral,2.5:angry,6:-0.6:-0.5 -o " + dir +
                                           "/cli_curve_plot.bvh --plot " + svg));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["asked_curve"].size(), 3u) << j.dump(2);
  const std::string picture = testing::ReadFileOrDie(svg);
  const plot::PlotGeometry g;
  // "x,y" of a polyline as the plot writes them (a tenth of a pixel).
  const auto canvas = [&g](const nlohmann::json& point) {
    const plot::CanvasPoint c =
        plot::ToCanvas(g, {point["valence"].get<double>(), point["arousal"].get<double>()});
    char text[64];
    std::snprintf(text, sizeof(text), "%.1f,%.1f", c.x_px, c.y_px);
    return std::string(text);
  };
  std::string asked;
  for (const auto& key : j["asked_curve"])
    asked += (asked.empty() ? "" : " ") + canvas(key["point"]);
  EXPECT_NE(picture.find("class=\"asked-curve\" points=\"" + asked + "\""), std::string::npos)
      << asked;
  size_t keys = 0;
  for (size_t at = picture.find("class=\"asked-key\""); at != std::string::npos;
       at = picture.find("class=\"asked-key\"", at + 1)) {
    ++keys;
  }
  EXPECT_EQ(keys, 3u);
  EXPECT_NE(picture.find(">0s</text>"), std::string::npos);
  // The second key at 2.5 input seconds: output seconds to a tenth, "2s"
  // rather than "2.0s".
  char tenths[32];
  std::snprintf(tenths, sizeof(tenths), "%.1f", 2.5 / j["tempo"].get<double>());
  std::string second = tenths;
  if (second.size() > 2 && second.substr(second.size() - 2) == ".0")
    second.resize(second.size() - 2);
  EXPECT_NE(picture.find(">" + second + "s</text>"), std::string::npos) << second;
  EXPECT_NE(picture.find(">curve mean</text>"), std::string::npos);
  std::string achieved;
  for (const auto& w : j["achieved_timeline"]) {
    achieved += (achieved.empty() ? "" : " ") + canvas(w["point"]);
  }
  EXPECT_NE(picture.find("class=\"achieved-timeline\" points=\"" + achieved + "\""),
            std::string::npos);
}

TEST_F(CliStylize, CoefficientRangesReachTheEngineAndBadOnesAreNamed) {
  StylizeOptions options;
  options.max_passes = 1;
  options.tempo_range.min = 0.9;
  options.tempo_range.max = 1.1;
  options.hand_range.min = 0.8;
  options.hand_range.max = 1.2;
  options.pelvis_range.max = 1.2;
  const Offline offline = OfflineStylize(SampleClip(), WordPoint(*FindWord("tired")), options);
  const std::string out = ::testing::TempDir() + "/cli_tired_ranges.bvh";
  std::remove(out.c_str());
  const auto r =
      RunCommand(Client("stylize --json --passes 1 --tempo-range 0.9 1.1 "
                        "--hand-range 0.8 1.2 --pelvis-range 0.7 1.2 " +
                        SampleClip() + " --to tired -o " + out));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["tempo"].get<double>(), offline.result.diagnostics.tempo);
  EXPECT_GE(j["tempo"].get<double>(), 0.9);
  EXPECT_LE(j["tempo"].get<double>(), 1.1);
  EXPECT_DOUBLE_EQ(j["achieved"]["valence"].get<double>(), offline.result.achieved.valence);
  EXPECT_DOUBLE_EQ(j["achieved"]["arousal"].get<double>(), offline.result.achieved.arousal);
  EXPECT_TRUE(testing::ReadFileOrDie(out) == offline.bvh_text)
      << "output BVH differs from the offline engine's";
  const auto bad = RunCommand(
      Client("stylize " + SampleClip() + " --to tired --tempo-range 0.1 1.1 -o " + out + ".x"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.out.find("header.tempo_range.min must be in [0.25, 1], got 0.1"), std::string::npos)
      << bad.out;
  const auto one_number = RunCommand(
      Client("stylize " + SampleClip() + " --to tired -o " + out + ".x --tempo-range 0.9"));
  EXPECT_EQ(one_number.exit_code, 2) << one_number.out;
}

TEST_F(CliStylize, SampleClipInManyBatchesEqualsTheOfflineEngine) {
  const Offline offline = OfflineStylize(SampleClip(), WordPoint(*FindWord("happy")));
  const std::string out = ::testing::TempDir() + "/cli_happy.bvh";
  const std::string svg = ::testing::TempDir() + "/cli_happy.svg";
  std::remove(out.c_str());
  // 994 frames up in batches of 50 (20 messages); the reply comes back in
  // batches of the server's choosing.
  const auto r = RunCommand(Client("stylize --json --frames-per-batch 50 " + SampleClip() +
                                   " --to happy -o " + out + " --plot " + svg));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  // Not a terminal: no progress bar in the output.
  EXPECT_EQ(r.out.find('\r'), std::string::npos);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["clip_id"], "131_01.bvh");
  EXPECT_EQ(j["target_word"], "happy");
  EXPECT_DOUBLE_EQ(j["input"]["valence"].get<double>(), offline.result.input.valence);
  EXPECT_DOUBLE_EQ(j["input"]["arousal"].get<double>(), offline.result.input.arousal);
  EXPECT_DOUBLE_EQ(j["target"]["valence"].get<double>(), offline.result.target.valence);
  EXPECT_DOUBLE_EQ(j["achieved"]["valence"].get<double>(), offline.result.achieved.valence);
  EXPECT_DOUBLE_EQ(j["achieved"]["arousal"].get<double>(), offline.result.achieved.arousal);
  EXPECT_DOUBLE_EQ(j["output_duration_s"].get<double>(), offline.result.output_duration_s);

  // The file written is the engine's output, byte for byte, in the input's
  // skeleton and channel layout.
  const std::string written = testing::ReadFileOrDie(out);
  EXPECT_EQ(written.size(), offline.bvh_text.size());
  EXPECT_TRUE(written == offline.bvh_text) << "output BVH differs from the offline engine's";
  const auto back = ReadBvhFile(out);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  const auto input = ReadBvhFile(SampleClip());
  ASSERT_TRUE(input.ok());
  ASSERT_EQ(back->skeleton.num_joints(), input->skeleton.num_joints());
  for (int joint = 0; joint < input->skeleton.num_joints(); ++joint) {
    EXPECT_EQ(back->skeleton.name(joint), input->skeleton.name(joint));
    EXPECT_EQ(back->skeleton.joint(joint).channels, input->skeleton.joint(joint).channels);
  }
  EXPECT_DOUBLE_EQ(back->frame_time_s, input->frame_time_s);
  EXPECT_EQ(back->num_frames, offline.result.clip.num_frames());

  // The plot shows the three points and the arrow from input to achieved
  // (when the edit moved the clip by more than the markers' size).
  const std::string picture = testing::ReadFileOrDie(svg);
  const plot::PlotGeometry g;
  for (const auto& [cls, p] :
       {std::pair{"clip", offline.result.input}, std::pair{"achieved", offline.result.achieved}}) {
    const plot::CanvasPoint at = plot::ToCanvas(g, p);
    char marker[160];
    std::snprintf(marker, sizeof(marker), "class=\"%s\" cx=\"%.2f\" cy=\"%.2f\"", cls, at.x_px,
                  at.y_px);
    EXPECT_NE(picture.find(marker), std::string::npos) << marker;
  }
  EXPECT_NE(picture.find("class=\"target\""), std::string::npos);
  EXPECT_NE(picture.find("class=\"arrow-target\""), std::string::npos);
  const plot::CanvasPoint from = plot::ToCanvas(g, offline.result.input);
  const plot::CanvasPoint to = plot::ToCanvas(g, offline.result.achieved);
  if (std::hypot(to.x_px - from.x_px, to.y_px - from.y_px) > 20) {
    EXPECT_NE(picture.find("class=\"arrow-achieved\""), std::string::npos);
  }
  EXPECT_NE(picture.find("class=\"timeline\""), std::string::npos);
  EXPECT_NE(picture.find("class=\"achieved-timeline\""), std::string::npos);
}

// The edited clip is written before the plot: a plot that cannot be
// written fails the command but keeps the result.
TEST_F(CliStylize, AFailingPlotKeepsTheEditedClip) {
  const std::string out = ::testing::TempDir() + "/cli_plot_fails.bvh";
  std::remove(out.c_str());
  const auto r = RunCommand(Client("stylize " + SampleClip() + " --to sad -o " + out +
                                   " --plot /nonexistent-dir/plot.svg"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find(out + " was written; only the plot failed"), std::string::npos) << r.out;
  auto written = ReadBvhFile(out);
  ASSERT_TRUE(written.ok()) << written.status().ToString();
  EXPECT_GT(written->num_frames, 1);
}

TEST_F(CliStylize, TextOutputSaysBeforeTargetAchieved) {
  const AffectPoint target{-0.5, -0.5};
  const Offline offline = OfflineStylize(SampleClip(), target);
  const std::string out = ::testing::TempDir() + "/cli_point.bvh";
  const auto r =
      RunCommand(Client("stylize " + SampleClip() + " --valence -0.5 --arousal -0.5 -o " + out));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  char achieved[128];
  std::snprintf(achieved, sizeof(achieved), "  achieved   valence %+.3f, arousal %+.3f",
                offline.result.achieved.valence, offline.result.achieved.arousal);
  EXPECT_NE(r.out.find("  before     valence"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  target     valence -0.500, arousal -0.500"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(achieved), std::string::npos) << r.out;
  // The explanation's pushes line: the three most asked features, each
  // with the change of (valence, arousal) its achieved change makes.
  const auto model = LoadBundle(testing::TestBundlePath());
  ASSERT_TRUE(model.ok());
  const std::vector<FeatureChange>& changes = offline.result.diagnostics.feature_changes;
  ASSERT_FALSE(changes.empty());
  std::string pushes = "  pushes     (valence, arousal) towards:";
  for (size_t i = 0; i < changes.size() && i < 3; ++i) {
    char push[96];
    std::snprintf(push, sizeof(push), " (%+.3f, %+.3f) ", changes[i].push.valence,
                  changes[i].push.arousal);
    pushes += std::string(i == 0 ? " " : ", ") + (*model)->feature_names[changes[i].feature] +
              push + changes[i].push_word;
  }
  EXPECT_NE(r.out.find(pushes + "\n"), std::string::npos) << pushes << "\n" << r.out;
  // And the analysis line: the three read features that pushed most.
  const std::vector<FeatureChange>& read = offline.result.diagnostics.read_feature_changes;
  ASSERT_FALSE(read.empty());
  std::string saw = "  analysis   saw:";
  for (size_t i = 0; i < read.size() && i < 3; ++i) {
    char push[96];
    std::snprintf(push, sizeof(push), " %+.3f (%+.3f, %+.3f) ", read[i].achieved,
                  read[i].push.valence, read[i].push.arousal);
    saw += std::string(i == 0 ? " " : ", ") + (*model)->feature_names[read[i].feature] + push +
           read[i].push_word;
  }
  EXPECT_NE(r.out.find(saw + "\n"), std::string::npos) << saw << "\n" << r.out;
  EXPECT_NE(r.out.find("  wrote      " + out + " (" +
                       std::to_string(offline.result.clip.num_frames()) + " frames)"),
            std::string::npos)
      << r.out;
}

TEST_F(CliStylize, ProgressBarOnlyOnATerminal) {
  if (RunCommand("command -v script").exit_code != 0) GTEST_SKIP() << "no script(1) for a pty";
  const std::string out = ::testing::TempDir() + "/cli_tty.bvh";
  // script(1) gives the client a terminal; its output shows what was drawn.
  const auto r = RunCommand(
      "script -qec '" + Client("stylize " + SampleClip() + " --to sad -o " + out) + "' /dev/null");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("\r[#"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("100%"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("131_01.bvh -> sad"), std::string::npos) << r.out;

  const auto quiet = RunCommand(
      "script -qec '" + Client("stylize --no-progress " + SampleClip() + " --to sad -o " + out) +
      "' /dev/null");
  ASSERT_EQ(quiet.exit_code, 0) << quiet.out;
  EXPECT_EQ(quiet.out.find("[#"), std::string::npos) << quiet.out;
}

TEST_F(CliStylize, RealBandaiClipEqualsTheOfflineEngine) {
  CIRCUMPLEX_REQUIRE_DATA();
  const std::string path = testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_walk_happy_001.bvh";
  const Offline offline = OfflineStylize(path, WordPoint(*FindWord("sad")));
  const std::string out = ::testing::TempDir() + "/cli_bandai_sad.bvh";
  const auto r =
      RunCommand(Client("stylize --json --frames-per-batch 10 " + path + " --to sad -o " + out));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["achieved"]["valence"].get<double>(), offline.result.achieved.valence);
  EXPECT_DOUBLE_EQ(j["achieved"]["arousal"].get<double>(), offline.result.achieved.arousal);
  EXPECT_TRUE(testing::ReadFileOrDie(out) == offline.bvh_text);
}

}  // namespace
}  // namespace circumplex
