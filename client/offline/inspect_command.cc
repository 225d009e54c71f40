// `circumplex-offline inspect FILE.bvh [--json] [--map OVERRIDES]`: what the
// engine sees in a clip — skeleton, timing, units, up axis, body height and
// the humanoid map — so a pipeline engineer can check a new source before
// training or stylising with it.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "client/offline/commands.h"
#include "engine/motion/bvh.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/humanoid.h"

namespace circumplex::offline {
namespace {

struct InspectArgs {
  std::string file;
  std::string map_file;
  bool json = false;
  BvhLimits limits;
};

const char* AxisName(int axis, double sign) {
  static const char* kNames[2][3] = {{"-X", "-Y", "-Z"}, {"+X", "+Y", "+Z"}};
  return kNames[sign > 0 ? 1 : 0][axis];
}

Status RunInspect(const InspectArgs& args) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(RawBvh raw, ReadBvhFile(args.file, args.limits));
  CIRCUMPLEX_ASSIGN_OR_RETURN(Clip clip, BuildClip(raw));
  HumanoidOverrides overrides;
  if (!args.map_file.empty()) {
    std::ifstream in(args.map_file);
    if (!in) return NotFoundError("cannot read humanoid map file " + args.map_file);
    std::stringstream text;
    text << in.rdbuf();
    CIRCUMPLEX_ASSIGN_OR_RETURN(overrides, ParseHumanoidOverrides(text.str(), args.map_file));
  }
  Result<HumanoidMap> mapped = MapHumanoid(clip.skeleton(), overrides);
  if (!mapped.ok()) return mapped.status().WithContext(args.file);
  const HumanoidMap& map = *mapped;
  const std::vector<Eigen::Vector3d> world = WorldPositions(clip);
  CIRCUMPLEX_ASSIGN_OR_RETURN(BodyMetrics body, MeasureBody(clip, map, world));
  const Skeleton& sk = clip.skeleton();

  if (args.json) {
    nlohmann::ordered_json j;
    j["file"] = args.file;
    j["joints"] = sk.num_joints();
    j["channels"] = sk.num_channels();
    j["frames"] = clip.num_frames();
    j["frame_rate_hz"] = clip.frame_rate_hz();
    j["duration_s"] = clip.duration_s();
    j["unit"] = body.unit_name;
    j["metres_per_unit"] = body.metres_per_unit;
    j["up_axis"] = AxisName(body.up_axis, body.up_sign);
    j["body_height_m"] = body.height_m;
    j["floor_height_units"] = body.floor_height_units;
    nlohmann::ordered_json parts = nlohmann::ordered_json::object();
    for (int p = 0; p < kNumBodyParts; ++p) {
      const int joint = map.joint[p];
      parts[BodyPartName(static_cast<BodyPart>(p))] =
          joint < 0 ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(sk.name(joint));
    }
    j["humanoid_map"] = parts;
    nlohmann::ordered_json names = nlohmann::ordered_json::array();
    for (int i = 0; i < sk.num_joints(); ++i) names.push_back(sk.name(i));
    j["joint_names"] = names;
    std::cout << j.dump(2) << "\n";
    return Status::Ok();
  }
  std::printf("file          %s\n", args.file.c_str());
  std::printf("joints        %d (%d channels per frame)\n", sk.num_joints(), sk.num_channels());
  std::printf("frames        %d at %.3f Hz, %.3f s\n", clip.num_frames(), clip.frame_rate_hz(),
              clip.duration_s());
  std::printf("units         %s (%.6g m per unit)\n", body.unit_name.c_str(), body.metres_per_unit);
  std::printf("up axis       %s\n", AxisName(body.up_axis, body.up_sign));
  std::printf("body height   %.3f m\n", body.height_m);
  std::printf("humanoid map\n");
  for (int p = 0; p < kNumBodyParts; ++p) {
    const int joint = map.joint[p];
    std::printf("  %-15s %s\n", BodyPartName(static_cast<BodyPart>(p)),
                joint < 0 ? "(none)" : sk.name(joint).c_str());
  }
  return Status::Ok();
}

}  // namespace

void AddInspectCommand(CLI::App& app) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* cmd = app.add_subcommand(
      "inspect", "Print a clip's skeleton, timing, units, up axis, body height and humanoid map");
  cmd->add_option("file", args->file, "BVH file")->required();
  cmd->add_flag("--json", args->json, "Print JSON instead of text");
  cmd->add_option("--map", args->map_file, "Humanoid map overrides: lines 'left_hand = JointName'");
  cmd->add_option("--max-bytes", args->limits.max_bytes, "Refuse larger files")
      ->capture_default_str();
  cmd->add_option("--max-frames", args->limits.max_frames, "Refuse clips with more frames")
      ->capture_default_str();
  cmd->add_option("--max-joints", args->limits.max_joints, "Refuse skeletons with more joints")
      ->capture_default_str();
  cmd->callback([args]() {
    const Status status = RunInspect(*args);
    if (!status.ok()) {
      std::fprintf(stderr, "error: %s\n", status.message().c_str());
      SetExitCode(status.code() == StatusCode::kInternal ? 2 : 1);
    }
  });
}

}  // namespace circumplex::offline
