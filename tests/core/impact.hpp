// A head-on (or oblique) impact driver shared by the Hertz, restitution and friction tests:
// builds a sphere-sphere or sphere-wall world with zero gravity, runs it until the bodies have
// separated, and measures the contact from the engine's public state only (positions,
// velocities, World::contacts()). The expected values are computed by the tests themselves.
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "clumpdem/contact_law.hpp"
#include "clumpdem/world.hpp"

namespace clumpdem_test {

using clumpdem::Interaction;
using clumpdem::Material;
using clumpdem::Template;
using clumpdem::Vec3;
using clumpdem::World;

struct ImpactSetup {
  // Sphere a (always present) and sphere b (absent when `wall` is true).
  double radius_a = 0.01, radius_b = 0.01;
  Material material_a, material_b;  // material_b is the wall's when `wall`
  bool wall = false;
  Interaction interaction;
  double speed = 1.0;          // relative normal approach speed, m/s
  double tangent_speed = 0.0;  // tangential speed of a (along +x) for oblique wall impacts, m/s
  double dt = 0.0;             // time step, s
  double initial_gap = 0.0;    // gap at t = 0, m (default: 2 dt v, so contact starts within 2 steps)
};

struct ImpactResult {
  long contact_steps = 0;             // number of steps (states) with an active contact in World::contacts()
  double duration = 0.0;              // contact duration from linear interpolation of the gap, s
  double max_overlap = 0.0;           // largest overlap over all states, m
  double peak_force = 0.0;            // largest compressive normal force over all states, N
  double min_force = 0.0;             // most negative (attractive) normal force, N
  double max_tangential_ratio = 0.0;  // largest |F_t| / |F_n| over the contact states
  // Sums over the contact states of F_n dt, |F_n| dt and |F_t| dt (force on a). With velocity
  // Verlet the impulse of a contact that starts and ends between steps is exactly sum F_k dt.
  double sum_fn_dt = 0.0, sum_abs_fn_dt = 0.0, sum_ft_dt = 0.0;
  Vec3 rel_velocity_before, rel_velocity_after;  // velocity of a relative to b (or the wall), m/s
  Vec3 spin_after = Vec3::Zero();                // angular velocity of a after contact, rad/s
  double mass_a = 0.0, mass_b = 0.0;
  double normal_before = 0.0, normal_after = 0.0;  // relative velocity along the line of centres
};

// Sphere a moves toward sphere b (along +x) or toward the wall z = 0 (along -z). The bodies
// are placed in their centre-of-mass frame for a pair.
inline ImpactResult run_impact(const ImpactSetup& s) {
  World world(Vec3::Zero());
  auto ta = Template::sphere(s.radius_a, s.material_a);
  const double gap0 = s.initial_gap > 0.0 ? s.initial_gap : 2.0 * s.dt * s.speed;
  ImpactResult res;
  res.mass_a = ta->mass();
  Vec3 n;  // unit normal from a toward b (or toward the wall)
  if (s.wall) {
    n = Vec3(0, 0, -1);
    world.add_plane(Vec3::Zero(), Vec3::UnitZ(), s.material_b);
    world.add_body(ta, Vec3(0, 0, s.radius_a + gap0), clumpdem::quat_identity(), Vec3(s.tangent_speed, 0, -s.speed));
    world.set_interaction(s.material_a, s.material_b, s.interaction);
  } else {
    auto tb = Template::sphere(s.radius_b, s.material_b);
    res.mass_b = tb->mass();
    n = Vec3::UnitX();
    const double ma = ta->mass(), mb = tb->mass();
    world.add_body(ta, Vec3(-s.radius_a - 0.5 * gap0, 0, 0), clumpdem::quat_identity(),
                   Vec3(s.speed * mb / (ma + mb), 0, 0));
    world.add_body(tb, Vec3(s.radius_b + 0.5 * gap0, 0, 0), clumpdem::quat_identity(),
                   Vec3(-s.speed * ma / (ma + mb), 0, 0));
    world.set_interaction(s.material_a, s.material_b, s.interaction);
  }
  world.set_dt(s.dt);

  auto gap = [&]() {
    if (s.wall) return world.body_position()[0].z() - s.radius_a;
    return (world.body_position()[1] - world.body_position()[0]).norm() - s.radius_a - s.radius_b;
  };
  auto rel_velocity = [&]() {
    return s.wall ? Vec3(world.body_velocity()[0]) : Vec3(world.body_velocity()[0] - world.body_velocity()[1]);
  };
  res.rel_velocity_before = rel_velocity();
  res.normal_before = res.rel_velocity_before.dot(n);

  double g_prev = gap();
  double t_start = -1.0, t_end = -1.0;
  bool started = false;
  const long max_steps = 1000000;
  long k = 0;
  for (; k < max_steps; ++k) {
    world.step();
    const double g = gap();
    const auto contacts = world.contacts();
    if (!contacts.empty()) {
      ++res.contact_steps;
      for (const auto& c : contacts) {
        const double fn = c.force.dot(c.normal);
        res.peak_force = std::max(res.peak_force, fn);
        res.min_force = std::min(res.min_force, fn);
        const double ft = (c.force - fn * c.normal).norm();
        if (fn != 0.0) res.max_tangential_ratio = std::max(res.max_tangential_ratio, ft / std::abs(fn));
        res.sum_fn_dt += fn * s.dt;
        res.sum_abs_fn_dt += std::abs(fn) * s.dt;
        res.sum_ft_dt += ft * s.dt;
      }
    }
    res.max_overlap = std::max(res.max_overlap, -g);
    const double t = world.time();
    if (!started && g < 0.0) {
      started = true;
      t_start = t - world.dt() * (-g) / (g_prev - g);
    }
    if (started && g >= 0.0) {
      t_end = t - world.dt() * g / (g - g_prev);
      break;
    }
    g_prev = g;
  }
  if (k == max_steps) throw std::runtime_error("impact did not end");
  res.duration = t_end - t_start;
  res.rel_velocity_after = rel_velocity();
  res.normal_after = res.rel_velocity_after.dot(n);
  res.spin_after = world.body_angular_velocity()[0];
  return res;
}

}  // namespace clumpdem_test
