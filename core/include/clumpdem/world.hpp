// The simulation world: bodies (clumps) instanced from templates, walls, material-pair
// interactions, the broadphase, the integrator and the writers.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "clumpdem/broadphase.hpp"
#include "clumpdem/material.hpp"
#include "clumpdem/sphere_tree.hpp"
#include "clumpdem/template.hpp"
#include "clumpdem/types.hpp"
#include "clumpdem/writer.hpp"

namespace clumpdem {

// An infinite plane wall; the half-space on the side of `normal` is inside.
struct Wall {
  Vec3 point;      // m
  Vec3 normal;     // unit, pointing into the allowed region
  int material;    // index into World::materials()
};

// One active contact, as reported by World::contacts().
struct ContactRecord {
  int body_a, body_b;      // body indices; body_b = -1 for a wall contact
  int sphere_a, sphere_b;  // member indices within the bodies; sphere_b = -1 for a wall
  int wall;                // wall index, or -1 for a sphere-sphere contact
  Vec3 point;              // contact point, m
  Vec3 normal;             // unit normal pointing into body_a (from the contact to a's sphere)
  double overlap;          // m
  Vec3 force;              // force on body_a, N (force . normal > 0 is compressive)
  // Couples on body_a from the rolling and twisting sub-models, N m, and the cohesive part of
  // the normal force, N (<= 0: force . normal includes it); zero with the default law.
  Vec3 rolling_torque = Vec3::Zero(), twisting_torque = Vec3::Zero();
  double cohesion_force = 0.0;
};

// How many contacts are active, as World::count_contacts() reports them.
struct ContactCounts {
  long sphere_sphere = 0;  // touching sphere pairs of two different bodies
  long sphere_wall = 0;    // touching sphere-wall pairs
};

class World {
 public:
  explicit World(const Vec3& gravity = Vec3(0, 0, -9.81));
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // --- scene -------------------------------------------------------------------------------
  // Contact parameters of a material pair (order irrelevant); replaces an earlier setting.
  // The interaction is validated here (Interaction::validate()).
  void set_interaction(const Material& a, const Material& b, const Interaction& interaction);
  // A plane through `point` with inward `normal` (normalised here). Returns the wall index.
  int add_plane(const Vec3& point, const Vec3& normal, const Material& material);
  // Six inward-facing planes bounding lower <= x <= upper. Returns the first wall index.
  int add_box(const Vec3& lower, const Vec3& upper, const Material& material);
  // A body at centre of mass `position` (m) with the principal frame at `orientation`
  // ((w, x, y, z), normalised here), velocity (m/s) and angular velocity (rad/s, world frame).
  // Returns the body index.
  int add_body(const TemplatePtr& tmpl, const Vec3& position, const Quat& orientation = quat_identity(),
               const Vec3& velocity = Vec3::Zero(), const Vec3& angular_velocity = Vec3::Zero());
  // A constant external force (N) and torque (N m), world frame, on one body.
  void set_external_load(int body, const Vec3& force, const Vec3& torque);
  // Replaces the broadphase. The default is the core's uniform grid (GridBroadPhase), the
  // fastest of the back ends measured (docs/performance.md "Broadphase back ends").
  void set_broadphase(std::unique_ptr<BroadPhase> broadphase);
  const BroadPhase& broadphase() const { return *broadphase_; }

  // --- time step ---------------------------------------------------------------------------
  // The time step, s. Until set, a safe default: half the stability bound.
  double dt() const;
  void set_dt(double dt);
  // The largest time step accepted when check_time_step is on: 0.2 x the smallest Rayleigh
  // time of the member spheres in the scene (method.md section 4), and 0.2 x the half period
  // of each given spring stiffness (hooke k_n, epsd k_r) on the bodies it acts on; +inf
  // without bodies.
  double stability_bound() const;
  std::string stability_bound_reason() const;
  bool check_time_step = true;
  // Verlet skin, m: neighbour lists are rebuilt when a sphere may have moved skin/2.
  // Default (when <= 0): 0.2 x the smallest member radius, or twice the largest distance at
  // which a JKR contact in tension breaks if that is more (a given skin must exceed it).
  double skin = 0.0;
  // The skin in use, m: `skin` if > 0, else the default.
  double effective_skin() const;
  // Buried contacts (a member's surface point on the contact normal lies inside another
  // member of its own clump, docs/method.md "Midphase and buried contacts") produce no force
  // and are not reported by contacts() when true (the default).
  bool filter_buried_contacts = true;
  // Body-pair damping (option, default off): the sphere contacts between two bodies (or a body
  // and a wall) share the damping of one contact of their summed stiffness, so that a clump
  // touching with many spheres keeps the requested restitution (docs/method.md).
  bool body_pair_damping = false;
  // Threads used by step() (OpenMP). Trajectories are bit for bit the same for any count:
  // every per-pair and per-body result is computed by the same code whatever the partition,
  // and each body sums its contacts in a fixed order (docs/performance.md "Threads").
  int threads = 1;
  // Whether the engine was built with OpenMP (otherwise threads > 1 is refused).
  static bool has_openmp();
  // Whether step() may run the per-body pass of plain spheres and the contact law of their
  // sphere-sphere and sphere-wall pairs eight at a time in vector kernels (AVX-512 or AVX2,
  // whichever the processor has; CLUMPDEM_VECTOR_KERNELS=avx2|none caps it). The kernels do
  // the scalar path's arithmetic operation for operation, so the trajectory is the same bit for
  // bit either way; off is for testing that.
  bool vector_kernels = true;
  // Whether this processor and build have the kernels, and which: "avx512", "avx2" or "".
  static bool has_vector_kernels();
  static std::string vector_kernel_isa();

