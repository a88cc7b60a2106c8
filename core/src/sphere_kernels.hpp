// Vector kernels for the two hot loops of World::step() on plain spheres (one sphere at the
// COM, isotropic): the per-body pass and the contact law of sphere pairs, eight bodies or
// pairs at a time. Private to the core: world.cpp calls them, nothing else.
//
// Each kernel does exactly the arithmetic of the scalar path, operation for operation and
// without fused multiply-adds, so that its results equal the scalar path's bit for bit (the
// test VectorKernels.MatchScalarBitForBit holds it to that). They are compiled for AVX-512
// (eight lanes) and for AVX2 (four lanes, twice), and chosen at run time by what the
// processor has; without either, World keeps to the scalar path.
#pragma once

#include <cstdint>

namespace clumpdem::detail {

// Bodies and pairs per kernel call.
constexpr int kKernelBlock = 8;

// Eight consecutive plain-sphere bodies: pointers to the first of them in the World's arrays
// (Vec3 arrays as 24 doubles, quaternions as 32, per-body scalars as 8).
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

// Eight consecutive sphere-sphere candidate pairs between plain spheres, all of one material
// pair: their keys, the World's sphere and body arrays (whole, indexed by the keys), and
// their slots (at the first of the eight).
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
  // Out, 24 doubles each: per pair q, the torque of its force on i's body (about c_i) and on
  // j's (about c_j), x at [q], y at [8 + q], z at [16 + q].
  double* torque_i;
  double* torque_j;
};
// kKernelBlock consecutive sphere-wall candidate pairs of plain spheres, all of one material
// pair: as PairBlock, with the walls packed as 8 doubles each (point, normal, 2 unused).
struct WallBlock {
  const std::uint64_t* key;
  const double* sphere_position;
  const double* sphere_radius;
  const int* sphere_body;  // null when sphere s is body s
  const double* inv_mass;
  const double* contact_velocity;
  const double* contact_angular_velocity;
  const double* wall;
  double* xi;
  double* force;
  double* point;
  std::uint8_t* touching;
  double* torque;  // out, 24 doubles: x, y, z runs of the torque on each pair's body (about its centre)
};
// The contact-law parameters of the material pair (ContactInput's), and the time step.
struct PairLaw {
  double e_star, g_star, zeta_n, zeta_t, friction, tangential_root_ratio, dt;
  bool clamp_normal_force;
};

// The instruction set the kernels run with here: "avx512", "avx2", or "" (none: the scalar
// path only).
const char* sphere_kernels_isa();

// kick_drift() of the eight bodies, preceded by the second half kick of the previous step
// when `second_kick`; returns the largest of their squared displacements since the last
// rebuild. Only when sphere_kernels_isa() is not empty.
double kick_drift_spheres8(const SphereBlock& block, const double gravity[3], double h, bool second_kick);

// World::evaluate_contacts()'s sphere-sphere slot update (geometry, contact_law(), the slot's
// force, point, history and touching flag) for the eight pairs, bit for bit. Returns a mask
// with bit k set when pair k touches; the caller adds those forces (and torque_i, torque_j)
// to the bodies. Slots that do not touch get touching = 0 and xi = 0 (their force and point
// are not meaningful).
unsigned sphere_pairs8(const PairBlock& block, const PairLaw& law);

// The same for sphere-wall pairs (wall_contact() and the wall slot update).
unsigned sphere_walls8(const WallBlock& block, const PairLaw& law);

namespace avx2 {
double kick_drift_spheres8(const SphereBlock& block, const double gravity[3], double h, bool second_kick);
unsigned sphere_pairs8(const PairBlock& block, const PairLaw& law);
unsigned sphere_walls8(const WallBlock& block, const PairLaw& law);
}  // namespace avx2
namespace avx512 {
double kick_drift_spheres8(const SphereBlock& block, const double gravity[3], double h, bool second_kick);
unsigned sphere_pairs8(const PairBlock& block, const PairLaw& law);
unsigned sphere_walls8(const WallBlock& block, const PairLaw& law);
}  // namespace avx512

}  // namespace clumpdem::detail
