// `circumplex-offline stylize [--model BUNDLE] IN.bvh (--to WORD | --valence V
// --arousal A) [--strength S] -o OUT.bvh [--json]`: edits a clip towards a
// target emotion (engine/synthesis/stylize.h) and writes it with the input's
// hierarchy, names, channel order and frame rate. Prints the input's point,
// the target, the point the output analyses to, the duration change and the
// seconds each stage took. Without --model the bundle defaults as
// model_flags.h's ResolveBundle says; the one used is named (stderr for
// text, "bundle" in JSON).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "client/common/coefficient_range_flags.h"
#include "client/offline/commands.h"
#include "client/offline/model_flags.h"
#include "engine/model/bundle.h"
#include "engine/model/emotion_space.h"
#include "engine/motion/bvh.h"
#include "engine/synthesis/stylize.h"

namespace circumplex::offline {
namespace {

struct StylizeArgs {
  std::string model;
  std::string input;
  std::string output;
  std::string word;
  std::optional<double> valence, arousal;
  std::string map_file;
  bool json = false;
  StylizeOptions options;
  client::CoefficientRangeFlags ranges;
};

// The --*-range flags given, into the options (checked with the rest in
// StylizeOptions::Validate, which names the flag through StylizeFlag).
void ApplyRanges(const client::CoefficientRangeFlags& ranges, StylizeOptions* o) {
  auto apply = [](const std::vector<double>& range, Interval<double>* out) {
    if (range.size() == 2) *out = {range[0], range[1]};
  };
  apply(ranges.pelvis, &o->pelvis_range);
  apply(ranges.torso, &o->torso_range);
  apply(ranges.hand, &o->hand_range);
  apply(ranges.tempo, &o->tempo_range);
}

// The flag that sets a StylizeOptions field, for Validate's messages
// ("--tempo-range MIN must be in [0.25, 1], got 0.2").
std::string StylizeFlag(std::string_view field) {
  static const std::map<std::string_view, std::string_view> kFlags = {
      {"target", "the target (--to or --valence/--arousal)"},
      {"strength", "--strength"},
      {"keyframe_stride", "--keyframe-stride"},
      {"max_passes", "--passes"},
      {"pass_tolerance", "--pass-tolerance"},
      {"max_new_step_deg", "--max-new-step-deg"},
      {"pelvis_range.min", "--pelvis-range MIN"},
      {"pelvis_range.max", "--pelvis-range MAX"},
      {"torso_range.min", "--torso-range MIN"},
      {"torso_range.max", "--torso-range MAX"},
      {"hand_range.min", "--hand-range MIN"},
      {"hand_range.max", "--hand-range MAX"},
      {"tempo_range.min", "--tempo-range MIN"},
      {"tempo_range.max", "--tempo-range MAX"},
  };
  const auto it = kFlags.find(field);
  return it != kFlags.end() ? std::string(it->second) : "StylizeOptions." + std::string(field);
}

Result<AffectPoint> Target(const StylizeArgs& args) {
  const bool by_word = !args.word.empty();
  const bool by_point = args.valence.has_value() || args.arousal.has_value();
  if (by_word == by_point) {
    return InvalidArgumentError(
        "give the target either as --to WORD or as --valence V --arousal A");
  }
  if (by_word) {
    const EmotionWord* word = FindWord(args.word);
    if (word == nullptr) {
      std::string known;
      for (const EmotionWord& w : EmotionWords())
        known += std::string(known.empty() ? "" : ", ") + w.name;
      return InvalidArgumentError("unknown emotion word '" + args.word + "'; known: " + known);
    }
    return WordPoint(*word);
  }
  if (!args.valence || !args.arousal) {
    return InvalidArgumentError("--valence and --arousal go together");
  }
  return AffectPoint{*args.valence, *args.arousal};
}

nlohmann::ordered_json PointJson(const AffectPoint& p) {
  nlohmann::ordered_json j;
  j["valence"] = p.valence;
  j["arousal"] = p.arousal;
  j["quadrant"] = static_cast<int>(QuadrantOf(p));
  j["nearest_word"] = DescribeAffect(p);
  return j;
}

Status RunStylize(StylizeArgs& args) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(args.options.target, Target(args));
  ApplyRanges(args.ranges, &args.options);
  CIRCUMPLEX_RETURN_IF_ERROR(args.options.Validate(StylizeFlag));
  CIRCUMPLEX_ASSIGN_OR_RETURN(const BundleChoice bundle, ResolveBundle(args.model));
  CIRCUMPLEX_ASSIGN_OR_RETURN(const std::shared_ptr<const Model> model, LoadBundle(bundle.path));
  if (!args.json) AnnounceBundle(bundle);
  CIRCUMPLEX_ASSIGN_OR_RETURN(const RawBvh raw, ReadBvhFile(args.input));
  CIRCUMPLEX_ASSIGN_OR_RETURN(Clip clip, BuildClip(raw));
  CIRCUMPLEX_ASSIGN_OR_RETURN(HumanoidOverrides overrides, LoadOverridesFile(args.map_file));
  clip.set_humanoid_overrides(std::move(overrides));
  Result<StylizeResult> result = Stylize(*model, clip, args.options);
  if (!result.ok()) return result.status().WithContext(args.input);
  const StylizeResult& r = *result;
  // The input's file is the Euler hint, so unedited joints keep their exact
  // values and edited ones stay on the input's branch.
  CIRCUMPLEX_RETURN_IF_ERROR(WriteBvhFile(args.output, ClipToRawBvh(r.clip, &raw)));

