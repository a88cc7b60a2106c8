// The simulation world: bodies (clumps) instanced from templates, walls, material-pair
// interactions, the broadphase, the integrator and the writers. Its data are a model, a
// state and a workspace (world_data.hpp); step() runs the stages of core/src/world/ on them.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "clumpdem/broadphase.hpp"
#include "clumpdem/material.hpp"
#include "clumpdem/mesh.hpp"
#include "clumpdem/mesh_midphase.hpp"
#include "clumpdem/template.hpp"
#include "clumpdem/types.hpp"
#include "clumpdem/world_data.hpp"
#include "clumpdem/writer.hpp"

namespace clumpdem {

// One active contact, as reported by World::contacts().
struct ContactRecord {
  int body_a, body_b;      // body indices; body_b = -1 for a wall contact
  int sphere_a, sphere_b;  // member indices within the bodies; sphere_b = -1 for a wall
  int wall;                // wall id, or -1 for a sphere-sphere contact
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

// Thrown by step() and run() when a non-finite position, velocity, force or torque appears
// (World::check_finite): what(), and the body, step and time it was found at.
class NonFiniteError : public std::runtime_error {
 public:
  NonFiniteError(const std::string& what, int body, long step, double time)
      : std::runtime_error(what), body(body), step(step), time(time) {}
  int body;
  long step;
  double time;
};

// Thrown by step() and run() when the interrupt flag (World::set_interrupt_flag) was set: the
// run stopped at a step boundary, the writers flushed. `signal` is the flag's value.
class Interrupted : public std::runtime_error {
 public:
  Interrupted(const std::string& what, int signal) : std::runtime_error(what), signal(signal) {}
  int signal;
};

// What happens to a body found outside the domain box (World::set_domain; LIGGGHTS's
// thermo_modify lost error|warn|ignore, with freeze in place of removal).
enum class LostBodies { error, warn, freeze };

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
  // A plane through `point` with inward `normal` (normalised here). Returns the wall id (planes,
  // boxes and meshes are numbered together in the order they are added, from 0).
  int add_plane(const Vec3& point, const Vec3& normal, const Material& material);
  // Six inward-facing planes bounding lower <= x <= upper (ids in the order -x, +x, -y, +y,
  // -z, +z faces). Returns the first wall id.
  int add_box(const Vec3& lower, const Vec3& upper, const Material& material);
  // A triangle-mesh wall (docs/method.md "Mesh walls"): the mesh's vertices times `scale`, in a
  // frame at `position` with `orientation` ((w, x, y, z), normalised here). The surface may be
  // open; contacts are two-sided, or with one_sided only on the side of the triangles' normals
  // ((b - a) x (c - a)). `midphase` finds the triangles near a sphere (the brute-force twin when
  // null; the Python module passes Bullet's tree). Returns the wall id. Bodies already in the
  // scene are not checked against it (an overlap is reported at the first step).
  int add_mesh(const TriangleMesh& mesh, const Material& material, double scale = 1.0,
               const Vec3& position = Vec3::Zero(), const Quat& orientation = quat_identity(), bool one_sided = false,
               std::shared_ptr<MeshMidphase> midphase = nullptr);
  // A body at centre of mass `position` (m) with the principal frame at `orientation`
  // ((w, x, y, z), normalised here), velocity (m/s) and angular velocity (rad/s, world frame).
  // Returns the body index.
  int add_body(const TemplatePtr& tmpl, const Vec3& position, const Quat& orientation = quat_identity(),
               const Vec3& velocity = Vec3::Zero(), const Vec3& angular_velocity = Vec3::Zero());
  // Removes the bodies `ids` (any order; each in [0, n_bodies()) and given once, else
  // std::invalid_argument and nothing changes; an empty list changes nothing). The remaining
  // bodies keep their order and are numbered compactly: body b becomes b minus the number of
  // removed ids below it, and their member spheres likewise. Returns the map old index -> new
  // index (-1 for a removed body). Everything per body and per sphere follows (poses, momenta,
  // forces, external loads, lost_body_ids(), frozen flags); the contact history of pairs
  // among the remaining bodies and with walls is kept under the new numbers (a contact keeps
  // its tangential spring). The neighbour lists are rebuilt at the next step. When no removed
  // body touched a remaining one at the last evaluation, the forces of the remaining bodies
  // are unchanged and kept, so that the run goes on bit for bit as if the removed bodies had
  // never been there; otherwise they are evaluated again at the next step, as after add_body.
  // Refused while a writer has begun (its scene is fixed: close_writers() first).
  std::vector<int> remove_bodies(const std::vector<int>& ids);
  // A constant external force (N) and torque (N m), world frame, on one body.
  void set_external_load(int body, const Vec3& force, const Vec3& torque);
  // Periodic boundaries (docs/method.md "Periodic boundaries") along axis 0, 1 or 2 (x, y, z):
  // the cell lower <= x_axis < upper repeats; spheres near one face meet the images of those near
  // the other, and bodies are wrapped into the cell (body_position(); body_image() counts the
  // cells crossed). The cell must be more than twice as long as any body's bounding box plus the
  // skin (checked at the next step). Planes must be parallel to the axis (their normal's
  // component along it zero); mesh walls are not repeated: one spanning the axis must reach
  // past the faces by the largest sphere diameter plus the skin. clear_periodic() ends it.
  void set_periodic(int axis, double lower, double upper);
  void clear_periodic(int axis);
  const PeriodicCell& periodic() const { return model_.periodic; }
  // Replaces the broadphase. The default is the core's uniform grid (GridBroadPhase), the
  // fastest of the back ends measured (docs/performance.md "Broadphase back ends").
  void set_broadphase(std::unique_ptr<BroadPhase> broadphase);
  const BroadPhase& broadphase() const { return *broadphase_; }

