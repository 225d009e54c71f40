#include "engine/motion/rotation.h"

#include <cmath>

namespace circumplex {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kRadToDeg = 180.0 / M_PI;

Eigen::Vector3d UnitAxis(Axis a) { return Eigen::Vector3d::Unit(static_cast<int>(a)); }

// Shifts `angle` by multiples of 360 so it lies within 180 of `hint`.
double WrapNear(double angle, double hint) {
  return angle + 360.0 * std::round((hint - angle) / 360.0);
}

// The missing axes of a partial order, so a 1- or 2-axis order can be
// decomposed as a 3-axis one whose extra angles are then dropped.
EulerOrder CompleteOrder(const EulerOrder& order) {
  EulerOrder full = order;
  bool used[3] = {false, false, false};
  for (int i = 0; i < order.count; ++i) used[static_cast<int>(order.axes[i])] = true;
  for (int a = 0; a < 3 && full.count < 3; ++a) {
    if (!used[a]) full.axes[full.count++] = static_cast<Axis>(a);
  }
  return full;
}

// Decomposes R = Ra(al) Rb(be) Rc(ga) for a permutation (a, b, c) of the axes.
// `parity` is +1 when (a, b, c) is a cyclic order of (x, y, z), else -1; then
// e_a x e_b = parity * e_c, which fixes every sign below.
void DecomposeTaitBryan(const Eigen::Matrix3d& r, int a, int b, int c, double gimbal_hint_rad,
                        double out_rad[3]) {
  const double s = ((b - a + 3) % 3 == 1) ? 1.0 : -1.0;
  const double sin_be = s * r(a, c);
  const double cos_be = std::hypot(r(a, a), r(a, b));
  const double be = std::atan2(sin_be, cos_be);
  double ga;
  if (cos_be > 1e-9) {
    ga = std::atan2(-s * r(a, b), r(a, a));
  } else {
    ga = gimbal_hint_rad;  // gimbal lock: only al + ga is defined
  }
  // M = R * Rc(-ga) = Ra(al) Rb(be); its column b is Ra(al) e_b
  // = cos(al) e_b + parity * sin(al) e_c.
  const Eigen::Matrix3d m = r * Eigen::AngleAxisd(-ga, Eigen::Vector3d::Unit(c)).toRotationMatrix();
  const double al = std::atan2(s * m(c, b), m(b, b));
  out_rad[0] = al;
  out_rad[1] = be;
  out_rad[2] = ga;
}

}  // namespace

Eigen::Quaterniond EulerToQuaternion(const EulerOrder& order, const double* angles_deg) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (int i = 0; i < order.count; ++i) {
    q = q *
        Eigen::Quaterniond(Eigen::AngleAxisd(angles_deg[i] * kDegToRad, UnitAxis(order.axes[i])));
  }
  return q;
}

void QuaternionToEuler(const Eigen::Quaterniond& q, const EulerOrder& order, const double* hint_deg,
                       double* out_deg) {
  if (order.count == 0) return;
  const EulerOrder full = CompleteOrder(order);
  const int a = static_cast<int>(full.axes[0]);
  const int b = static_cast<int>(full.axes[1]);
  const int c = static_cast<int>(full.axes[2]);
  double hint[3] = {0.0, 0.0, 0.0};
  if (hint_deg != nullptr) {
    for (int i = 0; i < order.count; ++i) hint[i] = hint_deg[i];
  }
  double rad[3];
  DecomposeTaitBryan(q.normalized().toRotationMatrix(), a, b, c, hint[2] * kDegToRad, rad);
  // The second solution of a Tait-Bryan decomposition.
  double first[3], second[3];
  const double alt[3] = {rad[0] + M_PI, M_PI - rad[1], rad[2] + M_PI};
  double cost_first = 0.0, cost_second = 0.0;
  for (int i = 0; i < 3; ++i) {
    first[i] = WrapNear(rad[i] * kRadToDeg, hint[i]);
    second[i] = WrapNear(alt[i] * kRadToDeg, hint[i]);
    cost_first += (first[i] - hint[i]) * (first[i] - hint[i]);
    cost_second += (second[i] - hint[i]) * (second[i] - hint[i]);
  }
  // A partial order can only use the solution whose dropped angles vanish
  // (mod 360): for two axes that is the second one whenever |beta| > 90.
  const double* best = cost_second < cost_first ? second : first;
  if (order.count < 3) {
    double dropped_first = 0.0, dropped_second = 0.0;
    for (int i = order.count; i < 3; ++i) {
      dropped_first += std::abs(WrapNear(first[i], 0.0));
      dropped_second += std::abs(WrapNear(second[i], 0.0));
    }
    best = dropped_second < dropped_first ? second : first;
  }
  for (int i = 0; i < order.count; ++i) out_deg[i] = best[i];
}

double QuaternionAngleRad(const Eigen::Quaterniond& q) {
  const double w = std::min(1.0, std::abs(q.w()) / q.norm());
  return 2.0 * std::acos(w);
}

Eigen::Vector3d QuaternionLog(const Eigen::Quaterniond& q, double eps) {
  Eigen::Quaterniond u = q.normalized();
  if (u.w() < 0.0) u.coeffs() = -u.coeffs();
  const Eigen::Vector3d v = u.vec();
  const double sin_half = v.norm();
  if (sin_half < eps) return v;  // log(q) ~ v for tiny angles
  const double half = std::atan2(sin_half, u.w());
  return v * (half / sin_half);
}

}  // namespace circumplex
