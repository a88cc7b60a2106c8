// Stage: the integrator (docs/method.md "Integrator"): half kicks and drift with the
// quaternion leapfrog of Karavaev, Kopysov & Sarmakeeva (2015), the member spheres, and the
// angular velocities derived from L and q.
#include "world/stages.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#ifdef CLUMPDEM_OPENMP
#include <omp.h>
#endif

#include "../sphere_kernels.hpp"

namespace clumpdem::stages {

namespace {

// 1 / sqrt(x) for x near 1, as used to normalise quaternions (x = |q|^2). With e = x - 1 below
// 1e-6 (any step with |w| h < 2e-3), 1 / sqrt(1 + e) = 1 - e/2 + 3 e^2 / 8 - 5 e^3 / 16 ...,
// so the first three terms are exact to 3e-19, below the rounding of a double: two
// multiply-adds replace a square root and a division, which dominate the per-body cost of
// turning bodies. Larger e: the exact form.
inline double inverse_sqrt_near_one(double x) {
  const double e = x - 1.0;
  if (std::abs(e) < 1e-6) return 1.0 - e * (0.5 - 0.375 * e);
  return 1.0 / std::sqrt(x);
}

inline Quat normalized(const Quat& q) { return q * inverse_sqrt_near_one(q.squaredNorm()); }

// q + 1/2 q (0, w~) h, normalised: one sub-step of the quaternion leapfrog.
inline Quat advance_quat(const Quat& q, const Quat& q_rate_at, const Vec3& w_body, double h) {
  const Quat dq = 0.5 * quat_mul(q_rate_at, Quat(0.0, w_body[0], w_body[1], w_body[2]));
  return normalized(q + dq * h);
}

// Both sub-steps of the leapfrog for an isotropic body, whose world angular velocity is
// L / I (q (0, w~) = (0, R w~) q): with A = (0, w(t) h/4) and B = (0, w(t + h/2) h/2),
//   q(t + h/2) = (1 + A) q / |(1 + A) q|,  q(t + h) = norm(q + B q(t + h/2)) = C q / (|C| |q|),
//   C = 1 + B (1 + A) / |1 + A| = (1 - s b.a, s (b + b x a)),  s = 1 / sqrt(1 + |a|^2):
// the same scheme, with C formed from the angular velocities alone, so that one quaternion
// product and one normalisation depend on q.
inline Quat leapfrog_isotropic(const Quat& q, const Vec3& w_now, const Vec3& w_half, double h) {
  const Vec3 a = w_now * (0.25 * h), b = w_half * (0.5 * h);
  const double s = inverse_sqrt_near_one(1.0 + a.squaredNorm());
  const Vec3 cv = s * (b + b.cross(a));
  const Quat c(1.0 - s * b.dot(a), cv[0], cv[1], cv[2]);
  return quat_mul(c, q) * inverse_sqrt_near_one(c.squaredNorm() * q.squaredNorm());
}

// The larger of a and b, NaN once either is (std::max drops a NaN b).
inline double nan_max(double a, double b) { return a != a || !(b <= a) ? (a != a ? a : b) : a; }

// The per-body stages are inlined into the body pass (one pass per body, values kept in
// registers between them).
#if defined(__GNUC__)
#define CLUMPDEM_BODY_STAGE __attribute__((always_inline)) inline
#else
#define CLUMPDEM_BODY_STAGE inline
#endif

// Member sphere centres of one body from its pose.
CLUMPDEM_BODY_STAGE void update_spheres(const WorldModel& model, WorldState& state, int b) {
  const int first = model.body_first_sphere[b];
  if (model.body_plain_sphere[b]) {
    state.sphere_position[first] = state.position[b];
    return;
  }
  const Template& t = *model.templates[model.body_template[b]];
  const Mat3 r = quat_to_matrix(state.orientation[b]);
  for (int k = 0; k < t.n_spheres(); ++k)
    state.sphere_position[first + k] = state.position[b] + r * t.sphere_centers()[k];
}

// The square of an upper bound of how far any member centre of the body has moved since the
// last rebuild: |x - x0| + 2 r_c |vec(q q0^-1)|, r_c the largest member-centre distance from
// the COM (the chord of a rotation by theta is 2 sin(theta / 2) r_c, and |vec(dq)| =
// sin(theta / 2)); |x - x0|^2 when r_c = 0.
CLUMPDEM_BODY_STAGE double squared_displacement_since_rebuild(const WorldModel& model, const WorldState& state,
                                                              const WorldWorkspace& work, int b) {
  const double center_radius = model.body_plain_sphere[b] ? 0.0 : model.template_center_radius[model.body_template[b]];
  if (center_radius == 0.0) return (state.position[b] - work.rebuild_position[b]).squaredNorm();
  const Quat dq = quat_mul(state.orientation[b], quat_conj(work.rebuild_orientation[b]));
  const double bound =
      (state.position[b] - work.rebuild_position[b]).norm() + 2.0 * center_radius * dq.tail<3>().norm();
  return bound * bound;
}

// First half kick (v, L) and drift (x, quaternion leapfrog of Karavaev, Kopysov & Sarmakeeva
// 2015, section 2, after Fincham 1992, Mol. Simul. 8:165; arranged as velocity Verlet,
// docs/method.md "Integrator") of one body with the forces at t, the velocities the contact
// law sees at t + h, the member spheres, and the body's squared displacement since the last
// rebuild (an upper bound for any member centre, see squared_displacement_since_rebuild).
CLUMPDEM_BODY_STAGE double kick_drift(const WorldModel& model, WorldState& state, const WorldWorkspace& work, int b,
                                      double h) {
  const double hh = 0.5 * h;
  const Vec3 accel = state.force[b] * model.body_inv_mass[b] + model.gravity;
  const Vec3 v = state.velocity[b] + accel * hh;
  state.velocity[b] = v;
  const Vec3 l_now = state.angular_momentum[b];
  const Vec3 torque = state.torque[b];
  const Vec3 l_half = l_now + torque * hh;
  const Vec3 x = state.position[b] + v * h;
  state.position[b] = x;
  // Velocities for the forces at t + h, extrapolated with the forces at t (second order).
  state.contact_velocity[b] = v + accel * hh;
  state.angular_momentum[b] = l_half;
  if (model.body_isotropic[b]) {
    // w = L / I in the world frame: no rotation matrices. A body that does not turn
    // (L(t) = L(t + h/2) = 0) keeps its quaternion as it is.
    const double inv_i = model.body_inv_inertia[b];
    if (any_nonzero(l_now, l_half)) {
      state.orientation[b] = leapfrog_isotropic(state.orientation[b], l_now * inv_i, l_half * inv_i, h);
    }
    state.contact_angular_velocity[b] = (l_half + torque * hh) * inv_i;
    if (model.body_plain_sphere[b]) {
      // One sphere at the COM: its centre is the body position.
      state.sphere_position[model.body_first_sphere[b]] = x;
      return squared_displacement_since_rebuild(model, state, work, b);
    }
  } else {
    // w~(t) from q(t), L(t); q(t + h/2); w~(t + h/2) from q(t + h/2), L(t + h/2); q(t + h).
    const Vec3& inertia = model.templates[model.body_template[b]]->principal_inertia();
    const Quat q = state.orientation[b];
    const Vec3 wb = quat_to_matrix(q).transpose() * l_now;
    const Quat q_half = advance_quat(q, q, wb.cwiseQuotient(inertia), hh);
    const Vec3 wb_half = (quat_to_matrix(q_half).transpose() * l_half).cwiseQuotient(inertia);
    state.orientation[b] = advance_quat(q, q_half, wb_half, h);
    state.contact_angular_velocity[b] = angular_velocity_of(state.orientation[b], l_half + torque * hh, inertia);
  }
  update_spheres(model, state, b);
  return squared_displacement_since_rebuild(model, state, work, b);
}

// The second half kick with the forces at t + h: v(t + h), L(t + h).
CLUMPDEM_BODY_STAGE void second_half_kick(const WorldModel& model, WorldState& state, int b, double h) {
  state.velocity[b] += (state.force[b] * model.body_inv_mass[b] + model.gravity) * (0.5 * h);
  const Vec3 l = state.angular_momentum[b] + state.torque[b] * (0.5 * h);
  state.angular_momentum[b] = l;
}

// The per-body pass over block `block` (detail::kKernelBlock consecutive bodies): optionally
// the second half kick of the previous step (second_half_kick()), then kick_drift(); a block
// of plain spheres goes through the vector kernel when `kernels`. Without external loads the
// forces and torques, used up, are zeroed here, where they are at hand: the contact loop that
// follows sums into them (state.forces_cleared). Returns the largest squared displacement.
CLUMPDEM_BODY_STAGE double kick_drift_block(const WorldModel& model, WorldState& state, const WorldWorkspace& work,
                                            int block, double h, bool second_kick, bool kernels) {
  constexpr int kb = detail::kKernelBlock;
  const int b0 = kb * block;
  if (kernels && model.plain_block[block]) {
    const detail::SphereBlock blk{state.force[b0].data(),
                                  state.torque[b0].data(),
                                  &model.body_inv_mass[b0],
                                  &model.body_inv_inertia[b0],
                                  work.rebuild_position[b0].data(),
                                  state.velocity[b0].data(),
                                  state.angular_momentum[b0].data(),
                                  state.position[b0].data(),
                                  state.sphere_position[model.body_first_sphere[b0]].data(),
                                  state.contact_velocity[b0].data(),
                                  state.contact_angular_velocity[b0].data(),
                                  state.orientation[b0].data()};
    return detail::kick_drift_spheres8(blk, model.gravity.data(), h, second_kick, !state.external_loads);
  }
  double moved = 0.0;
  for (int b = b0; b < std::min(b0 + kb, model.n_bodies()); ++b) {
    if (model.frozen(b)) {  // lost from the domain box: at rest where it is
      state.force[b].setZero();
      state.torque[b].setZero();
      continue;
    }
    if (second_kick) second_half_kick(model, state, b, h);
    moved = nan_max(moved, kick_drift(model, state, work, b, h));
    if (!state.external_loads) {
      state.force[b].setZero();
      state.torque[b].setZero();
    }
  }
  // A NaN displacement as +inf, which the maxima over blocks keep: a rebuild is then due
  // (rebuild_due()) and the step's check sees it, instead of the NaN hiding.
  return moved != moved ? std::numeric_limits<double>::infinity() : moved;
}

}  // namespace

Vec3 angular_velocity_of(const Quat& q, const Vec3& l, const Vec3& inertia) {
  const Mat3 r = quat_to_matrix(q);
  return r * (r.transpose() * l).cwiseQuotient(inertia);
}

double body_pass(const WorldModel& model, WorldState& state, const WorldWorkspace& work, const StepOptions& opt,
                 bool second_kick) {
  const int threads = opt.threads;
  const int nb = model.n_bodies();
  const int n_blocks = (nb + detail::kKernelBlock - 1) / detail::kKernelBlock;
  const double h = opt.h;  // locals, not re-read from opt after every store into the state
  const bool kernels = opt.kernels;
  double moved = 0.0;
  CLUMPDEM_PARALLEL_FOR_MAX(nb, moved)
  for (int k = 0; k < n_blocks; ++k)
    moved = std::max(moved, kick_drift_block(model, state, work, k, h, second_kick, kernels));
  state.forces_cleared = !state.external_loads;
  return moved;
}

void second_half_kicks(const WorldModel& model, WorldState& state, const StepOptions& opt) {
  const int threads = opt.threads;
  const int nb = model.n_bodies();
  CLUMPDEM_PARALLEL_FOR(nb)
  for (int b = 0; b < nb; ++b)
    if (!model.frozen(b)) second_half_kick(model, state, b, opt.h);
}

void place_spheres(const WorldModel& model, WorldState& state) {
  for (int b = 0; b < model.n_bodies(); ++b) update_spheres(model, state, b);
}

double largest_displacement(const WorldModel& model, const WorldState& state, const WorldWorkspace& work) {
  double moved = 0.0;
  for (int b = 0; b < model.n_bodies(); ++b)
    moved = std::max(moved, squared_displacement_since_rebuild(model, state, work, b));
  return moved;
}

void finish_step(WorldState& state, double h) {
  state.time += h;
  ++state.steps;
  state.angular_velocity_valid = false;
}

}  // namespace clumpdem::stages

namespace clumpdem {

// w is derived from L and q again when next asked for: the values held until a step (given to
// add_body, or derived) are stale after it, and their storage is returned.
void WorldState::release_angular_velocity() {
  angular_velocity_valid = false;
  std::vector<Vec3>().swap(angular_velocity_cache);
}

// Sized when asked for: a step releases the derived values it makes stale.
const std::vector<Vec3>& WorldState::angular_velocity(const WorldModel& model) const {
  if (!angular_velocity_valid) {
    angular_velocity_cache.resize(angular_momentum.size());
    for (std::size_t b = 0; b < angular_velocity_cache.size(); ++b)
      angular_velocity_cache[b] =
          model.body_isotropic[b]
              ? Vec3(angular_momentum[b] * model.body_inv_inertia[b])
              : stages::angular_velocity_of(orientation[b], angular_momentum[b],
                                            model.templates[model.body_template[b]]->principal_inertia());
    angular_velocity_valid = true;
  }
  return angular_velocity_cache;
}

}  // namespace clumpdem
