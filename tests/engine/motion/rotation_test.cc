#include "engine/motion/rotation.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "tests/support/test_data.h"

namespace circumplex {
namespace {

EulerOrder Order(Axis a, Axis b, Axis c) { return EulerOrder{{a, b, c}, 3}; }

Eigen::Matrix3d Rx(double deg) {
  const double r = deg * M_PI / 180.0, c = std::cos(r), s = std::sin(r);
  Eigen::Matrix3d m;
  m << 1, 0, 0, 0, c, -s, 0, s, c;
  return m;
}
Eigen::Matrix3d Ry(double deg) {
  const double r = deg * M_PI / 180.0, c = std::cos(r), s = std::sin(r);
  Eigen::Matrix3d m;
  m << c, 0, s, 0, 1, 0, -s, 0, c;
  return m;
}
Eigen::Matrix3d Rz(double deg) {
  const double r = deg * M_PI / 180.0, c = std::cos(r), s = std::sin(r);
  Eigen::Matrix3d m;
  m << c, -s, 0, s, c, 0, 0, 0, 1;
  return m;
}

TEST(EulerToQuaternion, SingleAxesMatchHandWrittenMatrices) {
  const double a = 30.0;
  EulerOrder x{{Axis::kX}, 1}, y{{Axis::kY}, 1}, z{{Axis::kZ}, 1};
  EXPECT_TRUE(EulerToQuaternion(x, &a).toRotationMatrix().isApprox(Rx(a), 1e-12));
  EXPECT_TRUE(EulerToQuaternion(y, &a).toRotationMatrix().isApprox(Ry(a), 1e-12));
  EXPECT_TRUE(EulerToQuaternion(z, &a).toRotationMatrix().isApprox(Rz(a), 1e-12));
}

TEST(EulerToQuaternion, ChannelOrderComposesLeftToRight) {
  // "Zrotation Xrotation Yrotation" 10 20 30 means Rz(10) Rx(20) Ry(30).
  const double angles[3] = {10.0, 20.0, 30.0};
  const Eigen::Matrix3d zxy =
      EulerToQuaternion(Order(Axis::kZ, Axis::kX, Axis::kY), angles).toRotationMatrix();
  EXPECT_TRUE(zxy.isApprox(Rz(10) * Rx(20) * Ry(30), 1e-12));
  const Eigen::Matrix3d xyz =
      EulerToQuaternion(Order(Axis::kX, Axis::kY, Axis::kZ), angles).toRotationMatrix();
  EXPECT_TRUE(xyz.isApprox(Rx(10) * Ry(20) * Rz(30), 1e-12));
  EXPECT_FALSE(zxy.isApprox(xyz, 1e-3)) << "different orders must differ";
}

TEST(EulerToQuaternion, RotatesAVectorAsExpected) {
  // Rz(90) maps +X to +Y.
  const double a = 90.0;
  EulerOrder z{{Axis::kZ}, 1};
  const Eigen::Vector3d v = EulerToQuaternion(z, &a) * Eigen::Vector3d::UnitX();
  EXPECT_TRUE(v.isApprox(Eigen::Vector3d::UnitY(), 1e-12));
}

TEST(QuaternionToEuler, RoundTripsEveryOrder) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ang(-179.0, 179.0), mid(-89.0, 89.0);
  const Axis all[3] = {Axis::kX, Axis::kY, Axis::kZ};
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      for (int c = 0; c < 3; ++c) {
        if (a == b || b == c || a == c) continue;
        const EulerOrder order = Order(all[a], all[b], all[c]);
        for (int trial = 0; trial < 200; ++trial) {
          const double in[3] = {ang(rng), mid(rng), ang(rng)};
          double out[3];
          QuaternionToEuler(EulerToQuaternion(order, in), order, in, out);
          for (int i = 0; i < 3; ++i) {
            EXPECT_NEAR(out[i], in[i], 1e-7) << "order " << a << b << c << " angle " << i;
          }
        }
      }
    }
  }
}

TEST(QuaternionToEuler, HintSelectsTheEquivalentBranch) {
  // 190 degrees is stored as the same rotation as -170; with the original as
  // hint the decomposition returns 190 exactly (round trips keep values).
  const EulerOrder order = Order(Axis::kZ, Axis::kY, Axis::kX);
  const double in[3] = {190.0, 100.0, -400.0};  // middle angle past 90 too
  double out[3];
  QuaternionToEuler(EulerToQuaternion(order, in), order, in, out);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(out[i], in[i], 1e-7);
  // Without a hint, a valid (principal) decomposition of the same rotation.
  double principal[3];
  QuaternionToEuler(EulerToQuaternion(order, in), order, nullptr, principal);
  EXPECT_QUAT_NEAR(EulerToQuaternion(order, principal), EulerToQuaternion(order, in), 1e-12);
  EXPECT_LE(std::abs(principal[1]), 90.0 + 1e-9);
}

TEST(QuaternionToEuler, GimbalLockStillReproducesTheRotation) {
  const EulerOrder order = Order(Axis::kZ, Axis::kX, Axis::kY);
  const double in[3] = {25.0, 90.0, 40.0};
  double out[3];
  QuaternionToEuler(EulerToQuaternion(order, in), order, nullptr, out);
  EXPECT_QUAT_NEAR(EulerToQuaternion(order, out), EulerToQuaternion(order, in), 1e-12);
}

TEST(QuaternionToEuler, PartialOrders) {
  EulerOrder z{{Axis::kZ}, 1};
  const double a = 42.0;
  double out = 0;
  QuaternionToEuler(EulerToQuaternion(z, &a), z, nullptr, &out);
  EXPECT_NEAR(out, 42.0, 1e-9);
  EulerOrder none{{Axis::kX}, 0};
  QuaternionToEuler(Eigen::Quaterniond::Identity(), none, nullptr, &out);  // writes nothing
  EXPECT_NEAR(out, 42.0, 1e-9);
}

TEST(QuaternionLog, MatchesHalfAngleAxis) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(1.2, Eigen::Vector3d(0, 0.6, 0.8)));
  EXPECT_TRUE(QuaternionLog(q).isApprox(Eigen::Vector3d(0, 0.6, 0.8) * 0.6, 1e-12));
  Eigen::Quaterniond neg = q;
  neg.coeffs() = -neg.coeffs();
  EXPECT_TRUE(QuaternionLog(neg).isApprox(QuaternionLog(q), 1e-12)) << "sign-insensitive";
  EXPECT_NEAR(QuaternionLog(Eigen::Quaterniond::Identity()).norm(), 0.0, 1e-15);
  EXPECT_NEAR(QuaternionAngleRad(q), 1.2, 1e-12);
}

}  // namespace
}  // namespace circumplex
