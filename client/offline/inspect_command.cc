// `circumplex-offline inspect FILE.bvh [--json] [--map OVERRIDES]
// [--require-humanoid]`: what the engine sees in a clip — skeleton, timing,
// the joint hierarchy with each joint's channels, the skeleton's extent in
// file units and, for a humanoid, units, up axis, body height and the
// humanoid map — so a pipeline engineer can check a new source before
// training or stylising with it. Any valid BVH is described (a prop, a
// camera rig, a two-bone chain): the humanoid map is a section that says
// what is missing, and what only a humanoid can measure is reported as not
// measured (null in JSON), never guessed. --require-humanoid makes a file
// that does not map (or cannot be measured) an error, exit code 1.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "client/offline/commands.h"
#include "client/offline/model_flags.h"
#include "engine/motion/bvh.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/humanoid.h"

namespace circumplex::offline {
namespace {

using Json = nlohmann::ordered_json;

struct InspectArgs {
  std::string file;
  std::string map_file;
  bool json = false;
  bool require_humanoid = false;
  BvhLimits limits;
};

const char* AxisName(int axis, double sign) {
  static const char* kNames[2][3] = {{"-X", "-Y", "-Z"}, {"+X", "+Y", "+Z"}};
  return kNames[sign > 0 ? 1 : 0][axis];
}

// Axis-aligned bounds of points, file units.
struct Box {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d max = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  void Add(const Eigen::Vector3d& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  Eigen::Vector3d size() const { return max - min; }
};

// Joint positions in the rest pose (offsets only, no channel values; end
// sites left out, as they are over the frames).
Box RestExtent(const Skeleton& sk) {
  Box box;
  std::vector<Eigen::Vector3d> at(sk.num_joints());
  for (int j = 0; j < sk.num_joints(); ++j) {
    at[j] = (sk.parent(j) < 0 ? Eigen::Vector3d::Zero() : at[sk.parent(j)]) + sk.offset(j);
    box.Add(at[j]);
  }
  return box;
}

// Every joint's position at every frame (empty bounds for a clip with no frames).
Box FramesExtent(const std::vector<Eigen::Vector3d>& world) {
  Box box;
  for (const Eigen::Vector3d& p : world) box.Add(p);
  return box;
}

Json Vec(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json BoxJson(const Box& b) {
  Json j;
  j["min"] = Vec(b.min);
  j["max"] = Vec(b.max);
  j["size"] = Vec(b.size());
  return j;
}

std::string SizeText(const Box& b) {
  const Eigen::Vector3d s = b.size();
  char buf[128];
  std::snprintf(buf, sizeof(buf), "%.4g x %.4g x %.4g", s.x(), s.y(), s.z());
  return buf;
}

int Depth(const Skeleton& sk, int j) {
  int depth = 0;
  for (int p = sk.parent(j); p >= 0; p = sk.parent(p)) ++depth;
  return depth;
}

std::string ChannelsText(const JointDesc& joint) {
  std::string text;
  for (const ChannelType c : joint.channels) {
    if (!text.empty()) text += ' ';
    text += ChannelTypeName(c);
  }
  return text.empty() ? "(none)" : text;
}

// What the humanoid part of the report found.
struct HumanoidSection {
  std::optional<HumanoidMap> map;
  std::string map_error;  // when !map
  std::optional<BodyMetrics> body;
  std::string body_error;  // when map && !body
};

// Everything inspect reports, computed once for both formats.
struct InspectReport {
  Clip clip;
  std::vector<Eigen::Vector3d> world;  // every joint at every frame
  HumanoidSection humanoid;
  Box rest, frames;
  const BodyMetrics* body() const { return humanoid.body ? &*humanoid.body : nullptr; }
};

Result<InspectReport> BuildReport(const InspectArgs& args) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(RawBvh raw, ReadBvhFile(args.file, args.limits));
  CIRCUMPLEX_ASSIGN_OR_RETURN(Clip built, BuildClip(raw));
  InspectReport r{std::move(built), {}, {}, {}, {}};
  Clip& clip = r.clip;
  CIRCUMPLEX_ASSIGN_OR_RETURN(HumanoidOverrides overrides, LoadOverridesFile(args.map_file));
  clip.set_humanoid_overrides(std::move(overrides));
  r.world = WorldPositions(clip);
  const Skeleton& sk = clip.skeleton();
  HumanoidSection& humanoid = r.humanoid;
  Result<HumanoidMap> mapped = MapHumanoid(sk);
  if (mapped.ok()) {
    humanoid.map = *mapped;
    Result<BodyMetrics> body = MeasureBody(clip, *humanoid.map, r.world);
    if (body.ok()) {
      humanoid.body = *body;
    } else {
      if (args.require_humanoid) return body.status().WithContext(args.file);
      humanoid.body_error = body.status().message();
    }
  } else {
    if (args.require_humanoid) return mapped.status().WithContext(args.file);
    humanoid.map_error = mapped.status().message();
  }
  r.rest = RestExtent(sk);
  r.frames = FramesExtent(r.world);
  return r;
}

void PrintJson(const InspectArgs& args, const InspectReport& r) {
  const Clip& clip = r.clip;
  const Skeleton& sk = clip.skeleton();
  const HumanoidSection& humanoid = r.humanoid;
  const BodyMetrics* body = r.body();
  const std::vector<Eigen::Vector3d>& world = r.world;
  const Box& rest = r.rest;
  const Box& frames = r.frames;
  Json j;
  j["file"] = args.file;
  j["joints"] = sk.num_joints();
  j["channels"] = sk.num_channels();
  j["frames"] = clip.num_frames();
  j["frame_rate_hz"] = clip.frame_rate_hz();
  j["frame_time_s"] = clip.frame_time_s();
  j["duration_s"] = clip.duration_s();
  // Measured from a humanoid only; null otherwise.
  j["unit"] = body ? Json(body->unit_name) : Json(nullptr);
  j["metres_per_unit"] = body ? Json(body->metres_per_unit) : Json(nullptr);
  j["up_axis"] = body ? Json(AxisName(body->up_axis, body->up_sign)) : Json(nullptr);
  j["body_height_m"] = body ? Json(body->height_m) : Json(nullptr);
  j["floor_height_units"] = body ? Json(body->floor_height_units) : Json(nullptr);
  Json h;
  h["mapped"] = humanoid.map.has_value();
  h["error"] = humanoid.map ? Json(nullptr) : Json(humanoid.map_error);
  h["measured"] = body != nullptr;
  h["measure_error"] = humanoid.map && !body ? Json(humanoid.body_error) : Json(nullptr);
  j["humanoid"] = h;
  if (humanoid.map) {
    Json parts = Json::object();
    for (int p = 0; p < kNumBodyParts; ++p) {
      const int joint = humanoid.map->joint[p];
      parts[BodyPartName(static_cast<BodyPart>(p))] =
          joint < 0 ? Json(nullptr) : Json(sk.name(joint));
    }
    j["humanoid_map"] = parts;
  } else {
    j["humanoid_map"] = nullptr;
  }
  Json names = Json::array();
  for (int i = 0; i < sk.num_joints(); ++i) names.push_back(sk.name(i));
  j["joint_names"] = names;
  Json hierarchy = Json::array();
  for (int i = 0; i < sk.num_joints(); ++i) {
    const JointDesc& joint = sk.joint(i);
    Json channels = Json::array();
    for (const ChannelType c : joint.channels) channels.push_back(ChannelTypeName(c));
    hierarchy.push_back({{"name", joint.name},
                         {"parent", joint.parent < 0 ? Json(nullptr) : Json(sk.name(joint.parent))},
                         {"offset", Vec(joint.offset)},
                         {"channels", channels},
                         {"end_site", joint.end_site ? Vec(*joint.end_site) : Json(nullptr)}});
  }
  j["hierarchy"] = hierarchy;
  j["extent_units"] = {{"rest", BoxJson(rest)},
                       {"frames", world.empty() ? Json(nullptr) : BoxJson(frames)}};
  std::cout << j.dump(2) << "\n";
}

void PrintText(const InspectArgs& args, const InspectReport& r) {
  const Clip& clip = r.clip;
  const Skeleton& sk = clip.skeleton();
  const HumanoidSection& humanoid = r.humanoid;
  const BodyMetrics* body = r.body();
  const std::vector<Eigen::Vector3d>& world = r.world;
  const Box& rest = r.rest;
  const Box& frames = r.frames;
  std::printf("file          %s\n", args.file.c_str());
  std::printf("joints        %d (%d channels per frame)\n", sk.num_joints(), sk.num_channels());
  std::printf("frames        %d at %.3f Hz, %.3f s\n", clip.num_frames(), clip.frame_rate_hz(),
              clip.duration_s());
  std::printf("rest extent   %s (joint positions, X x Y x Z, file units)\n",
              SizeText(rest).c_str());
  std::printf("motion extent %s (joint positions over all frames)\n",
              world.empty() ? "none (no frames)" : SizeText(frames).c_str());
  if (body) {
    std::printf("units         %s (%.6g m per unit)\n", body->unit_name.c_str(),
                body->metres_per_unit);
    std::printf("up axis       %s\n", AxisName(body->up_axis, body->up_sign));
    std::printf("body height   %.3f m\n", body->height_m);
  } else {
    const char* why = humanoid.map ? "the humanoid could not be measured" : "needs a humanoid";
    std::printf("units         not measured (%s); lengths are in file units\n", why);
    std::printf("up axis       not measured (%s)\n", why);
    std::printf("body height   not measured (%s)\n", why);
  }
  std::printf("hierarchy     joint, then its channels in file order\n");
  int width = 0;
  for (int i = 0; i < sk.num_joints(); ++i) {
    width = std::max(width, 2 * Depth(sk, i) + static_cast<int>(sk.name(i).size()));
  }
  width = std::min(width, 48);
  for (int i = 0; i < sk.num_joints(); ++i) {
    const int indent = 2 * Depth(sk, i);
    std::printf("  %*s%-*s  %s\n", indent, "", std::max(width - indent, 0), sk.name(i).c_str(),
                ChannelsText(sk.joint(i)).c_str());
  }
  if (!humanoid.map) {
    std::printf("humanoid map  none: %s\n", humanoid.map_error.c_str());
    return;
  }
  if (!body) std::printf("body          not measured: %s\n", humanoid.body_error.c_str());
  std::printf("humanoid map\n");
  for (int p = 0; p < kNumBodyParts; ++p) {
    const int joint = humanoid.map->joint[p];
    std::printf("  %-15s %s\n", BodyPartName(static_cast<BodyPart>(p)),
                joint < 0 ? "(none)" : sk.name(joint).c_str());
  }
}

Status RunInspect(const InspectArgs& args) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(const InspectReport report, BuildReport(args));
  if (args.json) {
    PrintJson(args, report);
  } else {
    PrintText(args, report);
  }
  return Status::Ok();
}

}  // namespace

void AddInspectCommand(CLI::App& app) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* cmd = app.add_subcommand(
      "inspect",
      "Print a clip's skeleton, timing, hierarchy, extent and, for a humanoid, units, up axis, "
      "body height and humanoid map");
  cmd->add_option("file", args->file, "BVH file")->required();
  cmd->add_flag("--json", args->json, "Print JSON instead of text");
  cmd->add_option("--map", args->map_file, "Humanoid map overrides: lines 'left_hand = JointName'");
  cmd->add_flag("--require-humanoid", args->require_humanoid,
                "Fail (exit code 1) unless the skeleton maps to a humanoid and can be measured");
  cmd->add_option("--max-bytes", args->limits.max_bytes, "Refuse larger files")
      ->capture_default_str();
  cmd->add_option("--max-frames", args->limits.max_frames, "Refuse clips with more frames")
      ->capture_default_str();
  cmd->add_option("--max-joints", args->limits.max_joints, "Refuse skeletons with more joints")
      ->capture_default_str();
  SetCommandHelpFooter(cmd, "inspect walk.bvh --json");
  cmd->callback([args]() {
    const Status status = RunInspect(*args);
    if (!status.ok()) ReportError(status);
  });
}

}  // namespace circumplex::offline
