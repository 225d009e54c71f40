// `circumplex-offline stylize [--model BUNDLE] IN.bvh (--to WORD | --valence V
// --arousal A) [--strength S] -o OUT.bvh [--json]`: edits a clip towards a
// target emotion (engine/synthesis/stylize.h) and writes it with the input's
// hierarchy, names, channel order and frame rate. Prints the input's point,
// the target, the point the output analyses to, the duration change and the
// seconds each stage took (--json: the StylizeSummary `circumplex stylize
// --json` prints, and the offline-only figures). Without --model the bundle
// defaults as model_flags.h's ResolveBundle says; the one used is named
// (stderr for text, "bundle" in JSON).
//
// IN "-" reads the clip from stdin and `-o -` writes the edited clip to
// stdout; stdout then carries the BVH alone (the text report goes to
// stderr), and --json, which would print there too, is refused as a usage
// error rather than mixed into the clip.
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

#include "circumplex/v1/stylizer.pb.h"
#include "client/common/bvh_stdio.h"
#include "client/common/coefficient_range_flags.h"
#include "client/common/curve_flags.h"
#include "client/common/edit_region_flags.h"
#include "client/common/explanation_text.h"
#include "client/common/proto_json.h"
#include "client/offline/commands.h"
#include "client/offline/model_flags.h"
#include "engine/model/bundle.h"
#include "engine/model/emotion_space.h"
#include "engine/motion/bvh.h"
#include "engine/synthesis/stylize.h"
#include "wire/clip_codec.h"

namespace circumplex::offline {
namespace {

namespace pb = ::circumplex::v1;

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
  client::EditRegionFlags region;
  client::CurveFlags curve;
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
      {"region.start_s", "--range START"},
      {"region.end_s", "--range END"},
      {"region.blend_in_s", "--blend IN"},
      {"region.blend_out_s", "--blend OUT"},
      {"region.body_parts", "--parts"},
      {"curve", "the curve"},
  };
  const auto it = kFlags.find(field);
  return it != kFlags.end() ? std::string(it->second) : "StylizeOptions." + std::string(field);
}

// --curve / --curve-file into the engine's curve (words resolved here; the
// times and points are checked by StylizeOptions::Validate).
Result<EmotionCurve> Curve(const StylizeArgs& args) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(const std::vector<client::CurveKeyFlag> keys,
                              client::CurveKeysFromFlags(args.curve));
  EmotionCurve curve;
  for (size_t i = 0; i < keys.size(); ++i) {
    AffectPoint point;
    if (keys[i].point) {
      point = *keys[i].point;
    } else if (!CurveWordPoint(keys[i].word, &point)) {
      return InvalidArgumentError("curve key " + std::to_string(i + 1) +
                                  ": unknown emotion word '" + keys[i].word.substr(0, 64) +
                                  "' (an emotion word or neutral)");
    }
    curve.keys.push_back(CurveKey{keys[i].time_s, point});
  }
  return curve;
}

Result<AffectPoint> Target(const StylizeArgs& args) {
  const bool by_word = !args.word.empty();
  const bool by_point = args.valence.has_value() || args.arousal.has_value();
  if (!args.options.curve.empty()) {
    if (by_word || by_point) {
      return InvalidArgumentError(
          "give the target as --to, --valence/--arousal or a curve, "
          "not several");
    }
    return AffectPoint{};  // Stylize aims at the curve
  }
  if (by_word == by_point) {
    return InvalidArgumentError(
        "give the target either as --to WORD or as --valence V --arousal A");
  }
  if (by_word) {
    const EmotionWord* word = FindWord(args.word);
    if (word == nullptr) {
      return InvalidArgumentError("unknown emotion word '" + args.word +
                                  "'; known: " + EmotionWordNames());
    }
    return WordPoint(*word);
  }
  if (!args.valence || !args.arousal) {
    return InvalidArgumentError("--valence and --arousal go together");
  }
  return AffectPoint{*args.valence, *args.arousal};
}

// --json: the StylizeSummary `circumplex stylize --json` prints, filled by
// the conversion the server uses (wire/clip_codec.h; queue_s 0, there is no
// queue here) and printed the same way, so one script reads both; then what
// only this tool knows: the bundle, the files, the distances to the target,
// the output's frames and rate, and the passes rejected as unnatural.
nlohmann::ordered_json SummaryJson(const StylizeResult& r, const std::string& target_word,
                                   const EmotionCurve& curve, const Model& model,
                                   const std::string& bundle, const std::string& input,
                                   const std::string& output) {
  pb::StylizeSummary message;
  server::SummaryToProto(r, input.substr(input.find_last_of('/') + 1), target_word,
                         /*queue_s=*/0.0, curve, model.feature_names, &message);
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(client::ToJson(message));
  j["bundle"] = bundle;
  j["input_file"] = input;
  j["output_file"] = output;
  j["distance_before"] = Distance(r.input, r.target);
  j["distance_after"] = Distance(r.achieved, r.target);
  j["frame_rate_hz"] = r.clip.frame_rate_hz();
  j["frames"] = r.clip.num_frames();
  j["rejected_passes"] = r.diagnostics.rejected_passes;
  return j;
}