  // --- running -----------------------------------------------------------------------------
  void step(long n = 1);
  // Runs round(duration / dt) steps.
  void run(double duration);
  // Frames at the current time and then every `every` seconds of simulated time.
  void add_writer(std::shared_ptr<Writer> writer, double every);
  // Ends and removes every writer (their files are complete after this).
  void close_writers();

  // --- state (read-only views; body frame = template principal frame) -----------------------
  double time() const { return time_; }
  long step_count() const { return steps_; }
  const Vec3& gravity() const { return gravity_; }
  int n_bodies() const { return static_cast<int>(body_template_.size()); }
  int n_spheres() const { return static_cast<int>(sphere_radius_.size()); }
  const std::vector<Vec3>& body_position() const { return position_; }              // (N x 3), m
  const std::vector<Quat>& body_orientation() const { return orientation_; }        // (N x 4), (w,x,y,z)
  const std::vector<Vec3>& body_velocity() const { return velocity_; }              // (N x 3), m/s
  // (N x 3), rad/s, derived from L and q when asked for; the reference holds until the next
  // step() or add_body() (ask again after those).
  const std::vector<Vec3>& body_angular_velocity() const;
  const std::vector<Vec3>& body_angular_momentum() const { return angular_momentum_; }  // (N x 3), kg m^2/s
  const std::vector<Vec3>& body_force() const { return force_; }    // contact + external, N
  const std::vector<Vec3>& body_torque() const { return torque_; }  // about the COM, N m
  const std::vector<int>& body_template() const { return body_template_; }  // (N), index into templates()
  const std::vector<TemplatePtr>& templates() const { return templates_; }
  const std::vector<Material>& materials() const { return materials_; }
  const std::vector<Wall>& walls() const { return walls_; }
  // Interactions set so far, keyed by (material index, material index), first <= second.
  const std::map<std::pair<int, int>, Interaction>& interactions() const { return interactions_; }
  // World-space member spheres: (n_spheres x 3) m, (n_spheres) m, owning body.
  const std::vector<Vec3>& sphere_position() const { return sphere_position_; }
  const std::vector<double>& sphere_radius() const { return sphere_radius_; }
  const std::vector<int>& sphere_body() const { return sphere_body_; }

  // A 64-bit FNV-1a hash of the bits of the dynamic state: time and step count, every body's
  // position, orientation, velocity and angular momentum, and the contact history (the
  // neighbour lists' keys, touching flags and springs). Two runs agree bit for bit when their
  // hashes agree (determinism tests; as Box2D's world hash).
  std::uint64_t state_hash() const;

  // Translational + rotational kinetic energy, J.
  double kinetic_energy() const;
  // Gravitational potential energy -m g . x summed over bodies, J.
  double potential_energy() const;
  // Active contacts at the current state.
  std::vector<ContactRecord> contacts() const;
  // The numbers of those contacts (sphere-sphere ones between different bodies, sphere-wall
  // ones) without building the records.
  ContactCounts count_contacts() const;
  // How many times the neighbour lists (and so the broadphase) were rebuilt.
  long neighbor_rebuilds() const { return rebuilds_; }
  // Candidate pairs in the neighbour lists: each is one sphere-sphere (or sphere-wall)
  // distance test per step in the contact loop.
  long sphere_pair_candidates() const { return static_cast<long>(sphere_pairs_.size()); }
  long wall_pair_candidates() const { return static_cast<long>(wall_pairs_.size()); }

