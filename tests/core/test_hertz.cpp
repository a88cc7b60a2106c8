// Elastic Hertz impacts (damping 0, friction 0, gravity 0): contact duration, maximum overlap,
// peak force and rebound speed against the closed forms of Johnson (1985, section 11.4),
// written in test_util.hpp independently of the engine's hertz_* functions, at two time
// steps (t_c/50 and t_c/200). The integrator is second order, so the errors must shrink.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "clumpdem/contact_law.hpp"
#include "impact.hpp"
#include "test_util.hpp"

using namespace clumpdem;
using namespace clumpdem_test;

namespace {

struct HertzCase {
  std::string name;
  ImpactSetup setup;  // dt left 0: set from t_c below
  double e_star, r_star, m_star;
};

struct Errors {
  double duration, steps_duration, overlap, force, rebound;
};

Errors measure(const HertzCase& c, double dt, const std::string& tag) {
  ImpactSetup s = c.setup;
  s.dt = dt;
  const ImpactResult r = run_impact(s);
  const double v = s.speed;
  const double tc = closed_contact_time(c.e_star, c.r_star, c.m_star, v);
  const double dm = closed_max_overlap(c.e_star, c.r_star, c.m_star, v);
  const double fm = closed_peak_force(c.e_star, c.r_star, c.m_star, v);
  Errors e;
  e.duration = std::abs(r.duration - tc) / tc;
  e.steps_duration = std::abs(r.contact_steps * dt - tc) / dt;  // in steps
  e.overlap = std::abs(r.max_overlap - dm) / dm;
  e.force = std::abs(r.peak_force - fm) / fm;
  // Rebound: the relative normal velocity reverses, same magnitude (elastic).
  e.rebound = std::abs(-r.normal_after / r.normal_before - 1.0);
  note(c.name + "_" + tag + "_duration_relerr", e.duration);
  note(c.name + "_" + tag + "_stepcount_err_in_steps", e.steps_duration);
  note(c.name + "_" + tag + "_max_overlap_relerr", e.overlap);
  note(c.name + "_" + tag + "_peak_force_relerr", e.force);
  note(c.name + "_" + tag + "_rebound_relerr", e.rebound);
  return e;
}

void check_case(const HertzCase& c) {
  const double tc = closed_contact_time(c.e_star, c.r_star, c.m_star, c.setup.speed);
  note(c.name + "_closed_tc", tc);
  note(c.name + "_closed_dmax", closed_max_overlap(c.e_star, c.r_star, c.m_star, c.setup.speed));
  const Errors coarse = measure(c, tc / 50.0, "dt_tc50");
  const Errors fine = measure(c, tc / 200.0, "dt_tc200");

  // Step count: the first and last states in contact bracket the true contact interval, so the
  // count times dt is within one step of t_c (plus a rounding margin of half a step).
  EXPECT_LE(coarse.steps_duration, 1.5);
  EXPECT_LE(fine.steps_duration, 1.5);
  // Interpolated duration, overlap and force: a second-order scheme gives errors ~C (dt/t_c)^2.
  // Observed (the [measured] lines): 2.1e-4 (duration), 2.0e-4 (overlap), 3.0e-4 (force) at
  // t_c/50 and 1.3e-5, 1.2e-5, 1.8e-5 at t_c/200, the same in all three cases (the problem is
  // self-similar when dt scales with t_c and the gap with v dt). The tolerances, 2e-3 at
  // t_c/50 and 2e-4 at t_c/200, are loose enough for any correct second-order scheme and tight
  // enough to catch a wrong stiffness (a factor in E* or R* changes these by >= 10%) or a
  // first-order error (which would be ~1/50 = 2e-2 at t_c/50).
  EXPECT_LT(coarse.duration, 2e-3);
  EXPECT_LT(coarse.overlap, 2e-3);
  EXPECT_LT(coarse.force, 2e-3);
  EXPECT_LT(fine.duration, 2e-4);
  EXPECT_LT(fine.overlap, 2e-4);
  EXPECT_LT(fine.force, 2e-4);
  // Rebound speed = impact speed: velocity Verlet is time-reversible, so the elastic rebound is
  // nearly exact. Observed 3.4e-6 at t_c/50 and 2.6e-8 at t_c/200; tolerances 1e-3 and 1e-4
  // (a damping or a stiffness asymmetry between loading and unloading shows at >= 1e-2).
  EXPECT_LT(coarse.rebound, 1e-3);
  EXPECT_LT(fine.rebound, 1e-4);
  // The errors shrink as dt shrinks (the step count error is quantised, so only the smooth
  // measures are compared).
  // Second order: a 4x smaller step should cut them ~16x (observed 16.2, 16.9, 16.9); >= 8
  // tolerates a pre-asymptotic ratio and still fails for first order (ratio ~4).
  EXPECT_GT(coarse.duration / fine.duration, 8.0);
  EXPECT_GT(coarse.overlap / fine.overlap, 8.0);
  EXPECT_GT(coarse.force / fine.force, 8.0);
}

}  // namespace

