// The World's data in three parts, after MuJoCo's mjModel / mjData: the model (what is
// constant while the scene is not edited), the state (what a step advances) and the workspace
// (what a step derives and keeps between steps for speed). The stage functions of a step
// (core/src/world/stages.hpp) take the model by const reference: their signatures say what
// they change. Writers receive the model and the state.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <utility>
#include <vector>

#include "clumpdem/material.hpp"
#include "clumpdem/mesh_midphase.hpp"
#include "clumpdem/pair_law.hpp"
#include "clumpdem/sphere_tree.hpp"
#include "clumpdem/template.hpp"
#include "clumpdem/types.hpp"

namespace clumpdem {

// An infinite plane wall; the half-space on the side of `normal` is inside.
struct Wall {
  Vec3 point;    // m
  Vec3 normal;   // unit, pointing into the allowed region
  int material;  // index into World::materials()
};

// A triangle-mesh wall (World::add_mesh): the triangles in the mesh's own frame, that frame's
// pose, and the topology the contact rule reads (docs/method.md "Mesh walls"). Open surfaces
// are allowed; contacts are two-sided unless one_sided (then only on the side of the normals,
// (b - a) x (c - a) for a triangle (a, b, c)).
struct MeshWall {
  std::vector<Vec3> vertices;  // mesh frame, m
  std::vector<std::array<int, 3>> triangles;
  std::vector<Vec3> normals;                      // per triangle, unit, mesh frame
  std::vector<std::array<int, 3>> tri_edge;       // per triangle: the edges (a, b), (b, c), (c, a)
  std::vector<std::array<int, 2>> edge_vertex;    // per edge: its two vertices
  std::vector<int> edge_tri_first, edge_tri;      // per edge: its triangles (CSR)
  std::vector<int> vertex_tri_first, vertex_tri;  // per vertex: its triangles (CSR)
  Vec3 position = Vec3::Zero();                   // the mesh frame's origin in the world, m
  Quat orientation = quat_identity();             // and its orientation, (w, x, y, z)
  int material = 0;
  bool one_sided = false;
  double tolerance = 0.0;  // m: coplanarity and coincidence, 1e-9 x the mesh's bounding-box diagonal
  std::shared_ptr<const MeshMidphase> midphase;
};

// The rigid motion of a wall (World::set_wall_motion, set_wall_vibration, set_wall_path), as a
// transform of its pose when the motion was set (the base pose) over tau = t - start: a point x
// of the base pose is at c + d(tau) + R(tau) (x - c), c the centre. Its velocity at a world
// point p is d'(tau) + w(tau) x (p - c - d(tau)).
//   constant   d = v tau, R = exp(w tau) (closed form: no drift of a drum's axis)
//   vibration  d = A (sin(2 pi f tau + phase) - sin(phase)), R = I
//   path       d and R piecewise linear (slerp) between knots (tau_i, d_i, q_i), held before the
//              first and after the last
struct WallMotion {
  enum class Kind { none, constant, vibration, path };
  Kind kind = Kind::none;
  double start = 0.0;  // s
  Vec3 center = Vec3::Zero();
  Vec3 velocity = Vec3::Zero(), angular_velocity = Vec3::Zero();  // constant
  Vec3 amplitude = Vec3::Zero();                                  // vibration, m
  double frequency = 0.0, phase = 0.0;                            // vibration, Hz, rad
  std::vector<double> times;                                      // path: tau_i, s, increasing
  std::vector<Vec3> displacements;                                // path: d_i, m
  std::vector<Quat> rotations;                                    // path: q_i, unit
  // The base pose: a plane's point and normal, a mesh's frame.
  Vec3 base_point = Vec3::Zero(), base_normal = Vec3::UnitZ();
  Quat base_orientation = quat_identity();
};

// A wall's motion at one time: the transform (d, R as a unit quaternion) from its base pose,
// the velocity d' of the moving centre c + d, and the angular velocity.
struct WallKinematics {
  Vec3 displacement = Vec3::Zero();
  Quat rotation = quat_identity();
  Vec3 velocity = Vec3::Zero(), angular_velocity = Vec3::Zero();
  Vec3 center = Vec3::Zero();  // c + d, m
  // The surface velocity at world point p, m/s.
  Vec3 velocity_at(const Vec3& p) const { return velocity + angular_velocity.cross(p - center); }
};
// The kinematics of motion m at time t (core/src/world/wall_motion.cpp).
WallKinematics wall_kinematics_at(const WallMotion& m, double t);

// Periodic boundaries (World::set_periodic, docs/method.md "Periodic boundaries"): per axis
// whether it is periodic, and the cell [lower, upper) along it. An image offset (o_x, o_y, o_z),
// each in {-1, 0, 1}, is coded 9 (o_x + 1) + 3 (o_y + 1) + (o_z + 1); kNoImage (13) is none.
struct PeriodicCell {
  std::array<bool, 3> on{false, false, false};
  Vec3 lower = Vec3::Zero(), upper = Vec3::Zero();
  static constexpr std::uint8_t kNoImage = 13;
  bool any() const { return on[0] || on[1] || on[2]; }
  double length(int axis) const { return upper[axis] - lower[axis]; }
  // The translation of image `code`: sum of o_a L_a e_a, m.
  Vec3 shift(std::uint8_t code) const {
    const int o[3] = {code / 9 - 1, code / 3 % 3 - 1, code % 3 - 1};
    Vec3 s = Vec3::Zero();
    for (int a = 0; a < 3; ++a)
      if (on[a] && o[a] != 0) s[a] = o[a] * length(a);
    return s;
  }
  // The code of the image that brings a separation d (x_j - x_i) nearest to zero: o_a =
  // -round(d_a / L_a) on periodic axes, for |d_a| < 1.5 L_a (the caller's guarantee).
  std::uint8_t nearest_image(const Vec3& d) const {
    int code = 0;
    for (int a = 0; a < 3; ++a) {
      int o = 0;
      if (on[a]) {
        const double half = 0.5 * length(a);
        o = d[a] > half ? -1 : d[a] < -half ? 1 : 0;
      }
      code = 3 * code + o + 1;
    }
    return static_cast<std::uint8_t>(code);
  }
  Vec3 nearest(const Vec3& d) const { return d + shift(nearest_image(d)); }
  // x brought into the cell along the periodic axes; *cells: the cells it was moved by
  // (x_original = x_wrapped + cells L).
  Vec3 wrap(const Vec3& x, std::array<int, 3>* cells = nullptr) const {
    Vec3 w = x;
    for (int a = 0; a < 3; ++a) {
      int n = 0;
      if (on[a]) {
        const double l = length(a);
        n = static_cast<int>(std::floor((x[a] - lower[a]) / l));
        w[a] = x[a] - n * l;
        if (w[a] >= upper[a]) w[a] -= l, ++n;  // round-off at the faces
        if (w[a] < lower[a]) w[a] += l, --n;
      }
      if (cells) (*cells)[a] = n;
    }
    return w;
  }
};

// Per template: the midphase tree over its members (body frame), and for each member the
// other members it overlaps (CSR: overlap[overlap_first[i] .. overlap_first[i+1])) for the
// buried-contact filter (docs/method.md "Midphase and buried contacts").
struct TemplateMidphase {
  SphereTree tree;
  std::vector<int> overlap_first, overlap;
};

// What is constant while the scene is not edited: materials and the compiled interaction
// table, templates, walls, and the per-body and per-sphere constants.
struct WorldModel {
  Vec3 gravity = Vec3(0, 0, -9.81);
  double dt = 0.0;    // the time step in use (World::dt()), s; set when a step or a frame begins
  double skin = 0.0;  // the skin in use (World::effective_skin()), m; likewise

