// Determinism: identical inputs give bit-identical results, however the run is split.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>

#include "clumpdem/world.hpp"
#include "scenes.hpp"
#include "test_util.hpp"

using namespace clumpdem;
using namespace clumpdem_test;

namespace {

// FNV-1a over the bytes of every state double, for a compact fingerprint in the log.
std::uint64_t state_hash(const World& w) {
  std::uint64_t h = 1469598103934665603ull;
  auto add = [&](const double* p, std::size_t n) {
    const unsigned char* b = reinterpret_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n * sizeof(double); ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  for (int i = 0; i < w.n_bodies(); ++i) {
    add(w.body_position()[i].data(), 3);
    add(w.body_orientation()[i].data(), 4);
    add(w.body_velocity()[i].data(), 3);
    add(w.body_angular_momentum()[i].data(), 3);
  }
  return h;
}

void expect_identical(const World& a, const World& b) {
  ASSERT_EQ(a.n_bodies(), b.n_bodies());
  for (int i = 0; i < a.n_bodies(); ++i) {
    EXPECT_EQ(a.body_position()[i], b.body_position()[i]) << "body " << i;
    EXPECT_EQ(a.body_orientation()[i], b.body_orientation()[i]) << "body " << i;
    EXPECT_EQ(a.body_velocity()[i], b.body_velocity()[i]) << "body " << i;
    EXPECT_EQ(a.body_angular_velocity()[i], b.body_angular_velocity()[i]) << "body " << i;
    EXPECT_EQ(a.body_angular_momentum()[i], b.body_angular_momentum()[i]) << "body " << i;
  }
  EXPECT_EQ(state_hash(a), state_hash(b));
}

std::unique_ptr<World> scene(const SceneMaterials& m) {
  auto w = random_scene(50, 0.12, 0.01, false, 4242u, m, Vec3(0, 0, -9.81), 1.0);
  w->set_dt(1e-5);
  return w;
}

}  // namespace

// ~50 bodies (spheres of three sizes and clumps) in a box with friction, 2000 steps.
TEST(Determinism, IdenticalWorldsAreBitIdentical) {
  SceneMaterials m;
  auto a = scene(m), b = scene(m);
  EXPECT_EQ(a->n_bodies(), 50);
  long contacts = 0;
  for (int k = 0; k < 20; ++k) {
    a->step(100);
    b->step(100);
    contacts += static_cast<long>(a->contacts().size());
  }
  expect_identical(*a, *b);
  // Something happened: contacts were active along the way and the lists were rebuilt.
  note("determinism_contact_samples", static_cast<double>(contacts));
  EXPECT_GT(contacts, 20);
  EXPECT_GT(a->neighbor_rebuilds(), 1);
  std::printf("  [measured] state hash after 2000 steps: %016llx\n", static_cast<unsigned long long>(state_hash(*a)));
}

// Splitting the run (step(2000) vs 4 x step(500) vs run(duration)) changes nothing: the forces
// carried between calls are those the next half kick needs.
TEST(Determinism, SplitRunsAreBitIdentical) {
  SceneMaterials m;
  auto a = scene(m), b = scene(m), c = scene(m);
  a->step(2000);
  for (int i = 0; i < 4; ++i) b->step(500);
  c->run(2000 * 1e-5);
  expect_identical(*a, *b);
  expect_identical(*a, *c);
  EXPECT_EQ(c->step_count(), 2000);
}
