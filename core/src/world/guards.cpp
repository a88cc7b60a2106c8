// The run-time guards (docs/method.md "Run-time guards", docs/python-api.md): non-finite
// forces and states, initial and growing overlaps, the domain box and lost bodies, the scene's
// scales, the thread cap, the step count of run(), the warnings log, the writers' flush.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#ifdef CLUMPDEM_OPENMP
#include <omp.h>
#endif
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

#include "../sphere_kernels.hpp"
#include "clumpdem/error.hpp"
#include "clumpdem/world.hpp"
#include "world/stages.hpp"

namespace clumpdem {

using stages::key_first;
using stages::key_second;

namespace {

// Whether every double in [p, p + n) is finite: a sum of 0 * x stays zero for finite x and
// turns NaN for an infinite or NaN one. With AVX2 (and FMA: the result is the same, exact either
// way) eight accumulators of 4 take 32 doubles per pass of the loop, one fused multiply-add per 4
// doubles; the step's own cost is about 120 instructions per sphere (settle_spheres), and this
// check of the forces adds about 1 (docs/method.md "Run-time guards").
bool all_finite_portable(const double* p, std::size_t n) {
  double acc = 0.0;
  for (std::size_t i = 0; i < n; ++i) acc += 0.0 * p[i];
  return acc == 0.0;
}

#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target("avx2,fma"))) bool all_finite_avx2(const double* p, std::size_t n) {
  const __m256d zero = _mm256_setzero_pd();
  __m256d a[8];
  for (__m256d& x : a) x = zero;
  std::size_t i = 0;
  for (; i + 32 <= n; i += 32)
    for (int k = 0; k < 8; ++k) a[k] = _mm256_fmadd_pd(zero, _mm256_loadu_pd(p + i + 4 * k), a[k]);
  __m256d s = zero;
  for (const __m256d& x : a) s = _mm256_add_pd(s, x);
  alignas(32) double lanes[4];
  _mm256_store_pd(lanes, s);
  return lanes[0] + lanes[1] + lanes[2] + lanes[3] == 0.0 && all_finite_portable(p + i, n - i);
}
#endif

bool all_finite_values(const double* p, std::size_t n) {
#if defined(__x86_64__) && defined(__GNUC__)
  static const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  if (avx2) return all_finite_avx2(p, n);
#endif
  return all_finite_portable(p, n);
}

bool finite_state(const WorldState& s, int b) {
  return s.position[b].allFinite() && s.velocity[b].allFinite() && s.angular_momentum[b].allFinite() &&
         s.orientation[b].allFinite();
}

std::string str(double x) {
  std::ostringstream os;
  os.precision(4);
  os << x;
  return os.str();
}

}  // namespace

int World::max_threads() {
#ifdef CLUMPDEM_OPENMP
  return std::max(1, std::min(4 * omp_get_num_procs(), omp_get_thread_limit()));
#else
  return 1;
#endif
}

long World::steps_for(double duration) const {
  if (!(duration >= 0.0) || !std::isfinite(duration)) fail("duration must be >= 0 and finite (got ", duration, " s)");
  if (n_bodies() == 0) fail("the world has no bodies");
  const double h = dt();
  if (!(h > 0.0) || !std::isfinite(h))
    fail("no usable time step: dt = ", h, " s (the stability bound is ", stability_bound(),
         " s: ", stability_bound_reason(), "); set dt");
  const double n = std::round(duration / h);
  if (!(n <= max_run_steps))
    fail("run(", duration, " s) with dt = ", h, " s would take ", duration / h,
         " steps, more than the limit 2^53 (about 9.0e15, beyond which t + dt no longer advances the time); "
         "use a larger dt or a shorter duration");
  return static_cast<long>(n);
}

