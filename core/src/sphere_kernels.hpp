// Vector kernels for the per-body pass of plain spheres (one sphere at the COM, isotropic),
// four bodies at a time. Private to the core: world.cpp calls them, nothing else.
//
// Each kernel does exactly the arithmetic of World::kick_drift() (and, optionally, the second
// half kick of accumulate_kick()) for four consecutive bodies, operation for operation and
// without fused multiply-adds, so that its results equal the scalar path's bit for bit (the
// test VectorKernels.MatchScalarBitForBit holds it to that). It is compiled for AVX2 and
// chosen at run time when the processor has it.
#pragma once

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

}  // namespace clumpdem::detail