  // Wall-clock seconds spent in each stage of step() (docs/performance.md "Where the time goes").
  struct StageTimes {
    double bodies = 0.0;          // per body: force and torque sums, half kicks, drift, members
    double broadphase = 0.0;      // body boxes and the broadphase back end (at rebuilds)
    double neighbor_lists = 0.0;  // midphase, sphere pair lists, history carry-over (at rebuilds)
    double contacts = 0.0;        // the contact law over every candidate pair
    double output = 0.0;          // writers
    long steps = 0;
  };
  const StageTimes& stage_times() const { return stage_times_; }
  void reset_stage_times() { stage_times_ = StageTimes{}; }

 private:
  // Candidate pairs (neighbour list) in structure-of-arrays form, sorted by key, with the
  // tangential history and the last force (for contacts()). The contact point is not kept:
  // contacts() forms it again from the sphere centres, which between steps are those the
  // last evaluation saw.
  struct PairList {
    std::vector<std::uint64_t> key;  // (sphere a << 32) | sphere b, a < b; or (sphere << 32) | wall
    std::vector<Vec3> xi;            // tangential displacement, m
    std::vector<Vec3> force;         // last force on the b side (the sphere for walls), N
    std::vector<std::uint8_t> touching;
    // Only while some law has rolling, twisting or cohesion (World::extended_), else empty:
    // the epsd spring couple (N m) and marshall twist (rad), history like xi; and the last
    // evaluation's couples on the b side (rolling + twisting, and the twisting part alone)
    // and cohesive normal force, like `force`.
    std::vector<Vec3> rolling, couple, twisting_couple;
    std::vector<double> twisting, cohesion;
    std::size_t size() const { return key.size(); }
    bool extended = false;  // the arrays above are held
    // Only the touching slots kept (keys, history), the others returned.
    void keep_touching();
    // New keys (sorted) become the list, `keys` is left empty; the history of keys also in the
    // old list is carried over. The forces are taken afresh (zero).
    void replace_keys(std::vector<std::uint64_t>& keys);
  };
  int material_index(const Material& m);
  std::pair<double, std::string> stability_bound_and_reason(bool explain) const;
  void check_inside_walls(int body) const;
  void check_scene();
  // Scene checks and the forces at the current state; `stepping`: steps follow (the derived
  // angular velocities may then be released once used).
  void prepare(bool stepping);
  void release_angular_velocity();
  void prepare_bodies();
  void update_spheres(int body);
  double squared_displacement_since_rebuild(int body) const;
  bool rebuild_due(double moved_sq) const;
  void finish_step(double h);
  void rebuild_neighbors();
  void build_neighbor_lists();
  void build_contact_partition(int ranges);
  void build_pair_blocks();
  void evaluate_contacts();
  double kick_drift(int body, double h);
  void second_half_kick(int body, double h);
  double kick_drift_block(int block, double h, bool second_kick, bool kernels);
  bool frame_due(double t) const;
  void write_due_frames();
  const PairLaw& pair_law(int mat_a, int mat_b) const;
  // 1 / (the smallest principal moment of inertia) of a body, 1/(kg m^2).
  double body_max_inv_inertia(int body) const;

  Vec3 gravity_;
  double dt_ = 0.0;  // 0: default
  double time_ = 0.0;
  long steps_ = 0;
  long rebuilds_ = 0;
  bool forces_valid_ = false;
  bool scene_checked_ = false;
  bool neighbors_valid_ = false;
  double built_skin_ = 0.0;

  std::vector<Material> materials_;
  std::map<std::pair<int, int>, Interaction> interactions_;
  std::vector<PairLaw> pair_table_;  // n_materials^2, compiled by check_scene()
  // Whether some law of the table has rolling, twisting or cohesion (the lists then hold their
  // history and outputs), or JKR; the largest distance at which a JKR contact breaks, m.
  bool extended_ = false, jkr_ = false;
  double jkr_reach_ = 0.0;
  std::vector<TemplatePtr> templates_;
  std::vector<int> template_material_;
  // Per template (same index): the midphase tree over its members (body frame), and for each
  // member the other members it overlaps (CSR: overlap[overlap_first[i] .. overlap_first[i+1]))
  // for the buried-contact filter (docs/method.md "Midphase and buried contacts").
  struct TemplateMidphase {
    SphereTree tree;
    std::vector<int> overlap_first, overlap;
  };
  std::vector<TemplateMidphase> template_midphase_;
  std::vector<double> template_center_radius_;  // per template: largest |member centre|, m
  // Whether the surface point s of member `local` of `body` lies inside another member of it.
  bool buried(int body, int local, const Vec3& s) const;
  std::vector<Wall> walls_;

