// Regression: stored end states of short, non-chaotic runs. Physics tests elsewhere hold the
// engine to closed forms with tolerances; these hold it to its own trajectory, so that a
// change of the step (integrator, contact law, summation, neighbour lists) that moves a
// trajectory by more than round-off fails here. Tolerance 1e-9 relative: a change of the
// arithmetic's order (last bits) passes, a change of the physics does not. When a change of
// the results is intended, rerun, check the printed values against the physics tests, and
// update the table with the reason in the commit message.
#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "clumpdem/union_mass.hpp"
#include "clumpdem/world.hpp"

using namespace clumpdem;

namespace {

// A sphere and a bent three-sphere clump (overlapping members) thrown spinning onto a floor
// with friction, bouncing and rolling, and a flat dimer landing on both spheres at once; no
// body-body contact, so the motion is smooth in the inputs. 0.15 s at dt = 2e-5 s.
std::unique_ptr<World> scene(bool body_pair_damping) {
  const Material grain = Material::make(1e6, 0.3, 1500.0, "grain"), floor_mat = Material::rigid("floor");
  auto w = std::make_unique<World>(Vec3(0, 0, -9.81));
  w->set_interaction(grain, floor_mat, Interaction::from_restitution(0.7, 0.4));
  w->set_interaction(grain, grain, Interaction::from_restitution(0.7, 0.4));  // never used: they stay apart
  w->add_plane(Vec3::Zero(), Vec3(0, 0, 1), floor_mat);
  const std::vector<Vec3> centers{Vec3(-0.01, 0, 0), Vec3(0.004, 0.002, 0), Vec3(0.012, 0.009, 0.003)};
  const std::vector<double> radii{0.008, 0.007, 0.005};
  auto clump =
      Template::from_spheres(centers, radii, grain, union_mass_properties(centers, radii, grain.density, 6).value);
  auto ball = Template::sphere(0.01, grain);
  w->add_body(ball, Vec3(0, 0, 0.03), quat_identity(), Vec3(0.4, 0.1, -0.5), Vec3(3, -20, 5));
  w->add_body(clump, Vec3(0.2, 0, 0.04), Quat(0.9, 0.1, 0.3, -0.2), Vec3(-0.3, 0.2, -0.2), Vec3(15, 7, -9));
  // A flat dimer landing on both spheres at once (where body-pair damping differs).
  const std::vector<Vec3> pair_centers{Vec3(-0.008, 0, 0), Vec3(0.008, 0, 0)};
  const std::vector<double> pair_radii{0.008, 0.008};
  auto dimer = Template::from_spheres(pair_centers, pair_radii, grain,
                                      union_mass_properties(pair_centers, pair_radii, grain.density, 6).value);
  w->add_body(dimer, Vec3(-0.2, 0, 0.02), quat_identity(), Vec3(0.1, 0, -0.5), Vec3(0, 0, 4));
  w->body_pair_damping = body_pair_damping;
  w->set_dt(2e-5);
  return w;
}

struct Expected {
  double x[3], v[3], q[4], w[3];
};

void check(const World& w, int b, const Expected& e) {
  auto near = [](double got, double want, const char* what, int k) {
    EXPECT_NEAR(got, want, 1e-9 * std::max(1.0, std::abs(want))) << what << "[" << k << "]";
  };
  for (int k = 0; k < 3; ++k) near(w.body_position()[b][k], e.x[k], "x", k);
  for (int k = 0; k < 3; ++k) near(w.body_velocity()[b][k], e.v[k], "v", k);
  for (int k = 0; k < 4; ++k) near(w.body_orientation()[b][k], e.q[k], "q", k);
  for (int k = 0; k < 3; ++k) near(w.body_angular_velocity()[b][k], e.w[k], "w", k);
}

void print(const World& w, int b) {
  const Vec3 &x = w.body_position()[b], &v = w.body_velocity()[b], &om = w.body_angular_velocity()[b];
  const Quat& q = w.body_orientation()[b];
  std::printf(
      "  [measured] body %d: {{%.17g, %.17g, %.17g}, {%.17g, %.17g, %.17g},\n"
      "    {%.17g, %.17g, %.17g, %.17g}, {%.17g, %.17g, %.17g}}\n",
      b, x[0], x[1], x[2], v[0], v[1], v[2], q[0], q[1], q[2], q[3], om[0], om[1], om[2]);
}

// End states after 7500 steps (measured 2026-12-13, commit cc52c83 and its successors).
const Expected kDefault[3] = {{{0.037549616732453939, 0.010122292779166056, 0.0093123628292057087},
                               {0.23008609033930205, 0.063077251556174219, 0.032393933570823298},
                               {0.26095717421086589, -0.11615435642883205, 0.9352442710688722, 0.20911162603580363},
                               {-5.8814571983619608, 20.876635959125725, 5}},
                              {{0.16016666784226494, 0.032949335221218276, 0.015362237498438146},
                               {0.0024170312180808299, 0.076819048672445711, 0.18790723834971079},
                               {0.9467635738709721, -0.0056149046624501906, -0.11023512870834599, -0.3024159791336275},
                               {-3.2959413506648727, 12.705124818410173, -2.8092114950977383}},
                              {{-0.19441132229632191, -0.0017810988780369822, 0.010085203960328172},
                               {0.086638722369877158, -0.01458046722191036, -0.0079670879666984135},
                               {0.98758993719437715, 0.052299170792008638, 0.11801412538402364, -0.089462723503805186},
                               {1.6175540203194148, 0.22430090911026043, -1.8197478727410461}}};
const Expected kWithPairDamping[3] = {
    {{0.037549616732453939, 0.010122292779166056, 0.0093123628292057087},
     {0.23008609033930205, 0.063077251556174219, 0.032393933570823298},
     {0.26095717421086589, -0.11615435642883205, 0.9352442710688722, 0.20911162603580363},
     {-5.8814571983619608, 20.876635959125725, 5}},
    {{0.16016666784226494, 0.032949335221218276, 0.015362237498438146},
     {0.0024170312180808299, 0.076819048672445711, 0.18790723834971079},
     {0.9467635738709721, -0.0056149046624501906, -0.11023512870834599, -0.3024159791336275},
     {-3.2959413506648727, 12.705124818410173, -2.8092114950977383}},
    {{-0.19626933997420434, -0.0016222844796708071, 0.01215301450499552},
     {0.15327293011381629, -0.034290771088854845, 0.052588642011635489},
     {0.99059289309298837, 0.088776931996150721, 0.07474235172385775, -0.072511773925352241},
     {2.961501093572767, 5.9879074593089632, 1.1329222450609877}}};

}  // namespace

TEST(Regression, SphereAndClumpOnAFloor) {
  for (bool pair_damping : {false, true}) {
    auto w = scene(pair_damping);
    w->step(7500);
    std::printf("  body_pair_damping = %d\n", pair_damping);
    const Expected* e = pair_damping ? kWithPairDamping : kDefault;
    for (int b = 0; b < 3; ++b) {
      print(*w, b);
      check(*w, b, e[b]);
    }
  }
}