  std::vector<Material> materials;
  std::map<std::pair<int, int>, Interaction> interactions;  // (material, material), first <= second
  // The laws compiled per material pair, n_materials^2 (World::check_scene()); whether some
  // law has rolling, twisting or cohesion (the lists then hold their history and outputs) or
  // JKR; the largest distance at which a JKR contact breaks, m.
  std::vector<PairLaw> pair_table;
  bool extended = false, jkr = false;
  double jkr_reach = 0.0;

  std::vector<TemplatePtr> templates;
  std::vector<int> template_material;
  std::vector<TemplateMidphase> template_midphase;
  std::vector<double> template_center_radius;  // per template: largest |member centre|, m

  // Periodic boundaries (none by default).
  PeriodicCell periodic;

  std::vector<Wall> walls;        // the planes
  std::vector<double> wall_data;  // per plane: point, normal, 2 unused (the vector kernels' layout)
  std::vector<MeshWall> meshes;
  // Wall ids (what add_plane, add_box and add_mesh return, ContactRecord::wall) count planes and
  // meshes together in the order they were added: per plane and per mesh its id.
  std::vector<int> plane_wall_id, mesh_wall_id;
  int n_walls() const { return static_cast<int>(plane_wall_id.size() + mesh_wall_id.size()); }
  // Per wall id: whether it is a mesh, and its index among the planes or the meshes.
  std::vector<std::uint8_t> wall_is_mesh;
  std::vector<int> wall_index;
  // Per wall id, only once some wall moves (else empty): the motion, and the kinematics at the
  // time the poses were last placed (World::place_walls: the walls' point, normal and frame
  // above are then those of that time). `any_wall_moving`: some wall has a motion.
  std::vector<WallMotion> wall_motion;
  std::vector<WallKinematics> wall_kinematics;
  bool any_wall_moving = false;
  bool wall_moving(int id) const { return any_wall_moving && wall_motion[id].kind != WallMotion::Kind::none; }