  // --- time step ---------------------------------------------------------------------------
  // The time step, s. Until set, a safe default: half the stability bound without the damped
  // limits, or the bound itself where that is smaller.
  double dt() const;
  void set_dt(double dt);
  // The largest time step accepted when check_time_step is on: 0.2 x the smallest Rayleigh
  // time of the member spheres in the scene (method.md section 4), and 0.2 x the half period
  // of each given spring stiffness (hooke k_n, epsd k_r) on the bodies it acts on; +inf
  // without bodies; and the damped contact oscillator's limit w h < 2 / (sqrt(1 + 4 zeta^2) +
  // 2 zeta) for each law with damping ratio zeta on a body (docs/method.md "Time step").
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
  // --- run-time guards (docs/python-api.md "Run-time guards"); each on by default -------------
  // Non-finite forces or torques stop step() before they are applied (NonFiniteError, naming
  // the body, step, time and likely cause; the writers flushed); the world is left at the last
  // finite configuration (see docs/method.md "Run-time guards").
  bool check_finite = true;
  // Initial overlaps (sphere-sphere between bodies, sphere-wall) are reported at the first step
  // (warnings()) and refused above max_initial_overlap x the smaller radius unless
  // allow_initial_overlap.
  bool allow_initial_overlap = false;
  double max_initial_overlap = 0.1;
  // During the run, every guard_interval steps: a warning when a contact's overlap exceeds
  // overlap_warning x the smaller radius (once per contact pair), and the domain check.
  bool warn_overlap = true;
  double overlap_warning = 0.05;
  long guard_interval = 100;
  // A warning when the scene's scales look implausible together (gravity, radii, materials).
  bool check_scales = true;
  // An optional domain box: a body whose centre of mass leaves it is handled as `mode` says
  // (checked every guard_interval steps). clear_domain() removes it.
  void set_domain(const Vec3& lower, const Vec3& upper, LostBodies mode);
  void clear_domain();
  bool has_domain() const { return domain_set_; }
  // Bodies found outside the domain box so far (each counted once), and which; frozen bodies
  // (LostBodies::freeze) keep their place, have zero velocity and are no longer integrated.
  long lost_bodies() const { return static_cast<long>(lost_.size()); }
  const std::vector<int>& lost_body_ids() const { return lost_; }
  // The warnings of the guards so far (oldest first); take_new_warnings() returns those not
  // yet taken (the Python binding turns them into RuntimeWarnings when step() returns).
  const std::vector<std::string>& warnings() const { return warnings_; }
  std::vector<std::string> take_new_warnings();
  // step() polls *flag once per step; a non-zero value stops it at a step boundary, flushes the
  // writers and throws Interrupted (the flag is left as it is). nullptr: no polling.
  void set_interrupt_flag(const std::atomic<int>* flag) { interrupt_ = flag; }
  // The step count of run(duration): round(duration / dt), refused (std::invalid_argument)
  // when duration is negative or not finite, or the count exceeds max_run_steps.
  long steps_for(double duration) const;
  static constexpr double max_run_steps = 9007199254740992.0;  // 2^53
  // The most threads step() accepts: 4 x the processors OpenMP sees, or 1 without OpenMP.
  static int max_threads();

