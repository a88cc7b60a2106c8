// Conservation laws and exact cases of the integrator: constant loads are integrated exactly,
// and contacts between bodies (clumps included, with friction) conserve total linear and
// angular momentum to round-off, since every contact force acts with its reaction at one point.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "clumpdem/world.hpp"
#include "scenes.hpp"
#include "test_util.hpp"

using namespace clumpdem;
using namespace clumpdem_test;

// Velocity Verlet integrates a constant acceleration exactly: x = x0 + v0 t + a t^2 / 2 with
// a = g + F/m, v = v0 + a t. Tolerance 1e-12 relative to the displacement (round-off of 1000
// steps).
TEST(Integrator, ConstantForceIsExact) {
  const Material m = Material::make(1e7, 0.3, 1000, "ball");
  const auto t = Template::sphere(0.01, m);
  World w(Vec3(0, 0, -9.81));
  const Vec3 x0(0.1, 0.2, 0.3), v0(1.0, -0.5, 2.0), f(0.002, 0.001, 0.0);
  w.add_body(t, x0, quat_identity(), v0);
  w.set_external_load(0, f, Vec3::Zero());
  w.set_dt(1e-4);
  w.step(1000);
  const double time = 1000 * 1e-4;
  const double mass = 1000 * 4.0 / 3.0 * M_PI * 1e-6;
  const Vec3 a = Vec3(0, 0, -9.81) + f / mass;
  const Vec3 x = x0 + v0 * time + 0.5 * a * time * time;
  EXPECT_NEAR(w.time(), time, 1e-13);  // the sum of 1000 dt: round-off ~1e-15
  EXPECT_NEAR((w.body_position()[0] - x).norm() / (x - x0).norm(), 0.0, 1e-12);
  EXPECT_NEAR((w.body_velocity()[0] - (v0 + a * time)).norm() / (a * time).norm(), 0.0, 1e-12);
  // Energies: E_k = 1/2 m v^2 (no spin), E_p = -m g . x.
  const Vec3 v = w.body_velocity()[0];
  EXPECT_NEAR(w.kinetic_energy() / (0.5 * mass * v.squaredNorm()), 1.0, 1e-14);
  EXPECT_NEAR(w.potential_energy() / (mass * 9.81 * w.body_position()[0].z()), 1.0, 1e-14);
}

// A constant torque on a sphere changes L linearly and exactly: L = L0 + T t; w = L / I
// (isotropic inertia). Tolerance 1e-12 relative.
TEST(Integrator, ConstantTorqueIsExact) {
  const double r = 0.02, rho = 1500;
  const Material m = Material::make(1e7, 0.3, rho, "ball");
  World w(Vec3::Zero());
  const Vec3 w0(1.0, 2.0, -1.0), torque(1e-6, -3e-6, 2e-6);
  w.add_body(Template::sphere(r, m), Vec3::Zero(), quat_identity(), Vec3::Zero(), w0);
  w.set_external_load(0, Vec3::Zero(), torque);
  w.set_dt(1e-4);
  w.step(2000);
  const double mass = rho * 4.0 / 3.0 * M_PI * r * r * r, inertia = 0.4 * mass * r * r;
  const Vec3 l = inertia * w0 + torque * 0.2;
  EXPECT_NEAR((w.body_angular_momentum()[0] - l).norm() / l.norm(), 0.0, 1e-12);
  EXPECT_NEAR((w.body_angular_velocity()[0] - l / inertia).norm() / (l / inertia).norm(), 0.0, 1e-12);
  EXPECT_NEAR(w.kinetic_energy() / (0.5 * l.squaredNorm() / inertia), 1.0, 1e-12);
  EXPECT_EQ(w.body_position()[0], Vec3::Zero());
}

