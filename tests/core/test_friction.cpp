// Coulomb friction in the Hertz-Mindlin contact: a sphere sliding into rolling on a floor, and
// oblique impacts in gross sliding against rigid-body impulse theory.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "impact.hpp"
#include "test_util.hpp"

using namespace clumpdem;
using namespace clumpdem_test;

// (a) A solid sphere put down on a rigid floor with horizontal speed v0 and no spin slides,
// the friction mu m g decelerating it and spinning it up, until the contact point stops:
// v(t) = v0 - mu g t, r w(t) = 5/2 mu g t, rolling at t_r = 2 v0 / (7 mu g) with v = 5/7 v0.
// It starts at the static overlap m g = 4/3 E* sqrt(r) d^1.5, so there is no bounce.
TEST(Friction, SlidingSphereStartsRollingAtAnalyticTime) {
  const double r = 0.01, rho = 2500.0, E = 1e8, nu = 0.3, mu = 0.5, g = 9.81, v0 = 1.0;
  const Material ball = Material::make(E, nu, rho, "ball");
  const Material floor = Material::rigid("floor");
  World world(Vec3(0, 0, -g));
  world.add_plane(Vec3::Zero(), Vec3::UnitZ(), floor);
  // e = 0.5 (zeta_n = zeta_t = 0.197) damps any residual vertical motion and, after the
  // transition, the oscillation of the tangential spring.
  world.set_interaction(ball, floor, Interaction::from_restitution(0.5, mu));
  const double m = rho * 4.0 / 3.0 * M_PI * r * r * r;
  const double es = E / (1.0 - nu * nu);
  const double d_static = std::pow(3.0 * m * g / (4.0 * es * std::sqrt(r)), 2.0 / 3.0);
  world.add_body(Template::sphere(r, ball), Vec3(0, 0, r - d_static), quat_identity(), Vec3(v0, 0, 0));
  const double dt = 1e-5;  // bound 0.2 t_Rayleigh = 5.5e-5 s; the normal oscillation period is 3 ms
  world.set_dt(dt);
  ASSERT_LT(dt, world.stability_bound());

  const double t_roll = 2.0 * v0 / (7.0 * mu * g);
  // Slip velocity of the contact point p = x - (r - d/2) e_z (the engine's contact point).
  auto slip = [&]() {
    const Vec3& x = world.body_position()[0];
    const double d = r - x.z();
    const Vec3 lever(0, 0, -(r - 0.5 * d));
    return (world.body_velocity()[0] + world.body_angular_velocity()[0].cross(lever)).x();
  };
  double s_prev = slip(), t_cross = -1.0, max_dz = 0.0;
  bool checked_half = false;
  while (world.time() < 2.0 * t_roll) {
    world.step();
    max_dz = std::max(max_dz, std::abs(world.body_position()[0].z() - (r - d_static)));
    const double s = slip();
    if (t_cross < 0 && s <= 0.0) t_cross = world.time() - dt * (-s) / (s_prev - s);
    s_prev = s;
    if (!checked_half && world.time() >= 0.5 * t_roll) {
      checked_half = true;
      // Mid-slide: v = v0 - mu g t and w = 5/2 mu g t / r. Observed: v exact to 4e-13 (the
      // friction is mu m g from the first step, the normal force being m g exactly at the static
      // overlap); w low by 1.8e-4 = d/2r, the lever of the contact point being r - d/2.
      // Tolerances 1e-6 (v) and 5e-4 (w).
      const double t = world.time();
      const double v_err = world.body_velocity()[0].x() / (v0 - mu * g * t) - 1.0;
      const double w_err = world.body_angular_velocity()[0].y() * r / (2.5 * mu * g * t) - 1.0;
      note("mid_slide_velocity_relerr", v_err);
      note("mid_slide_spin_relerr", w_err);
      EXPECT_NEAR(v_err, 0.0, 1e-6);
      EXPECT_NEAR(w_err, 0.0, 5e-4);
    }
  }
  note("t_roll_closed", t_roll);
  note("t_roll_measured", t_cross);
  note("t_roll_relerr", t_cross / t_roll - 1.0);
  const double v_end = world.body_velocity()[0].x();
  note("v_end_over_v0", v_end / v0);
  note("v_end_relerr", v_end / (5.0 / 7.0 * v0) - 1.0);
  note("rolling_slip_end", slip());
  note("max_vertical_excursion_m", max_dz);
  // The transition time (first zero of the slip, interpolated between steps): observed
  // +2.6e-4 (the lever r - d/2 lowers the spin-up rate by d/2r, which delays t_r by ~1.3e-4;
  // the rest is the step-wise slip). Tolerance 1e-3 (58 us of 58 ms, 6 steps).
  EXPECT_NEAR(t_cross / t_roll, 1.0, 1e-3);
  // After the transition the tangential spring holds the contact: angular momentum about the
  // contact point, m v r + I w, is conserved throughout, so v = 5/7 v0 once rolling. The spring
  // may ring after the transition (amplitude <~ mu g / omega_t ~ 2 mm/s, damped by zeta_t).
  // Observed at t = 2 t_r: -1.0e-4 (again the lever r - d/2). Tolerance 1e-3.
  EXPECT_NEAR(v_end / (5.0 / 7.0 * v0), 1.0, 1e-3);
  // Rolling: the slip stays small (|slip| < 1% of v0).
  EXPECT_LT(std::abs(slip()), 1e-2 * v0);
  // No bounce: the centre stays within 10% of the static overlap of its start height.
  EXPECT_LT(max_dz, 0.1 * d_static);
}

