// Contact sub-models (issue 11): rolling resistance (cdt, epsd), twisting (marshall), cohesion
// (sjkr, jkr, dmt), normal hooke, tangential linear. Every expected value is computed here from
// the closed forms written out in the comments (the conventions: the sub-model spec;
// Johnson, Contact Mechanics, 1985, for JKR; Ai et al. 2011 for epsd; Marshall 2009 for the
// twist; Derjaguin-Muller-Toporov for DMT), never from the engine's own helpers, except where a
// test checks such a helper against the formula.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "clumpdem/contact_law.hpp"
#include "clumpdem/material.hpp"
#include "clumpdem/world.hpp"
#include "impact.hpp"
#include "test_util.hpp"

using namespace clumpdem;
using namespace clumpdem_test;

namespace {

constexpr double kG = 9.81;
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

// A glass ball (r = 1 cm, E = 70 GPa, nu = 0.22, rho = 2500) on a rigid floor:
// E* = E / (1 - nu^2) = 7.36e10 Pa, G* = G / (2 - nu) = 1.61e10 Pa, m = 10.47 g, I = 2/5 m r^2;
// under its weight the Hertz overlap is d0 = 4.8e-8 m (d0 / r = 4.8e-6), and the stability
// bound 0.2 t_Rayleigh = 2.03e-6 s.
struct Glass {
  double r = 0.01, rho = 2500.0, E = 7e10, nu = 0.22;
  Material ball = Material::make(E, nu, rho, "glass");
  Material floor = Material::rigid("floor");
  double mass() const { return rho * 4.0 / 3.0 * M_PI * r * r * r; }
  double inertia() const { return 0.4 * mass() * r * r; }
  double es() const { return e_star(E, nu, kInf, 0.0); }
  double gs() const { return E / (2.0 * (1.0 + nu)) / (2.0 - nu); }
  // Hertz overlap under the normal load N: N = 4/3 E* sqrt(r) d^1.5.
  double overlap(double load) const { return std::pow(3.0 * load / (4.0 * es() * std::sqrt(r)), 2.0 / 3.0); }
};

// One ball on the floor z = 0 (inward normal +z) under gravity g, placed at the static overlap of
// its normal load -g_z m, with velocity v and angular velocity w.
std::unique_ptr<World> ball_on_floor(const Glass& b, const Interaction& it, const Vec3& g, double dt, const Vec3& v,
                                     const Vec3& w) {
  auto world = std::make_unique<World>(g);
  world->add_plane(Vec3::Zero(), Vec3::UnitZ(), b.floor);
  world->set_interaction(b.ball, b.floor, it);
  const double d0 = b.overlap(-g.z() * b.mass());
  world->add_body(Template::sphere(b.r, b.ball), Vec3(0, 0, b.r - d0), quat_identity(), v, w);
  world->set_dt(dt);
  return world;
}

// Steps until the world's time is t (to the nearest step).
void run_to(World& w, double t) {
  const long n = std::lround((t - w.time()) / w.dt());
  if (n > 0) w.step(n);
}

Interaction with_cdt(Interaction it, double mu_r) {
  it.rolling_model = RollingModel::cdt;
  it.rolling_friction = mu_r;
  return it;
}

Interaction with_epsd(Interaction it, double mu_r, double k_r = 0.0, double eta_r = 0.0) {
  it.rolling_model = RollingModel::epsd;
  it.rolling_friction = mu_r;
  it.rolling_stiffness = k_r;
  it.rolling_damping = eta_r;
  return it;
}

// Kinematics of one contact along n = +z with zero velocities.
ContactKinematics kinematics(double overlap, double r_star, double m_star, double dt) {
  ContactKinematics k{};
  k.overlap = overlap;
  k.normal = Vec3::UnitZ();
  k.velocity = Vec3::Zero();
  k.angular_velocity = Vec3::Zero();
  k.r_star = r_star;
  k.m_star = m_star;
  k.contact_area = 0.0;
  k.inv_inertia_sum = 0.0;
  k.rolling_inertia = 0.0;
  k.touching_before = false;
  k.dt = dt;
  return k;
}

// One evaluation with a fresh history.
ContactResult evaluate_fresh(const PairLaw& law, const ContactKinematics& k) {
  ContactHistory h;
  return evaluate_law(law, k, h);
}

double hertz(double es, double rs, double d) { return 4.0 / 3.0 * es * std::sqrt(rs) * std::pow(d, 1.5); }

// Minimum of f on [lo, hi] by a grid of n points refined by golden-section search around the
// best grid point (f unimodal near its minimum).
double minimum(const std::function<double(double)>& f, double lo, double hi, int n = 2000) {
  double best_x = lo, best_f = f(lo);
  for (int i = 1; i <= n; ++i) {
    const double x = lo + (hi - lo) * i / n;
    const double fx = f(x);
    if (fx < best_f) best_f = fx, best_x = x;
  }
  double a = std::max(lo, best_x - (hi - lo) / n), c = std::min(hi, best_x + (hi - lo) / n);
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 200; ++it) {
    const double x1 = c - phi * (c - a), x2 = a + phi * (c - a);
    if (f(x1) < f(x2))
      c = x2;
    else
      a = x1;
  }
  return std::min(best_f, f(0.5 * (a + c)));
}