  // Threads used by step() (OpenMP). Trajectories are bit for bit the same for any count:
  // every per-pair and per-body result is computed by the same code whatever the partition,
  // and each body sums its contacts in a fixed order (docs/performance.md "Threads").
  // Default: default_threads().
  int threads = default_threads();
  // The environment's CLUMPDEM_THREADS (an integer >= 1) where it is set and not empty, else 1
  // (make sanitize runs the whole suite under ThreadSanitizer with 2). Anything else is a
  // std::invalid_argument naming the variable.
  static int default_threads();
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
  double time() const { return state_.time; }
  long step_count() const { return state_.steps; }
  const Vec3& gravity() const { return model_.gravity; }
  int n_bodies() const { return model_.n_bodies(); }
  int n_spheres() const { return model_.n_spheres(); }
  // (N x 3), m; with periodic boundaries inside the cell (the reference holds until the next
  // step() or edit).
  const std::vector<Vec3>& body_position() const;
  // (N x 3): the cells each body has crossed along the periodic axes, so that its unwrapped
  // position is body_position() + image L (zero without periodic boundaries).
  std::vector<std::array<int, 3>> body_image() const;
  const std::vector<Quat>& body_orientation() const { return state_.orientation; }  // (N x 4), (w,x,y,z)
  const std::vector<Vec3>& body_velocity() const { return state_.velocity; }        // (N x 3), m/s
  // (N x 3), rad/s, derived from L and q when asked for; the reference holds until the next
  // step() or add_body() (ask again after those).
  const std::vector<Vec3>& body_angular_velocity() const;
  const std::vector<Vec3>& body_angular_momentum() const { return state_.angular_momentum; }  // (N x 3), kg m^2/s
  const std::vector<Vec3>& body_force() const { return state_.force; }                        // contact + external, N
  const std::vector<Vec3>& body_torque() const { return state_.torque; }                      // about the COM, N m
  const std::vector<int>& body_template() const { return model_.body_template; }  // (N), index into templates()
  const std::vector<TemplatePtr>& templates() const { return model_.templates; }
  const std::vector<Material>& materials() const { return model_.materials; }
  const std::vector<Wall>& walls() const { return model_.walls; }  // the planes
  const std::vector<MeshWall>& meshes() const { return model_.meshes; }
  int n_walls() const { return model_.n_walls(); }
  // std::invalid_argument "no wall <id> (the world has <n>)" unless 0 <= wall < n_walls().
  void check_wall(int wall) const;
  // The wall ids of the planes (walls()[k] has id plane_wall_ids()[k]) and of the meshes.
  const std::vector<int>& plane_wall_ids() const { return model_.plane_wall_id; }
  const std::vector<int>& mesh_wall_ids() const { return model_.mesh_wall_id; }
  // The total contact force on a wall (the opposite of the forces its contacts put on the
  // spheres) at the last evaluation, N; its torque about `about`, N m (the contact couples of
  // rolling and twisting resistance included).
  Vec3 wall_force(int wall) const;
  Vec3 wall_torque(int wall, const Vec3& about) const;
  // Moving walls (docs/method.md "Moving walls"): a rigid motion of a plane or a mesh from its
  // pose now, replacing any earlier one (a box is six walls: give each the same motion). The
  // surface velocity enters the contacts' relative velocity. Constant: velocity v of the point
  // `center` and angular velocity w about it (all zero: the wall stops); the pose is in closed
  // form (exact for constant w). Vibration: displacement A (sin(2 pi f tau + phase) -
  // sin(phase)), tau the time since it was set. Path: displacements d_i and rotations q_i
  // about `center` at times tau_i (increasing), linear and slerp between them, held outside.
  void set_wall_motion(int wall, const Vec3& velocity, const Vec3& angular_velocity, const Vec3& center);
  void set_wall_vibration(int wall, const Vec3& amplitude, double frequency, double phase = 0.0);
  void set_wall_path(int wall, const std::vector<double>& times, const std::vector<Vec3>& displacements,
                     const std::vector<Quat>& rotations, const Vec3& center);
  // The wall's motion now: displacement and rotation from its base pose, the centre's velocity,
  // angular velocity, and velocity_at(p) (zero for a wall at rest).
  WallKinematics wall_kinematics(int wall) const;
  // Interactions set so far, keyed by (material index, material index), first <= second.
  const std::map<std::pair<int, int>, Interaction>& interactions() const { return model_.interactions; }
  // World-space member spheres: (n_spheres x 3) m, (n_spheres) m, owning body.
  const std::vector<Vec3>& sphere_position() const { return state_.sphere_position; }
  const std::vector<double>& sphere_radius() const { return model_.sphere_radius; }
  const std::vector<int>& sphere_body() const { return model_.sphere_body; }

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
  long neighbor_rebuilds() const { return work_.rebuilds; }
  // Candidate pairs in the neighbour lists: each is one sphere-sphere (or sphere-wall)
  // distance test per step in the contact loop.
  long sphere_pair_candidates() const { return static_cast<long>(state_.sphere_pairs.size()); }
  long wall_pair_candidates() const { return static_cast<long>(state_.wall_pairs.size()); }

