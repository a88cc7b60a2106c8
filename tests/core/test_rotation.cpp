// Torque-free rigid-body rotation with the paper's quaternion leapfrog (method.md section 2):
// conservation of angular momentum and energy, the intermediate-axis (Dzhanibekov) flip at the
// period of Euler's equations, second-order convergence, and exact spin about a principal axis.
// The reference solutions are computed here: a fine RK4 of Euler's equations plus the
// quaternion kinematics, and the Jacobi-elliptic closed form 4 K(k) / omega_p of the period.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "clumpdem/world.hpp"
#include "test_util.hpp"

using namespace clumpdem;
using namespace clumpdem_test;

namespace {

// Principal moments (kg m^2) of the test body: asymmetric, I1 < I2 < I3.
const Vec3 kI(0.1, 0.2, 0.3);
const Vec3 kW0(0.01, 1.0, 0.01);  // rad/s, body = world frame at t = 0: mostly about axis 2

// A one-sphere template with user-given inertia diag(kI) (not a sphere's own).
TemplatePtr asymmetric_body() {
  // Soft and light, so the Rayleigh-time bound (0.2 t_R = 0.11 s) is far above the steps used.
  const Material m = Material::make(1e5, 0.3, 1000.0, "top");
  MassProperties mp;
  mp.mass = 1.0;
  mp.inertia = kI.asDiagonal();
  return Template::from_spheres({Vec3::Zero()}, {1.0}, m, mp);
}

// --- independent reference: state (w~ body frame, q body to world) --------------------------
struct State {
  Vec3 w;
  std::array<double, 4> q;  // (w, x, y, z)
};

State derivative(const State& s) {
  State d;
  // Euler: I1 dw1/dt = (I2 - I3) w2 w3, and cyclic.
  d.w = Vec3((kI[1] - kI[2]) * s.w[1] * s.w[2] / kI[0], (kI[2] - kI[0]) * s.w[2] * s.w[0] / kI[1],
             (kI[0] - kI[1]) * s.w[0] * s.w[1] / kI[2]);
  // dq/dt = 1/2 q (0, w~), Hamilton product written out.
  const auto& q = s.q;
  const double a = s.w[0], b = s.w[1], c = s.w[2];
  d.q = {0.5 * (-q[1] * a - q[2] * b - q[3] * c), 0.5 * (q[0] * a + q[2] * c - q[3] * b),
         0.5 * (q[0] * b - q[1] * c + q[3] * a), 0.5 * (q[0] * c + q[1] * b - q[2] * a)};
  return d;
}

State axpy(const State& s, const State& d, double h) {
  State o;
  o.w = s.w + h * d.w;
  for (int i = 0; i < 4; ++i) o.q[i] = s.q[i] + h * d.q[i];
  return o;
}

// RK4 from t = 0 to each of `times` (ascending), step <= h.
std::vector<State> reference(const std::vector<double>& times, double h) {
  State s{kW0, {1.0, 0.0, 0.0, 0.0}};
  double t = 0.0;
  std::vector<State> out;
  for (double target : times) {
    while (t < target) {
      const double step = std::min(h, target - t);
      const State k1 = derivative(s);
      const State k2 = derivative(axpy(s, k1, step / 2));
      const State k3 = derivative(axpy(s, k2, step / 2));
      const State k4 = derivative(axpy(s, k3, step));
      s.w += step / 6 * (k1.w + 2 * k2.w + 2 * k3.w + k4.w);
      for (int i = 0; i < 4; ++i) s.q[i] += step / 6 * (k1.q[i] + 2 * k2.q[i] + 2 * k3.q[i] + k4.q[i]);
      t += step;
    }
    out.push_back(s);
  }
  return out;
}

// Complete elliptic integral of the first kind K(m), m = k^2, by the arithmetic-geometric mean.
double elliptic_k(double m) {
  double a = 1.0, b = std::sqrt(1.0 - m);
  for (int i = 0; i < 50 && std::abs(a - b) > 1e-16 * a; ++i) {
    const double an = 0.5 * (a + b);
    b = std::sqrt(a * b);
    a = an;
  }
  return M_PI / (2.0 * a);
}

// Period of w~(t) for a torque-free asymmetric top (Landau & Lifshitz, Mechanics, section 37).
double euler_period() {
  const double I1 = kI[0], I2 = kI[1], I3 = kI[2];
  const double e2 = I1 * kW0[0] * kW0[0] + I2 * kW0[1] * kW0[1] + I3 * kW0[2] * kW0[2];  // 2E
  const double l2 = std::pow(I1 * kW0[0], 2) + std::pow(I2 * kW0[1], 2) + std::pow(I3 * kW0[2], 2);
  double wp, m;
  if (l2 > e2 * I2) {
    wp = std::sqrt((I3 - I2) * (l2 - e2 * I1) / (I1 * I2 * I3));
    m = (I2 - I1) * (e2 * I3 - l2) / ((I3 - I2) * (l2 - e2 * I1));
  } else {
    wp = std::sqrt((I2 - I1) * (e2 * I3 - l2) / (I1 * I2 * I3));
    m = (I3 - I2) * (l2 - e2 * I1) / ((I2 - I1) * (e2 * I3 - l2));
  }
  return 4.0 * elliptic_k(m) / wp;
}

// The engine's body-frame angular velocity, R^T w.
Vec3 body_omega(const World& w) {
  return quat_to_matrix(w.body_orientation()[0]).transpose() * w.body_angular_velocity()[0];
}

struct Flips {
  std::vector<double> times;  // zero crossings of w~_2, interpolated
};

}  // namespace