// Johnson's JKR curve in parametric form (contact radius a), w = 2 gamma the work of adhesion:
// d(a) = a^2/R* - sqrt(2 pi w a / E*),  F(a) = 4 E* a^3 / (3 R*) - sqrt(8 pi w E* a^3).
struct JohnsonJkr {
  double es, rs, w;
  double d(double a) const { return a * a / rs - std::sqrt(2.0 * M_PI * w * a / es); }
  double f(double a) const { return 4.0 * es * a * a * a / (3.0 * rs) - std::sqrt(8.0 * M_PI * w * es * a * a * a); }
  // d(a0) = 0: a0^3 = 2 pi w R*^2 / E*.
  double a0() const { return std::cbrt(2.0 * M_PI * w * rs * rs / es); }
  // dd/da = 0 (the break under displacement control): a_c^3 = pi w R*^2 / (8 E*).
  double ac() const { return std::cbrt(M_PI * w * rs * rs / (8.0 * es)); }
  // dF/da = 0 (the pull-off under load control): a_p^3 = 9 pi w R*^2 / (8 E*).
  double ap() const { return std::cbrt(9.0 * M_PI * w * rs * rs / (8.0 * es)); }
  // The length scale (pi^2 w^2 R* / E*^2)^(1/3); d_c = -3/4 of it.
  double scale() const { return std::cbrt(M_PI * M_PI * w * w * rs / (es * es)); }
  // a on the stable branch (a > a_c, where d increases with a) at which F = load: bisection
  // (F increases with a for a > a_p).
  double a_at_load(double load) const {
    double lo = ap(), hi = 100.0 * a0();
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      (f(mid) < load ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
};

}  // namespace

// =============================================================================================
// Rolling resistance: cdt
// =============================================================================================

// A ball rolling without slip along +x (v0, w_y = v0 / r, so the contact point is at rest) on a
// horizontal floor with cdt: the rolling torque -mu_r r N about y (N = m g) and the friction
// force F give m dv/dt = F and I dw/dt = -r F - mu_r r m g with v = r w, so
//   dv/dt = -mu_r g m r^2 / (I + m r^2) = -(5/7) mu_r g,  stopping after t_s = v0 / |dv/dt| at
//   s = v0^2 / (2 |dv/dt|) = 7 v0^2 / (10 mu_r g).
// mu = 1 (the friction needed, (2/7) mu_r m g, is far below mu m g), e = 0.3. Corrections: the
// lever r - d0/2 and the overlap, O(d0 / r) = 5e-6; the tangential spring starts unloaded and
// rings (period 0.2 ms, zeta_t = 0.33) for about a millisecond, long before t_s / 4 = 9 ms.
// The deceleration is measured between t_s/4 and 3 t_s/4 from v, the distance at 1.3 t_s (the ball
// is then at rest). Tolerance 1e-3 relative on both, at dt = 2e-6 s (0.98 of the bound) and 1e-6 s.
TEST(SubModelRolling, CdtRollingDecelerationAndStoppingDistance) {
  const Glass b;
  const double mu_r = 0.2, v0 = 0.05;
  const double decel = 5.0 / 7.0 * mu_r * kG, t_s = v0 / decel, s = 7.0 * v0 * v0 / (10.0 * mu_r * kG);
  const Interaction it = with_cdt(Interaction::from_restitution(0.3, 1.0), mu_r);
  for (double dt : {2e-6, 1e-6}) {
    const std::string tag = "cdt_dt" + std::to_string(static_cast<int>(std::lround(dt * 1e7)));
    auto w = ball_on_floor(b, it, Vec3(0, 0, -kG), dt, Vec3(v0, 0, 0), Vec3(0, v0 / b.r, 0));
    ASSERT_LT(dt, w->stability_bound());
    run_to(*w, 0.25 * t_s);
    const double t1 = w->time(), v1 = w->body_velocity()[0].x();
    // Rolling without slip: the contact point's velocity v - w_y (r - d/2) below 1e-3 v0.
    EXPECT_LT(std::abs(v1 - w->body_angular_velocity()[0].y() * b.r), 1e-3 * v0);
    run_to(*w, 0.75 * t_s);
    const double t2 = w->time(), v2 = w->body_velocity()[0].x();
    const double a_meas = (v1 - v2) / (t2 - t1);
    run_to(*w, 1.3 * t_s);
    const double x = w->body_position()[0].x();
    note(tag + "_decel_relerr", a_meas / decel - 1.0);
    note(tag + "_distance_relerr", x / s - 1.0);
    EXPECT_NEAR(a_meas / decel, 1.0, 1e-3) << dt;
    EXPECT_NEAR(x / s, 1.0, 1e-3) << dt;
    // At rest after the stop: speed below 1e-4 v0 (the residual ringing of the tangential spring).
    EXPECT_LT(std::abs(w->body_velocity()[0].x()), 1e-4 * v0) << dt;
    // The motion stays in the x-z plane.
    EXPECT_EQ(w->body_velocity()[0].y(), 0.0);
    EXPECT_EQ(w->body_angular_velocity()[0].x(), 0.0);
    EXPECT_EQ(w->body_angular_velocity()[0].z(), 0.0);
  }
}

// cdt must not chatter (docs/method.md: "a body at rest feels no couple, and one that is about to
// stop comes to rest instead of turning back"). (a) A ball exactly at rest on a horizontal
// floor: w_r is exactly zero, so the couple must be exactly zero (not 0/0), and velocity and spin
// stay exactly zero. (b) A ball rolled at v0 = 5 mm/s stops after t_s = 3.6 ms and must then
// rest. An unlimited couple -mu_r r N w_r/|w_r| would flip the spin by dw = mu_r r N h / I
// (9.8e-4 rad/s at h = 2e-6 s) every step; with the limit |M| <= |w_r| I / h it must settle.
// Over [20, 30] ms: the couple |M| < 1e-3 M_max (M_max = mu_r r m g), max |w| < 1e-3 dw, and the
// centre moves less than 1e-10 m. (c) The same for a ball spinning freely about y (friction 0,
// so no coupling to the translation), which stops after w0 I / M_max = 25 us: afterwards
// |M| < 1e-3 M_max and |w| < 1e-3 dw over 2000 steps.
TEST(SubModelRolling, CdtBallAtRestStaysAtRest) {
  const Glass b;
  const double mu_r = 0.2, m_max = mu_r * b.r * b.mass() * kG;
  const Interaction it = with_cdt(Interaction::from_restitution(0.3, 1.0), mu_r);
  for (double dt : {2e-6, 1e-6}) {
    const std::string tag = "_dt" + std::to_string(static_cast<int>(std::lround(dt * 1e7)));
    const double chatter = m_max * dt / b.inertia();
    {
      auto w = ball_on_floor(b, it, Vec3(0, 0, -kG), dt, Vec3::Zero(), Vec3::Zero());
      w->step(2000);
      const Vec3 om = w->body_angular_velocity()[0], v = w->body_velocity()[0];
      EXPECT_TRUE(om.allFinite() && v.allFinite());
      EXPECT_EQ(om.norm(), 0.0) << dt;
      EXPECT_EQ(v.x(), 0.0) << dt;
      EXPECT_EQ(v.y(), 0.0) << dt;
      EXPECT_EQ(w->contacts()[0].rolling_torque, Vec3::Zero()) << dt;
    }
    {
      const double v0 = 5e-3;
      auto w = ball_on_floor(b, it, Vec3(0, 0, -kG), dt, Vec3(v0, 0, 0), Vec3(0, v0 / b.r, 0));
      run_to(*w, 0.02);
      const double x_20 = w->body_position()[0].x();
      double max_w = 0.0, max_m = 0.0;
      while (w->time() < 0.03 - 0.5 * dt) {
        w->step();
        max_w = std::max(max_w, w->body_angular_velocity()[0].norm());
        max_m = std::max(max_m, w->contacts()[0].rolling_torque.norm());
      }
      const double drift = std::abs(w->body_position()[0].x() - x_20);
      note("cdt_rest_max_spin_over_chatter" + tag, max_w / chatter);
      note("cdt_rest_max_couple_over_Mmax" + tag, max_m / m_max);
      note("cdt_rest_drift_m" + tag, drift);
      EXPECT_LT(max_m, 1e-3 * m_max) << dt;
      EXPECT_LT(max_w, 1e-3 * chatter) << dt;
      EXPECT_LT(drift, 1e-10) << dt;
      // It did roll, and stopped where cdt says (1e-3; see the test above).
      EXPECT_NEAR(x_20 / (7.0 * v0 * v0 / (10.0 * mu_r * kG)), 1.0, 1e-3) << dt;
    }
    {
      const double w0 = 0.0123;  // stops after 12.5 steps at h = 2e-6 s
      auto w = ball_on_floor(b, with_cdt(Interaction::from_restitution(0.3, 0.0), mu_r), Vec3(0, 0, -kG), dt,
                             Vec3::Zero(), Vec3(0, w0, 0));
      run_to(*w, 2.0 * w0 * b.inertia() / m_max + 100 * dt);
      double max_w = 0.0, max_m = 0.0;
      for (int k = 0; k < 2000; ++k) {
        w->step();
        max_w = std::max(max_w, w->body_angular_velocity()[0].norm());
        max_m = std::max(max_m, w->contacts()[0].rolling_torque.norm());
      }
      note("cdt_free_spin_max_couple_over_Mmax" + tag, max_m / m_max);
      note("cdt_free_spin_max_spin_over_chatter" + tag, max_w / chatter);
      EXPECT_LT(max_m, 1e-3 * m_max) << dt;
      EXPECT_LT(max_w, 1e-3 * chatter) << dt;
    }
  }
}

// cdt at the level of one evaluation: M = -mu_r R* N w_r / |w_r|, w_r = w - (w.n) n, N = F_n
// (Hertz, no damping at zero velocity); the part of w along n does not count; the magnitude is
// limited to |w_r| / (h (1/I_i + 1/I_j)). Tolerance 1e-14 relative.
TEST(SubModelRolling, CdtLaw) {
  const Glass b;
  const double mu_r = 0.2, d = 1e-6, rs = 0.01, ms = 0.01, h = 1e-6, inv_i = 1.0 / 4e-7;
  const PairLaw law = compile_law(b.ball, b.floor, with_cdt(Interaction::from_damping_ratio(0.0, 1.0), mu_r));
  const double fn = hertz(b.es(), rs, d);  // 9.8 N
  ContactKinematics k = kinematics(d, rs, ms, h);
  k.inv_inertia_sum = inv_i;
  k.angular_velocity = Vec3(3.0, -4.0, 7.0);  // w_r = (3, -4, 0), |w_r| = 5
  ContactResult r = evaluate_fresh(law, k);
  ASSERT_TRUE(r.touching);
  EXPECT_NEAR(r.normal_force / fn, 1.0, 1e-14);
  const Vec3 expected = -mu_r * rs * fn * Vec3(3.0, -4.0, 0.0) / 5.0;
  EXPECT_NEAR((r.rolling_torque - expected).norm() / expected.norm(), 0.0, 1e-14);
  EXPECT_EQ(r.twisting_torque, Vec3::Zero());
  EXPECT_EQ(r.cohesion_force, 0.0);
  // Slow rolling: |w_r| / (h / I) = 4e-4 N m < mu_r R* N = 0.0196 N m: the limit holds.
  k.angular_velocity = Vec3(0.0, 1e-3, 0.0);
  r = evaluate_fresh(law, k);
  EXPECT_NEAR(r.rolling_torque.y() / (-1e-3 / (h * inv_i)), 1.0, 1e-14);
  EXPECT_EQ(r.rolling_torque.x(), 0.0);
  EXPECT_EQ(r.rolling_torque.z(), 0.0);
  // Spin about the normal only: no rolling torque.
  k.angular_velocity = Vec3(0.0, 0.0, 5.0);
  r = evaluate_fresh(law, k);
  EXPECT_EQ(r.rolling_torque, Vec3::Zero());
}

// =============================================================================================
// Rolling resistance: epsd
// =============================================================================================

// epsd at the level of one evaluation (Ai et al. 2011): from an unloaded spring, M_k = -k_r w_r h
// (explicit k_r), kept in the history; with w = 0 the spring holds its torque; a large w_r caps
// it at M_m = mu_r R* N (plastic). The default k_r = 2.25 mu_r^2 R*^2 S_n, S_n = 2 E* sqrt(R* d).
// The viscous part -2 eta_r sqrt(I_r k_r) w_r adds below the limit. Tolerances 1e-14 relative
// (1e-12 where a square root of a product enters).
TEST(SubModelRolling, EpsdLaw) {
  const Glass b;
  const double mu_r = 0.2, d = 1e-6, rs = 0.01, ms = 0.01, h = 1e-6, k_r = 50.0;
  const double fn = hertz(b.es(), rs, d), m_m = mu_r * rs * fn;  // M_m = 0.0196 N m
  {
    const PairLaw law = compile_law(b.ball, b.floor, with_epsd(Interaction::from_damping_ratio(0.0, 1.0), mu_r, k_r));
    ContactKinematics k = kinematics(d, rs, ms, h);
    k.angular_velocity = Vec3(0.0, 2.0, 9.0);  // w_r = (0, 2, 0)
    ContactHistory hist;
    ContactResult r = evaluate_law(law, k, hist);
    EXPECT_NEAR(r.rolling_torque.y() / (-k_r * 2.0 * h), 1.0, 1e-14);
    EXPECT_EQ(r.rolling_torque.x(), 0.0);
    EXPECT_EQ(r.rolling_torque.z(), 0.0);
    // The spring holds its torque when the rolling stops.
    k.angular_velocity = Vec3::Zero();
    r = evaluate_law(law, k, hist);
    EXPECT_NEAR(r.rolling_torque.y() / (-k_r * 2.0 * h), 1.0, 1e-14);
    // Fast rolling (from an unloaded spring): capped at M_m, against w_r.
    k.angular_velocity = Vec3(-1e6, 0.0, 0.0);
    r = evaluate_fresh(law, k);
    EXPECT_NEAR(r.rolling_torque.norm() / m_m, 1.0, 1e-14);
    EXPECT_NEAR(r.rolling_torque.x() / m_m, 1.0, 1e-14);
  }
  {
    // The default stiffness.
    const PairLaw law = compile_law(b.ball, b.floor, with_epsd(Interaction::from_damping_ratio(0.0, 1.0), mu_r));
    const double k_def = 2.25 * mu_r * mu_r * rs * rs * 2.0 * b.es() * std::sqrt(rs * d);  // 132 N m/rad
    ContactKinematics k = kinematics(d, rs, ms, h);
    k.angular_velocity = Vec3(0.0, 2.0, 0.0);
    const ContactResult r = evaluate_fresh(law, k);
    EXPECT_NEAR(r.rolling_torque.y() / (-k_def * 2.0 * h), 1.0, 1e-12);
  }
  {
    // Viscous part below the limit: I_r given (the wall's term is zero).
    const double eta_r = 0.5, i_r = 1.4e-6;
    const PairLaw law =
        compile_law(b.ball, b.floor, with_epsd(Interaction::from_damping_ratio(0.0, 1.0), mu_r, k_r, eta_r));
    ContactKinematics k = kinematics(d, rs, ms, h);
    k.rolling_inertia = i_r;
    k.angular_velocity = Vec3(0.0, 2.0, 0.0);
    const double expected = -k_r * 2.0 * h - 2.0 * eta_r * std::sqrt(i_r * k_r) * 2.0;  // 1.7e-2 < M_m
    ASSERT_LT(std::abs(expected), m_m);
    const ContactResult r = evaluate_fresh(law, k);
    EXPECT_NEAR(r.rolling_torque.y() / expected, 1.0, 1e-12);
  }
}

// epsd rolling to a stop. While the spring is elastic it resists with k_r theta (theta the roll
// since the start), then at theta_m = M_m / k_r it is capped at M_m = mu_r r m g and acts as cdt.
// The rolling torque's work, int M dtheta = M_m (theta - theta_m / 2), takes the kinetic energy
// 7/10 m v0^2, so the ball turns round at x_max = s + r theta_m / 2, s the cdt distance
// 7 v0^2 / (10 mu_r g); afterwards it springs back elastically (no rolling damping here) by up
// to 2 r theta_m. Bound used: |x_max - (s + r theta_m / 2)| < 1e-3 s (as for cdt), and, for the
// default k_r (2.25 mu_r^2 r^2 S_n: r theta_m / s = 8e-5), |x_max - s| < 1e-3 s + r theta_m.
// With a soft explicit k_r (r theta_m = 0.02 s) the elastic part is visible: x_max = 1.01 s,
// and the test would fail (by 10x its tolerance) for a law without it.
TEST(SubModelRolling, EpsdStoppingDistance) {
  const Glass b;
  const double mu_r = 0.2, v0 = 0.05, m = b.mass();
  const double s = 7.0 * v0 * v0 / (10.0 * mu_r * kG), t_s = v0 / (5.0 / 7.0 * mu_r * kG);
  const double d0 = b.overlap(m * kG), m_m = mu_r * b.r * m * kG;
  const double k_default = 2.25 * mu_r * mu_r * b.r * b.r * 2.0 * b.es() * std::sqrt(b.r * d0);
  const double k_soft = m_m / (0.02 * s / b.r);
  for (double k_r : {0.0, k_soft}) {
    const double theta_m = m_m / (k_r > 0.0 ? k_r : k_default);
    const double expected = s + 0.5 * b.r * theta_m;
    for (double dt : {2e-6, 1e-6}) {
      const Interaction it = with_epsd(Interaction::from_restitution(0.3, 1.0), mu_r, k_r);
      auto w = ball_on_floor(b, it, Vec3(0, 0, -kG), dt, Vec3(v0, 0, 0), Vec3(0, v0 / b.r, 0));
      run_to(*w, 0.9 * t_s);
      double x_max = w->body_position()[0].x();
      while (w->time() < 1.3 * t_s) {
        w->step();
        x_max = std::max(x_max, w->body_position()[0].x());
      }
      note(std::string(k_r > 0.0 ? "epsd_soft" : "epsd_default") + "_xmax_relerr_dt" +
               std::to_string(static_cast<int>(std::lround(dt * 1e7))),
           (x_max - expected) / s);
      note(std::string(k_r > 0.0 ? "epsd_soft" : "epsd_default") + "_r_theta_m_over_s", b.r * theta_m / s);
      EXPECT_NEAR(x_max, expected, 1e-3 * s) << k_r << " " << dt;
      if (k_r == 0.0) EXPECT_LT(std::abs(x_max - s), 1e-3 * s + b.r * theta_m) << dt;
      // Afterwards it only rings on the spring (amplitude r theta_m about x_max - r theta_m): it
      // neither rolls on nor rolls back further.
      const double x_end = w->body_position()[0].x();
      EXPECT_GT(x_end, x_max - 2.0 * b.r * theta_m - 1e-3 * s) << k_r << " " << dt;
    }
  }
}

// A ball on a floor tilted by alpha (gravity g (sin a, 0, -cos a), horizontal floor) with epsd:
// at rest the rolling spring carries the torque about the contact point r m g sin a, which the
// cap M_m = mu_r r m g cos a allows iff tan a <= mu_r. The rolling spring is critically damped
// (eta_r = 1, I_r = I + m r^2 the inertia of rolling about the contact point) so that the step
// load does not overshoot.
// tan a = 0.98 mu_r: the ball settles at x = 0.98 r theta_m plus the tangential spring's
// m g sin a / S_t (7e-8 and 7e-9 m); bound after T = 50 ms: |x| < 2 (r theta_m + m g sin a / S_t)
// and |v| < 1e-6 m/s.
// tan a = 1.02 mu_r: the spring is capped and the ball rolls away with the constant acceleration
// (I + m r^2) dw/dt = r m g (sin a - mu_r cos a), dv/dt = (5/7) g (sin a - mu_r cos a) =
// 0.028 m/s^2; x(T) = 3.5e-5 m, 250 times the bound above. The acceleration from v(T/2) and
// v(T): within 1e-2 (the net torque is 2% of the cap, so a relative error e in the cap shows as
// 50 e in it; d0 / r = 4.7e-6).
TEST(SubModelRolling, EpsdTiltedPlaneHoldsBelowMuRRollsAbove) {
  const Glass b;
  const double mu_r = 0.2, m = b.mass(), T = 0.05;
  for (double dt : {2e-6, 1e-6}) {
    for (double ratio : {0.98, 1.02}) {
      const double alpha = std::atan(ratio * mu_r);
      const Vec3 g(kG * std::sin(alpha), 0.0, -kG * std::cos(alpha));
      const Interaction it = with_epsd(Interaction::from_restitution(0.3, 1.0), mu_r, 0.0, 1.0);
      auto w = ball_on_floor(b, it, g, dt, Vec3::Zero(), Vec3::Zero());
      const double n_load = m * kG * std::cos(alpha), d0 = b.overlap(n_load);
      const double s_n = 2.0 * b.es() * std::sqrt(b.r * d0), s_t = 8.0 * b.gs() * std::sqrt(b.r * d0);
      const double theta_m = mu_r * b.r * n_load / (2.25 * mu_r * mu_r * b.r * b.r * s_n);
      const double bound = 2.0 * (b.r * theta_m + m * g.x() / s_t);
      run_to(*w, 0.5 * T);
      const double t1 = w->time(), v1 = w->body_velocity()[0].x();
      run_to(*w, T);
      const double t2 = w->time(), v2 = w->body_velocity()[0].x(), x = w->body_position()[0].x();
      const std::string tag = "epsd_tilt_" + std::to_string(static_cast<int>(std::lround(ratio * 100))) + "_dt" +
                              std::to_string(static_cast<int>(std::lround(dt * 1e7)));
      note(tag + "_x", x);
      if (ratio < 1.0) {
        note(tag + "_x_over_bound", x / bound);
        EXPECT_LT(std::abs(x), bound) << dt;
        EXPECT_LT(std::abs(v2), 1e-6) << dt;
      } else {
        const double accel = 5.0 / 7.0 * (g.x() - mu_r * n_load / m);
        const double a_meas = (v2 - v1) / (t2 - t1);
        note(tag + "_accel_relerr", a_meas / accel - 1.0);
        EXPECT_GT(x, 0.5 * 0.5 * accel * T * T) << dt;
        EXPECT_GT(v2, v1) << dt;
        EXPECT_GT(v1, 0.0) << dt;
        EXPECT_NEAR(a_meas / accel, 1.0, 1e-2) << dt;
      }
    }
  }
}

// With friction 0 (no tangential force: the rotation is decoupled from the translation) and an
// explicit k_r, a small spin w0 about a horizontal axis makes the rolling spring ring at
// Omega = sqrt(k_r / I), I = 2/5 m r^2, as long as k_r theta_max = k_r w0 / Omega < M_m
// (here 0.3 M_m). k_r = I (5000 rad/s)^2, so Omega h = 0.01 and 0.005; the scheme's frequency
// error is O((Omega h)^2) <= 1e-4. Frequency from the downward zero crossings of w_y over 4
// periods: tolerance 1e-3.
// The amplitude: the exact spring conserves it, and so does the scheme: the spring is advanced
// with the half-step spin (M_k -= k_r w_r h, w_r = L(t + h/2) / I), which makes spring and kick a
// leapfrog (energy kept to O((Omega h)^2)). Tolerance 1e-3 both ways. (Advanced with the
// predicted end-of-step spin it lost (Omega h)^2 / 4 of the amplitude per step: 6 % here.)
TEST(SubModelRolling, EpsdRollingSpringFrequency) {
  const Glass b;
  const double mu_r = 0.2, omega = 5000.0, i = b.inertia(), k_r = i * omega * omega;
  const double m_m = mu_r * b.r * b.mass() * kG, w0 = 0.3 * m_m / k_r * omega;
  const Interaction it = with_epsd(Interaction::from_restitution(0.3, 0.0), mu_r, k_r);
  for (double dt : {2e-6, 1e-6}) {
    auto w = ball_on_floor(b, it, Vec3(0, 0, -kG), dt, Vec3::Zero(), Vec3(0, w0, 0));
    std::vector<double> crossings;
    double prev = w0, max_late = 0.0;
    const double t_end = 4.6 * 2.0 * M_PI / omega;
    while (w->time() < t_end) {
      w->step();
      const double wy = w->body_angular_velocity()[0].y();
      if (prev > 0.0 && wy <= 0.0) crossings.push_back(w->time() - dt * (-wy) / (prev - wy));
      if (w->time() > t_end - 2.0 * M_PI / omega) max_late = std::max(max_late, std::abs(wy));
      prev = wy;
    }
    ASSERT_GE(crossings.size(), 4u);
    const double period = (crossings.back() - crossings.front()) / (crossings.size() - 1);
    const double omega_meas = 2.0 * M_PI / period;
    const std::string tag = "epsd_frequency_dt" + std::to_string(static_cast<int>(std::lround(dt * 1e7)));
    note(tag + "_relerr", omega_meas / omega - 1.0);
    note(tag + "_amplitude_relerr", max_late / w0 - 1.0);
    EXPECT_NEAR(omega_meas / omega, 1.0, 1e-3) << dt;
    EXPECT_NEAR(max_late / w0, 1.0, 1e-3) << dt;
  }
}

// =============================================================================================
// Twisting: marshall
// =============================================================================================

// One evaluation from an untwisted history (Marshall 2009, as LAMMPS): Omega_t = w.n,
// psi = Omega_t h, k_tw = 0.5 S_t a^2, gamma_tw = 0.5 eta_t a^2, eta_t = 2 zeta_t sqrt(m* S_t),
// S_t = 8 G* a, a = sqrt(R* d): M = -(k_tw psi + gamma_tw Omega_t) n, capped at (2/3) a mu N.
// Tolerance 1e-12 relative.
TEST(SubModelTwisting, MarshallLaw) {
  const Glass b;
  const double zeta = 0.2, mu = 0.5, d = 1e-6, rs = 0.01, ms = 0.01, h = 1e-6;
  Interaction it = Interaction::from_damping_ratio(zeta, mu);
  it.twisting_model = TwistingModel::marshall;
  const PairLaw law = compile_law(b.ball, b.floor, it);
  const double a = std::sqrt(rs * d), s_t = 8.0 * b.gs() * a, eta_t = 2.0 * zeta * std::sqrt(ms * s_t);
  const double k_tw = 0.5 * s_t * a * a, g_tw = 0.5 * eta_t * a * a;
  const double cap = 2.0 / 3.0 * a * mu * hertz(b.es(), rs, d);  // 3.3e-4 N m
  ContactKinematics k = kinematics(d, rs, ms, h);
  k.angular_velocity = Vec3(0.0, 0.0, 0.1);
  ContactHistory hist;
  ContactResult r = evaluate_law(law, k, hist);
  const double expected = -(k_tw * 0.1 * h + g_tw * 0.1);  // 7.8e-8 N m, below the cap
  ASSERT_LT(std::abs(expected), cap);
  EXPECT_NEAR(r.twisting_torque.z() / expected, 1.0, 1e-12);
  EXPECT_EQ(r.twisting_torque.x(), 0.0);
  EXPECT_EQ(r.twisting_torque.y(), 0.0);
  EXPECT_EQ(r.rolling_torque, Vec3::Zero());
  EXPECT_NEAR(hist.twisting / (0.1 * h), 1.0, 1e-12);
  // Fast spin the other way: capped, against the spin.
  k.angular_velocity = Vec3(0.0, 0.0, -1e4);
  r = evaluate_fresh(law, k);
  EXPECT_NEAR(r.twisting_torque.z() / cap, 1.0, 1e-12);
}

// A ball spinning about the floor normal at w0 = 10 rad/s (the contact point does not slip) with
// marshall, mu = 0.5: the twist spring (k_tw psi) reaches the cap (2/3) a mu N within about
// 0.1 ms and the twist slides, so dw_z/dt = -(2/3) a mu N / I with a = sqrt(r d0), N = m g
// (-1.8 rad/s^2). Slope from w_z at 2 ms and 12 ms; tolerance 1e-3 at dt = 2e-6 and 1e-6 s.
TEST(SubModelTwisting, MarshallSpinDecay) {
  const Glass b;
  const double mu = 0.5, w0 = 10.0, m = b.mass(), d0 = b.overlap(m * kG);
  const double rate = 2.0 / 3.0 * std::sqrt(b.r * d0) * mu * m * kG / b.inertia();
  Interaction it = Interaction::from_restitution(0.3, mu);
  it.twisting_model = TwistingModel::marshall;
  for (double dt : {2e-6, 1e-6}) {
    auto w = ball_on_floor(b, it, Vec3(0, 0, -kG), dt, Vec3::Zero(), Vec3(0, 0, w0));
    run_to(*w, 2e-3);
    const double t1 = w->time(), w1 = w->body_angular_velocity()[0].z();
    run_to(*w, 12e-3);
    const double t2 = w->time(), w2 = w->body_angular_velocity()[0].z();
    const double measured = (w1 - w2) / (t2 - t1);
    note("marshall_rate_relerr_dt" + std::to_string(static_cast<int>(std::lround(dt * 1e7))), measured / rate - 1.0);
    EXPECT_NEAR(measured / rate, 1.0, 1e-3) << dt;
    // Still spinning in place.
    EXPECT_LT(w->body_velocity()[0].head<2>().norm(), 1e-9);
  }
}

// =============================================================================================
// Cohesion: jkr, dmt, sjkr (single evaluations, static: zero velocity, no damping)
// =============================================================================================

namespace {
// Two soft spheres (E = 10 MPa, nu = 0.3, r = 1 cm): E* = E / (2 (1 - nu^2)) = 5.49e6 Pa,
// R* = 5 mm; gamma = 0.05 J/m^2, w = 0.1 J/m^2. JKR scale (pi^2 w^2 R* / E*^2)^(1/3) = 2.5e-6 m.
struct SoftPair {
  double E = 1e7, nu = 0.3, rho = 1000.0, gamma = 0.05, rs = 0.005, ms = 0.002;
  Material mat = Material::make(E, nu, rho, "soft");
  double es() const { return e_star(E, nu, E, nu); }
  JohnsonJkr johnson() const { return JohnsonJkr{es(), rs, 2.0 * gamma}; }
  PairLaw law(CohesionModel model, double mu = 0.5) const {
    Interaction it = Interaction::from_damping_ratio(0.0, mu);
    it.cohesion_model = model;
    it.surface_energy = gamma;
    return compile_law(mat, mat, it);
  }
};
}  // namespace

// The closed forms the engine exports: JKR pull-off 3 pi gamma R* (= 3/2 pi w R*) and break
// overlap d_c = -(3/4) (pi^2 w^2 R* / E*^2)^(1/3). Tolerance 1e-13 relative.
TEST(SubModelCohesion, JkrClosedForms) {
  const SoftPair p;
  EXPECT_NEAR(jkr_pulloff_force(p.gamma, p.rs) / (3.0 * M_PI * p.gamma * p.rs), 1.0, 1e-13);
  const JohnsonJkr j = p.johnson();
  EXPECT_NEAR(jkr_break_overlap(p.gamma, p.es(), p.rs) / (-0.75 * j.scale()), 1.0, 1e-13);
  // The same d_c as the minimum of d(a) (the fold of Johnson's curve): 1e-12.
  EXPECT_NEAR(j.d(j.ac()) / (-0.75 * j.scale()), 1.0, 1e-12);
}

// JKR force against Johnson's parametric curve, for 400 contact radii: loading (a first contact,
// touching_before false, at d > 0: a > a0) and unloading (touching_before true, from d = 0 down
// to just above d_c: a_c (1 + 1e-3) < a <= a0). Tolerance 1e-3 pi w R* on F. The cohesive part
// reported is <= 0, and the force is along n.
TEST(SubModelCohesion, JkrForceFollowsJohnsonCurve) {
  const SoftPair p;
  const JohnsonJkr j = p.johnson();
  const PairLaw law = p.law(CohesionModel::jkr);
  const double scale_f = M_PI * j.w * p.rs;
  double worst = 0.0;
  for (bool before : {false, true}) {
    for (int i = 0; i <= 200; ++i) {
      // loading: a from a0 (1 + 1e-3) to 4 a0; unloading (before = true): a from a_c (1 + 1e-3) to a0.
      const double lo = before ? j.ac() * (1.0 + 1e-3) : j.a0() * (1.0 + 1e-3), hi = before ? j.a0() : 4.0 * j.a0();
      const double a = lo + (hi - lo) * i / 200.0;
      ContactKinematics k = kinematics(j.d(a), p.rs, p.ms, 1e-6);
      k.touching_before = before;
      const ContactResult r = evaluate_fresh(law, k);
      ASSERT_TRUE(r.touching) << "a = " << a << ", d = " << j.d(a) << ", before = " << before;
      const double err = std::abs(r.normal_force - j.f(a)) / scale_f;
      worst = std::max(worst, err);
      EXPECT_LT(err, 1e-3) << "a/a0 = " << a / j.a0() << ", before = " << before;
      EXPECT_LE(r.cohesion_force, 0.0);
      EXPECT_NEAR((r.force - r.normal_force * k.normal).norm(), 0.0, 1e-15 * scale_f);
    }
  }
  note("jkr_curve_max_err_over_pi_w_R", worst);
  // At d = 0+ (touching_before false) the force is F(a0) = -4/3 pi w R*: 1e-3 pi w R*.
  ContactKinematics k = kinematics(1e-9 * j.scale(), p.rs, p.ms, 1e-6);
  EXPECT_NEAR(evaluate_fresh(law, k).normal_force / scale_f, -4.0 / 3.0, 1e-3);
}

// Pull-off: the minimum of the static F over d in (d_c, 2 X) is -(3/2) pi w R* (at a_p^3 =
// 9 pi w R*^2 / (8 E*), d_p = -0.36 X, X = (pi^2 w^2 R*/E*^2)^(1/3)); tolerance 1e-3 relative.
TEST(SubModelCohesion, JkrPullOffForce) {
  const SoftPair p;
  const JohnsonJkr j = p.johnson();
  const PairLaw law = p.law(CohesionModel::jkr);
  const double d_c = j.d(j.ac());
  auto f = [&](double d) {
    ContactKinematics k = kinematics(d, p.rs, p.ms, 1e-6);
    k.touching_before = true;
    const ContactResult r = evaluate_fresh(law, k);
    return r.touching ? r.normal_force : 0.0;
  };
  const double f_min = minimum(f, d_c * (1.0 - 1e-6), 2.0 * j.scale());
  const double expected = -1.5 * M_PI * j.w * p.rs;
  note("jkr_pulloff_relerr", f_min / expected - 1.0);
  EXPECT_NEAR(f_min / expected, 1.0, 1e-3);
  // Johnson's own minimum (the formula, not the engine) is the same to 1e-12: the check above
  // compares with the right closed form.
  EXPECT_NEAR(j.f(j.ap()) / expected, 1.0, 1e-12);
}

// The neck breaks at d_c = -(3/4) (pi^2 w^2 R* / E*^2)^(1/3): a touching contact
// (touching_before true) holds at d_c (1 - 1e-3), breaks at d_c (1 + 1e-3) (no force then); and
// no contact forms at d < 0 when the pair was not touching.
TEST(SubModelCohesion, JkrBreakAndNoNewContactInTension) {
  const SoftPair p;
  const PairLaw law = p.law(CohesionModel::jkr);
  const double d_c = -0.75 * p.johnson().scale();
  ContactKinematics k = kinematics(d_c * (1.0 - 1e-3), p.rs, p.ms, 1e-6);
  k.touching_before = true;
  ContactResult r = evaluate_fresh(law, k);
  EXPECT_TRUE(r.touching);
  EXPECT_LT(r.normal_force, 0.0);
  k.overlap = d_c * (1.0 + 1e-3);
  r = evaluate_fresh(law, k);
  EXPECT_FALSE(r.touching);
  EXPECT_EQ(r.normal_force, 0.0);
  EXPECT_EQ(r.force, Vec3::Zero());
  k.touching_before = false;
  for (double d : {d_c * (1.0 - 1e-3), 0.5 * d_c, -1e-6 * p.johnson().scale()}) {
    k.overlap = d;
    r = evaluate_fresh(law, k);
    EXPECT_FALSE(r.touching) << d;
    EXPECT_EQ(r.force, Vec3::Zero()) << d;
  }
}

// DMT: F = 4/3 E* sqrt(R*) d^1.5 - 2 pi w R* (w = 2 gamma) for d > 0, nothing for d <= 0. The
// minimum over d > 0 (the pull-off) is -2 pi w R* = -4 pi gamma R*, approached as d -> 0+.
// Tolerances: 1e-12 relative on F and the cohesive part; pull-off 1e-3.
TEST(SubModelCohesion, DmtForceAndPullOff) {
  const SoftPair p;
  const PairLaw law = p.law(CohesionModel::dmt);
  const double f_coh = -4.0 * M_PI * p.gamma * p.rs;
  double f_min = kInf;
  for (int i = 0; i <= 400; ++i) {
    const double d = 1e-6 * std::pow(10.0, -8.0 + 8.0 * i / 400.0);  // 1e-14 .. 1e-6 m
    const ContactResult r = evaluate_fresh(law, kinematics(d, p.rs, p.ms, 1e-6));
    ASSERT_TRUE(r.touching) << d;
    EXPECT_NEAR(r.normal_force, hertz(p.es(), p.rs, d) + f_coh, 1e-12 * std::abs(f_coh)) << d;
    EXPECT_NEAR(r.cohesion_force / f_coh, 1.0, 1e-12) << d;
    f_min = std::min(f_min, r.normal_force);
  }
  note("dmt_pulloff_relerr", f_min / f_coh - 1.0);
  EXPECT_NEAR(f_min / f_coh, 1.0, 1e-3);
  EXPECT_GE(f_min, f_coh * (1.0 + 1e-12));
  for (bool before : {false, true}) {
    ContactKinematics k = kinematics(-1e-9, p.rs, p.ms, 1e-6);
    k.touching_before = before;
    EXPECT_FALSE(evaluate_fresh(law, k).touching);
  }
}

// SJKR on a sphere-wall pair (r = 1 cm, E* = E / (1 - nu^2) = 1.1e7 Pa, k_c = 1e4 J/m^3):
// F = 4/3 E* sqrt(r) d^1.5 - k_c A with A = pi (2 r d - d^2) (given to the law, as the engine's
// geometry gives it). Its minimum over d: with A ~ 2 pi r d, d* = pi^2 r k_c^2 / E*^2 (d*/r =
// 8e-6) and F_min = -(2/3) pi^3 k_c^3 r^2 / E*^2. Tolerances: the force 1e-12 relative to k_c A;
// the engine's minimum against the closed form 1e-3 (its neglect of d^2 in A is O(d*/r)), and
// against the minimum of the exact formula computed here 1e-8.
TEST(SubModelCohesion, SjkrForceAndPullOff) {
  const double E = 1e7, nu = 0.3, r = 0.01, k_c = 1e4, ms = 0.004;
  const Material mat = Material::make(E, nu, 1000.0, "soft"), wall = Material::rigid("wall");
  const double es = e_star(E, nu, kInf, 0.0);
  Interaction it = Interaction::from_damping_ratio(0.0, 0.5);
  it.cohesion_model = CohesionModel::sjkr;
  it.cohesion_energy_density = k_c;
  const PairLaw law = compile_law(mat, wall, it);
  auto area = [&](double d) { return M_PI * (2.0 * r * d - d * d); };
  auto engine = [&](double d) {
    ContactKinematics k = kinematics(d, r, ms, 1e-6);
    k.contact_area = area(d);
    return evaluate_fresh(law, k);
  };
  const double d_star = M_PI * M_PI * r * k_c * k_c / (es * es);
  for (double d : {0.1 * d_star, d_star, 10.0 * d_star}) {
    const ContactResult res = engine(d);
    ASSERT_TRUE(res.touching);
    EXPECT_NEAR(res.normal_force, hertz(es, r, d) - k_c * area(d), 1e-12 * k_c * area(d)) << d;
    EXPECT_NEAR(res.cohesion_force / (-k_c * area(d)), 1.0, 1e-12) << d;
  }
  const double closed = -2.0 / 3.0 * std::pow(M_PI, 3) * k_c * k_c * k_c * r * r / (es * es);
  const double f_engine = minimum([&](double d) { return engine(d).normal_force; }, 1e-3 * d_star, 4.0 * d_star);
  const double f_exact =
      minimum([&](double d) { return hertz(es, r, d) - k_c * area(d); }, 1e-3 * d_star, 4.0 * d_star);
  note("sjkr_pulloff_relerr_closed_form", f_engine / closed - 1.0);
  note("sjkr_pulloff_relerr_exact_area", f_engine / f_exact - 1.0);
  EXPECT_NEAR(f_engine / closed, 1.0, 1e-3);
  EXPECT_NEAR(f_engine / f_exact, 1.0, 1e-8);
  // No contact without overlap, whatever the history.
  for (bool before : {false, true}) {
    ContactKinematics k = kinematics(-1e-9, r, ms, 1e-6);
    k.touching_before = before;
    EXPECT_FALSE(evaluate_fresh(law, k).touching);
  }
}

// The load N of the Coulomb cap with cohesion (the spec; Thornton, LAMMPS): sjkr N = |F_n + k_c A|,
// jkr and dmt N = |F_n + 2 F_pulloff| with F_pulloff = 3 pi gamma R* (jkr), 4 pi gamma R* (dmt).
// Gross sliding (v_t = 10 m/s over h = 1 ms, far above the cap, no dashpot): |F_t| = mu N, 1e-12.
TEST(SubModelCohesion, CoulombCapUsesTheCohesionFreeLoad) {
  const SoftPair p;
  const double mu = 0.5, d = 1e-6;
  for (CohesionModel model : {CohesionModel::jkr, CohesionModel::dmt, CohesionModel::sjkr}) {
    Interaction it = Interaction::from_damping_ratio(0.0, mu);
    it.cohesion_model = model;
    double pull = 0.0;
    if (model == CohesionModel::sjkr) {
      it.cohesion_energy_density = 1e4;
    } else {
      it.surface_energy = p.gamma;
      pull = (model == CohesionModel::jkr ? 3.0 : 4.0) * M_PI * p.gamma * p.rs;
    }
    const PairLaw law = compile_law(p.mat, p.mat, it);
    ContactKinematics k = kinematics(d, p.rs, p.ms, 1e-3);
    k.velocity = Vec3(10.0, 0.0, 0.0);
    k.contact_area = M_PI * 2.0 * p.rs * d;
    k.touching_before = true;
    const ContactResult r = evaluate_fresh(law, k);
    ASSERT_TRUE(r.touching);
    EXPECT_TRUE(r.sliding);
    const double n_load = model == CohesionModel::sjkr ? std::abs(r.normal_force + 1e4 * k.contact_area)
                                                       : std::abs(r.normal_force + 2.0 * pull);
    const Vec3 ft = r.force - r.normal_force * k.normal;
    EXPECT_NEAR(ft.norm() / (mu * n_load), 1.0, 1e-12) << static_cast<int>(model);
    EXPECT_LT(ft.x(), 0.0);
  }
}

// A ball held to a wall by JKR adhesion while gravity pulls it off (gravity +z, the wall z = 0
// below it, normal +z; sphere-wall: R* = r, E* = E / (1 - nu^2)). It starts at rest at the
// zero-load JKR overlap (F(a) = 0: a^3 = 9 pi w r^2 / (2 E*), d = 0.91 X > 0, so the contact
// forms). Damping ratio 1 (with S_n = 2 E* a; the JKR stiffness is lower, so over-damped) keeps
// the sudden load from overshooting. Load m g = 0.9 F_pull (F_pull = 3 pi gamma r): it stays,
// at the Johnson overlap of F = -0.9 F_pull on the stable branch (tolerance 1e-3 X) with
// |v| < 1e-6 m/s after 0.2 s; m g = 1.1 F_pull: no equilibrium exists, it detaches (no contact,
// moving away, gap > 0) within 0.2 s. At dt = 5e-5 and 2.5e-5 s (bound 1.1e-4 s; the contact
// period is 6 ms).
TEST(SubModelCohesion, JkrBallHeldBelowPullOffDetachesAbove) {
  const double E = 1e7, nu = 0.3, rho = 1000.0, r = 0.01, gamma = 0.05;
  const Material mat = Material::make(E, nu, rho, "soft"), wall = Material::rigid("wall");
  const double es = e_star(E, nu, kInf, 0.0), m = rho * 4.0 / 3.0 * M_PI * r * r * r;
  const JohnsonJkr j{es, r, 2.0 * gamma};
  const double f_pull = 3.0 * M_PI * gamma * r;
  const double d_start = j.d(j.a_at_load(0.0));
  ASSERT_GT(d_start, 0.0);
  Interaction it = Interaction::from_damping_ratio(1.0, 0.5);
  it.cohesion_model = CohesionModel::jkr;
  it.surface_energy = gamma;
  for (double dt : {5e-5, 2.5e-5}) {
    for (double ratio : {0.9, 1.1}) {
      World w(Vec3(0, 0, ratio * f_pull / m));
      w.add_plane(Vec3::Zero(), Vec3::UnitZ(), wall);
      w.set_interaction(mat, wall, it);
      w.add_body(Template::sphere(r, mat), Vec3(0, 0, r - d_start));
      w.set_dt(dt);
      run_to(w, 0.2);
      const double d = r - w.body_position()[0].z();
      const auto cs = w.contacts();
      if (ratio < 1.0) {
        const double d_eq = j.d(j.a_at_load(-ratio * f_pull));
        note("jkr_held_overlap_err_over_X_dt" + std::to_string(static_cast<int>(std::lround(dt * 1e7))),
             (d - d_eq) / j.scale());
        ASSERT_EQ(cs.size(), 1u) << dt;
        EXPECT_NEAR(d, d_eq, 1e-3 * j.scale()) << dt;
        EXPECT_LT(std::abs(w.body_velocity()[0].z()), 1e-6) << dt;
        EXPECT_LT(cs[0].cohesion_force, 0.0);
      } else {
        EXPECT_TRUE(cs.empty()) << dt;
        EXPECT_LT(d, 0.0) << dt;
        EXPECT_GT(w.body_velocity()[0].z(), 0.0) << dt;
      }
    }
  }
}

// =============================================================================================
// Normal hooke, tangential linear
// =============================================================================================

// hooke and linear at the level of one evaluation (R* = 1 cm, m* = 10 g, d = 10 um):
//   F_n = k_n d - 2 zeta sqrt(m* k_n) v_n; from a restitution e, zeta = -ln e / sqrt(ln^2 e + pi^2);
//   k_n from characteristic_velocity v: 16/15 sqrt(R*) E* (15 m* v^2 / (16 sqrt(R*) E*))^(1/5);
//   linear: F_t = -k_t xi - 2 zeta_t sqrt(m* k_t) v_t, xi = v_t h from rest, k_t = 2/7 k_n by default
//   with hooke, explicit with hertz. Tolerance 1e-13 relative.
TEST(SubModelNormal, HookeAndLinearLaw) {
  const Glass b;
  const double d = 1e-5, rs = 0.01, ms = 0.01, h = 1e-6, k_n = 1e5, zeta = 0.2;
  auto hooke = [&](Interaction it) {
    it.normal_model = NormalModel::hooke;
    it.normal_stiffness = k_n;
    return it;
  };
  {
    const PairLaw law = compile_law(b.ball, b.floor, hooke(Interaction::from_damping_ratio(zeta, 0.4)));
    ContactKinematics k = kinematics(d, rs, ms, h);
    k.velocity = Vec3(0, 0, -0.3);
    const ContactResult r = evaluate_fresh(law, k);
    EXPECT_NEAR(r.normal_force / (k_n * d + 2.0 * zeta * std::sqrt(ms * k_n) * 0.3), 1.0, 1e-13);
  }
  {
    const double e = 0.5, l = std::log(e), zeta_h = -l / std::sqrt(l * l + M_PI * M_PI);  // 0.2155
    const PairLaw law = compile_law(b.ball, b.floor, hooke(Interaction::from_restitution(e, 0.4)));
    ContactKinematics k = kinematics(d, rs, ms, h);
    k.velocity = Vec3(0, 0, -0.3);
    const ContactResult r = evaluate_fresh(law, k);
    EXPECT_NEAR(r.normal_force / (k_n * d + 2.0 * zeta_h * std::sqrt(ms * k_n) * 0.3), 1.0, 1e-13);
  }
  {
    const double v = 1.5, es = b.es();
    Interaction it = Interaction::from_damping_ratio(zeta, 0.4);
    it.normal_model = NormalModel::hooke;
    it.characteristic_velocity = v;
    const double k_v =
        16.0 / 15.0 * std::sqrt(rs) * es * std::pow(15.0 * ms * v * v / (16.0 * std::sqrt(rs) * es), 0.2);
    const ContactResult r = evaluate_fresh(compile_law(b.ball, b.floor, it), kinematics(d, rs, ms, h));
    EXPECT_NEAR(r.normal_force / (k_v * d), 1.0, 1e-13);
  }
  {
    // linear with hooke, default k_t = 2/7 k_n; micro-slip far below the cap.
    Interaction it = hooke(Interaction::from_damping_ratio(zeta, 0.4));
    it.tangential_model = TangentialModel::linear;
    const PairLaw law = compile_law(b.ball, b.floor, it);
    ContactKinematics k = kinematics(d, rs, ms, h);
    k.velocity = Vec3(1e-3, 0, 0);
    const ContactResult r = evaluate_fresh(law, k);
    const double k_t = 2.0 / 7.0 * k_n;
    const double ft = -k_t * 1e-3 * h - 2.0 * zeta * std::sqrt(ms * k_t) * 1e-3;
    EXPECT_FALSE(r.sliding);
    EXPECT_NEAR(r.force.x() / ft, 1.0, 1e-13);
    EXPECT_NEAR(r.normal_force / (k_n * d), 1.0, 1e-13);
  }
  {
    // linear with hertz and an explicit k_t.
    Interaction it = Interaction::from_damping_ratio(zeta, 0.4);
    it.tangential_model = TangentialModel::linear;
    it.tangential_stiffness = 3e4;
    const PairLaw law = compile_law(b.ball, b.floor, it);
    ContactKinematics k = kinematics(d, rs, ms, h);
    k.velocity = Vec3(0, 1e-3, 0);
    const ContactResult r = evaluate_fresh(law, k);
    const double ft = -3e4 * 1e-3 * h - 2.0 * zeta * std::sqrt(ms * 3e4) * 1e-3;
    EXPECT_NEAR(r.force.y() / ft, 1.0, 1e-13);
    EXPECT_NEAR(r.normal_force / hertz(b.es(), rs, d), 1.0, 1e-13);
  }
}

// Head-on hooke impacts (tests/core/impact.hpp) with k_n = 1e4 N/m, at 0.5 m/s. The linear
// damped oscillator (omega0 = sqrt(k_n / m*)): contact time pi / (omega0 sqrt(1 - zeta^2)) and
// restitution exp(-zeta pi / sqrt(1 - zeta^2)) = e with the hooke relation, undamped
// pi sqrt(m* / k_n). Sphere-wall (m* = m) and an unequal sphere pair (m* = ma mb / (ma + mb)),
// at h = t_c / 50, t_c / 100, t_c / 200. Error bounds: without damping the force is continuous
// (a kink at d = 0) and the leapfrog's phase error is (omega0 h)^2 / 24 over the half period:
// tolerance (omega0 h)^2 / 4 on t_c. With damping the force jumps at both ends by the dashpot
// 2 zeta omega0 m* v, which the step-wise force misses or adds over up to half a step at each end:
// the impulse error is at most zeta omega0 h m* v0 (1 + e), so |e_meas - e| <= zeta omega0 h (1 + e)
// (= 2% at t_c/50, first order in h / t_c), and the same bound relative on t_c. (impact.hpp starts
// the contact on a step, at a gap of zero up to rounding: where the rounding leaves the first
// state just outside, the dashpot misses half a step at the onset and e comes out low by about
// zeta omega0 h; observed on the wall at t_c/100: -7.1e-3 against zeta omega0 h = 6.9e-3, bound 1.0e-2.)
// Glass-like density with E = 1 MPa, so the Rayleigh bound (5.5e-4 s) admits h = t_c / 50.
TEST(SubModelNormal, HookeImpactContactTimeAndRestitution) {
  const double k_n = 1e4, v = 0.5;
  const Material mat = Material::make(1e6, 0.3, 2500.0, "soft glass");
  for (bool wall : {true, false}) {
    for (double e : {1.0, 0.5}) {
      for (int per : {50, 100, 200}) {
        ImpactSetup s;
        s.radius_a = 0.01;
        s.radius_b = 0.015;
        s.material_a = mat;
        s.material_b = wall ? Material::rigid("wall") : mat;
        s.wall = wall;
        s.interaction = Interaction::from_restitution(e, 0.0);
        s.interaction.normal_model = NormalModel::hooke;
        s.interaction.normal_stiffness = k_n;
        s.speed = v;
        const double ma = 2500.0 * 4.0 / 3.0 * M_PI * std::pow(0.01, 3),
                     mb = 2500.0 * 4.0 / 3.0 * M_PI * std::pow(0.015, 3);
        const double ms = wall ? ma : ma * mb / (ma + mb);
        const double l = std::log(e), zeta = e < 1.0 ? -l / std::sqrt(l * l + M_PI * M_PI) : 0.0;
        const double omega0 = std::sqrt(k_n / ms), t_c = M_PI / (omega0 * std::sqrt(1.0 - zeta * zeta));
        s.dt = t_c / per;
        const ImpactResult res = run_impact(s);
        const double e_meas = -res.normal_after / res.normal_before, h = s.dt;
        const std::string tag = std::string("hooke_") + (wall ? "wall" : "pair") + "_e" +
                                std::to_string(static_cast<int>(e * 10)) + "_per" + std::to_string(per);
        note(tag + "_tc_relerr", res.duration / t_c - 1.0);
        note(tag + "_e_err", e_meas - e);
        const double tol_t = e < 1.0 ? zeta * omega0 * h * (1.0 + e) : 0.25 * std::pow(omega0 * h, 2);
        const double tol_e = e < 1.0 ? zeta * omega0 * h * (1.0 + e) : 0.25 * std::pow(omega0 * h, 2);
        EXPECT_NEAR(res.duration / t_c, 1.0, tol_t) << tag;
        EXPECT_NEAR(e_meas, e, tol_e) << tag;
      }
    }
  }
}

// =============================================================================================
// Clumps
// =============================================================================================

// A dimer (two members of radius r = 1 cm at y = -+1.5 cm; mass 2 m_ball; given inertia
// diag(m (0.4 r^2 + b^2), 0.3 m r^2, m (0.4 r^2 + b^2)) so that I_yy differs from a solid
// sphere's) lies on the floor with its axis along y, both members touching, each at the
// overlap of its half load, rolling without slip along +x with cdt. Each member contact adds
// -mu_r r N_i about y with sum N_i = m g, so
//   (I_yy + m r^2) dw/dt = -mu_r r m g,  dv/dt = -mu_r m g r^2 / (I_yy + m r^2) = -mu_r g / 1.3.
// Measured and tolerated as for the single ball: 1e-3 relative at dt = 2e-6 and 1e-6 s.
TEST(SubModelClump, DimerRollingWithCdt) {
  const Glass b;
  const double mu_r = 0.2, v0 = 0.05, half = 0.015, m = 2.0 * b.mass(), r = b.r;
  MassProperties mp;
  mp.mass = m;
  mp.center_of_mass = Vec3::Zero();
  const double i_yy = 0.3 * m * r * r, i_xx = m * (0.4 * r * r + half * half);
  mp.inertia = Vec3(i_xx, i_yy, i_xx).asDiagonal();
  const auto dimer = Template::from_spheres({Vec3(0, -half, 0), Vec3(0, half, 0)}, {r, r}, b.ball, mp);
  ASSERT_NEAR(dimer->principal_inertia().y(), i_yy, 1e-15 * i_yy);  // the frame is kept: axis along y
  const double decel = mu_r * m * kG * r * r / (i_yy + m * r * r), t_s = v0 / decel, s = v0 * v0 / (2.0 * decel);
  const double d0 = b.overlap(0.5 * m * kG);
  for (double dt : {2e-6, 1e-6}) {
    World w(Vec3(0, 0, -kG));
    w.add_plane(Vec3::Zero(), Vec3::UnitZ(), b.floor);
    w.set_interaction(b.ball, b.floor, with_cdt(Interaction::from_restitution(0.3, 1.0), mu_r));
    w.add_body(dimer, Vec3(0, 0, r - d0), quat_identity(), Vec3(v0, 0, 0), Vec3(0, v0 / r, 0));
    w.set_dt(dt);
    w.step();
    ASSERT_EQ(w.contacts().size(), 2u);
    run_to(w, 0.25 * t_s);
    const double t1 = w.time(), v1 = w.body_velocity()[0].x();
    run_to(w, 0.75 * t_s);
    const double t2 = w.time(), v2 = w.body_velocity()[0].x();
    EXPECT_EQ(w.contacts().size(), 2u);
    run_to(w, 1.3 * t_s);
    const double a_meas = (v1 - v2) / (t2 - t1), x = w.body_position()[0].x();
    const std::string tag = "dimer_dt" + std::to_string(static_cast<int>(std::lround(dt * 1e7)));
    note(tag + "_decel_relerr", a_meas / decel - 1.0);
    note(tag + "_distance_relerr", x / s - 1.0);
    EXPECT_NEAR(a_meas / decel, 1.0, 1e-3) << dt;
    EXPECT_NEAR(x / s, 1.0, 1e-3) << dt;
  }
}

// =============================================================================================
// Contact records
// =============================================================================================

// World::contacts() reports the rolling and twisting torques and the cohesive normal force on
// body a (for a wall contact, the sphere; the normal points into body a).
TEST(SubModelRecords, TorquesAndCohesionReported) {
  const Glass b;
  const double dt = 1e-6, mu_r = 0.2, mu = 0.5, v0 = 0.05, wz = 10.0;
  {
    // The default law: all zero, exactly, on a rolling and spinning ball.
    auto w = ball_on_floor(b, Interaction::from_restitution(0.3, mu), Vec3(0, 0, -kG), dt, Vec3(v0, 0, 0),
                           Vec3(0, v0 / b.r, wz));
    w->step(300);
    const auto cs = w->contacts();
    ASSERT_EQ(cs.size(), 1u);
    EXPECT_EQ(cs[0].rolling_torque, Vec3::Zero());
    EXPECT_EQ(cs[0].twisting_torque, Vec3::Zero());
    EXPECT_EQ(cs[0].cohesion_force, 0.0);
  }
  {
    // cdt + marshall: rolling torque -mu_r r N e_y (N = F . n, no cohesion), twisting torque
    // saturated after 300 steps (the cap is reached in about 60): -(2/3) a mu N e_z with
    // a = sqrt(r d) at the recorded overlap. Tolerance 1e-9 relative (same evaluation).
    Interaction it = with_cdt(Interaction::from_restitution(0.3, mu), mu_r);
    it.twisting_model = TwistingModel::marshall;
    auto w = ball_on_floor(b, it, Vec3(0, 0, -kG), dt, Vec3(v0, 0, 0), Vec3(0, v0 / b.r, wz));
    w->step(300);
    const auto cs = w->contacts();
    ASSERT_EQ(cs.size(), 1u);
    const ContactRecord& c = cs[0];
    EXPECT_EQ(c.body_a, 0);
    EXPECT_EQ(c.body_b, -1);
    const double n_load = c.force.dot(c.normal);
    ASSERT_GT(n_load, 0.0);
    const Vec3 roll = -mu_r * b.r * n_load * Vec3::UnitY();
    const Vec3 twist = -2.0 / 3.0 * std::sqrt(b.r * c.overlap) * mu * n_load * Vec3::UnitZ();
    EXPECT_NEAR((c.rolling_torque - roll).norm() / roll.norm(), 0.0, 1e-9);
    EXPECT_NEAR((c.twisting_torque - twist).norm() / twist.norm(), 0.0, 1e-9);
    EXPECT_EQ(c.cohesion_force, 0.0);
  }
  {
    // dmt on the floor: cohesion -4 pi gamma r exactly (1e-12); jkr: negative.
    const double gamma = 0.05;
    for (CohesionModel model : {CohesionModel::dmt, CohesionModel::jkr}) {
      Interaction it = Interaction::from_restitution(0.3, mu);
      it.cohesion_model = model;
      it.surface_energy = gamma;
      auto w = ball_on_floor(b, it, Vec3(0, 0, -kG), dt, Vec3::Zero(), Vec3::Zero());
      w->step(10);
      const auto cs = w->contacts();
      ASSERT_EQ(cs.size(), 1u);
      if (model == CohesionModel::dmt)
        EXPECT_NEAR(cs[0].cohesion_force / (-4.0 * M_PI * gamma * b.r), 1.0, 1e-12);
      else
        EXPECT_LT(cs[0].cohesion_force, 0.0);
      EXPECT_EQ(cs[0].rolling_torque, Vec3::Zero());
    }
  }
  // Two soft spheres (r = 1 cm and 1.2 cm) pressed together along x by external loads of 0.1 N,
  // no gravity.
  const Material soft = Material::make(1e7, 0.3, 1000.0, "soft");
  const double r0 = 0.01, r1 = 0.012, rs = r0 * r1 / (r0 + r1), push = 0.1;
  const double es = e_star(1e7, 0.3, 1e7, 0.3), d_press = std::pow(3.0 * push / (4.0 * es * std::sqrt(rs)), 2.0 / 3.0);
  auto pair_world = [&](const Interaction& it, const Vec3& w1) {
    auto w = std::make_unique<World>(Vec3::Zero());
    w->set_interaction(soft, soft, it);
    w->add_body(Template::sphere(r0, soft), Vec3::Zero());
    w->add_body(Template::sphere(r1, soft), Vec3(r0 + r1 - d_press, 0, 0), quat_identity(), Vec3::Zero(), w1);
    w->set_external_load(0, Vec3(push, 0, 0), Vec3::Zero());
    w->set_external_load(1, Vec3(-push, 0, 0), Vec3::Zero());
    w->set_dt(1e-5);
    w->step(10);
    return w;
  };
  {
    // sjkr between the spheres: cohesion -k_c A with A the area of the intersection circle,
    // pi (r0^2 - x0^2), x0 = (D^2 + r0^2 - r1^2) / (2 D), D = r0 + r1 - overlap. 1e-9.
    const double k_c = 1e4;
    Interaction it = Interaction::from_restitution(0.3, mu);
    it.cohesion_model = CohesionModel::sjkr;
    it.cohesion_energy_density = k_c;
    auto w = pair_world(it, Vec3::Zero());
    const auto cs = w->contacts();
    ASSERT_EQ(cs.size(), 1u);
    const double dist = r0 + r1 - cs[0].overlap, x0 = (dist * dist + r0 * r0 - r1 * r1) / (2.0 * dist);
    const double area = M_PI * (r0 * r0 - x0 * x0);
    EXPECT_NEAR(cs[0].cohesion_force / (-k_c * area), 1.0, 1e-9);
  }
  {
    // cdt between the spheres, sphere 1 spinning about z: on body a (sphere 0) the rolling
    // torque is along w_b - w_a (it is dragged along) with magnitude mu_r R* N. 1e-9.
    const auto w = pair_world(with_cdt(Interaction::from_restitution(0.3, mu), mu_r), Vec3(0, 0, 5.0));
    const auto cs = w->contacts();
    ASSERT_EQ(cs.size(), 1u);
    const ContactRecord& c = cs[0];
    ASSERT_EQ(c.body_a, 0);
    const Vec3 rel = w->body_angular_velocity()[c.body_b] - w->body_angular_velocity()[c.body_a];
    const Vec3 rel_t = rel - rel.dot(c.normal) * c.normal;
    const Vec3 expected = mu_r * rs * c.force.dot(c.normal) * rel_t.normalized();
    EXPECT_NEAR((c.rolling_torque - expected).norm() / expected.norm(), 0.0, 1e-6);
    EXPECT_GT(c.rolling_torque.dot(rel), 0.0);
  }
}

// =============================================================================================
// The API: names, models, bad values
// =============================================================================================

// set_model(kind, name) and set(parameter, value) set the same fields as direct assignment.
TEST(SubModelApi, SetModelAndSetByName) {
  Interaction it;
  it.set_model("normal", "hooke").set_model("tangential", "linear").set_model("rolling", "epsd");
  it.set_model("twisting", "marshall").set_model("cohesion", "dmt");
  EXPECT_EQ(it.normal_model, NormalModel::hooke);
  EXPECT_EQ(it.tangential_model, TangentialModel::linear);
  EXPECT_EQ(it.rolling_model, RollingModel::epsd);
  EXPECT_EQ(it.twisting_model, TwistingModel::marshall);
  EXPECT_EQ(it.cohesion_model, CohesionModel::dmt);
  it.set_model("normal", "hertz").set_model("tangential", "mindlin").set_model("rolling", "cdt");
  EXPECT_EQ(it.normal_model, NormalModel::hertz);
  EXPECT_EQ(it.tangential_model, TangentialModel::mindlin);
  EXPECT_EQ(it.rolling_model, RollingModel::cdt);
  it.set_model("rolling", "none").set_model("twisting", "none").set_model("cohesion", "sjkr");
  EXPECT_EQ(it.rolling_model, RollingModel::none);
  EXPECT_EQ(it.twisting_model, TwistingModel::none);
  EXPECT_EQ(it.cohesion_model, CohesionModel::sjkr);
  it.set_model("cohesion", "jkr");
  EXPECT_EQ(it.cohesion_model, CohesionModel::jkr);
  it.set_model("cohesion", "none");
  EXPECT_EQ(it.cohesion_model, CohesionModel::none);
  it.set("normal_stiffness", 1.0).set("characteristic_velocity", 2.0).set("tangential_stiffness", 3.0);
  it.set("rolling_friction", 4.0).set("rolling_stiffness", 5.0).set("rolling_damping", 6.0);
  it.set("cohesion_energy_density", 7.0).set("surface_energy", 8.0);
  EXPECT_EQ(it.normal_stiffness, 1.0);
  EXPECT_EQ(it.characteristic_velocity, 2.0);
  EXPECT_EQ(it.tangential_stiffness, 3.0);
  EXPECT_EQ(it.rolling_friction, 4.0);
  EXPECT_EQ(it.rolling_stiffness, 5.0);
  EXPECT_EQ(it.rolling_damping, 6.0);
  EXPECT_EQ(it.cohesion_energy_density, 7.0);
  EXPECT_EQ(it.surface_energy, 8.0);
  // The defaults: Hertz-Mindlin, nothing else, every new parameter 0.
  const Interaction d = Interaction::from_restitution(0.5, 0.3);
  EXPECT_EQ(d.normal_model, NormalModel::hertz);
  EXPECT_EQ(d.tangential_model, TangentialModel::mindlin);
  EXPECT_EQ(d.rolling_model, RollingModel::none);
  EXPECT_EQ(d.twisting_model, TwistingModel::none);
  EXPECT_EQ(d.cohesion_model, CohesionModel::none);
  for (double v : {d.normal_stiffness, d.characteristic_velocity, d.tangential_stiffness, d.rolling_friction,
                   d.rolling_stiffness, d.rolling_damping, d.cohesion_energy_density, d.surface_energy})
    EXPECT_EQ(v, 0.0);
}

// Unknown model names and kinds, unknown parameter names: refused, the message listing what is allowed.
TEST(SubModelApi, UnknownNamesListTheAllowedOnes) {
  Interaction it;
  EXPECT_TRUE(throws_with([&] { it.set_model("normal", "hertzz"); }, {"hertz", "hooke"}));
  EXPECT_TRUE(throws_with([&] { it.set_model("tangential", "linea"); }, {"mindlin", "linear"}));
  EXPECT_TRUE(throws_with([&] { it.set_model("rolling", "cdtt"); }, {"none", "cdt", "epsd"}));
  EXPECT_TRUE(throws_with([&] { it.set_model("twisting", "marshal"); }, {"none", "marshall"}));
  EXPECT_TRUE(throws_with([&] { it.set_model("cohesion", "jkrr"); }, {"none", "sjkr", "jkr", "dmt"}));
  EXPECT_TRUE(
      throws_with([&] { it.set_model("rollin", "cdt"); }, {"normal", "tangential", "rolling", "twisting", "cohesion"}));
  EXPECT_TRUE(throws_with([&] { it.set("rolling_fricton", 0.1); },
                          {"normal_stiffness", "characteristic_velocity", "tangential_stiffness", "rolling_friction",
                           "rolling_stiffness", "rolling_damping", "cohesion_energy_density", "surface_energy"}));
  // Nothing was changed by the refused calls.
  EXPECT_EQ(it.normal_model, NormalModel::hertz);
  EXPECT_EQ(it.rolling_model, RollingModel::none);
  EXPECT_EQ(it.cohesion_model, CohesionModel::none);
  EXPECT_EQ(it.rolling_friction, 0.0);
}

namespace {
struct ParamCase {
  std::string name;
  double Interaction::*field;
  std::function<void(Interaction&)> enable;  // chooses the model(s) that take the parameter
};

std::vector<ParamCase> parameter_cases() {
  return {
      {"normal_stiffness", &Interaction::normal_stiffness,
       [](Interaction& it) { it.normal_model = NormalModel::hooke, it.normal_stiffness = 1e4; }},
      {"characteristic_velocity", &Interaction::characteristic_velocity,
       [](Interaction& it) { it.normal_model = NormalModel::hooke, it.characteristic_velocity = 1.0; }},
      {"tangential_stiffness", &Interaction::tangential_stiffness,
       [](Interaction& it) {
         it.normal_model = NormalModel::hooke, it.normal_stiffness = 1e4;
         it.tangential_model = TangentialModel::linear, it.tangential_stiffness = 3e3;
       }},
      {"rolling_friction", &Interaction::rolling_friction,
       [](Interaction& it) { it.rolling_model = RollingModel::cdt, it.rolling_friction = 0.1; }},
      {"rolling_stiffness", &Interaction::rolling_stiffness,
       [](Interaction& it) {
         it.rolling_model = RollingModel::epsd, it.rolling_friction = 0.1, it.rolling_stiffness = 1.0;
       }},
      {"rolling_damping", &Interaction::rolling_damping,
       [](Interaction& it) {
         it.rolling_model = RollingModel::epsd, it.rolling_friction = 0.1, it.rolling_damping = 0.3;
       }},
      {"cohesion_energy_density", &Interaction::cohesion_energy_density,
       [](Interaction& it) { it.cohesion_model = CohesionModel::sjkr, it.cohesion_energy_density = 1e4; }},
      {"surface_energy", &Interaction::surface_energy,
       [](Interaction& it) { it.cohesion_model = CohesionModel::jkr, it.surface_energy = 0.05; }},
      {"surface_energy", &Interaction::surface_energy,
       [](Interaction& it) { it.cohesion_model = CohesionModel::dmt, it.surface_energy = 0.05; }},
  };
}
}  // namespace

// Every new parameter is refused when negative, NaN or infinite, by World::set_interaction (a
// field set directly) and by set(name, value) (there or at set_interaction), with a message
// naming the parameter; the refused call leaves the world without the interaction.
TEST(SubModelApi, BadParameterValuesRefused) {
  const Glass b;
  for (const ParamCase& c : parameter_cases()) {
    Interaction base = Interaction::from_restitution(0.5, 0.3);
    c.enable(base);
    {
      World w;
      EXPECT_NO_THROW(w.set_interaction(b.ball, b.floor, base)) << c.name;
    }
    for (double bad : {-1.0, -1e-300, kNaN, kInf, -kInf}) {
      Interaction it = base;
      it.*c.field = bad;
      World w;
      EXPECT_TRUE(throws_with([&] { w.set_interaction(b.ball, b.floor, it); }, {c.name})) << c.name << " = " << bad;
      EXPECT_TRUE(w.interactions().empty()) << c.name;
      EXPECT_TRUE(throws_with(
          [&] {
            Interaction it2 = base;
            it2.set(c.name, bad);
            World w2;
            w2.set_interaction(b.ball, b.floor, it2);
          },
          {c.name}))
          << c.name << " = " << bad << " by set()";
    }
  }
}

// A parameter of a model that is not chosen is refused (it would be silently ignored).
TEST(SubModelApi, ParameterOfModelNotChosenRefused) {
  const Glass b;
  auto refused = [&](const std::function<void(Interaction&)>& edit, const std::string& name) {
    Interaction it = Interaction::from_restitution(0.5, 0.3);
    edit(it);
    World w;
    return throws_with([&] { w.set_interaction(b.ball, b.floor, it); }, {name});
  };
  EXPECT_TRUE(refused([](Interaction& it) { it.rolling_friction = 0.1; }, "rolling_friction"));
  EXPECT_TRUE(refused([](Interaction& it) { it.rolling_stiffness = 1.0; }, "rolling_stiffness"));
  EXPECT_TRUE(refused([](Interaction& it) { it.rolling_damping = 0.3; }, "rolling_damping"));
  EXPECT_TRUE(refused(
      [](Interaction& it) {
        it.rolling_model = RollingModel::cdt, it.rolling_friction = 0.1, it.rolling_stiffness = 1.0;
      },
      "rolling_stiffness"));
  EXPECT_TRUE(refused(
      [](Interaction& it) {
        it.rolling_model = RollingModel::cdt, it.rolling_friction = 0.1, it.rolling_damping = 0.3;
      },
      "rolling_damping"));
  EXPECT_TRUE(refused([](Interaction& it) { it.cohesion_energy_density = 1e4; }, "cohesion_energy_density"));
  EXPECT_TRUE(refused(
      [](Interaction& it) {
        it.cohesion_model = CohesionModel::jkr, it.surface_energy = 0.05, it.cohesion_energy_density = 1e4;
      },
      "cohesion_energy_density"));
  EXPECT_TRUE(refused([](Interaction& it) { it.surface_energy = 0.05; }, "surface_energy"));
  EXPECT_TRUE(refused(
      [](Interaction& it) {
        it.cohesion_model = CohesionModel::sjkr, it.cohesion_energy_density = 1e4, it.surface_energy = 0.05;
      },
      "surface_energy"));
  EXPECT_TRUE(refused([](Interaction& it) { it.normal_stiffness = 1e4; }, "normal_stiffness"));
  EXPECT_TRUE(refused([](Interaction& it) { it.characteristic_velocity = 1.0; }, "characteristic_velocity"));
  EXPECT_TRUE(refused([](Interaction& it) { it.tangential_stiffness = 1e4; }, "tangential_stiffness"));
}

// A model without its required parameter is refused, naming it.
TEST(SubModelApi, MissingRequiredParameterRefused) {
  const Glass b;
  auto refused = [&](const std::function<void(Interaction&)>& edit, std::initializer_list<std::string> parts) {
    Interaction it = Interaction::from_restitution(0.5, 0.3);
    edit(it);
    World w;
    return throws_with([&] { w.set_interaction(b.ball, b.floor, it); }, parts);
  };
  EXPECT_TRUE(refused([](Interaction& it) { it.rolling_model = RollingModel::cdt; }, {"rolling_friction"}));
  EXPECT_TRUE(refused([](Interaction& it) { it.rolling_model = RollingModel::epsd; }, {"rolling_friction"}));
  EXPECT_TRUE(refused([](Interaction& it) { it.cohesion_model = CohesionModel::sjkr; }, {"cohesion_energy_density"}));
  EXPECT_TRUE(refused([](Interaction& it) { it.cohesion_model = CohesionModel::jkr; }, {"surface_energy"}));
  EXPECT_TRUE(refused([](Interaction& it) { it.cohesion_model = CohesionModel::dmt; }, {"surface_energy"}));
  EXPECT_TRUE(refused([](Interaction& it) { it.normal_model = NormalModel::hooke; },
                      {"normal_stiffness", "characteristic_velocity"}));
  EXPECT_TRUE(
      refused([](Interaction& it) { it.tangential_model = TangentialModel::linear; }, {"tangential_stiffness"}));
  // The default k_t = 2/7 k_n needs a given k_n (docs/method.md), not one derived per contact
  // from characteristic_velocity.
  EXPECT_TRUE(refused(
      [](Interaction& it) {
        it.normal_model = NormalModel::hooke, it.characteristic_velocity = 1.0;
        it.tangential_model = TangentialModel::linear;
      },
      {"tangential_stiffness"}));
  EXPECT_TRUE(refused(
      [](Interaction& it) {
        it.normal_model = NormalModel::hooke, it.normal_stiffness = 1e4;
        it.cohesion_model = CohesionModel::jkr, it.surface_energy = 0.05;
      },
      {"jkr", "hertz"}));
  // The valid counterparts are accepted.
  World w;
  Interaction ok = Interaction::from_restitution(0.5, 0.3);
  ok.tangential_model = TangentialModel::linear;
  ok.tangential_stiffness = 1e4;
  EXPECT_NO_THROW(w.set_interaction(b.ball, b.floor, ok));
  ok = Interaction::from_restitution(0.5, 0.3);
  ok.normal_model = NormalModel::hooke;
  ok.normal_stiffness = 1e4;
  ok.tangential_model = TangentialModel::linear;
  ok.rolling_model = RollingModel::epsd;
  ok.rolling_friction = 0.1;
  ok.twisting_model = TwistingModel::marshall;
  ok.cohesion_model = CohesionModel::dmt;
  ok.surface_energy = 0.05;
  EXPECT_NO_THROW(w.set_interaction(b.ball, b.floor, ok));
  ok = Interaction::from_restitution(0.5, 0.3);
  ok.normal_model = NormalModel::hooke;
  ok.characteristic_velocity = 1.0;
  EXPECT_NO_THROW(w.set_interaction(b.ball, b.floor, ok));
}