namespace {

struct ObliqueResult {
  double jn, jt;          // normal and tangential impulses on the sphere from its velocity change, N s
  double sum_abs_fn_dt;   // sum over contact states of |F_n| dt, N s
  double vt_after, spin;  // final tangential velocity (m/s) and spin about +y (rad/s)
  double e_measured, max_ratio, m;
};

// (b) Oblique impact on a rigid wall: v_n0 = 0.5 m/s, v_t0 = 5 v_n0, no spin, mu = 0.3, e = 0.7.
// Gross sliding throughout requires v_t0 > 7/2 mu (1 + e) v_n0 = 1.785 v_n0 (solid sphere).
// Glass-like sphere (E = 70 GPa), so d_max / r = 0.6% and the lever r - d/2 is close to r.
constexpr double kR = 0.01, kMu = 0.3, kE = 0.7, kVn0 = 0.5, kVt0 = 5.0 * kVn0;

ObliqueResult oblique(double zeta_t, bool clamp, const std::string& tag) {
  const double rho = 2500.0, E = 7e10, nu = 0.22;
  ImpactSetup s;
  s.radius_a = kR;
  s.material_a = Material::make(E, nu, rho, "glass");
  s.material_b = Material::rigid("wall");
  s.wall = true;
  s.interaction = Interaction::from_restitution(kE, kMu, zeta_t, clamp);
  s.speed = kVn0;
  s.tangent_speed = kVt0;
  ObliqueResult o;
  o.m = rho * 4.0 / 3.0 * M_PI * kR * kR * kR;
  s.dt = closed_contact_time(E / (1 - nu * nu), kR, o.m, kVn0) / 400.0;
  const ImpactResult res = run_impact(s);
  o.jn = o.m * (res.rel_velocity_after.z() - res.rel_velocity_before.z());  // > 0: pushed up
  o.jt = o.m * (res.rel_velocity_before.x() - res.rel_velocity_after.x());  // > 0: slowed down
  o.sum_abs_fn_dt = res.sum_abs_fn_dt;
  o.vt_after = res.rel_velocity_after.x();
  o.spin = res.spin_after.y();
  o.e_measured = -res.normal_after / res.normal_before;
  o.max_ratio = res.max_tangential_ratio;
  note(tag + "_Jt_over_mu_Jn", o.jt / (kMu * o.jn));
  note(tag + "_Jt_over_mu_sum_abs_Fn_dt", o.jt / (kMu * o.sum_abs_fn_dt));
  note(tag + "_vt_after", o.vt_after);
  note(tag + "_spin_after", o.spin);
  note(tag + "_e_measured", o.e_measured);
  note(tag + "_max_Ft_over_Fn", o.max_ratio);
  // The motion stays in the x-z plane: no spin about x or z, no velocity along y.
  EXPECT_EQ(res.spin_after.x(), 0.0);
  EXPECT_EQ(res.spin_after.z(), 0.0);
  EXPECT_EQ(res.rel_velocity_after.y(), 0.0);
  return o;
}

// Impulse theory (rigid sphere, Coulomb friction sliding throughout the impact), for a
// coefficient of restitution e and a friction impulse ratio mu_eff = J_t / J_n:
// v_t = v_t0 - mu_eff (1 + e) v_n0, w_y = r J_t / I = 5/2 mu_eff (1 + e) v_n0 / r.
double vt_theory(double mu_eff, double e) { return kVt0 - mu_eff * (1.0 + e) * kVn0; }
double spin_theory(double mu_eff, double e) { return 2.5 * mu_eff * (1.0 + e) * kVn0 / kR; }

void check_common(const ObliqueResult& o) {
  // The cap holds at every step for the total tangential force (spring + dashpot):
  // |F_t| <= mu |F_n| to round-off.
  EXPECT_LE(o.max_ratio, kMu * (1.0 + 1e-12));
  // Gross sliding: at every step the friction has the full magnitude mu |F_n| and opposes the
  // slip (a step where it were smaller, or turned along the slip, would lower J_t), so J_t
  // equals mu sum |F_n| dt. Observed: exact to 1e-15 with a tangential dashpot; with zeta_t = 0,
  // 1 - 6.1e-4, because at the first contact step the spring S_t v_t dt (S_t ~ sqrt(d)) is still
  // below the cap (whose dashpot part ~ d^(1/4) dominates at tiny overlap): one step of
  // Mindlin build-up. Tolerance: never above (1e-12 round-off), at most 2e-3 below.
  EXPECT_LE(o.jt / (kMu * o.sum_abs_fn_dt), 1.0 + 1e-12);
  EXPECT_GE(o.jt / (kMu * o.sum_abs_fn_dt), 1.0 - 2e-3);
  // Spin from the tangential impulse, w = r' J_t / I with the lever r' = r - d/2 of the
  // engine's contact point (d_max / r = 0.6%, force-weighted mean d / 2r ~ 0.2%): 1% of r J_t / I.
  EXPECT_NEAR(o.spin / (kR * o.jt / (0.4 * o.m * kR * kR)), 1.0, 1e-2);
}

}  // namespace

