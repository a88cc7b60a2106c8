// The World: checks before a run, and step(), which reads as the table of contents of the stages
// (world/stages.hpp).
#include "clumpdem/world.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "../sphere_kernels.hpp"
#include "clumpdem/error.hpp"
#include "clumpdem/grid_broadphase.hpp"
#include "clumpdem/text.hpp"
#include "world/stages.hpp"

namespace clumpdem {

namespace {
constexpr double kHuge = std::numeric_limits<double>::max();
// What the stages read of the World's settings, fixed for a step.
stages::StepOptions step_options(const World& w) {
  stages::StepOptions opt;
  opt.h = w.dt();
  opt.skin = w.effective_skin();
  opt.threads = w.threads;
  opt.kernels = w.vector_kernels && World::has_vector_kernels();
  opt.filter_buried = w.filter_buried_contacts;
  opt.body_pair_damping = w.body_pair_damping;
  return opt;
}
}  // namespace

int World::default_threads() {
  const char* env = std::getenv("CLUMPDEM_THREADS");
  if (env == nullptr || *env == '\0') return 1;
  char* end = nullptr;
  errno = 0;
  const long n = std::strtol(env, &end, 10);
  if (errno != 0 || end == env || *end != '\0' || n < 1 || n > std::numeric_limits<int>::max())
    fail("the environment variable CLUMPDEM_THREADS = ", quote_bytes(env), " is not a thread count (an integer >= 1)");
  return static_cast<int>(n);
}

World::World(const Vec3& gravity) : broadphase_(std::make_unique<GridBroadPhase>()) {
  model_.gravity = gravity;
  if (!gravity.allFinite()) fail("gravity must be finite (got ", fmt(gravity), ")");
}

// Writers are closed; a failure to close cannot propagate from a destructor, so it is reported.
World::~World() {
  try {
    close_writers();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "clumpdem: closing a writer failed: %s\n", e.what());
  }
}

bool World::has_vector_kernels() { return detail::sphere_kernels_isa()[0] != '\0'; }

std::string World::vector_kernel_isa() { return detail::sphere_kernels_isa(); }

bool World::has_openmp() {
#ifdef CLUMPDEM_OPENMP
  return true;
#else
  return false;
#endif
}

void World::prepare(bool stepping) {
  if (n_bodies() == 0) fail("the world has no bodies");
  if (!scene_checked_) check_scene();
  if (!(skin >= 0.0) || !std::isfinite(skin)) fail("skin must be >= 0 and finite (got ", skin, " m)");
  if (skin > 0.0 && skin <= model_.jkr_reach)
    fail("skin ", skin, " m must exceed ", model_.jkr_reach,
         " m, the distance at which a JKR contact in tension breaks (or leave skin = 0 for the default)");
  if (threads < 1) fail("threads must be >= 1 (got ", threads, ")");
  if (body_pair_damping && model_.jkr)
    fail("body_pair_damping does not combine with cohesion model 'jkr' (its damping share needs d > 0)");
  if (threads > 1 && !has_openmp())
    fail("threads = ", threads, " needs OpenMP, and this build of clumpdem has none; use threads = 1");
  if (threads > max_threads())
    fail("threads = ", threads, " exceeds the cap of ", max_threads(),
         " (4 x the processors the OpenMP runtime sees, at most its thread limit), beyond which it may not start them");
  // The time step: refused beyond the stability bound unless the check is off.
  const double h = dt();
  const double bound = stability_bound();
  if ((check_time_step || dt_ == 0.0) && !(bound > 0.0 && std::isfinite(bound)))
    fail("the stability bound is ", bound, " s (", stability_bound_reason(),
         "): the material values give no usable time step; check the Young's modulus and density (or set dt and "
         "check_time_step = false)");
  if (check_time_step && h > bound) {
    std::ostringstream os;
    os.precision(4);
    os << "time step " << h << " s exceeds the stability bound " << bound << " s (" << stability_bound_reason()
       << "); use a smaller dt, or set check_time_step = false to run beyond the bound on purpose";
    throw std::invalid_argument(os.str());
  }
  // Forces at the current state, for the first half kick.
  if (!forces_valid_) {
    state_.contact_velocity = state_.velocity;
    state_.contact_angular_velocity = state_.angular_velocity(model_);
    if (stepping) state_.release_angular_velocity();  // before the rebuild takes its storage
    stages::place_spheres(model_, state_);
    place_walls(state_.time);
    const double moved = stages::largest_displacement(model_, state_, work_);
    if (!neighbors_valid_ || stages::rebuild_due(work_, effective_skin(), moved) ||
        wall_moved_since_rebuild() > 0.5 * effective_skin())
      rebuild_neighbors();
    // First-step guards, again whenever the scene has grown since.
    if (checked_bodies_ != n_bodies() || checked_walls_ != model_.n_walls()) {
      if (check_scales) check_scene_scales();
      check_initial_overlaps();
      checked_bodies_ = n_bodies();
      checked_walls_ = model_.n_walls();
    }
    stages::evaluate_contacts(model_, state_, work_, step_options(*this));
    if (check_finite) check_forces_finite(false);
    forces_valid_ = true;
  }
  model_.dt = dt();
  model_.skin = effective_skin();
  write_due_frames();
}