// Two equal spheres approaching head-on: R* = r/2, m* = m/2, 1/E* = 2 (1 - nu^2)/E.
TEST(Hertz, EqualSpheresHeadOn) {
  const double r = 0.01, rho = 1000.0, E = 1e7, nu = 0.3;
  const Material m = Material::make(E, nu, rho, "soft");
  HertzCase c;
  c.name = "equal_spheres";
  c.setup.radius_a = c.setup.radius_b = r;
  c.setup.material_a = c.setup.material_b = m;
  c.setup.interaction = Interaction::from_damping_ratio(0.0, 0.0);
  c.setup.speed = 1.0;
  const double mass = rho * 4.0 / 3.0 * M_PI * r * r * r;
  c.e_star = e_star(E, nu, E, nu);
  c.r_star = r / 2.0;
  c.m_star = mass / 2.0;
  check_case(c);
}

// Unequal radii, densities and materials: R* = r1 r2 / (r1 + r2), m* = m1 m2 / (m1 + m2).
TEST(Hertz, UnequalSpheresHeadOn) {
  const double r1 = 0.01, rho1 = 1000.0, E1 = 1e7, nu1 = 0.3;
  const double r2 = 0.025, rho2 = 2500.0, E2 = 4e7, nu2 = 0.2;
  const Material m1 = Material::make(E1, nu1, rho1, "soft");
  const Material m2 = Material::make(E2, nu2, rho2, "stiff");
  HertzCase c;
  c.name = "unequal_spheres";
  c.setup.radius_a = r1;
  c.setup.radius_b = r2;
  c.setup.material_a = m1;
  c.setup.material_b = m2;
  c.setup.interaction = Interaction::from_damping_ratio(0.0, 0.0);
  c.setup.speed = 2.0;
  const double mass1 = rho1 * 4.0 / 3.0 * M_PI * r1 * r1 * r1;
  const double mass2 = rho2 * 4.0 / 3.0 * M_PI * r2 * r2 * r2;
  c.e_star = e_star(E1, nu1, E2, nu2);
  c.r_star = r1 * r2 / (r1 + r2);
  c.m_star = mass1 * mass2 / (mass1 + mass2);
  check_case(c);
}

// A sphere on a rigid wall: R* = r, m* = m, E* = E / (1 - nu^2).
TEST(Hertz, SphereOnRigidWall) {
  const double r = 0.01, rho = 1000.0, E = 1e7, nu = 0.3;
  HertzCase c;
  c.name = "sphere_wall";
  c.setup.radius_a = r;
  c.setup.material_a = Material::make(E, nu, rho, "soft");
  c.setup.material_b = Material::rigid("wall");
  c.setup.wall = true;
  c.setup.interaction = Interaction::from_damping_ratio(0.0, 0.0);
  c.setup.speed = 1.5;
  c.e_star = E / (1.0 - nu * nu);
  c.r_star = r;
  c.m_star = rho * 4.0 / 3.0 * M_PI * r * r * r;
  check_case(c);
}

// The engine's own closed forms agree with the independent ones (and with Johnson's
// t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5), whose constant is given to 4 digits: 2e-4).
TEST(Hertz, EngineClosedFormsMatchTextbook) {
  const double es = 3.3e7, rs = 0.004, ms = 0.02, v = 0.7;
  EXPECT_NEAR(hertz_max_overlap(es, rs, ms, v) / closed_max_overlap(es, rs, ms, v), 1.0, 1e-14);
  EXPECT_NEAR(hertz_contact_time(es, rs, ms, v) / closed_contact_time(es, rs, ms, v), 1.0, 1e-14);
  const double johnson = 2.868 * std::pow(ms * ms / (rs * es * es * v), 0.2);
  EXPECT_NEAR(closed_contact_time(es, rs, ms, v) / johnson, 1.0, 2e-4);
  EXPECT_NEAR(hertz_integral(), 1.4716, 1e-4);  // 2.9432 / 2, the classical constant
}