  const StylizeTimings& t = r.timings;
  const StylizeDiagnostics& d = r.diagnostics;
  if (args.json) {
    nlohmann::ordered_json j;
    j["bundle"] = bundle.path;
    j["input_file"] = args.input;
    j["output_file"] = args.output;
    j["input"] = PointJson(r.input);
    j["target"] = PointJson(r.target);
    j["achieved"] = PointJson(r.achieved);
    j["distance_before"] = Distance(r.input, r.target);
    j["distance_after"] = Distance(r.achieved, r.target);
    j["input_duration_s"] = r.input_duration_s;
    j["output_duration_s"] = r.output_duration_s;
    j["tempo"] = d.tempo;
    j["frame_rate_hz"] = r.clip.frame_rate_hz();
    j["frames"] = r.clip.num_frames();
    j["keyframes"] = d.keyframes;
    j["edited_keyframes"] = d.edited_keyframes;
    j["passes"] = d.passes;
    j["pass_tempos"] = d.pass_tempos;
    j["rejected_passes"] = d.rejected_passes;
    j["guided_passes"] = d.guided_passes;
    j["cue_rejected_passes"] = d.cue_rejected_passes;
    if (!d.reversed_cue.empty()) j["reversed_cue"] = d.reversed_cue;
    j["seconds"] = {
        {"analysis", t.analysis_s},           {"rules", t.rules_s},           {"ik", t.ik_s},
        {"interpolation", t.interpolation_s}, {"validation", t.validation_s}, {"total", t.total_s}};
    std::cout << j.dump(2) << "\n";
    return Status::Ok();
  }
  auto point = [](const AffectPoint& p) {
    char buf[96];
    std::snprintf(buf, sizeof(buf), "valence %+.3f, arousal %+.3f (%s)", p.valence, p.arousal,
                  DescribeAffect(p));
    return std::string(buf);
  };
  std::printf("input      %s\n", args.input.c_str());
  std::printf("  point    %s\n", point(r.input).c_str());
  std::printf("target     %s\n", point(r.target).c_str());
  std::printf("achieved   %s\n", point(r.achieved).c_str());
  std::printf("distance   %.3f -> %.3f to the target\n", Distance(r.input, r.target),
              Distance(r.achieved, r.target));
  std::printf("duration   %.3f s -> %.3f s (tempo x%.3f), %d frames at %.3f Hz\n",
              r.input_duration_s, r.output_duration_s, d.tempo, r.clip.num_frames(),
              r.clip.frame_rate_hz());
  std::printf(
      "edit       %d of %d keyframes, %d pass(es) (%d exemplar-guided), %d rejected "
      "as unnatural\n",
      d.edited_keyframes, d.keyframes, d.passes, d.guided_passes, d.rejected_passes);
  if (d.cue_rejected_passes > 0 || !d.reversed_cue.empty()) {
    std::printf("cues       %d pass(es) rejected for moving a cue the wrong way%s%s\n",
                d.cue_rejected_passes,
                d.reversed_cue.empty() ? "" : "; returned pass: ", d.reversed_cue.c_str());
  }
  std::printf(
      "seconds    analysis %.3f  rules %.3f  ik %.3f  interpolation %.3f  validation "
      "%.3f  total %.3f\n",
      t.analysis_s, t.rules_s, t.ik_s, t.interpolation_s, t.validation_s, t.total_s);
  std::printf("output     %s\n", args.output.c_str());
  return Status::Ok();
}

}  // namespace