// The stages of a step (world/stages.hpp), each timed in one line. One pass over the bodies per
// step: the second half kick of a step and the first half kick and drift of the next are done
// together, except where the state at the step's end must exist for all bodies at once (a frame
// is due, or the last step of the call). The arithmetic per body is the same either way.
void World::step(long n) {
  if (n < 0) fail("step count must be >= 0 (got ", n, ")");
  prepare(n > 0);
  if (n == 0) return;
  state_.release_angular_velocity();
  const stages::StepOptions opt = step_options(*this);
  StageTimes& times = work_.stage_times;
  using stages::timed;
  // The largest squared displacement of a member since the last rebuild.
  double moved = timed(times.bodies, [&] { return stages::body_pass(model_, state_, work_, opt, false); });
  if (check_finite && !(moved < kHuge)) check_state_finite();
  for (long s = 0; s < n; ++s) {
    // The moving walls at t + h; neighbour lists when some member or wall point may have moved
    // half the skin; then the forces at t + h.
    if (model_.any_wall_moving) place_walls(state_.time + opt.h);
    if (!neighbors_valid_ || stages::rebuild_due(work_, opt.skin, moved) ||
        (model_.any_wall_moving && wall_moved_since_rebuild() > 0.5 * opt.skin))
      rebuild_neighbors();
    timed(times.contacts, [&] { stages::evaluate_contacts(model_, state_, work_, opt); });
    // Guards: the forces before they are applied; every guard_interval steps, the rest. A
    // guard's halt or an interrupt ends the run at this step's end.
    std::string halt;
    timed(times.guards, [&] {
      if (check_finite) check_forces_finite(true);
      if (++guard_counter_ >= guard_interval) {
        guard_counter_ = 0;
        halt = periodic_checks();
      }
    });
    const bool stop = !halt.empty() || (interrupt_ != nullptr && interrupt_->load(std::memory_order_relaxed) != 0);
    const bool more = s + 1 < n && !stop;
    const bool fused = more && !frame_due(state_.time + opt.h);
    timed(times.bodies, [&] {
      if (fused)
        moved = stages::body_pass(model_, state_, work_, opt, true);
      else
        stages::second_half_kicks(model_, state_, opt);
      stages::finish_step(state_, opt.h);
    });
    ++times.steps;
    if (fused) {
      if (check_finite && !(moved < kHuge)) check_state_finite();
      continue;
    }
    if (!writers_.empty()) timed(times.output, [&] { write_due_frames(); });
    if (stop) {
      flush_writers();
      std::ostringstream os;
      os.precision(6);
      os << " at step " << state_.steps << " (t = " << state_.time
         << " s); the world is at that step, the writers flushed";
      if (!halt.empty()) throw std::runtime_error(halt + os.str());
      const int signal = interrupt_->load();
      throw Interrupted("run interrupted (signal " + std::to_string(signal) + ")" + os.str(), signal);
    }
    if (more) {
      moved = timed(times.bodies, [&] { return stages::body_pass(model_, state_, work_, opt, false); });
      if (check_finite && !(moved < kHuge)) check_state_finite();
    }
  }
}

void World::run(double duration) { step(steps_for(duration)); }

const std::vector<Vec3>& World::body_angular_velocity() const { return state_.angular_velocity(model_); }

// The neighbour lists rebuilt (stages::find_body_pairs(), build_pair_lists()); a failure leaves them
// consistent (zero forces) and stale, so that they are rebuilt before they are next used.
void World::rebuild_neighbors() {
  try {
    const stages::StepOptions opt = step_options(*this);
    StageTimes& times = work_.stage_times;
    stages::BodyPairs candidates =
        stages::timed(times.broadphase, [&] { return stages::find_body_pairs(model_, state_, *broadphase_, opt); });
    stages::timed(times.neighbor_lists, [&] { stages::build_pair_lists(model_, state_, work_, opt, candidates); });
    note_walls_at_rebuild();
    neighbors_valid_ = true;
  } catch (...) {
    // A broadphase refusing non-finite boxes is not what the user should see first.
    if (check_finite) check_state_finite();
    for (PairList* l : {&state_.sphere_pairs, &state_.wall_pairs}) {
      l->force.assign(l->size(), Vec3::Zero());
      const std::size_t n = l->rolling.empty() ? 0 : l->size();
      l->couple.assign(n, Vec3::Zero());
      l->twisting_couple.assign(n, Vec3::Zero());
      l->cohesion.assign(n, 0.0);
    }
    neighbors_valid_ = false;
    throw;
  }
}

}  // namespace clumpdem
