// Random scenes shared by the neighbour-list and determinism tests.
#pragma once

#include <memory>
#include <random>
#include <vector>

#include "clumpdem/world.hpp"

namespace clumpdem_test {

using namespace clumpdem;

struct SceneMaterials {
  Material grain = Material::make(1e7, 0.3, 2000.0, "grain");
  Material wall = Material::rigid("wall");
};

// Templates: spheres of three radii and a three-sphere clump (overlapping members) with
// user-given mass properties.
inline std::vector<TemplatePtr> scene_templates(const Material& m, double r0) {
  std::vector<TemplatePtr> t = {Template::sphere(r0, m), Template::sphere(0.7 * r0, m), Template::sphere(1.3 * r0, m)};
  MassProperties mp;
  mp.mass = 3.0 * m.density * 4.0 / 3.0 * M_PI * std::pow(0.8 * r0, 3);
  mp.inertia = Vec3(0.4, 0.9, 1.0).asDiagonal() * (mp.mass * r0 * r0);
  t.push_back(Template::from_spheres({Vec3(-r0, 0, 0), Vec3(0, 0, 0), Vec3(r0, 0.2 * r0, 0)},
                                     {0.8 * r0, 0.8 * r0, 0.7 * r0}, m, mp));
  return t;
}

// n bodies at random positions (centres inside the box [0, size]^3; overlaps allowed when
// `allow_overlap`, otherwise bounding spheres kept 0.1 r0 apart), random velocities and spins.
inline std::unique_ptr<World> random_scene(int n, double size, double r0, bool allow_overlap, unsigned seed,
                                           const SceneMaterials& mats, const Vec3& gravity, double speed) {
  auto w = std::make_unique<World>(gravity);
  w->allow_initial_overlap = true;  // members may start overlapping the walls (and each other)
  w->add_box(Vec3::Zero(), Vec3::Constant(size), mats.wall);
  w->set_interaction(mats.grain, mats.grain, Interaction::from_restitution(0.6, 0.5));
  w->set_interaction(mats.grain, mats.wall, Interaction::from_restitution(0.5, 0.4));
  const auto templates = scene_templates(mats.grain, r0);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> placed;
  std::vector<double> placed_radius;
  int attempts = 0;
  while (w->n_bodies() < n && attempts++ < 100000) {
    const auto& t = templates[rng() % templates.size()];
    const double margin = t->bounding_radius() * 0.5;
    Vec3 x(margin + (size - 2 * margin) * u(rng), margin + (size - 2 * margin) * u(rng),
           margin + (size - 2 * margin) * u(rng));
    if (!allow_overlap) {
      bool ok = true;
      for (std::size_t i = 0; i < placed.size(); ++i)
        ok = ok && (placed[i] - x).norm() > placed_radius[i] + t->bounding_radius() + 0.1 * r0;
      if (!ok) continue;
    }
    Quat q(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
    Vec3 v(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
    Vec3 om(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
    try {
      w->add_body(t, x, q, speed * v, (speed / r0) * om);
      placed.push_back(x);
      placed_radius.push_back(t->bounding_radius());
    } catch (const std::invalid_argument&) {
      // a member sphere centre outside the box: try elsewhere
    }
  }
  return w;
}

}  // namespace clumpdem_test