Status RunStylize(StylizeArgs& args) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(args.options.curve, Curve(args));
  CIRCUMPLEX_ASSIGN_OR_RETURN(args.options.target, Target(args));
  ApplyRanges(args.ranges, &args.options);
  CIRCUMPLEX_ASSIGN_OR_RETURN(args.options.region, client::EditRegionFromFlags(args.region));
  CIRCUMPLEX_RETURN_IF_ERROR(args.options.Validate(StylizeFlag));
  CIRCUMPLEX_ASSIGN_OR_RETURN(const BundleChoice bundle, ResolveBundle(args.model));
  CIRCUMPLEX_ASSIGN_OR_RETURN(const std::shared_ptr<const Model> model, LoadBundle(bundle.path));
  if (!args.json) AnnounceBundle(bundle);
  const std::string input = client::InputName(args.input);
  const std::string output = client::OutputName(args.output);
  CIRCUMPLEX_ASSIGN_OR_RETURN(const RawBvh raw, client::ReadBvhInput(args.input));
  Result<Clip> built = BuildClip(raw);
  if (!built.ok()) return built.status().WithContext(input);
  Clip clip = std::move(built).value();
  CIRCUMPLEX_ASSIGN_OR_RETURN(HumanoidOverrides overrides, LoadOverridesFile(args.map_file));
  clip.set_humanoid_overrides(std::move(overrides));
  Result<StylizeResult> result = Stylize(*model, clip, args.options);
  if (!result.ok()) return result.status().WithContext(input);
  const StylizeResult& r = *result;
  // The input's file is the Euler hint, so unedited joints keep their exact
  // values and edited ones stay on the input's branch.
  CIRCUMPLEX_ASSIGN_OR_RETURN(const RawBvh edited, EditedRawBvh(r.clip, raw, args.options.region));
  CIRCUMPLEX_RETURN_IF_ERROR(client::WriteBvhOutput(args.output, edited));

  const StylizeTimings& t = r.timings;
  const StylizeDiagnostics& d = r.diagnostics;
  if (args.json) {
    // The word as the engine spells it (Target found it), as the server
    // echoes it.
    const std::string word = args.word.empty() ? "" : FindWord(args.word)->name;
    std::cout
        << SummaryJson(r, word, args.options.curve, *model, bundle.path, input, output).dump(2)
        << "\n";
    return Status::Ok();
  }
  // stdout, unless it carries the BVH.
  std::FILE* out = client::IsStdio(args.output) ? stderr : stdout;
  auto point = [](const AffectPoint& p) {
    char buf[96];
    std::snprintf(buf, sizeof(buf), "valence %+.3f, arousal %+.3f (%s)", p.valence, p.arousal,
                  DescribeAffect(p));
    return std::string(buf);
  };
  std::fprintf(out, "input      %s\n", input.c_str());
  std::fprintf(out, "  point    %s\n", point(r.input).c_str());
  std::fprintf(out, "target     %s\n", point(r.target).c_str());
  std::fprintf(out, "achieved   %s\n", point(r.achieved).c_str());
  std::fprintf(out, "distance   %.3f -> %.3f to the target\n", Distance(r.input, r.target),
               Distance(r.achieved, r.target));
  std::fprintf(out, "duration   %.3f s -> %.3f s (tempo x%.3f%s%s), %d frames at %.3f Hz\n",
               r.input_duration_s, r.output_duration_s, d.tempo,
               d.tempo_held == TempoHold::kFree ? "" : ", held: ", TempoHoldText(d.tempo_held),
               r.clip.num_frames(), r.clip.frame_rate_hz());
  std::fprintf(out,
               "edit       %d of %d keyframes, %d pass(es) (%d exemplar-guided), %d rejected "
               "as unnatural\n",
               d.edited_keyframes, d.keyframes, d.passes, d.guided_passes, d.rejected_passes);
  if (d.cue_rejected_passes > 0 || !d.reversed_cue.empty()) {
    std::fprintf(out, "cues       %d pass(es) rejected for moving a cue the wrong way%s%s\n",
                 d.cue_rejected_passes,
                 d.reversed_cue.empty() ? "" : "; returned pass: ", d.reversed_cue.c_str());
  }
  {
    pb::StylizeSummary summary;
    server::SummaryToProto(r, input, "", 0.0, args.options.curve, model->feature_names, &summary);
    std::fputs(client::ExplanationText(summary, "").c_str(), out);
  }
  std::fprintf(out,
               "seconds    analysis %.3f  rules %.3f  ik %.3f  interpolation %.3f  validation "
               "%.3f  total %.3f\n",
               t.analysis_s, t.rules_s, t.ik_s, t.interpolation_s, t.validation_s, t.total_s);
  std::fprintf(out, "output     %s\n", output.c_str());
  return Status::Ok();
}

}  // namespace

void AddStylizeCommand(CLI::App& app) {
  auto args = std::make_shared<StylizeArgs>();
  CLI::App* cmd = app.add_subcommand("stylize", "Edit a clip towards a target emotion");
  cmd->add_option("--model", args->model, ModelFlagHelp());
  cmd->add_option("input", args->input, "BVH file to edit ('-': read stdin)")->required();
  cmd->add_option("-o,--output", args->output,
                  "BVH file to write ('-': stdout; the report then goes to stderr)")
      ->required();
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
  client::AddEditRegionFlags(cmd, &args->region);
  client::AddCurveFlags(cmd, &args->curve);
  cmd->add_option("--map", args->map_file, "Humanoid map overrides: lines 'left_hand = JointName'");
  cmd->add_flag("--json", args->json, "Print JSON instead of text");
  SetCommandHelpFooter(cmd, "stylize walk.bvh --to sad -o walk_sad.bvh");
  cmd->callback([args]() {
    // Checked before anything is read: a usage error (exit 2).
    if (args->json && client::IsStdio(args->output)) {
      throw CLI::ValidationError(
          "--json",
          "cannot go with -o -: stdout carries the edited BVH (write it to a file to "
          "get the JSON report)");
    }
    const Status status = RunStylize(*args);
    if (!status.ok()) ReportError(status);
  });
}

}  // namespace circumplex::offline
