// Vector kernels for the hot loops of World::step() on plain spheres (one sphere at the
// COM, isotropic): the per-body pass and the contact law of sphere-sphere and sphere-wall
// pairs, eight bodies or pairs at a time. Private to the core: the World's stages call them, nothing
// else.
//
// Each kernel does exactly the arithmetic of the scalar path, operation for operation and
// without fused multiply-adds, so that its results equal the scalar path's bit for bit (the
// test VectorKernels.MatchScalarBitForBit holds it to that). They are compiled for AVX-512
// (eight lanes) and for AVX2 (four lanes, twice), and chosen at run time by what the
// processor has; without either, World keeps to the scalar path.
#pragma once

#include <cstdint>

#include "clumpdem/pair_law.hpp"

namespace clumpdem::detail {

// Bodies and pairs per kernel call.
constexpr int kKernelBlock = 8;

// kKernelBlock consecutive plain-sphere bodies: pointers to the first of them in the World's arrays
// (Vec3 arrays as 24 doubles, quaternions as 32, per-body scalars as 8).
struct SphereBlock {
  double* force;  // read, then zeroed when `clear` (the step's contact loop sums into it next)
  double* torque;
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

// kKernelBlock consecutive sphere-sphere candidate pairs between plain spheres: their keys,
// the World's sphere and body arrays (whole, indexed by the keys), and their slots (history
// and touching flags, at the first of them; or, for the law pass, the whole history array).
struct PairBlock {
  const std::uint64_t* key;
  const double* sphere_position;
  const double* sphere_radius;
  const int* sphere_body;  // null when sphere s is body s (a world of plain spheres only)
  const double* inv_mass;
  const double* contact_velocity;
  const double* contact_angular_velocity;
  double* xi;
  std::uint8_t* touching;
  // For laws with rolling, twisting or cohesion (PairLaw::extended), else unused: the bodies'
  // angular momenta and 1 / I, and the epsd and marshall history (at the block, or whole for the
  // law pass, as xi).
  const double* angular_momentum = nullptr;
  const double* inv_inertia = nullptr;
  double* rolling = nullptr;
  double* twisting = nullptr;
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
  double* point;  // out, 24 doubles: the contact point of each pair (x, y, z), not kept by the World
  std::uint8_t* touching;
  double* torque;  // out, 24 doubles: x, y, z runs of the torque on each pair's body (about its centre)
  // For extended laws, as PairBlock's, all at the block: history in and out, and the couples on
  // the sphere (rolling + twisting, and twisting alone) and the cohesive force out.
  const double* angular_momentum = nullptr;
  const double* inv_inertia = nullptr;
  double* rolling = nullptr;
  double* twisting = nullptr;
  double* couple = nullptr;
  double* twisting_couple = nullptr;
  double* cohesion = nullptr;
};
// The instruction set the kernels run with here: "avx512", "avx2", or "" (none: the scalar
// path only).
const char* sphere_kernels_isa();

// kick_drift() of the eight bodies, preceded by the second half kick of the previous step
// when `second_kick`; returns the largest of their squared displacements since the last
// rebuild. Only when sphere_kernels_isa() is not empty.
double kick_drift_spheres8(const SphereBlock& block, const double gravity[3], double h, bool second_kick, bool clear);

// The contact pass's sphere-wall slot update (wall_contact(), the law, the slot's force,
// history and touching flag, and the contact point) for the block's pairs, bit for bit. Returns
// a mask with bit k set when pair k touches; the caller adds those forces (and `torque`) to
// the bodies. Slots that do not touch get touching = 0 and xi = 0 (their force and point are
// not meaningful).
unsigned sphere_walls8(const WallBlock& block, const PairLaw& law, double dt);

// The sphere-pair update in two passes, so that the contact law runs on full vectors of
// touching pairs only: sphere_pair_geometry8() tests a block and appends its touching pairs
// (pair index and key) to a TouchingPairs; sphere_pair_law8() evaluates entries
// [offset, offset + 8) of it (all valid: the caller pads with copies of the last) and leaves
// the results in its output columns; the caller copies them into the slots, in order.
struct TouchingPairs {
  static constexpr int kCapacity = 128 + kKernelBlock;  // one chunk of 128 pairs, and padding
  int n = 0;
  std::uint64_t key[kCapacity];
  std::int64_t pair[kCapacity];
  // Outputs: force on j, contact point, new history, torques on i's and j's bodies; for
  // extended laws also the new epsd and marshall history, the couples on j (rolling + twisting,
  // twisting alone) and the cohesive force.
  double force[3][kCapacity], point[3][kCapacity], xi[3][kCapacity], torque_i[3][kCapacity], torque_j[3][kCapacity];
  double rolling[3][kCapacity], couple[3][kCapacity], twisting_couple[3][kCapacity], twisting[kCapacity],
      cohesion[kCapacity];
};
// Geometry of the block's pairs (PairBlock: key, sphere_position, sphere_radius, xi and
// touching at the block; first: the block's first pair index): sets the touching flags,
// zeroes the history of pairs that came apart, appends the touching ones; returns their mask.
unsigned sphere_pair_geometry8(const PairBlock& block, long first, TouchingPairs& out);
// The law for entries [offset, offset + 8) (PairBlock: the whole arrays, xi at pair 0).
void sphere_pair_law8(const PairBlock& arrays, const PairLaw& law, double dt, TouchingPairs& pairs, int offset);

namespace avx2 {
double kick_drift_spheres8(const SphereBlock& block, const double gravity[3], double h, bool second_kick, bool clear);
unsigned sphere_walls8(const WallBlock& block, const PairLaw& law, double dt);
unsigned sphere_pair_geometry8(const PairBlock& block, long first, TouchingPairs& out);
void sphere_pair_law8(const PairBlock& arrays, const PairLaw& law, double dt, TouchingPairs& pairs, int offset);
}  // namespace avx2
namespace avx512 {
double kick_drift_spheres8(const SphereBlock& block, const double gravity[3], double h, bool second_kick, bool clear);
unsigned sphere_walls8(const WallBlock& block, const PairLaw& law, double dt);
unsigned sphere_pair_geometry8(const PairBlock& block, long first, TouchingPairs& out);
void sphere_pair_law8(const PairBlock& arrays, const PairLaw& law, double dt, TouchingPairs& pairs, int offset);
}  // namespace avx512

}  // namespace clumpdem::detail