  // Per body: template, first member sphere, 1 / mass, 1 / I1 (used if isotropic), whether it
  // is isotropic (I1 = I2 = I3), and whether it is one sphere centred at its COM (the fast
  // path: no rotation of members). The principal inertia and the largest member-centre
  // distance are the template's.
  std::vector<int> body_template, body_first_sphere;
  std::vector<double> body_inv_mass, body_inv_inertia;
  std::vector<std::uint8_t> body_isotropic, body_plain_sphere;
  // Per block of detail::kKernelBlock (8) consecutive bodies: whether all are plain spheres
  // with isotropic inertia, for the body kernel.
  std::vector<std::uint8_t> plain_block;
  // Per body: frozen (lost from the domain box, World::set_domain): at rest, not integrated.
  // Empty while no body is.
  std::vector<std::uint8_t> body_frozen;
  bool frozen(int body) const { return !body_frozen.empty() && body_frozen[body]; }

  // Per member sphere in the world: radius, owning body, material.
  std::vector<double> sphere_radius;
  std::vector<int> sphere_body, sphere_material;
  double min_sphere_radius = std::numeric_limits<double>::infinity();
  bool spheres_are_bodies = false;  // every body a plain sphere: sphere s is body s

  int n_bodies() const { return static_cast<int>(body_template.size()); }
  int n_spheres() const { return static_cast<int>(sphere_radius.size()); }
  const PairLaw& pair_law(int mat_a, int mat_b) const { return pair_table[mat_a * materials.size() + mat_b]; }
  // 1 / (the smallest principal moment of inertia) of a body, 1/(kg m^2).
  double body_max_inv_inertia(int body) const;
};

// Candidate pairs (neighbour list) in structure-of-arrays form, sorted by key, with the
// contact history and the last force (for contacts()). The contact point is not kept:
// contacts() forms it again from the sphere centres, which between steps are those the last
// evaluation saw.
struct PairList {
  std::vector<std::uint64_t> key;  // (sphere a << 32) | sphere b, a < b; or (sphere << 32) | wall
  std::vector<Vec3> xi;            // tangential displacement, m
  std::vector<Vec3> force;         // last force on the b side (the sphere for walls), N
  std::vector<std::uint8_t> touching;
  // Only while some law has rolling, twisting or cohesion (WorldModel::extended), else empty:
  // the epsd spring couple (N m) and marshall twist (rad), history like xi; and the last
  // evaluation's couples on the b side (rolling + twisting, and the twisting part alone) and
  // cohesive normal force, like `force`.
  std::vector<Vec3> rolling, couple, twisting_couple;
  std::vector<double> twisting, cohesion;
  bool extended = false;  // the arrays above are held
  std::size_t size() const { return key.size(); }
  // Only the touching slots kept (keys, history), the others returned.
  void keep_touching();
  // New keys (sorted) become the list, `keys` is left empty; the history of keys also in the
  // old list is carried over. The forces are taken afresh (zero).
  void replace_keys(std::vector<std::uint64_t>& keys);
};

// One contact of a sphere with a mesh as the contact rule finds it (stages::mesh_hits()), in the
// mesh frame: the closest point on the surface, the
// unit normal from it to the sphere centre, the distance, the feature (kind 0 face: triangle id;
// 1 edge: edge id; 2 vertex: vertex id) and the triangle it came from.
struct MeshHit {
  Vec3 point, normal;
  double distance;
  int kind, feature, triangle;
};

// Sphere-mesh candidates (neighbour lists, at rebuilds): per (sphere << 32) | mesh key, sorted,
// the triangles within the skin, sorted: triangle[first[k] .. first[k + 1]).
struct MeshCandidates {
  std::vector<std::uint64_t> key;
  std::vector<long> first{0};
  std::vector<int> triangle;
  std::size_t size() const { return key.size(); }
};

// The contacts of spheres with mesh walls at the last evaluation, in key order; a key
// ((sphere << 32) | mesh) may have several (a sphere in a corner), each with its own history
// (carried from step to step by the nearest normal, so across the triangles' seams). `list`
// holds the key, history and forces as for the planes; beside it the world-frame normal (from
// the mesh to the sphere), the contact point and the overlap.
struct MeshContacts {
  PairList list;
  std::vector<Vec3> normal, point;
  std::vector<double> overlap;
  std::size_t size() const { return list.size(); }
};

// What a step advances: time, the bodies' poses and momenta, the forces at the current time,
// the member spheres' centres, and the contact history.
struct WorldState {
  double time = 0.0;
  long steps = 0;
  std::vector<Vec3> position, velocity, angular_momentum;
  std::vector<Quat> orientation;
  std::vector<Vec3> force, torque;  // contact + external, at `time`
  // External loads, one per body; empty while every load is +0 (none set yet, or only +0
  // ones), which is what they would hold.
  std::vector<Vec3> external_force, external_torque;
  bool external_loads = false;  // some body has a non-zero external load (implies stored)
  // Whether the body pass has zeroed force and torque for the contact pass to sum into.
  bool forces_cleared = false;
  std::vector<Vec3> sphere_position;
  // Velocities the contact law sees at t + h: v(t) + a(t) h and w from L(t) + T(t) h.
  std::vector<Vec3> contact_velocity, contact_angular_velocity;
  PairList sphere_pairs, wall_pairs;
  // Periodic boundaries only (else empty): per sphere pair, the image of its sphere b that is
  // near its sphere a (PeriodicCell codes; fixed between rebuilds); per body, the cells it was
  // moved by when wrapped at rebuilds (its unwrapped position is x + image L).
  std::vector<std::uint8_t> sphere_pair_image;
  std::vector<std::array<int, 3>> image;
  // A point x of sphere pair k's second sphere (or its body) as the pair sees it: x, or its
  // image near the first sphere.
  Vec3 seen(const WorldModel& model, std::size_t k, const Vec3& x) const {
    return sphere_pair_image.empty() || sphere_pair_image[k] == PeriodicCell::kNoImage
               ? x
               : Vec3(x + model.periodic.shift(sphere_pair_image[k]));
  }
  MeshCandidates mesh_candidates;
  MeshContacts mesh_contacts;