void World::set_domain(const Vec3& lower, const Vec3& upper, LostBodies mode) {
  if (!lower.allFinite() || !upper.allFinite() || !(lower.array() < upper.array()).all())
    fail("domain needs finite corners with lower < upper on every axis (got ", fmt(lower), " and ", fmt(upper), ")");
  domain_lower_ = lower;
  domain_upper_ = upper;
  lost_mode_ = mode;
  domain_set_ = true;
}

void World::clear_domain() { domain_set_ = false; }

void World::warn(const std::string& message) { warnings_.push_back(message); }

std::vector<std::string> World::take_new_warnings() {
  std::vector<std::string> out(warnings_.begin() + static_cast<std::ptrdiff_t>(warnings_taken_), warnings_.end());
  warnings_taken_ = warnings_.size();
  return out;
}

void World::flush_writers() {
  for (WriterEntry& w : writers_)
    if (w.begun) w.writer->flush(model_, state_);
}

// One pass over the forces (3 doubles per body) before the body pass applies them. The torques
// are checked with the state every guard_interval steps (World::periodic_checks()): a torque
// is non-finite without its force only through a rolling or twisting couple or an overflow.
void World::check_forces_finite(bool ahead) const {
  const std::size_t n = 3 * state_.force.size();
  if (n == 0 || all_finite_values(state_.force[0].data(), n)) return;
  for (int b = 0; b < n_bodies(); ++b) {
    if (!state_.force[b].allFinite()) fail_non_finite(b, "force", ahead);
    if (!state_.torque[b].allFinite()) fail_non_finite(b, "torque", ahead);
  }
}

void World::check_state_finite() const {
  const std::size_t n = state_.position.size();
  if (n == 0) return;
  if (all_finite_values(state_.position[0].data(), 3 * n) && all_finite_values(state_.velocity[0].data(), 3 * n) &&
      all_finite_values(state_.angular_momentum[0].data(), 3 * n) &&
      all_finite_values(state_.orientation[0].data(), 4 * n))
    return;
  for (int b = 0; b < n_bodies(); ++b)
    if (!finite_state(state_, b)) fail_non_finite(b, "state", false);
}

// The message names the body, the step whose end the forces belong to, its time, and the likely
// cause, read off the body's state and contacts; the writers are flushed first.
void World::fail_non_finite(int body, const char* what, bool ahead) const {
  const long step = state_.steps + (ahead ? 1 : 0);
  const double t = state_.time + (ahead ? dt() : 0.0);
  std::ostringstream os;
  os.precision(6);
  os << "non-finite " << what << " on body " << body << " at step " << step << " (t = " << t << " s): ";
  // The body's contacts: the largest overlap relative to the smaller radius, coincident centres.
  double worst = 0.0;
  int other = -2;
  bool coincident = false;
  const int first = model_.body_first_sphere[body];
  const int last = body + 1 < n_bodies() ? model_.body_first_sphere[body + 1] : n_spheres();
  auto mine = [&](int s) { return s >= first && s < last; };
  for (std::size_t k = 0; k < state_.sphere_pairs.size(); ++k) {
    const int i = key_first(state_.sphere_pairs.key[k]), j = key_second(state_.sphere_pairs.key[k]);
    if (!mine(i) && !mine(j)) continue;
    const double dist = (state_.seen(model_, k, state_.sphere_position[j]) - state_.sphere_position[i]).norm();
    const double ri = model_.sphere_radius[i], rj = model_.sphere_radius[j];
    const double rel = (ri + rj - dist) / std::min(ri, rj);
    if (dist == 0.0) coincident = true;
    if (rel > worst) worst = rel, other = model_.sphere_body[mine(i) ? j : i];
  }
  for (std::size_t k = 0; k < state_.wall_pairs.size(); ++k) {
    const int s = key_first(state_.wall_pairs.key[k]);
    if (!mine(s)) continue;
    const Wall& w = model_.walls[key_second(state_.wall_pairs.key[k])];
    const double rel = 1.0 - (state_.sphere_position[s] - w.point).dot(w.normal) / model_.sphere_radius[s];
    if (rel > worst) worst = rel, other = -1;
  }
  const double bound = stability_bound();
  os << "likely cause: ";
  if (!finite_state(state_, body))
    os << "its position, velocity or angular momentum is not finite (a NaN or infinite input, or an overflow)";
  else if (coincident)
    os << "two sphere centres coincide (the contact normal is undefined); separate the bodies";
  else if (dt() > bound)
    os << "the time step " << dt() << " s exceeds the stability bound " << bound << " s (check_time_step is off)";
  else if (worst > 1.0)
    os << "a huge overlap (" << worst << " x the smaller radius, with "
       << (other == -1 ? std::string("a wall") : "body " + std::to_string(other)) << ")";
  else
    os << "the time step is too large for the contact stiffness, or a material or load value is extreme";
  if (ahead)
    os << ". The world is left at the configuration of that step (finite; velocities at its half step, the "
          "non-finite values not applied)";
  os << "; the writers flushed; check_finite = false turns this check off";
  for (const WriterEntry& w : writers_)
    if (w.begun) w.writer->flush(model_, state_);
  throw NonFiniteError(os.str(), body, step, t);
}

