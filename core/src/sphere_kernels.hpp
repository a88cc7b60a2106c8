// Vector kernels for the per-body pass of plain spheres (one sphere at the COM, isotropic),
// four bodies at a time. Private to the core: world.cpp calls them, nothing else.
//
// Each kernel does exactly the arithmetic of World::kick_drift() (and, optionally, the second
// half kick of accumulate_kick()) for four consecutive bodies, operation for operation and
// without fused multiply-adds, so that its results equal the scalar path's bit for bit (the
// test VectorKernels.MatchScalarBitForBit holds it to that). It is compiled for AVX2 and
// chosen at run time when the processor has it.
#pragma once

#include <cstdint>

namespace clumpdem::detail {

// Four consecutive plain-sphere bodies: pointers to the first of them in the World's arrays
// (Vec3 arrays as 12 doubles, quaternions as 16, per-body scalars as 4).
struct SphereBlock {
  const double* force;
  const double* torque;
  const double* inv_mass;
  const double* inv_inertia;
  const double* rebuild_position;
  double* velocity;
  double* angular_momentum;
  double* position;
  double* sphere_position;
  double* contact_velocity;
  double* contact_angular_velocity;
  double* orientation;
};

// Whether this processor can run the AVX2 kernels (and this build has them).
bool sphere_kernels_available();

// kick_drift() of the four bodies, preceded by the second half kick of the previous step when
// `second_kick`; returns the largest of their squared displacements since the last rebuild.
double kick_drift_spheres4(const SphereBlock& block, const double gravity[3], double h, bool second_kick);

// Four consecutive sphere-sphere candidate pairs between plain spheres, all of one material
// pair: their keys, the World's sphere and body arrays (whole, indexed by the keys), and
// their slots (at the first of the four).
struct PairBlock {
  const std::uint64_t* key;
  const double* sphere_position;
  const double* sphere_radius;
  const int* sphere_body;  // null when sphere s is body s (a world of plain spheres only)
  const double* inv_mass;
  const double* contact_velocity;
  const double* contact_angular_velocity;
  double* xi;
  double* force;
  double* point;
  std::uint8_t* touching;
  double* torque_i;  // out, 12 doubles: per pair, the torque of its force on i's body (about c_i)
  double* torque_j;  // out, 12 doubles: the same on j's body (about c_j)
};
// The contact-law parameters of the material pair (ContactInput's), and the time step.
struct PairLaw {
  double e_star, g_star, zeta_n, zeta_t, friction, tangential_root_ratio, dt;
  bool clamp_normal_force;
};

// World::evaluate_contacts()'s sphere-sphere slot update (geometry, evaluate_contact(), the
// slot's force, point, history and touching flag) for the four pairs, bit for bit. Returns
// a mask with bit k set when pair k touches; the caller adds those forces to the bodies.
// Slots that do not touch get touching = 0 and xi = 0 (and force, point = 0).
int sphere_pairs4(const PairBlock& block, const PairLaw& law);

}  // namespace clumpdem::detail
