// State the World holds only when needed (docs/performance.md "Engine memory"): the external
// loads (stored from the first load that is not +0), the derived angular velocities (released
// by step(), derived again when asked for) and the orientations at the last rebuild (held once
// a body has members off its centre of mass). Each is taken late here and compared, bit for
// bit, with a twin world that holds it from the start.
#include <gtest/gtest.h>

#include <random>

#include "clumpdem/union_mass.hpp"
#include "clumpdem/world.hpp"
#include "scenes.hpp"

using namespace clumpdem;
using namespace clumpdem_test;

namespace {

// Bodies [0, n) of `a` against bodies [offset, offset + n) of `b`: pose, velocities, angular
// momentum, and the last forces and torques.
void expect_same_bodies(const World& a, const World& b, int offset = 0) {
  ASSERT_EQ(a.n_bodies() + offset, b.n_bodies());
  for (int i = 0; i < a.n_bodies(); ++i) {
    const int j = i + offset;
    EXPECT_EQ(a.body_position()[i], b.body_position()[j]) << "body " << i;
    EXPECT_EQ(a.body_orientation()[i], b.body_orientation()[j]) << "body " << i;
    EXPECT_EQ(a.body_velocity()[i], b.body_velocity()[j]) << "body " << i;
    EXPECT_EQ(a.body_angular_momentum()[i], b.body_angular_momentum()[j]) << "body " << i;
    EXPECT_EQ(a.body_force()[i], b.body_force()[j]) << "body " << i;
    EXPECT_EQ(a.body_torque()[i], b.body_torque()[j]) << "body " << i;
  }
}

// ~50 spheres and clumps in a box under gravity, with contacts (as in test_determinism.cpp).
std::unique_ptr<World> scene(const SceneMaterials& m) {
  auto w = random_scene(50, 0.12, 0.01, false, 4242u, m, Vec3(0, 0, -9.81), 1.0);
  w->set_dt(1e-5);
  return w;
}

}  // namespace

// A world that stores no external load until one that is not +0 is set after 500 steps, and
// its twin that stores them from the start (a load set and taken back before the first step):
// the same trajectories, through a +0 load set in between (stored by neither, but a change of
// the loads all the same), the late first load, and more steps.
TEST(LazyState, ExternalLoadsStoredLateMatchStoredFromTheStart) {
  SceneMaterials m;
  auto late = scene(m), early = scene(m), signed_zero = scene(m);
  early->set_external_load(7, Vec3(1.0, 2.0, 3.0), Vec3(0.0, 0.0, 1e-3));
  early->set_external_load(7, Vec3::Zero(), Vec3::Zero());
  for (World* w : {late.get(), early.get(), signed_zero.get()}) {
    w->step(500);
    // A -0 component is stored (the world then holds its loads), +0 is not.
    w->set_external_load(3, Vec3(w == signed_zero.get() ? -0.0 : 0.0, 0.0, 0.0), Vec3::Zero());
    w->step(300);
    w->set_external_load(5, Vec3(0.0, 0.0, 0.05), Vec3(0.0, 1e-4, 0.0));
    w->step(500);
  }
  expect_same_bodies(*late, *early);
  expect_same_bodies(*signed_zero, *early);
  // The load acted: body 5 is not where it is without it.
  auto none = scene(m);
  none->step(1300);
  EXPECT_NE(none->body_position()[5], late->body_position()[5]);
}

// A body added after the loads are stored gets a zero load, as one added before them.
TEST(LazyState, BodyAddedAfterTheLoadsAreStored) {
  SceneMaterials m;
  auto ball = Template::sphere(0.01, m.grain);
  const Vec3 x(0.06, 0.06, 0.11), v(0.1, -0.2, -0.5);
  auto after = scene(m), before = scene(m);
  after->set_external_load(0, Vec3(0.0, 0.1, 0.0), Vec3(1e-4, 0.0, 0.0));
  after->add_body(ball, x, quat_identity(), v);
  before->add_body(ball, x, quat_identity(), v);
  before->set_external_load(0, Vec3(0.0, 0.1, 0.0), Vec3(1e-4, 0.0, 0.0));
  after->step(1000);
  before->step(1000);
  expect_same_bodies(*after, *before);
}