// Sphere-sphere (of different bodies) and sphere-wall overlaps in the neighbour lists: reported
// (count, largest relative to the smaller radius) and refused above max_initial_overlap.
void World::check_initial_overlaps() {
  long count = 0;
  double worst = 0.0;
  std::string where;
  auto consider = [&](double overlap, double r_min, auto&& describe) {
    if (!(overlap > 0.0)) return;
    ++count;
    const double rel = overlap / r_min;
    if (rel > worst) {
      worst = rel;
      where = describe();
    }
  };
  for (std::size_t k = 0; k < state_.sphere_pairs.size(); ++k) {
    const int i = key_first(state_.sphere_pairs.key[k]), j = key_second(state_.sphere_pairs.key[k]);
    const int a = model_.sphere_body[i], b = model_.sphere_body[j];
    if (a == b) continue;
    const double dist = (state_.seen(model_, k, state_.sphere_position[j]) - state_.sphere_position[i]).norm();
    const double ri = model_.sphere_radius[i], rj = model_.sphere_radius[j];
    consider(ri + rj - dist, std::min(ri, rj), [&] {
      return "bodies " + std::to_string(a) + " and " + std::to_string(b) +
             (dist == 0.0 ? " (coincident sphere centres)" : "");
    });
  }
  for (std::size_t k = 0; k < state_.wall_pairs.size(); ++k) {
    const int s = key_first(state_.wall_pairs.key[k]), wi = key_second(state_.wall_pairs.key[k]);
    const Wall& w = model_.walls[wi];
    const double r = model_.sphere_radius[s];
    consider(r - (state_.sphere_position[s] - w.point).dot(w.normal), r, [&] {
      return "body " + std::to_string(model_.sphere_body[s]) + " and wall " + std::to_string(model_.plane_wall_id[wi]);
    });
  }
  // Mesh walls: the contacts the contact rule would make (stages::mesh_hits()).
  const MeshCandidates& mc = state_.mesh_candidates;
  std::vector<MeshHit> hits;
  for (std::size_t k = 0; k < mc.size(); ++k) {
    const int s = key_first(mc.key[k]), mi = key_second(mc.key[k]);
    const MeshWall& m = model_.meshes[mi];
    const double r = model_.sphere_radius[s];
    stages::mesh_hits(m, quat_to_matrix(m.orientation).transpose() * (state_.sphere_position[s] - m.position), r,
                      &mc.triangle[mc.first[k]], static_cast<int>(mc.first[k + 1] - mc.first[k]), hits);
    for (const MeshHit& hit : hits)
      consider(r - hit.distance, r, [&] {
        return "body " + std::to_string(model_.sphere_body[s]) + " and wall " + std::to_string(model_.mesh_wall_id[mi]);
      });
  }
  if (count == 0) return;
  std::ostringstream os;
  os.precision(4);
  os << "initial overlaps at t = " << state_.time << " s: " << count << " overlapping pair" << (count > 1 ? "s" : "")
     << ", the largest " << worst << " x the smaller radius (" << where << ")";
  if (worst > max_initial_overlap && !allow_initial_overlap)
    fail(os.str(), "; more than max_initial_overlap = ", max_initial_overlap,
         ": overlapping bodies are pushed apart with the elastic energy of the overlap. Move them apart, or set "
         "allow_initial_overlap = true (or raise max_initial_overlap) to start so on purpose");
  warn(os.str());
}