TEST(Rotation, ReferenceMatchesEllipticPeriod) {
  // Sanity of the reference itself: the RK4 (h = 1e-3 s, error ~1e-12) sign changes of w~_2
  // are half a period apart, and that period equals 4 K(k) / omega_p to 1e-6.
  const double period = euler_period();
  note("elliptic_period_s", period);
  std::vector<double> ts;
  for (double t = 0.0; t <= 2.6 * period; t += 1e-3) ts.push_back(t);
  const auto ref = reference(ts, 1e-3);
  std::vector<double> zeros;
  for (std::size_t i = 1; i < ref.size(); ++i)
    if ((ref[i - 1].w[1] > 0) != (ref[i].w[1] > 0))
      zeros.push_back(ts[i - 1] + (ts[i] - ts[i - 1]) * ref[i - 1].w[1] / (ref[i - 1].w[1] - ref[i].w[1]));
  ASSERT_GE(zeros.size(), 5u);
  note("rk4_first_flip_s", zeros[0]);
  EXPECT_NEAR((zeros[2] - zeros[0]) / period, 1.0, 1e-6);
  EXPECT_NEAR((zeros[4] - zeros[2]) / period, 1.0, 1e-6);
}

namespace {

struct EngineRun {
  std::vector<double> flips;  // interpolated zero crossings of w~_2, s
  double max_rel_energy_error = 0.0;
  double max_rel_momentum_error = 0.0;  // |L(t) - L(0)| / |L(0)|
  double final_energy_error = 0.0;
  Vec3 w_end;  // body-frame angular velocity at the end
  Quat q_end;
};

EngineRun run_engine(double dt, double duration) {
  World world(Vec3::Zero());
  world.add_body(asymmetric_body(), Vec3::Zero(), quat_identity(), Vec3::Zero(), kW0);
  world.set_dt(dt);
  EngineRun r;
  // Independent initial values: 2E = sum I w^2, L = I w (body = world at t = 0).
  const double e0 = 0.5 * kI.dot(kW0.cwiseProduct(kW0));
  const Vec3 l0 = kI.cwiseProduct(kW0);
  double w2_prev = kW0[1];
  const long n = std::lround(duration / dt);
  for (long k = 0; k < n; ++k) {
    world.step();
    const Vec3 wb = body_omega(world);
    if ((w2_prev > 0) != (wb[1] > 0)) r.flips.push_back(world.time() - dt * wb[1] / (wb[1] - w2_prev));
    w2_prev = wb[1];
    r.max_rel_energy_error = std::max(r.max_rel_energy_error, std::abs(world.kinetic_energy() / e0 - 1.0));
    r.max_rel_momentum_error =
        std::max(r.max_rel_momentum_error, (world.body_angular_momentum()[0] - l0).norm() / l0.norm());
  }
  r.final_energy_error = world.kinetic_energy() / e0 - 1.0;
  r.w_end = body_omega(world);
  r.q_end = world.body_orientation()[0];
  return r;
}

}  // namespace

