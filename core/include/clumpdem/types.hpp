// Basic numeric types shared by the whole engine: 3-vectors, (w, x, y, z) quaternions,
// and the quaternion helpers the integrator needs. Units are SI throughout.
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace clumpdem {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
// A unit quaternion stored as (w, x, y, z), body frame to world frame.
using Quat = Eigen::Vector4d;

inline Quat quat_identity() { return Quat(1.0, 0.0, 0.0, 0.0); }

// Hamilton product a * b of two (w, x, y, z) quaternions.
inline Quat quat_mul(const Quat& a, const Quat& b) {
  return Quat(
      a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3], a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
      a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1], a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]);
}

inline Quat quat_conj(const Quat& q) { return Quat(q[0], -q[1], -q[2], -q[3]); }

// Rotation matrix of a unit quaternion, body to world (the transpose of the paper's A(q)).
inline Mat3 quat_to_matrix(const Quat& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  Mat3 r;
  r << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y), 2 * (x * y + w * z), 1 - 2 * (x * x + z * z),
      2 * (y * z - w * x), 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  return r;
}

// Unit quaternion of a proper rotation matrix (Shepperd's method, numerically safe branch).
inline Quat matrix_to_quat(const Mat3& m) {
  Eigen::Quaterniond e(m);
  Quat q(e.w(), e.x(), e.y(), e.z());
  if (q[0] < 0) q = -q;
  return q / q.norm();
}

// The unit quaternion of a rotation by the vector phi (axis phi / |phi|, angle |phi|).
inline Quat rotation_quat(const Vec3& phi) {
  const double angle = phi.norm();
  if (!(angle > 0.0)) return quat_identity();
  const double s = std::sin(0.5 * angle) / angle;
  return Quat(std::cos(0.5 * angle), s * phi.x(), s * phi.y(), s * phi.z());
}

// q (x) conj(p) as a rotation vector (the rotation from p to q: q = rotation_quat(phi) p), angle
// in [0, pi].
inline Vec3 rotation_between(const Quat& p, const Quat& q) {
  Quat r = quat_mul(q, quat_conj(p));
  if (r[0] < 0.0) r = -r;
  const Vec3 v(r[1], r[2], r[3]);
  const double s = v.norm();
  if (!(s > 0.0)) return Vec3::Zero();
  return (2.0 * std::atan2(s, r[0]) / s) * v;
}

}  // namespace clumpdem
