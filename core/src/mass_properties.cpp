#include "clumpdem/mass_properties.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "clumpdem/error.hpp"

namespace clumpdem {

MassProperties MassProperties::solid_sphere(double radius, double density, const Vec3& center) {
  MassProperties mp;
  mp.mass = density * 4.0 / 3.0 * M_PI * radius * radius * radius;
  mp.center_of_mass = center;
  mp.inertia = Mat3::Identity() * (0.4 * mp.mass * radius * radius);
  return mp;
}

void MassProperties::validate() const {
  // Mass: positive and finite.
  if (!(mass > 0.0) || !std::isfinite(mass)) fail("mass must be positive and finite (got ", mass, " kg)");
  if (!center_of_mass.allFinite()) fail("centre of mass must be finite (got ", fmt(center_of_mass), ")");
  if (!inertia.allFinite()) fail("inertia tensor must be finite");
  // Inertia: symmetric to round-off.
  const double scale = inertia.cwiseAbs().maxCoeff();
  if ((inertia - inertia.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) fail("inertia tensor must be symmetric");
  // Positive definite, and the moments obey I1 + I2 >= I3 (any permutation) as any body's do.
  Vec3 m;
  Mat3 axes;
  principal(m, axes);
  if (!(m.minCoeff() > 0.0)) fail("inertia tensor must be positive definite (principal moments ", fmt(m), " kg m^2)");
  const double tol = 1e-9 * m.maxCoeff();
  if (m[0] + m[1] < m[2] - tol || m[1] + m[2] < m[0] - tol || m[0] + m[2] < m[1] - tol)
    fail("principal moments ", fmt(m), " kg m^2 violate the triangle inequality I1 + I2 >= I3 of a physical body");
}

MassProperties MassProperties::rotated(const Mat3& r) const {
  MassProperties out = *this;
  out.center_of_mass = r * center_of_mass;
  out.inertia = r * inertia * r.transpose();
  return out;
}

// Parallel-axis theorem: I_p = I_c + m (|d|^2 1 - d d^T), d = c - p.
Mat3 MassProperties::inertia_about(const Vec3& p) const {
  const Vec3 d = center_of_mass - p;
  return inertia + mass * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
}

void MassProperties::principal(Vec3& moments, Mat3& axes) const {
  // Already diagonal: keep the frame (no permutation, no sign flips).
  const Mat3 off = inertia - Mat3(inertia.diagonal().asDiagonal());
  if (off.cwiseAbs().maxCoeff() == 0.0) {
    moments = inertia.diagonal();
    axes = Mat3::Identity();
    return;
  }
  // Symmetric eigen-decomposition (ascending moments); make the axes a proper rotation.
  Eigen::SelfAdjointEigenSolver<Mat3> solver(inertia);
  moments = solver.eigenvalues();
  axes = solver.eigenvectors();
  if (axes.determinant() < 0.0) axes.col(2) = -axes.col(2);
}

}  // namespace clumpdem