// Zero torque: the velocity-Verlet kicks add T dt/2 = 0, so L is untouched (world frame), and
// |L| is conserved exactly; asserted to 1e-12 relative (round-off only). Kinetic energy: the
// quaternion leapfrog is not symplectic and shows a slow one-signed drift; observed max
// |E/E0 - 1| over 5 periods (195 s, 19,500 steps) at dt = 0.01 s (w dt = 0.01): 2.1e-6
// (2.7e-7 at dt = 0.005: the drift scales as dt^3). Bound 1e-5.
// The flip: w~_2 changes sign every half period of Euler's equations. First flip at
// 10.9168 s (RK4) vs 10.9168 s (engine, observed difference 1.4e-5 s): tolerance 1e-3 relative.
// Period (closed form 4 K(k) / omega_p = 39.106 s): each full period measured from successive
// same-direction sign changes within 1% (observed: the last one 39.233 s, +0.33%; the period
// near the separatrix is very sensitive to the energy: +3% at dt = 0.02, -11% at dt = 0.05).
TEST(Rotation, TorqueFreeTopConservesMomentumEnergyAndFlipsOnTime) {
  const double period = euler_period();
  const double dt = 0.01;
  const EngineRun r = run_engine(dt, 5.0 * period);
  note("max_rel_momentum_error", r.max_rel_momentum_error);
  note("max_rel_energy_error_dt0.01_5periods", r.max_rel_energy_error);
  EXPECT_LE(r.max_rel_momentum_error, 1e-12);
  EXPECT_LE(r.max_rel_energy_error, 1e-5);

  // The reference first flip from the RK4 (h = 1e-3 s).
  std::vector<double> ts;
  for (double t = 0.0; t <= 0.5 * period; t += 1e-3) ts.push_back(t);
  const auto ref = reference(ts, 1e-3);
  double ref_flip = -1.0;
  for (std::size_t i = 1; i < ref.size() && ref_flip < 0; ++i)
    if (ref[i].w[1] <= 0)
      ref_flip = ts[i - 1] + (ts[i] - ts[i - 1]) * ref[i - 1].w[1] / (ref[i - 1].w[1] - ref[i].w[1]);
  ASSERT_GT(ref_flip, 0.0);
  // 5 periods = 10 sign changes.
  ASSERT_EQ(r.flips.size(), 10u);
  note("first_flip_engine_s", r.flips[0]);
  note("first_flip_reference_s", ref_flip);
  EXPECT_NEAR(r.flips[0] / ref_flip, 1.0, 1e-3);
  for (std::size_t i = 2; i < r.flips.size(); ++i) {
    const double p = r.flips[i] - r.flips[i - 2];
    note("flip_period_" + std::to_string(i - 1) + "_s", p);
    EXPECT_NEAR(p / period, 1.0, 1e-2) << "period " << i - 1;
  }
}

