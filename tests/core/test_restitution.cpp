// Coefficient of restitution: the measured e (rebound relative normal speed / impact speed)
// against the requested e of Interaction::from_restitution, for sphere-sphere and sphere-wall
// contacts, at two impact speeds, without and with clamping of the normal force.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "impact.hpp"
#include "test_util.hpp"

using namespace clumpdem;
using namespace clumpdem_test;

namespace {

const std::vector<double> kRestitutions = {0.1, 0.3, 0.5, 0.7, 0.9};
const std::vector<double> kSpeeds = {0.2, 3.0};  // m/s: a factor 15 apart

// Measured e of one impact. dt = t_c / steps_per_tc with t_c the elastic Hertz time at that
// speed (closed form from test_util.hpp); damping shortens the contact only a little.
double measured_e(bool wall, double e, double speed, bool clamp, double steps_per_tc = 400.0) {
  const double r = 0.01, rho = 2000.0, E = 5e7, nu = 0.25;
  ImpactSetup s;
  s.radius_a = r;
  s.radius_b = 0.6 * r;  // unequal pair: R* and m* both differ from the single-sphere values
  s.material_a = Material::make(E, nu, rho, "ball");
  s.wall = wall;
  s.material_b = wall ? Material::rigid("wall") : Material::make(2 * E, 0.3, 3 * rho, "other");
  s.interaction = Interaction::from_restitution(e, 0.0, -1.0, clamp);
  s.speed = speed;
  const double ma = rho * 4.0 / 3.0 * M_PI * r * r * r;
  const double mb = 3 * rho * 4.0 / 3.0 * M_PI * std::pow(s.radius_b, 3);
  const double es = wall ? E / (1 - nu * nu) : e_star(E, nu, 2 * E, 0.3);
  const double rs = wall ? r : r * s.radius_b / (r + s.radius_b);
  const double ms = wall ? ma : ma * mb / (ma + mb);
  s.dt = closed_contact_time(es, rs, ms, speed) / steps_per_tc;
  const ImpactResult res = run_impact(s);
  return -res.normal_after / res.normal_before;
}

std::string tag(bool wall, double e, double v, bool clamp) {
  return std::string(wall ? "wall" : "pair") + "_e" + std::to_string(e).substr(0, 3) + "_v" +
         std::to_string(v).substr(0, 3) + (clamp ? "_clamped" : "");
}

}  // namespace

// Without clamping, the viscous Hertz model with zeta(e) of EDEM/LIGGGHTS reproduces e (the
// damped Hertz oscillator's rebound depends on zeta only, not on speed or stiffness; method.md
// section 3). What remains is the integration error. It is FIRST order in dt: the damping force
// at t + dt is evaluated with the half-step velocity v(t + dt/2) (the documented velocity-Verlet
// arrangement), a lag of dt/2. Observed |e_meas - e|, largest at e = 0.1: 4.3e-4 at t_c/400 and
// 1.2e-4 at t_c/1600 (ratio 3.5, e = 0.3: 2.9e-4 -> 8.9e-5; e = 0.9: 2.3e-5 -> 8.0e-6).
// Tolerances: 1e-3 at t_c/400 and 3e-4 at t_c/1600 (2.3x and 2.5x the worst observed value),
// far below what a wrong damping form gives (m instead of m*, a constant stiffness instead of
// S_n(d), or a missing factor 2 shift e by > 0.02); and the error must shrink by > 2x for a
// 4x smaller step (first order gives ~4; observed 3.0-3.9 where the error is not tiny).
TEST(Restitution, UnclampedMatchesRequested) {
  for (bool wall : {false, true})
    for (double v : kSpeeds)
      for (double e : kRestitutions) {
        const double em = measured_e(wall, e, v, false, 400.0);
        const double ef = measured_e(wall, e, v, false, 1600.0);
        note(tag(wall, e, v, false) + "_dt_tc400", em);
        note(tag(wall, e, v, false) + "_dt_tc1600", ef);
        EXPECT_NEAR(em, e, 1e-3) << (wall ? "wall" : "pair") << " v=" << v << " e=" << e;
        EXPECT_NEAR(ef, e, 3e-4) << (wall ? "wall" : "pair") << " v=" << v << " e=" << e;
        if (std::abs(em - e) > 1e-5) {
          EXPECT_LT(std::abs(ef - e), 0.5 * std::abs(em - e));
        }
      }
}

// Velocity independence: the same e at 0.2 and 3 m/s (a factor 15) to 1e-5. The model's e is
// speed independent, and with dt scaled by t_c the integration error is the same too; observed
// differences <= 1e-6 (round-off in the wall geometry). A velocity-dependent damping (e.g. a
// linear dashpot with constant eta) would change e by > 0.05 over this range.
TEST(Restitution, IndependentOfImpactSpeed) {
  for (bool wall : {false, true})
    for (double e : kRestitutions)
      EXPECT_NEAR(measured_e(wall, e, kSpeeds[0], false), measured_e(wall, e, kSpeeds[1], false), 1e-5)
          << (wall ? "wall" : "pair") << " e=" << e;
}

// With clamp_normal_force the attractive end of the damped force is cut off, so less momentum
// is taken back and the rebound is faster: measured e >= requested e. Observed at t_c/400
// (the same for pair and wall, and at both speeds): requested 0.1 -> 0.2525, 0.3 -> 0.3970,
// 0.5 -> 0.5503, 0.7 -> 0.7183, 0.9 -> 0.9021 (excess +0.152, +0.097, +0.050, +0.018, +0.002).
// Asserted: measured >= requested - 1e-4 (the unclamped integration error at e >= 0.3 is below
// that; at e = 0.1 clamping adds 0.15, so no tolerance is needed), clamped > unclamped, the
// excess decreases as e -> 1 (less damping, less attraction to cut) and e stays <= 1.
TEST(Restitution, ClampingRaisesMeasuredValue) {
  for (bool wall : {false, true})
    for (double v : kSpeeds) {
      double previous_excess = 1.0;
      for (double e : kRestitutions) {
        const double em = measured_e(wall, e, v, true);
        const double eu = measured_e(wall, e, v, false);
        note(tag(wall, e, v, true), em);
        note(tag(wall, e, v, true) + "_excess", em - e);
        EXPECT_GE(em, e - 1e-4);
        EXPECT_GT(em, eu);
        EXPECT_LE(em, 1.0);
        EXPECT_LT(em - e, previous_excess);
        previous_excess = em - e;
      }
    }
}
