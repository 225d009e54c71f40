// Shared by the stylizer's tests: the model they edit with, and the
// naturalness measures every edit must pass (the list).
#ifndef CIRCUMPLEX_TESTS_ENGINE_SYNTHESIS_STYLIZE_FIXTURES_H_
#define CIRCUMPLEX_TESTS_ENGINE_SYNTHESIS_STYLIZE_FIXTURES_H_

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "engine/model/bundle.h"
#include "engine/model/emotion_space.h"
#include "engine/model/manifest.h"
#include "engine/model/trainer.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/humanoid.h"
#include "engine/synthesis/foot_contacts.h"
#include "engine/synthesis/ik.h"
#include "engine/synthesis/stylize.h"
#include "engine/synthesis/time_warp.h"
#include "tests/support/test_data.h"

namespace circumplex::testing {

// The committed model, or (when models/default.bundle is missing) one
// trained on the shared manifest with the default options; nullptr if
// neither is possible.
inline const Model* StylizeModel() {
  static const std::shared_ptr<const Model> model = []() -> std::shared_ptr<const Model> {
    Result<std::shared_ptr<const Model>> loaded =
        LoadBundle(SourceDir() + "/models/default.bundle");
    if (loaded.ok()) return *loaded;
    Result<Manifest> manifest = LoadManifest(DataDir() + "/bandai-namco-1/emotions.csv");
    if (!manifest.ok()) return nullptr;
    TrainingOptions options;
    options.evaluate = false;
    Result<Model> trained = TrainModel(*manifest, options);
    if (!trained.ok()) return nullptr;
    return std::make_shared<const Model>(std::move(trained).value());
  }();
  return model.get();
}

// A model trained on the shared manifest with the exemplar predictor (the
// default before the cue ridge), for the tests of exemplar guidance;
// nullptr without the shared data.
inline const Model* ExemplarModel() {
  static const std::shared_ptr<const Model> model = []() -> std::shared_ptr<const Model> {
    Result<Manifest> manifest = LoadManifest(DataDir() + "/bandai-namco-1/emotions.csv");
    if (!manifest.ok()) return nullptr;
    TrainingOptions options;
    options.evaluate = false;
    options.predictor = Predictor::kExemplars;
    Result<Model> trained = TrainModel(*manifest, options);
    if (!trained.ok()) return nullptr;
    return std::make_shared<const Model>(std::move(trained).value());
  }();
  return model.get();
}

// The `normal` clips of the shared manifest (absolute paths).
inline std::vector<std::string> NormalClips() {
  std::vector<std::string> out;
  Result<Manifest> manifest = LoadManifest(DataDir() + "/bandai-namco-1/emotions.csv");
  if (!manifest.ok()) return out;
  for (const ManifestEntry& e : manifest->entries) {
    if (e.label == "normal") out.push_back(e.path);
  }
  return out;
}

struct Naturalness {
  bool finite = true;
  // Largest relative change of a bone's length (every parent-child link but
  // the IK's translation joint, which carries the body's position).
  double max_bone_error = 0.0;
  // Mean planted-foot speed (body heights / s) of the input played at the
  // output's tempo, and of the output, over the same contacts.
  double sliding_input = 0.0, sliding_output = 0.0;
  // Frame-to-frame joint rotation steps above 30 degrees that the input (at
  // the same tempo) does not have at that frame, and the largest step.
  int new_jumps = 0;
  double max_step_deg = 0.0;
  // Lowest ankle or toe height above the input's floor, in cm, of the input
  // and the output.
  double min_foot_input_cm = 0.0, min_foot_output_cm = 0.0;
  std::string error;  // set when the measures could not be taken
};

inline Naturalness MeasureNaturalness(const Clip& input, const StylizeResult& result) {
  Naturalness n;
  const Clip& output = result.clip;
  for (const Eigen::Quaterniond& q : output.local_rotations()) n.finite &= q.coeffs().allFinite();
  for (const Eigen::Vector3d& t : output.translations()) n.finite &= t.allFinite();
  if (!n.finite) return n;
  Result<HumanoidMap> map = MapHumanoid(input.skeleton());
  if (!map.ok()) return n.error = map.status().ToString(), n;
  const std::vector<Eigen::Vector3d> world_in = WorldPositions(input);
  Result<BodyMetrics> body = MeasureBody(input, *map, world_in);
  Result<IkRig> rig = IkRig::Create(input.skeleton(), *map);
  if (!body.ok() || !rig.ok()) return n.error = "body or rig", n;
  const int joints = input.num_joints();
  const Skeleton& skeleton = input.skeleton();

  // The input at the output's tempo: frame for frame what the output would
  // be without the spatial edit (played through each pass's warp in turn,
  // as the stylizer did).
  std::vector<double> tempos = result.diagnostics.pass_tempos;
  if (tempos.empty()) tempos.push_back(result.diagnostics.tempo);
  double product = 1.0;
  for (double t : tempos) product *= t;
  if (std::abs(product - result.diagnostics.tempo) > 1e-12 * product) {
    return n.error = "diagnostics.tempo is not the product of pass_tempos", n;
  }
  Result<Clip> reference = input.Copy();
  for (double t : tempos) {
    Result<TimeWarp> warp = TimeWarp::Uniform(t);
    if (!warp.ok()) return n.error = warp.status().ToString(), n;
    reference = ApplyTimeWarp(*reference, *warp);
    if (!reference.ok()) return n.error = reference.status().ToString(), n;
  }
  if (reference->num_frames() != output.num_frames()) {
    return n.error = "reference frames differ: " + std::to_string(reference->num_frames()) +
                     " vs " + std::to_string(output.num_frames()),
           n;
  }
  const std::vector<Eigen::Vector3d> world_ref = WorldPositions(*reference);
  const std::vector<Eigen::Vector3d> world_out = WorldPositions(output);
  const int frames = output.num_frames();

  for (int j = 1; j < joints; ++j) {
    if (j == rig->translation_joint()) continue;
    const int p = skeleton.parent(j);
    const double length = (world_in[j] - world_in[p]).norm();
    if (!(length > 0.0)) continue;
    for (int f = 0; f < frames; ++f) {
      const size_t o = static_cast<size_t>(f) * joints;
      const double l = (world_out[o + j] - world_out[o + p]).norm();
      n.max_bone_error = std::max(n.max_bone_error, std::abs(l - length) / length);
    }
  }

  Result<FootContacts> contacts =
      DetectFootContacts(world_ref, joints, *map, *body, output.frame_time_s());
  if (!contacts.ok()) return n.error = contacts.status().ToString(), n;
  Result<FootSliding> slide_ref =
      MeasureFootSliding(world_ref, joints, *map, *body, output.frame_time_s(), *contacts);
  Result<FootSliding> slide_out =
      MeasureFootSliding(world_out, joints, *map, *body, output.frame_time_s(), *contacts);
  if (!slide_ref.ok() || !slide_out.ok()) return n.error = "sliding", n;
  n.sliding_input = slide_ref->mean_speed_body_per_s;
  n.sliding_output = slide_out->mean_speed_body_per_s;

  constexpr double kJumpDeg = 30.0;
  for (int f = 1; f < frames; ++f) {
    for (int j = 0; j < joints; ++j) {
      const double out_deg = QuaternionAngleRad(output.local_rotation(f - 1, j).conjugate() *
                                                output.local_rotation(f, j)) *
                             180.0 / M_PI;
      n.max_step_deg = std::max(n.max_step_deg, out_deg);
      if (out_deg <= kJumpDeg) continue;
      const double ref_deg = QuaternionAngleRad(reference->local_rotation(f - 1, j).conjugate() *
                                                reference->local_rotation(f, j)) *
                             180.0 / M_PI;
      if (ref_deg <= kJumpDeg) ++n.new_jumps;
    }
  }

  const double cm = 0.01 / body->metres_per_unit;
  const BodyPart feet[4] = {BodyPart::kLeftFoot, BodyPart::kRightFoot, BodyPart::kLeftToe,
                            BodyPart::kRightToe};
  auto lowest = [&](const std::vector<Eigen::Vector3d>& world, int num_frames) {
    double low = 1e300;
    for (int f = 0; f < num_frames; ++f) {
      for (BodyPart part : feet) {
        const int j = (*map)[part];
        if (j < 0) continue;
        low = std::min(low, body->HeightAboveFloor(world[static_cast<size_t>(f) * joints + j]));
      }
    }
    return low / cm;
  };
  n.min_foot_input_cm = lowest(world_in, input.num_frames());
  n.min_foot_output_cm = lowest(world_out, frames);
  return n;
}

// The thresholds: bones exact, sliding at most 10% above the
// input's (plus 1e-3 body heights/s, far below visible, for inputs that
// barely slide), no new jump over 30 degrees, no foot more than 1 cm below
// the floor (or below the input's own lowest foot, when the input already
// dips under its measured floor).
inline void ExpectNatural(const Naturalness& n, const std::string& what) {
  EXPECT_TRUE(n.error.empty()) << what << ": " << n.error;
  EXPECT_TRUE(n.finite) << what;
  EXPECT_LT(n.max_bone_error, 1e-6) << what;
  EXPECT_LE(n.sliding_output, 1.1 * n.sliding_input + 1e-3) << what;
  EXPECT_EQ(n.new_jumps, 0) << what << " (largest step " << n.max_step_deg << " deg)";
  EXPECT_GE(n.min_foot_output_cm, std::min(n.min_foot_input_cm, 0.0) - 1.0) << what;
}

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_ENGINE_SYNTHESIS_STYLIZE_FIXTURES_H_
