// Constructed bodies for the pose tests: a 16-joint humanoid (no toes) in
// three postures, placed in the world with any facing, offset, length unit
// and up axis, so descriptor invariances can be checked exactly.
#ifndef CIRCUMPLEX_TESTS_ENGINE_MODEL_TEST_POSES_H_
#define CIRCUMPLEX_TESTS_ENGINE_MODEL_TEST_POSES_H_

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "engine/motion/humanoid.h"

namespace circumplex::testing {

constexpr int kTestJoints = 16;
// Standing height of the test body, metres.
constexpr double kTestHeightM = 1.7;

enum class Posture { kTPose, kStandArmsDown, kCrouch, kArmsUp };

// Joint order: pelvis, chest, neck, head, L shoulder, elbow, hand,
// R shoulder, elbow, hand, L hip, knee, foot, R hip, knee, foot.
inline HumanoidMap TestMap() {
  HumanoidMap m;
  const int order[kNumBodyParts] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, -1, 13, 14, 15, -1};
  for (int p = 0; p < kNumBodyParts; ++p) m.joint[p] = order[p];
  return m;
}

// Positions in body coordinates (x forward, y left, z up), metres, floor at
// z = 0, facing +x.
inline std::vector<Eigen::Vector3d> BodyPositions(Posture posture) {
  using V = Eigen::Vector3d;
  std::vector<V> p(kTestJoints);
  const bool crouch = posture == Posture::kCrouch;
  const double pelvis_z = crouch ? 0.55 : 0.95;
  p[0] = V(0, 0, pelvis_z);
  p[1] = crouch ? V(0.2, 0, 0.85) : V(0, 0, 1.3);
  p[2] = p[1] + (crouch ? V(0.08, 0, 0.13) : V(0, 0, 0.15));
  p[3] = p[2] + (crouch ? V(0.1, 0, 0.1) : V(0, 0, 0.15));
  for (int side = 0; side < 2; ++side) {
    const double s = side == 0 ? 1.0 : -1.0;
    const int sh = side == 0 ? 4 : 7;
    p[sh] = p[1] + V(0, 0.18 * s, 0.1);
    switch (posture) {
      case Posture::kTPose:
        p[sh + 1] = p[sh] + V(0, 0.28 * s, 0);
        p[sh + 2] = p[sh + 1] + V(0, 0.25 * s, 0);
        break;
      case Posture::kStandArmsDown:
      case Posture::kCrouch:
        p[sh + 1] = p[sh] + V(0, 0.02 * s, -0.28);
        p[sh + 2] = p[sh + 1] + V(0.03, 0, -0.25);
        break;
      case Posture::kArmsUp:
        p[sh + 1] = p[sh] + V(0, 0.03 * s, 0.28);
        p[sh + 2] = p[sh + 1] + V(0, 0.01 * s, 0.25);
        break;
    }
    const int hip = side == 0 ? 10 : 13;
    p[hip] = p[0] + V(0, 0.1 * s, -0.05);
    if (crouch) {
      p[hip + 1] = p[hip] + V(0.4, 0.05 * s, -0.05);
      p[hip + 2] = V(0.1, 0.15 * s, 0.08);
    } else {
      p[hip + 1] = p[hip] + V(0, 0, -0.42);
      p[hip + 2] = p[hip + 1] + V(0, 0, -0.4);
    }
  }
  return p;
}

// Adds uniform noise of +-amplitude metres to every joint.
inline void Jitter(std::vector<Eigen::Vector3d>* p, double amplitude, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-amplitude, amplitude);
  for (Eigen::Vector3d& x : *p) x += Eigen::Vector3d(u(*rng), u(*rng), u(*rng));
}

struct Placement {
  double yaw_deg = 0.0;                                // about up
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();  // body coordinates
  double units_per_m = 1.0;                            // 100: centimetres
  bool z_up = false;  // false: Y up, facing +Z, left +X (BVH); true: Z up
};

// World positions of a body, and the matching metrics.
inline std::vector<Eigen::Vector3d> ToWorld(const std::vector<Eigen::Vector3d>& body,
                                            const Placement& at) {
  const Eigen::AngleAxisd yaw(at.yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ());
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3d& b : body) {
    const Eigen::Vector3d v = (yaw * b + at.offset_m) * at.units_per_m;  // f, l, u
    out.push_back(at.z_up ? v : Eigen::Vector3d(v.y(), v.z(), v.x()));
  }
  return out;
}

inline BodyMetrics TestMetrics(const Placement& at) {
  BodyMetrics b;
  b.up_axis = at.z_up ? 2 : 1;
  b.up_sign = 1.0;
  b.metres_per_unit = 1.0 / at.units_per_m;
  b.height_units = kTestHeightM * at.units_per_m;
  b.height_m = kTestHeightM;
  b.floor_height_units = at.offset_m.z() * at.units_per_m;  // floor moves with the body
  return b;
}

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_ENGINE_MODEL_TEST_POSES_H_