// Second order: the body-frame angular velocity and the orientation at t = 12 s (just past the
// first flip, where the solution is most sensitive) against the RK4 (h = 1e-4 s, error < 1e-12)
// at dt = 0.02, 0.01, 0.005 s. Observed error ratios 3.98 and 3.99 for w~ (7.9e-3 at dt = 0.1,
// 3.3e-4, 8.3e-5, 2.1e-5 at the three steps): asserted in [3, 5]. A first-order code (e.g. one
// building A(q) once per step from q(t), method.md section 2) gives ratios ~2.
TEST(Rotation, SecondOrderConvergence) {
  const double t_end = 12.0;
  const State ref = reference({t_end}, 1e-4)[0];
  const Quat qref(ref.q[0], ref.q[1], ref.q[2], ref.q[3]);
  std::vector<double> w_err, q_err;
  for (double dt : {0.02, 0.01, 0.005}) {
    const EngineRun r = run_engine(dt, t_end);
    w_err.push_back((r.w_end - ref.w).norm());
    q_err.push_back(std::min((r.q_end - qref).norm(), (r.q_end + qref).norm()));
    note("w_error_dt" + std::to_string(dt), w_err.back());
    note("q_error_dt" + std::to_string(dt), q_err.back());
  }
  for (int i = 0; i < 2; ++i) {
    note("w_error_ratio_" + std::to_string(i), w_err[i] / w_err[i + 1]);
    note("q_error_ratio_" + std::to_string(i), q_err[i] / q_err[i + 1]);
    EXPECT_GT(w_err[i] / w_err[i + 1], 3.0);
    EXPECT_LT(w_err[i] / w_err[i + 1], 5.0);
    EXPECT_GT(q_err[i] / q_err[i + 1], 3.0);
    EXPECT_LT(q_err[i] / q_err[i + 1], 5.0);
  }
  // And the errors are small in absolute terms: w~ to 1e-3 rad/s at dt = 0.02 (|w| = 1 rad/s).
  EXPECT_LT(w_err[0], 1e-3);
}

// Spin about any principal axis, even the unstable intermediate one, stays exactly about that
// axis: A(q) L has exactly zero off-axis components when q rotates about the axis, so no
// round-off seeds the instability. Asserted with EXPECT_EQ for the off-axis components and to
// 4 ulps for the spin (L / I then times R: one rounding). The rotation angle advances at w0 to
// second order: the midpoint scheme's per-step angle works out to w0 dt (1 + (w0 dt)^2 / 96 +
// ...); observed relative angle error 4.1664e-6 = (0.02)^2 / 96 on all three axes. Bound
// (w0 dt)^2 / 10 = 4e-5 (a first-order scheme would be off by ~w0 dt = 2e-2).
TEST(Rotation, PrincipalAxisSpinIsKeptExactly) {
  const double dt = 0.01, w0 = 2.0;
  for (int axis = 0; axis < 3; ++axis) {
    World world(Vec3::Zero());
    const Vec3 w = w0 * Vec3::Unit(axis);
    world.add_body(asymmetric_body(), Vec3::Zero(), quat_identity(), Vec3::Zero(), w);
    world.set_dt(dt);
    const long n = 1000;  // 20 rad, ~3 turns
    world.step(n);
    const Vec3& we = world.body_angular_velocity()[0];
    for (int c = 0; c < 3; ++c) {
      if (c == axis)
        EXPECT_DOUBLE_EQ(we[c], w0) << "axis " << axis;
      else
        EXPECT_EQ(we[c], 0.0) << "axis " << axis << " component " << c;
    }
    EXPECT_EQ(world.body_position()[0], Vec3::Zero());
    // Rotation angle from the quaternion, unwrapped via the known number of turns.
    const Quat& q = world.body_orientation()[0];
    const double half = std::atan2(q.tail<3>().dot(Vec3::Unit(axis)), q[0]);  // in (-pi, pi]
    double angle = 2.0 * half;
    const double expected = w0 * dt * n;
    while (angle < expected - M_PI) angle += 2 * M_PI;
    const double rel = angle / expected - 1.0;
    note("principal_axis_" + std::to_string(axis) + "_angle_relerr", rel);
    EXPECT_LT(std::abs(rel), std::pow(w0 * dt, 2) / 10.0);
    EXPECT_EQ(q.tail<3>().cross(Vec3::Unit(axis)).norm(), 0.0);
  }
}