  // Body state (structure of arrays).
  std::vector<int> body_template_;
  std::vector<Vec3> position_, velocity_, angular_momentum_;
  // w = R (R^T L / I~), derived from L and q: computed when asked for, not every step; empty
  // (not held) from the start of step() until asked for again.
  mutable std::vector<Vec3> angular_velocity_;
  mutable bool angular_velocity_valid_ = true;
  std::vector<Quat> orientation_;
  std::vector<Vec3> force_, torque_;
  // External loads, one per body; empty while every load is +0 (none set yet, or only +0
  // ones), which is what they would hold (set_external_load()).
  std::vector<Vec3> external_force_, external_torque_;
  bool external_loads_ = false;  // some body has a non-zero external load (implies stored)
  // Whether the body pass has zeroed force_ and torque_ for the contact loop to sum into.
  bool forces_cleared_ = false;
  std::vector<int> body_first_sphere_;
  // Velocities the contact law sees at t + h: v(t) + a(t) h and w from L(t) + T(t) h.
  std::vector<Vec3> contact_velocity_, contact_angular_velocity_;
  // Pose at the last neighbour rebuild; the orientations only once some body has a member
  // centre off its COM (template_center_radius_ > 0), else empty.
  std::vector<Vec3> rebuild_position_;
  std::vector<Quat> rebuild_orientation_;

  // Per-body constants: 1 / mass, 1 / I1 (used if isotropic), whether it is isotropic (I1 =
  // I2 = I3), and whether the body is one sphere centred at its COM (the fast path: no
  // rotation of members). The principal inertia and the largest member-centre distance from
  // the COM are the template's (templates_, template_center_radius_).
  std::vector<double> body_inv_mass_, body_inv_inertia_;
  std::vector<std::uint8_t> body_isotropic_, body_plain_sphere_;
  // Per block of detail::kKernelBlock (8) consecutive bodies: whether all are plain spheres
  // with isotropic inertia, for the body kernel (set by prepare()).
  std::vector<std::uint8_t> plain_block_;

  // World-space spheres.
  std::vector<Vec3> sphere_position_;
  std::vector<double> sphere_radius_;
  std::vector<int> sphere_body_;
  std::vector<int> sphere_material_;
  double min_sphere_radius_ = std::numeric_limits<double>::infinity();

  // Neighbour lists, sorted by key, with tangential history.
  PairList sphere_pairs_, wall_pairs_;
  // The partition of the contact loop (build_contact_partition()): range r takes the bodies
  // [range_body_[r], range_body_[r + 1]) and the sphere and wall pairs from range_pair_[r] and
  // range_wall_[r] whose (first) body is among them. Cross pairs (second body in a later
  // range): cross_pair_, grouped by range from cross_first_[r], with whether they touch and
  // their contact points (cross_touching_, cross_point_); those reaching into range r:
  // cross_in_[cross_in_first_[r] ..), indices into cross_pair_. Built for contact_ranges_
  // ranges (0: stale).
  int contact_ranges_ = 0;
  std::vector<int> range_body_;
  std::vector<long> range_pair_, range_wall_, cross_pair_, cross_first_, cross_in_, cross_in_first_;
  std::vector<std::uint8_t> cross_touching_;
  std::vector<Vec3> cross_point_;
  // Per block of detail::kKernelBlock (8) sphere pairs: the pair_table_ index when the vector
  // kernel may take it (plain spheres, one material pair), else -1 (build_pair_blocks()).
  std::vector<int> pair_block_law_;
  std::vector<int> wall_block_law_;  // the same for blocks of sphere-wall pairs
  std::vector<double> wall_data_;    // per wall: point, normal, 2 unused (the kernel's layout)
  bool spheres_are_bodies_ = false;  // every body a plain sphere: sphere s is body s
  StageTimes stage_times_;
  std::map<std::uint64_t, double> group_stiffness_;  // body-pair damping: sum of sqrt(R* d) per group
  std::unique_ptr<BroadPhase> broadphase_;

  struct WriterEntry {
    std::shared_ptr<Writer> writer;
    double every;   // s
    double start;   // time of frame 0, s
    long frames;    // frames written or skipped so far
    bool begun;
  };
  std::vector<WriterEntry> writers_;
};

}  // namespace clumpdem