namespace {

struct Totals {
  Vec3 p = Vec3::Zero(), l = Vec3::Zero();
  double e = 0.0;
};

// Total momentum and angular momentum about the origin, from the public state.
Totals totals(const World& w) {
  Totals t;
  for (int b = 0; b < w.n_bodies(); ++b) {
    const double m = w.templates()[w.body_template()[b]]->mass();
    t.p += m * w.body_velocity()[b];
    t.l += w.body_position()[b].cross(m * w.body_velocity()[b]) + w.body_angular_momentum()[b];
  }
  t.e = w.kinetic_energy();
  return t;
}

// Bodies (spheres and three-sphere clumps) in free space, no walls and no gravity, with
// random velocities and spins, dense enough to collide many times.
std::unique_ptr<World> free_cloud(const Interaction& it, unsigned seed) {
  const Material m = Material::make(1e7, 0.3, 2000.0, "grain");
  auto w = std::make_unique<World>(Vec3::Zero());
  w->set_interaction(m, m, it);
  const auto templates = scene_templates(m, 0.01);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // A 4 x 4 x 4 lattice of spacing 0.045 m (bounding radii up to 0.017 m), jittered, all moving
  // toward the centre a little so that collisions are many.
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) {
        const Vec3 x = 0.045 * Vec3(i - 1.5, j - 1.5, k - 1.5) + 0.003 * Vec3(u(rng), u(rng), u(rng));
        const Vec3 v = -1.0 * x + 0.5 * Vec3(u(rng), u(rng), u(rng));
        w->add_body(templates[(i + 2 * j + 3 * k) % templates.size()], x, Quat(u(rng), u(rng), u(rng), u(rng)), v,
                    50.0 * Vec3(u(rng), u(rng), u(rng)));
      }
  w->set_dt(2e-5);
  return w;
}

}  // namespace

// Contact forces come in action-reaction pairs at one contact point, and torques use the same
// point for both bodies, so with velocity Verlet the totals P and L (about the origin) are
// conserved to round-off even with friction and damping. Tolerances 1e-12 relative to the
// scale sum |m v| (P) and sum |x| |m v| + |L_i| (L); observed 1.2e-16 and 1.9e-14. A lever
// arm taken from the wrong point, or a torque with the wrong sign on one side, breaks L far
// above that.
TEST(Conservation, CollisionsConserveMomentumAndAngularMomentum) {
  for (bool friction : {false, true}) {
    const Interaction it = Interaction::from_restitution(0.7, friction ? 0.5 : 0.0);
    auto w = free_cloud(it, 99u);
    const Totals t0 = totals(*w);
    double p_scale = 0.0, l_scale = 0.0;
    for (int b = 0; b < w->n_bodies(); ++b) {
      const double m = w->templates()[w->body_template()[b]]->mass();
      p_scale += m * w->body_velocity()[b].norm();
      l_scale += w->body_position()[b].norm() * m * w->body_velocity()[b].norm() + w->body_angular_momentum()[b].norm();
    }
    long contacts = 0;
    double max_dp = 0.0, max_dl = 0.0;
    for (int k = 0; k < 100; ++k) {
      w->step(50);
      contacts += static_cast<long>(w->contacts().size());
      const Totals t = totals(*w);
      max_dp = std::max(max_dp, (t.p - t0.p).norm() / p_scale);
      max_dl = std::max(max_dl, (t.l - t0.l).norm() / l_scale);
    }
    const Totals t1 = totals(*w);
    note(std::string("cloud_friction") + (friction ? "1" : "0") + "_contact_samples", static_cast<double>(contacts));
    note(std::string("cloud_friction") + (friction ? "1" : "0") + "_max_rel_dP", max_dp);
    note(std::string("cloud_friction") + (friction ? "1" : "0") + "_max_rel_dL", max_dl);
    note(std::string("cloud_friction") + (friction ? "1" : "0") + "_energy_ratio", t1.e / t0.e);
    EXPECT_GT(contacts, 20);  // observed 57 and 54 contacts over the 100 samples
    EXPECT_LT(max_dp, 1e-12);
    EXPECT_LT(max_dl, 1e-12);
    EXPECT_LT(t1.e, t0.e);  // e < 1: the collisions dissipated energy
  }
}

// Elastic and frictionless, the same cloud keeps its kinetic energy once the bodies are
// apart again, to the integration error of the Hertz impacts: observed max 1.3e-6 relative
// over 10,000 steps; tolerance 1e-4. (An active contact holds elastic energy, so the check is
// made only at sample times when no contact is active.)
TEST(Conservation, ElasticFrictionlessCloudKeepsEnergy) {
  auto w = free_cloud(Interaction::from_damping_ratio(0.0, 0.0), 7u);
  const double e0 = totals(*w).e;
  int checked = 0;
  long contacts = 0;
  double max_err = 0.0;
  for (int k = 0; k < 400; ++k) {
    w->step(25);
    const auto c = w->contacts();
    contacts += static_cast<long>(c.size());
    if (!c.empty()) continue;
    ++checked;
    max_err = std::max(max_err, std::abs(totals(*w).e / e0 - 1.0));
  }
  note("elastic_cloud_contact_samples", static_cast<double>(contacts));
  note("elastic_cloud_states_checked", checked);
  note("elastic_cloud_max_rel_energy_error", max_err);
  EXPECT_GT(contacts, 50);
  EXPECT_GT(checked, 10);
  EXPECT_LT(max_err, 1e-4);
}
