// The stages of World::step() (world.cpp reads as their table of contents), each a function of
// the model (const), the state and the workspace (clumpdem/world_data.hpp), in a file of its
// own:
//   integrate.cpp          half kicks and drift (the quaternion leapfrog), member spheres
//   neighbor_lists.cpp     body boxes, broadphase, midphase, sphere and wall pair lists
//   contact_partition.cpp  the ranges of bodies and pairs the contact pass runs in parallel
//   contact_pass.cpp       the contact law over every candidate pair, force and torque sums
//   mesh_walls.cpp         mesh walls: their topology, sphere-mesh candidates, the contact rule
// Private to the core.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "clumpdem/broadphase.hpp"
#include "clumpdem/mesh.hpp"
#include "clumpdem/world_data.hpp"

namespace clumpdem::stages {

// What a step reads from the World's settings, fixed for the step.
struct StepOptions {
  double h = 0.0;        // time step, s
  double skin = 0.0;     // Verlet skin in use, m
  int threads = 1;       // OpenMP threads
  bool kernels = false;  // vector kernels allowed and available
  bool filter_buried = true;
  bool body_pair_damping = false;
};

// OpenMP loops over bodies or pairs: static partition, `threads` threads, and serial below
// kParallelMin items, where a parallel region costs more than it saves. The partition never
// changes a result (every item is computed by the same code), so this is for speed only.
constexpr long kParallelMin = 1024;
#ifdef CLUMPDEM_OPENMP
#define CLUMPDEM_PRAGMA(x) _Pragma(#x)
#define CLUMPDEM_PARALLEL_FOR(count) \
  CLUMPDEM_PRAGMA(omp parallel for schedule(static) num_threads(threads) if (threads > 1 && (count) >= kParallelMin))
#define CLUMPDEM_PARALLEL_FOR_MAX(count, var)                                                                        \
  CLUMPDEM_PRAGMA(omp parallel for schedule(static) num_threads(threads) if (threads > 1 && (count) >= kParallelMin) \
                      reduction(max : var))
#else
#define CLUMPDEM_PARALLEL_FOR(count)
#define CLUMPDEM_PARALLEL_FOR_MAX(count, var)
#endif

// Neighbour-list keys: (first << 32) | second.
inline std::uint64_t pair_key(int a, int b) {
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
}
inline int key_first(std::uint64_t k) { return static_cast<int>(k >> 32); }
inline int key_second(std::uint64_t k) { return static_cast<int>(k & 0xffffffffu); }

// The bit patterns of a's and b's components OR-ed together (no floating-point compares).
inline std::uint64_t or_bits(const Vec3& a, const Vec3& b) {
  std::uint64_t bits = 0;
  for (int k = 0; k < 3; ++k) {
    std::uint64_t x, y;
    std::memcpy(&x, &a[k], sizeof x);
    std::memcpy(&y, &b[k], sizeof y);
    bits |= x | y;
  }
  return bits;
}
// Whether any component of a or b is non-zero (+0 and -0 count as zero): sign bits dropped.
inline bool any_nonzero(const Vec3& a, const Vec3& b) { return (or_bits(a, b) & 0x7fffffffffffffffull) != 0; }
// Whether any bit of a or b is set: false only when every component is +0.
inline bool any_bits(const Vec3& a, const Vec3& b) { return or_bits(a, b) != 0; }

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Runs f() and adds its wall-clock seconds to `total`; returns what f() returns.
template <class F>
auto timed(double& total, F&& f) {
  const Clock::time_point t0 = Clock::now();
  if constexpr (std::is_void_v<decltype(f())>) {
    f();
    total += seconds_since(t0);
  } else {
    auto result = f();
    total += seconds_since(t0);
    return result;
  }
}

// --- integrate.cpp -----------------------------------------------------------------------------
// The per-body pass: the second half kick of the previous step (when `second_kick`), the first
// half kick and drift of this one, the member spheres, and (without external loads) the forces
// zeroed for the contact pass to sum into. Returns the largest squared displacement of a member
// since the last rebuild.
double body_pass(const WorldModel& model, WorldState& state, const WorldWorkspace& work, const StepOptions& opt,
                 bool second_kick);
// The second half kick of every body: v(t + h), L(t + h).
void second_half_kicks(const WorldModel& model, WorldState& state, const StepOptions& opt);
// Member sphere centres of every body from its pose; the largest squared displacement since the
// last rebuild.
void place_spheres(const WorldModel& model, WorldState& state);
double largest_displacement(const WorldModel& model, const WorldState& state, const WorldWorkspace& work);
// Time and step counter at the end of a step; w(t + h) is derived again when asked for.
void finish_step(WorldState& state, double h);
// World-frame angular velocity from world-frame angular momentum: w = R (R^T L / I~).
Vec3 angular_velocity_of(const Quat& q, const Vec3& l, const Vec3& inertia);

// --- neighbor_lists.cpp ------------------------------------------------------------------------
// Whether the lists must be rebuilt before the next contact pass: some member centre may have
// moved half the skin (moved_sq: the largest squared displacement since the last rebuild), or
// the skin changed.
bool rebuild_due(const WorldWorkspace& work, double skin, double moved_sq);
// A rebuild in two stages. find_body_pairs: the old lists cut to their touching slots (their
// forces returned: scratch at a rebuild), then skin-enlarged body boxes to the broadphase.
// build_pair_lists: the sphere pairs and sphere-wall pairs of those bodies within the skin
// (midphase for clumps), the contact history carried over by key, the kernels' block tables.
struct BodyPairs {
  std::vector<std::pair<int, int>> pairs;
  std::size_t old_sphere_pairs = 0, old_wall_pairs = 0;  // the old lists' sizes (for reserving)
};
BodyPairs find_body_pairs(const WorldModel& model, WorldState& state, BroadPhase& broadphase, const StepOptions& opt);
void build_pair_lists(const WorldModel& model, WorldState& state, WorldWorkspace& work, const StepOptions& opt,
                      BodyPairs& candidates);

// --- contact_partition.cpp ---------------------------------------------------------------------
void build_contact_partition(const WorldModel& model, const WorldState& state, WorldWorkspace& work, int ranges);

// --- contact_pass.cpp --------------------------------------------------------------------------
// The contact law of every candidate pair at the current positions and contact velocities, the
// forces and torques summed per body (from its external load).
void evaluate_contacts(const WorldModel& model, WorldState& state, WorldWorkspace& work, const StepOptions& opt);

// --- scene.cpp -------------------------------------------------------------------------------
// q normalised (scaled first where |q|^2 would overflow or underflow); std::invalid_argument
// "<what> must be a finite, non-zero quaternion (got (...))" otherwise.
Quat unit_quaternion(const Quat& q, const std::string& what);

// --- mesh_walls.cpp ----------------------------------------------------------------------------
// A mesh wall from a mesh (vertices scaled by `scale`, in the frame posed at position and
// orientation): std::invalid_argument for bad input; the midphase built (brute force if null).
MeshWall make_mesh_wall(const TriangleMesh& mesh, double scale, const Vec3& position, const Quat& orientation,
                        int material, bool one_sided, std::shared_ptr<MeshMidphase> midphase);
// The contacts of a sphere centred at c (mesh frame) with the candidate triangles tris[0 .. n)
// (ascending), those closer than `reach`: every face hit, then one hit per edge or vertex
// unless the surface around it lies behind the tangent plane of a kept hit (docs/method.md
// "Mesh walls").
void mesh_hits(const MeshWall& mesh, const Vec3& c, double reach, const int* tris, int n_tris,
               std::vector<MeshHit>& out);
// The sphere-mesh candidates within the skin (at a neighbour rebuild).
void build_mesh_candidates(const WorldModel& model, WorldState& state, double skin);

}  // namespace clumpdem::stages