// The angular velocities: those given to add_body until the first step (also through
// step(0)), then derived from L and q when asked for. A world asked after every call and one
// asked only at the end agree, and so do bodies added between steps.
TEST(LazyState, AngularVelocityAskedBeforeAndAfterSteps) {
  SceneMaterials m;
  auto asked = scene(m), quiet = scene(m);
  const std::vector<Vec3> given = asked->body_angular_velocity();
  ASSERT_EQ(static_cast<int>(given.size()), asked->n_bodies());
  asked->step(0);
  for (int i = 0; i < asked->n_bodies(); ++i) EXPECT_EQ(asked->body_angular_velocity()[i], given[i]) << "body " << i;
  for (int k = 0; k < 10; ++k) {
    asked->step(100);
    EXPECT_EQ(static_cast<int>(asked->body_angular_velocity().size()), asked->n_bodies());
    EXPECT_GT(asked->kinetic_energy(), 0.0);
  }
  quiet->step(1000);
  expect_same_bodies(*asked, *quiet);
  for (int i = 0; i < asked->n_bodies(); ++i)
    EXPECT_EQ(asked->body_angular_velocity()[i], quiet->body_angular_velocity()[i]) << "body " << i;
  EXPECT_EQ(asked->kinetic_energy(), quiet->kinetic_energy());

  // A clump added after steps: its given angular velocity until the next step, the others'
  // derived ones as in the world that asked all along.
  const TemplatePtr clump = scene_templates(m.grain, 0.01)[3];
  const Vec3 w_new(3.0, -1.0, 2.0);
  for (World* w : {asked.get(), quiet.get()})
    w->add_body(clump, Vec3(0.06, 0.06, 0.105), quat_identity(), Vec3::Zero(), w_new);
  const int last = asked->n_bodies() - 1;
  EXPECT_EQ(asked->body_angular_velocity()[last], w_new);
  EXPECT_EQ(quiet->body_angular_velocity()[last], w_new);
  asked->step(200);
  (void)asked->body_angular_velocity();
  quiet->step(200);
  expect_same_bodies(*asked, *quiet);
  for (int i = 0; i < asked->n_bodies(); ++i)
    EXPECT_EQ(asked->body_angular_velocity()[i], quiet->body_angular_velocity()[i]) << "body " << i;
}

// Spheres only, so no orientation at the last rebuild is held, until a spinning dumbbell is
// added after some steps; the twin world holds them from the start (a dumbbell at rest far
// away, body 0, which touches nothing). The dumbbell's rotation alone triggers rebuilds: the
// same rebuild count and trajectories (the twin's bodies shifted by one).
TEST(LazyState, FirstClumpAddedLateGetsItsRebuildOrientation) {
  SceneMaterials m;
  const double r = 5e-4;
  auto ball = Template::sphere(r, m.grain);
  const std::vector<Vec3> centers = {Vec3(-1.6 * r, 0, 0), Vec3(1.6 * r, 0, 0)};
  const std::vector<double> radii = {r, r};
  auto dumbbell = Template::from_spheres(centers, radii, m.grain,
                                         naive_sphere_sum_mass_properties(centers, radii, m.grain.density));
  auto make = [&](bool twin) {
    auto w = std::make_unique<World>(Vec3::Zero());
    w->add_box(Vec3::Zero(), Vec3::Constant(0.02), m.wall);
    w->set_interaction(m.grain, m.grain, Interaction::from_restitution(0.6, 0.5));
    w->set_interaction(m.grain, m.wall, Interaction::from_restitution(0.5, 0.4));
    if (twin) w->add_body(dumbbell, Vec3::Constant(0.017));
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-0.1, 0.1);
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i)
          w->add_body(ball, Vec3(2e-3 + 3e-3 * i, 2e-3 + 3e-3 * j, 2e-3 + 3e-3 * k), quat_identity(),
                      Vec3(u(rng), u(rng), u(rng)));
    w->set_dt(5e-6);
    w->skin = 0.2 * r;
    return w;
  };
  auto late = make(false), twin = make(true);
  Vec3 l0 = Vec3::Zero();
  for (World* w : {late.get(), twin.get()}) {
    w->step(1000);
    // Above the last sphere, spinning at 300 rad/s about y: a member sweeps into the sphere.
    const Vec3 x = w->body_position()[w->n_bodies() - 1] + Vec3(0.0, 0.0, 3.0 * r);
    w->add_body(dumbbell, x, quat_identity(), Vec3::Zero(), Vec3(0.0, 300.0, 0.0));
    l0 = w->body_angular_momentum().back();
    w->step(3000);
  }
  EXPECT_EQ(late->neighbor_rebuilds(), twin->neighbor_rebuilds());
  EXPECT_GT(late->neighbor_rebuilds(), 20);
  // The dumbbell hit something (without a contact torque its angular momentum stays as given).
  EXPECT_NE(late->body_angular_momentum().back(), l0);
  expect_same_bodies(*late, *twin, 1);
}
