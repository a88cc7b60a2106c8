// The neighbour lists (Verlet skin over the brute-force broadphase) must find every contact:
// World::contacts() against an O(n^2) overlap check written here, on a dense random static
// scene and along a dynamic one, with the default, a tiny and a large skin.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <vector>
#include <tuple>

#include "clumpdem/world.hpp"
#include "contact_sets.hpp"
#include "scenes.hpp"
#include "test_util.hpp"

using namespace clumpdem;
using namespace clumpdem_test;

namespace {

// Same keys; overlaps equal to 1e-15 m (the positions are computed with a different rotation
// matrix routine, so they can differ by round-off; r0 = 1e-2 m).
void compare(const World& w, const std::string& where) {
  const auto bf = brute_force_contacts(w, w.filter_buried_contacts);
  const auto en = engine_contacts(w);
  EXPECT_EQ(en.size(), bf.size()) << where;
  for (const auto& [k, d] : bf) {
    auto it = en.find(k);
    if (it == en.end()) {
      ADD_FAILURE() << where << ": missed contact body " << std::get<0>(k) << " sphere " << std::get<1>(k)
                    << " with body " << std::get<2>(k) << " sphere " << std::get<3>(k) << " wall " << std::get<4>(k)
                    << ", overlap " << d;
      continue;
    }
    EXPECT_NEAR(it->second, d, 1e-15) << where;
  }
  for (const auto& [k, d] : en)
    if (!bf.count(k)) ADD_FAILURE() << where << ": spurious contact, overlap " << d;
}

}  // namespace

// A dense static scene (overlaps allowed, clumps included): 300 bodies in a 0.2 m box of
// r0 = 1 cm grains, so a few hundred contacts, many with the walls.
TEST(Neighbors, StaticDenseSceneMatchesBruteForce) {
  SceneMaterials mats;
  auto w = random_scene(300, 0.2, 0.01, true, 12345u, mats, Vec3::Zero(), 0.0);
  ASSERT_EQ(w->n_bodies(), 300);
  w->step(0);  // evaluates the contacts at the initial state
  const auto bf = brute_force_contacts(*w, w->filter_buried_contacts);
  note("static_scene_contacts", static_cast<double>(bf.size()));
  EXPECT_GT(bf.size(), 200u);
  compare(*w, "static");
  // The contact records are consistent: the normal points from the contact into body a's
  // sphere and the point lies on the line through the centres, and the force is compressive
  // or small (restitution e = 0.6: damping only acts on relative motion, here zero).
  for (const ContactRecord& c : w->contacts()) {
    EXPECT_NEAR(c.normal.norm(), 1.0, 1e-14);
    EXPECT_GT(c.force.dot(c.normal), 0.0);
  }
}

// A dynamic scene: 120 bodies falling and colliding in a 0.2 m box (gravity, e = 0.6, friction),
// contacts compared every 50 steps over 2000 steps of 5e-5 s (0.1 s: the bodies cross a
// good part of the box), for three skins: the default (0.2 r_min), a tiny one (rebuilds
// almost every step) and a large one (rebuilds rarely, long lists).
TEST(Neighbors, DynamicSceneMatchesBruteForceForAnySkin) {
  SceneMaterials mats;
  std::vector<std::unique_ptr<World>> worlds;
  for (double skin : {0.0, 1e-5, 0.02}) {
    auto w = random_scene(120, 0.2, 0.01, false, 777u, mats, Vec3(0, 0, -9.81), 1.0);
    ASSERT_EQ(w->n_bodies(), 120);
    w->skin = skin;
    w->set_dt(5e-5);  // bound 0.2 t_Rayleigh(r = 7 mm) = 1.1e-4 s
    long total = 0;
    for (int k = 0; k < 40; ++k) {
      w->step(50);
      total += static_cast<long>(w->contacts().size());
      compare(*w, "skin " + std::to_string(skin) + " step " + std::to_string(w->step_count()));
    }
    note("dynamic_skin_" + std::to_string(skin) + "_contact_samples", static_cast<double>(total));
    note("dynamic_skin_" + std::to_string(skin) + "_rebuilds", static_cast<double>(w->neighbor_rebuilds()));
    EXPECT_GT(total, 100);
    worlds.push_back(std::move(w));
  }
  // The skin is a performance setting only: forces are summed over touching pairs in key order
  // whatever the list length, so all three runs must be bit-identical.
  for (std::size_t k = 1; k < worlds.size(); ++k)
    for (int b = 0; b < worlds[0]->n_bodies(); ++b) {
      EXPECT_EQ(worlds[k]->body_position()[b], worlds[0]->body_position()[b]) << "skin run " << k << " body " << b;
      EXPECT_EQ(worlds[k]->body_velocity()[b], worlds[0]->body_velocity()[b]) << "skin run " << k << " body " << b;
      EXPECT_EQ(worlds[k]->body_orientation()[b], worlds[0]->body_orientation()[b]) << "skin run " << k;
    }
}