void AddStylizeCommand(CLI::App& app) {
  auto args = std::make_shared<StylizeArgs>();
  CLI::App* cmd = app.add_subcommand("stylize", "Edit a clip towards a target emotion");
  cmd->add_option("--model", args->model, ModelFlagHelp());
  cmd->add_option("input", args->input, "BVH file to edit")->required();
  cmd->add_option("-o,--output", args->output, "BVH file to write")->required();
  cmd->add_option("--to", args->word, "Target emotion word (e.g. happy, sad, angry, tired)");
  cmd->add_option("--valence", args->valence, "Target valence, with --arousal (unit disk)");
  cmd->add_option("--arousal", args->arousal, "Target arousal, with --valence");
  cmd->add_option("--strength", args->options.strength,
                  "s in f* = f + s (RCMF(e*) - RCMF(e)), in [" +
                      MessageNumber(kStrengthLimits.min) + ", " +
                      MessageNumber(kStrengthLimits.max) + "]")
      ->capture_default_str();
  cmd->add_option("--keyframe-stride", args->options.keyframe_stride,
                  "30 Hz frames between keyframes")
      ->capture_default_str();
  cmd->add_option("--passes", args->options.max_passes,
                  "Passes at most: repeat the edit from the output until it analyses within "
                  "--pass-tolerance of the target")
      ->capture_default_str();
  cmd->add_option("--pass-tolerance", args->options.pass_tolerance,
                  "Distance to the target that ends the passes")
      ->capture_default_str();
  cmd->add_option("--max-new-step-deg", args->options.max_new_step_deg,
                  "A further pass adding a joint rotation step above this (degrees) is "
                  "discarded and ends the passes")
      ->capture_default_str();
  cmd->add_flag(
      "--keep-tempo", [args](int64_t) { args->options.edit_tempo = false; },
      "Do not change the tempo (keep the duration)");
  cmd->add_flag(
      "--no-guidance", [args](int64_t) { args->options.exemplar_guidance = false; },
      "When the passes miss, do not rerun them aimed at a training exemplar (the "
      "paper's edit alone)");
  cmd->add_flag(
      "--no-cue-guard", [args](int64_t) { args->options.cue_guard = false; },
      "Let the analyser alone steer: no tempo or speed direction from the requested "
      "arousal, no pass rejected for moving a cue the wrong way");
  client::AddCoefficientRangeFlags(cmd, &args->ranges);
  cmd->add_option("--map", args->map_file, "Humanoid map overrides: lines 'left_hand = JointName'");
  cmd->add_flag("--json", args->json, "Print JSON instead of text");
  cmd->callback([args]() {
    const Status status = RunStylize(*args);
    if (!status.ok()) ReportError(status);
  });
}

}  // namespace circumplex::offline
