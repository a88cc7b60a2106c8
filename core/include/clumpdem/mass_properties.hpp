// Mass properties as a value type: mass, centre of mass and inertia tensor, with shift,
// rotate and principal decomposition.
#pragma once

#include "clumpdem/types.hpp"

namespace clumpdem {

struct MassProperties {
  double mass = 0.0;                   // kg
  Vec3 center_of_mass = Vec3::Zero();  // m, in the frame the values are given in
  Mat3 inertia = Mat3::Zero();         // kg m^2, about the centre of mass, same frame

  // Of a homogeneous solid sphere of radius r (m) and density rho (kg/m^3) centred at c.
  static MassProperties solid_sphere(double radius, double density, const Vec3& center = Vec3::Zero());

  // Throws std::invalid_argument unless mass > 0, all finite, inertia symmetric positive
  // definite and satisfying the triangle inequalities of a physical body.
  void validate() const;

  // The same body described in a frame rotated by `r` (new = r * old coordinates).
  MassProperties rotated(const Mat3& r) const;
  // Inertia about a point `p` instead of the centre of mass (parallel-axis theorem).
  Mat3 inertia_about(const Vec3& p) const;

  // Principal decomposition: inertia = axes * diag(moments) * axes^T, axes a proper rotation
  // (det = +1) whose columns are the principal axes. An inertia that is already diagonal
  // keeps the identity, so a sphere's frame is never permuted.
  void principal(Vec3& moments, Mat3& axes) const;
};

}  // namespace clumpdem