// Plausibility of the scene's scales: warnings only (docs/python-api.md "Run-time guards").
void World::check_scene_scales() {
  const double g = model_.gravity.norm();
  if (g > 0.0 && (g < 0.1 || g > 100.0))
    warn("gravity |g| = " + str(g) + " m/s^2 is " + str(g / 9.81) +
         " x Earth's 9.81 m/s^2: check its units (check_scales = false silences this)");
  for (const TemplatePtr& t : model_.templates) {
    const Material& m = t->material();
    const std::string what = "template of material '" + m.name + "'";
    if (t->min_radius() < 1e-6 || t->bounding_radius() > 0.5)
      warn("a " + what + " has spheres of radius " + str(t->min_radius()) + " m to a bounding radius of " +
           str(t->bounding_radius()) +
           " m, outside the grain sizes of 1 um to 0.5 m: check the length unit (m) (check_scales = false silences "
           "this)");
    if (!m.is_rigid() && (m.density < 100.0 || m.density > 3e4))
      warn("material '" + m.name + "' has density " + str(m.density) +
           " kg/m^3, outside 100 to 30000 kg/m^3 of solids: check its unit (check_scales = false silences this)");
    if (!m.is_rigid() && (m.young_modulus < 1e4 || m.young_modulus > 1e13))
      warn("material '" + m.name + "' has Young's modulus " + str(m.young_modulus) +
           " Pa, outside 1e4 to 1e13 Pa of solids: check its unit (check_scales = false silences this)");
  }
}