  // w = R (R^T L / I~), derived from L and q: computed when asked for, not every step; empty
  // (not held) from the start of a step until asked for again.
  const std::vector<Vec3>& angular_velocity(const WorldModel& model) const;
  void release_angular_velocity();
  mutable std::vector<Vec3> angular_velocity_cache;
  mutable bool angular_velocity_valid = true;
};

// The bodies' positions as reported (World::body_position, the writers): inside the periodic
// cell along its axes (the state's may have left it since the last rebuild by up to half the
// skin), and with `image` (if not null) each body's cells from its unwrapped position: x_unwrapped
// = x + image L. Without periodic boundaries the state's positions and zero images.
void cell_positions(const WorldModel& model, const WorldState& state, std::vector<Vec3>& position,
                    std::vector<std::array<int, 3>>* image = nullptr);

// The contact loads on every wall (by wall id) at the last evaluation: the total force (minus the
// forces its contacts put on the spheres), N, and its torque about the world origin, N m (the
// contact couples included); about a point a: torque - a x force (core/src/world/queries.cpp).
void wall_loads(const WorldModel& model, const WorldState& state, std::vector<Vec3>& force, std::vector<Vec3>& torque);

// Wall-clock seconds spent in each stage of step() (docs/performance.md "Where the time goes").
struct StageTimes {
  double bodies = 0.0;          // per body: force and torque sums, half kicks, drift, members
  double broadphase = 0.0;      // body boxes and the broadphase back end (at rebuilds)
  double neighbor_lists = 0.0;  // midphase, sphere pair lists, history carry-over (at rebuilds)
  double contacts = 0.0;        // the contact law over every candidate pair
  double output = 0.0;          // writers
  double guards = 0.0;          // the run-time guards' checks during steps (docs/method.md)
  long steps = 0;
};

// What a step derives and keeps between steps: the pose at the last neighbour rebuild, the
// partition of the contact pass, the vector kernels' block tables, the stage timers.
struct WorldWorkspace {
  // Pose at the last neighbour rebuild; the orientations only once some body has a member
  // centre off its COM (template_center_radius > 0), else empty.
  std::vector<Vec3> rebuild_position;
  std::vector<Quat> rebuild_orientation;
  double built_skin = 0.0;
  long rebuilds = 0;
  // The partition of the contact pass (build_contact_partition()): range r takes the bodies
  // [range_body[r], range_body[r + 1]) and the sphere and wall pairs from range_pair[r] and
  // range_wall[r] whose (first) body is among them. Cross pairs (second body in a later
  // range): cross_pair, grouped by range from cross_first[r], with whether they touch and
  // their contact points (cross_touching, cross_point); those reaching into range r:
  // cross_in[cross_in_first[r] ..), indices into cross_pair. Built for contact_ranges ranges
  // (0: stale).
  int contact_ranges = 0;
  std::vector<int> range_body;
  std::vector<long> range_pair, range_wall, cross_pair, cross_first, cross_in, cross_in_first;
  std::vector<std::uint8_t> cross_touching;
  std::vector<Vec3> cross_point;
  // Per block of detail::kKernelBlock (8) sphere pairs: the pair_table index when the vector
  // kernel may take it (plain spheres, one material pair, a kernel law), else -1.
  std::vector<int> pair_block_law;
  std::vector<int> wall_block_law;                  // the same for blocks of sphere-wall pairs
  std::map<std::uint64_t, double> group_stiffness;  // body-pair damping: sum of sqrt(R* d) per group
  // Moving walls: their kinematics at the last rebuild, and per wall the radius about its centre
  // within which its motion matters (World::note_walls_at_rebuild).
  std::vector<WallKinematics> rebuild_wall_kinematics;
  std::vector<double> wall_reach;
  // Scratch of the mesh contacts (their capacity kept from step to step): the lists being
  // filled (swapped with WorldState::mesh_contacts), one sphere's hits and their normals.
  MeshContacts mesh_spare;
  std::vector<MeshHit> mesh_hits;
  std::vector<Vec3> mesh_normals;
  StageTimes stage_times;
};

}  // namespace clumpdem