  // Wall-clock seconds spent in each stage of step() (docs/performance.md "Where the time goes").
  using StageTimes = clumpdem::StageTimes;
  const StageTimes& stage_times() const { return work_.stage_times; }
  void reset_stage_times() { work_.stage_times = StageTimes{}; }

  // The model, state and workspace the stages run on (read only; world_data.hpp).
  const WorldModel& model() const { return model_; }
  const WorldState& state() const { return state_; }

 private:
  int material_index(const Material& m);
  // The bound and its reason; *undamped: the bound left by the damped limits (dt()'s default).
  std::pair<double, std::string> stability_bound_and_reason(bool explain, double* undamped = nullptr) const;
  // Compiles the interaction table and checks that every material pair that can meet has one.
  void check_scene();
  // Scene checks and the forces at the current state; `stepping`: steps follow (the derived
  // angular velocities may then be released once used).
  void prepare(bool stepping);
  // What an edit of the scene makes stale: the one place that decides it.
  enum class Edit { interaction, wall, body, removal, broadphase, load };
  void invalidate(Edit edit);
  void rebuild_neighbors();
  int register_wall(bool mesh, int index);
  void check_plane_periodic(const Vec3& normal) const;
  // Moving walls (wall_motion.cpp).
  void set_motion(int wall, WallMotion motion);
  bool wall_pose_place_pending() const;
  void place_walls(double t);
  void note_walls_at_rebuild();
  double wall_moved_since_rebuild() const;
  double placed_walls_time_ = 0.0;
  // Guards (world/guards.cpp).
  // ahead: the forces are those of the step's end (in step()), else of the current state.
  void check_forces_finite(bool ahead) const;
  void check_state_finite() const;
  [[noreturn]] void fail_non_finite(int body, const char* what, bool ahead) const;
  void check_initial_overlaps();
  void check_scene_scales();
  // Returns a halt message (a body lost with LostBodies::error), or "".
  std::string periodic_checks();
  void warn(const std::string& message);
  void flush_writers();
  bool frame_due(double t) const;
  void write_due_frames();

  double dt_ = 0.0;               // 0: default
  bool forces_valid_ = false;     // the state's forces are those of its positions and velocities
  bool scene_checked_ = false;    // the interaction table is compiled and complete
  bool neighbors_valid_ = false;  // the neighbour lists may be used (else rebuilt first)
  // The scene (bodies, walls) the first-step guards (initial overlaps, scales) last checked.
  int checked_bodies_ = 0, checked_walls_ = 0;
  long guard_counter_ = 0;  // steps since the last periodic guard check

  Vec3 domain_lower_ = Vec3::Zero(), domain_upper_ = Vec3::Zero();
  bool domain_set_ = false;
  LostBodies lost_mode_ = LostBodies::error;
  std::vector<int> lost_;
  std::vector<std::string> warnings_;
  std::size_t warnings_taken_ = 0;
  std::vector<std::uint64_t> overlap_warned_;  // sorted pair keys already warned of
  const std::atomic<int>* interrupt_ = nullptr;

  WorldModel model_;
  WorldState state_;
  WorldWorkspace work_;
  std::unique_ptr<BroadPhase> broadphase_;

  struct WriterEntry {
    std::shared_ptr<Writer> writer;
    double every;  // s
    double start;  // time of frame 0, s
    long frames;   // frames written or skipped so far
    bool begun;
  };
  std::vector<WriterEntry> writers_;
  mutable std::vector<Vec3> cell_position_;  // body_position() with periodic boundaries
};

}  // namespace clumpdem
