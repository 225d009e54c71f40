// Rotation conventions for the whole engine, fixed in one place.
//
// - Quaternions are Eigen::Quaterniond, stored [x, y, z, w] in memory (Eigen's
//   order; Ceres' EigenQuaternionManifold uses the same order).
// - A joint's local rotation maps vectors from the joint's frame into its
//   parent's frame: p_parent = offset + R * p_joint.
// - BVH Euler angles are in degrees. A joint whose rotation channels are listed
//   "Zrotation Xrotation Yrotation" has R = Rz(z) * Rx(x) * Ry(y): the
//   channels compose left to right in the order they appear in the file, each
//   about the axis of the frame produced so far (intrinsic). This is the
//   convention of CMU's, Bandai-Namco's and Blender's BVH files.
// - EulerToQuaternion / QuaternionToEuler are the only conversions between
//   the two; nothing else in the engine touches Euler angles.
#ifndef CIRCUMPLEX_ENGINE_MOTION_ROTATION_H_
#define CIRCUMPLEX_ENGINE_MOTION_ROTATION_H_

#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace circumplex {

enum class Axis : uint8_t { kX = 0, kY = 1, kZ = 2 };

// The rotation axes of one joint in channel order; 0 to 3 distinct axes.
struct EulerOrder {
  std::array<Axis, 3> axes{Axis::kZ, Axis::kX, Axis::kY};
  int count = 3;
};

// R = R_axes[0](angles_deg[0]) * ... * R_axes[count-1](angles_deg[count-1]).
Eigen::Quaterniond EulerToQuaternion(const EulerOrder& order, const double* angles_deg);

// Writes `order.count` angles (degrees) into out_deg whose composition
// reproduces q as closely as the order allows (exactly for 3 distinct axes).
// Of the two Euler solutions and their 360-degree wraps, returns the one
// nearest to hint_deg (may be null: nearest to zero), so curves stay
// continuous when the previous frame's angles are passed as the hint, and an
// unmodified rotation comes back as the very angles it was read from.
void QuaternionToEuler(const Eigen::Quaterniond& q, const EulerOrder& order, const double* hint_deg,
                       double* out_deg);

// Rotation angle of q in radians, in [0, pi]; insensitive to the q/-q sign.
double QuaternionAngleRad(const Eigen::Quaterniond& q);

// Logarithm map: the rotation vector (axis * angle / 2) of a unit quaternion,
// taking the shorter of q and -q. |result| <= pi/2.
Eigen::Vector3d QuaternionLog(const Eigen::Quaterniond& q, double eps = 1e-12);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MOTION_ROTATION_H_