// Clamped normal force (F_n >= 0 throughout): J_t = mu J_n exactly as impulse theory assumes.
// Observed J_t / (mu J_n) - 1 = -2.6e-15. Tolerance 1%, as the requirement states (this is the
// ratio that codes adding the dashpot after the cap get wrong by double-digit percentages).
// With the measured e (0.718: clamping raises e, see test_restitution.cpp), final v_t and spin
// match impulse theory to 1% of the change and 1% respectively (observed: [measured] lines).
TEST(Friction, ObliqueImpactGrossSlidingClamped) {
  const ObliqueResult o = oblique(-1.0, true, "oblique_clamped");
  check_common(o);
  EXPECT_NEAR(o.jt / (kMu * o.jn), 1.0, 1e-2);
  EXPECT_NEAR(o.vt_after, vt_theory(kMu, o.e_measured), 1e-2 * kMu * (1 + kE) * kVn0);
  EXPECT_NEAR(o.spin / spin_theory(kMu, o.e_measured), 1.0, 1e-2);
}

// Unclamped (the default): the damped normal force turns slightly attractive (tensile) at the
// end of the contact, and the cap mu |F_n| (method.md: |F_t| <= mu |F_n|) keeps friction acting
// there, while the normal impulse is reduced by the tensile part. So J_t / J_n exceeds mu by
// twice the tensile impulse fraction: observed +2.14% with zeta_t = zeta_n and +2.08% with
// zeta_t = 0 (the difference: the stick-free start differs by one step). The tolerance on
// J_t / (mu J_n) is therefore 3% (not 1%), and the impulse-theory v_t and spin, with the
// requested e (measured e = 0.70005), are held to 3% of the change and 3%.
// The exact statement, J_t = mu sum |F_n| dt, is checked in check_common.
void check_unclamped(const ObliqueResult& o) {
  check_common(o);
  EXPECT_NEAR(o.e_measured, kE, 1e-3);
  EXPECT_NEAR(o.jt / (kMu * o.jn), 1.0, 3e-2);
  EXPECT_GT(o.jt / (kMu * o.jn), 1.0);  // the tensile tail can only add friction impulse
  EXPECT_NEAR(o.vt_after, vt_theory(kMu, kE), 3e-2 * kMu * (1 + kE) * kVn0);
  EXPECT_NEAR(o.spin / spin_theory(kMu, kE), 1.0, 3e-2);
}

TEST(Friction, ObliqueImpactGrossSlidingWithTangentialDamping) {
  check_unclamped(oblique(-1.0, false, "oblique_zeta_t_eq_zeta_n"));  // zeta_t = zeta_n = 0.103
}

TEST(Friction, ObliqueImpactGrossSlidingWithoutTangentialDamping) {
  check_unclamped(oblique(0.0, false, "oblique_zeta_t_0"));
}

TEST(Friction, ObliqueImpactStrongTangentialDamping) {
  // zeta_t = 1: the dashpot alone exceeds the cap early in the contact; the cap must still
  // hold on the total and friction must still oppose the slip.
  check_unclamped(oblique(1.0, false, "oblique_zeta_t_1"));
}