// Every guard_interval steps, after the contact pass: overlaps passing overlap_warning (once per
// pair), the domain box, and the state of every body (what the force check cannot see).
std::string World::periodic_checks() {
  if (check_finite) {
    if (!state_.torque.empty() && !all_finite_values(state_.torque[0].data(), 3 * state_.torque.size()))
      for (int b = 0; b < n_bodies(); ++b)
        if (!state_.torque[b].allFinite()) fail_non_finite(b, "torque", true);
    check_state_finite();
  }
  std::string halt;
  if (warn_overlap) {
    const double t = state_.time + dt();
    // Once per pair (wall pairs keyed apart by the top bit): the pair, the overlap, and either
    // a time step that keeps the overlap's growth per step under overlap_warning x r, when the
    // step is the cause, or the note that the contact is soft for its load.
    auto report = [&](std::uint64_t key, double overlap, double r, double approach, const std::string& who,
                      const char* radius) {
      if (!(overlap > overlap_warning * r)) return;
      const auto it = std::lower_bound(overlap_warned_.begin(), overlap_warned_.end(), key);
      if (it != overlap_warned_.end() && *it == key) return;
      overlap_warned_.insert(it, key);
      std::ostringstream os;
      os.precision(4);
      os << "overlap of " << who << " at t = " << t << " s is " << overlap / r << " x " << radius
         << " (more than overlap_warning = " << overlap_warning << "); ";
      const double step = overlap_warning * r / approach;
      if (approach > 0.0 && step < dt())
        os << "approach speed " << approach << " m/s: dt <= " << step
           << " s keeps the overlap's growth per step under that";
      else
        os << (approach > 0.0 ? "approaching" : "separating") << " at " << std::abs(approach)
           << " m/s, so the time step (" << dt() << " s) is not the cause: the contact is soft for its load";
      warn(os.str());
    };
    for (std::size_t k = 0; k < state_.sphere_pairs.size(); ++k) {
      if (!state_.sphere_pairs.touching[k]) continue;
      const std::uint64_t key = state_.sphere_pairs.key[k];
      const int i = key_first(key), j = key_second(key);
      const int a = model_.sphere_body[i], b = model_.sphere_body[j];
      if (a == b) continue;
      const Vec3 d = state_.seen(model_, k, state_.sphere_position[j]) - state_.sphere_position[i];
      const double dist = d.norm();
      const Vec3 n = dist > 0.0 ? Vec3(d / dist) : Vec3::UnitZ();
      report(key, model_.sphere_radius[i] + model_.sphere_radius[j] - dist,
             std::min(model_.sphere_radius[i], model_.sphere_radius[j]),
             (state_.contact_velocity[a] - state_.contact_velocity[b]).dot(n),
             "bodies " + std::to_string(a) + " and " + std::to_string(b), "the smaller radius");
    }
    for (std::size_t k = 0; k < state_.wall_pairs.size(); ++k) {
      if (!state_.wall_pairs.touching[k]) continue;
      const std::uint64_t key = state_.wall_pairs.key[k];
      const int s = key_first(key), wi = key_second(key), a = model_.sphere_body[s];
      const Wall& w = model_.walls[wi];
      report(key | 0x8000000000000000ull, model_.sphere_radius[s] - (state_.sphere_position[s] - w.point).dot(w.normal),
             model_.sphere_radius[s], -state_.contact_velocity[a].dot(w.normal),
             "body " + std::to_string(a) + " and wall " + std::to_string(model_.plane_wall_id[wi]), "the radius");
    }
    // Mesh contacts: keyed apart by the top two bits.
    const MeshContacts& mc = state_.mesh_contacts;
    for (std::size_t k = 0; k < mc.size(); ++k) {
      const std::uint64_t key = mc.list.key[k];
      const int s = key_first(key), a = model_.sphere_body[s];
      report(key | 0xc000000000000000ull, mc.overlap[k], model_.sphere_radius[s],
             -state_.contact_velocity[a].dot(mc.normal[k]),
             "body " + std::to_string(a) + " and wall " + std::to_string(model_.mesh_wall_id[key_second(key)]),
             "the radius");
    }
  }
  if (domain_set_) {
    for (int b = 0; b < n_bodies(); ++b) {
      // With periodic boundaries, where the body is reported: in the cell.
      const Vec3 x = model_.periodic.any() ? model_.periodic.wrap(state_.position[b]) : state_.position[b];
      if ((x.array() >= domain_lower_.array()).all() && (x.array() <= domain_upper_.array()).all()) continue;
      if (std::find(lost_.begin(), lost_.end(), b) != lost_.end()) continue;
      lost_.push_back(b);
      std::ostringstream os;
      os.precision(6);
      os << "body " << b << " left the domain box " << fmt(domain_lower_) << " - " << fmt(domain_upper_)
         << " at t = " << state_.time + dt() << " s (position " << fmt(x) << ")";
      if (lost_mode_ == LostBodies::error) {
        if (halt.empty()) halt = os.str() + " (set_domain mode 'warn' or 'freeze' goes on)";
        continue;
      }
      if (lost_mode_ == LostBodies::freeze) {
        // In place, at rest, no longer integrated (the scalar body pass skips it).
        if (model_.body_frozen.empty()) model_.body_frozen.assign(n_bodies(), 0);
        model_.body_frozen[b] = 1;
        model_.plain_block[b / detail::kKernelBlock] = 0;
        state_.velocity[b].setZero();
        state_.angular_momentum[b].setZero();
        state_.contact_velocity[b].setZero();
        state_.contact_angular_velocity[b].setZero();
        os << "; frozen there";
      }
      warn(os.str());
    }
  }
  return halt;
}

}  // namespace clumpdem
