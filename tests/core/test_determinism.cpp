// Determinism: identical inputs give bit-identical results, however the run is split.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <random>

#include "clumpdem/union_mass.hpp"
#include "clumpdem/world.hpp"
#include "scenes.hpp"
#include "test_util.hpp"

using namespace clumpdem;
using namespace clumpdem_test;

namespace {

// FNV-1a over the bytes of every state double, for a compact fingerprint in the log.
// World::state_hash(): the bits of the bodies' state and of the contact history.
std::uint64_t state_hash(const World& w) { return w.state_hash(); }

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

// nx x nx x nz bodies of `tmpl` on a lattice of spacing `a` in a box, velocities U(-v, v),
// angular velocities U(-100 v, 100 v); every `other_every`-th body (when > 0) is `other`
// instead, every `small_every`-th (when > 0) is `small`, and every `still_every`-th (when > 0)
// starts without rotation. `shuffled`: the sites are taken in a random order (so that body
// numbers say nothing of position, and many pairs join bodies far apart in number).
std::unique_ptr<World> lattice(const SceneMaterials& m, const TemplatePtr& tmpl, int nx, int nz, double a, double v,
                               int threads, bool pair_damping, const TemplatePtr& other = nullptr, int other_every = 0,
                               int still_every = 0, const TemplatePtr& small = nullptr, int small_every = 0,
                               bool shuffled = false) {
  auto w = std::make_unique<World>(Vec3(0, 0, -9.81));
  w->add_box(Vec3::Zero(), Vec3(nx * a, nx * a, 0.2), m.wall);
  w->set_interaction(m.grain, m.grain, Interaction::from_restitution(0.5, 0.5));
  w->set_interaction(m.grain, m.wall, Interaction::from_restitution(0.5, 0.5));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-v, v);
  std::vector<int> sites(nx * nx * nz);
  for (int s = 0; s < static_cast<int>(sites.size()); ++s) sites[s] = s;
  if (shuffled) {
    std::mt19937_64 order(11);
    for (int s = static_cast<int>(sites.size()) - 1; s > 0; --s)
      std::swap(sites[s], sites[static_cast<int>(order() % static_cast<std::uint64_t>(s + 1))]);
  }
  for (int n = 0; n < static_cast<int>(sites.size()); ++n) {
    const int i = sites[n] % nx, j = sites[n] / nx % nx, k = sites[n] / (nx * nx);
    const Vec3 vel(u(rng), u(rng), u(rng)), omega = Vec3(u(rng), u(rng), u(rng)) * 100.0;
    const bool is_other = other_every > 0 && n % other_every == other_every - 1;
    const bool is_small = small_every > 0 && n % small_every == 1;
    w->add_body(is_other   ? other
                : is_small ? small
                           : tmpl,
                Vec3((i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a), quat_identity(), vel,
                still_every > 0 && n % still_every == 0 ? Vec3::Zero() : omega);
  }
  w->set_dt(5e-6);
  w->threads = threads;
  w->body_pair_damping = pair_damping;
  return w;
}

// Two overlapping spheres of 0.6 mm, centres 0.8 mm apart (mass summed over the members).
TemplatePtr two_sphere_clump(const SceneMaterials& m) {
  const std::vector<Vec3> centers{Vec3(-0.4e-3, 0, 0), Vec3(0.4e-3, 0, 0)};
  const std::vector<double> radii{0.6e-3, 0.6e-3};
  return Template::from_spheres(centers, radii, m.grain,
                                naive_sphere_sum_mass_properties(centers, radii, m.grain.density));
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

// The number of threads changes nothing (World::threads; OpenMP). Loops below 1024 items run
// serially whatever `threads` says, so the scenes are large enough for every loop to be split:
// a settling lattice of 2048 spheres and one of 1152 clumps (8 spheres each) with friction,
// with 1, 2 and 3 threads, and with body-pair damping on.
TEST(Determinism, ThreadCountDoesNotChangeTrajectories) {
  if (!World::has_openmp()) GTEST_SKIP() << "built without OpenMP";
  SceneMaterials m;
  // Spheres of 1 mm, spacing 2.2 mm: after 0.02 s the lower layers have landed.
  auto ball = Template::sphere(1e-3, m.grain);
  auto one = lattice(m, ball, 16, 8, 2.2e-3, 0.01, 1, false);
  auto two = lattice(m, ball, 16, 8, 2.2e-3, 0.01, 2, false);
  one->step(4000);
  two->step(4000);
  EXPECT_GT(one->contacts().size(), 300u);
  note("threads_sphere_contacts", static_cast<double>(one->contacts().size()));
  expect_identical(*one, *two);
  // Clumps of 2 x 2 x 2 spheres (r = 1 mm, centres +-0.6 mm), 0.1 mm apart, colliding at
  // up to 0.1 m/s; 3 threads and body-pair damping as well.
  std::vector<Vec3> centers;
  for (int c = 0; c < 8; ++c)
    centers.push_back(Vec3(c & 1 ? 0.6e-3 : -0.6e-3, c & 2 ? 0.6e-3 : -0.6e-3, c & 4 ? 0.6e-3 : -0.6e-3));
  auto clump =
      Template::from_spheres(centers, std::vector<double>(8, 1e-3), m.grain,
                             naive_sphere_sum_mass_properties(centers, std::vector<double>(8, 1e-3), m.grain.density));
  for (bool pair_damping : {false, true}) {
    std::vector<std::unique_ptr<World>> worlds;
    for (int threads : {1, 2, 3}) {
      worlds.push_back(lattice(m, clump, 12, 8, 3.3e-3, 0.05, threads, pair_damping));
      worlds.back()->step(1000);
    }
    EXPECT_GT(worlds[0]->contacts().size(), 300u);
    note(pair_damping ? "threads_clump_contacts_pair_damping" : "threads_clump_contacts",
         static_cast<double>(worlds[0]->contacts().size()));
    expect_identical(*worlds[0], *worlds[1]);
    expect_identical(*worlds[0], *worlds[2]);
  }
}

// Bodies numbered in random order: most pairs then join bodies of different threads' ranges
// (cross pairs, evaluated before the rest and added by both ranges), in kernel blocks and on
// the scalar path (a few two-sphere clumps mixed in); 1, 2 and 3 threads agree bit for bit.
TEST(Determinism, ThreadCountWithBodiesInRandomOrder) {
  if (!World::has_openmp()) GTEST_SKIP() << "built without OpenMP";
  SceneMaterials m;
  auto ball = Template::sphere(1e-3, m.grain);
  auto dimer = two_sphere_clump(m);
  std::vector<std::unique_ptr<World>> worlds;
  for (int threads : {1, 2, 3}) {
    worlds.push_back(lattice(m, ball, 16, 8, 2.2e-3, 0.01, threads, false, dimer, 29, 0, nullptr, 0, true));
    worlds.back()->step(4000);
  }
  EXPECT_GT(worlds[0]->contacts().size(), 300u);
  note("threads_shuffled_contacts", static_cast<double>(worlds[0]->contacts().size()));
  expect_identical(*worlds[0], *worlds[1]);
  expect_identical(*worlds[0], *worlds[2]);
}

// The vector kernels (World::vector_kernels, AVX-512 or AVX2: the body pass of plain
// spheres and the contact law of sphere pairs between them) give the scalar path's
// trajectory bit for bit: a settling lattice of 1 mm and 0.7 mm spheres, some of them
// starting without rotation, with a few two-sphere clumps among them (so that some blocks of
// eight take the scalar path) and a body count that leaves a partial block; one thread
// (forces added by the contact loop) and two (forces summed per body). CTest runs it again
// with CLUMPDEM_VECTOR_KERNELS=avx2.
TEST(VectorKernels, MatchScalarBitForBit) {
  if (!World::has_vector_kernels()) GTEST_SKIP() << "no AVX2 or AVX-512 on this processor";
  std::printf("  [measured] vector kernels: %s\n", World::vector_kernel_isa().c_str());
  SceneMaterials m;
  auto ball = Template::sphere(1e-3, m.grain);
  auto dimer = two_sphere_clump(m);
  auto small = Template::sphere(0.7e-3, m.grain);
  for (int threads : {1, 2}) {
    if (threads > 1 && !World::has_openmp()) continue;
    auto scalar = lattice(m, ball, 13, 9, 2.2e-3, 0.01, threads, false, dimer, 37, 5, small, 3);
    auto vector = lattice(m, ball, 13, 9, 2.2e-3, 0.01, threads, false, dimer, 37, 5, small, 3);
    ASSERT_EQ(scalar->n_bodies() % 8, 1);
    scalar->vector_kernels = false;
    for (int k = 0; k < 4; ++k) {
      scalar->step(1000);
      vector->step(1000);
    }
    EXPECT_GT(vector->contacts().size(), 200u);
    expect_identical(*scalar, *vector);
  }
}

// Laws with rolling and twisting resistance and cohesion go through the vector kernels too (the
// same source, contact/law.hpp, for four or eight lanes): the scene of MatchScalarBitForBit with
// epsd + marshall + sjkr between grains and cdt + dmt on the walls, and again with hooke +
// linear + epsd with a dashpot between grains; kernels on and off agree bit for bit, with 1
// and 2 threads, and the sub-models act (couples and cohesive forces reported).
TEST(VectorKernels, ExtendedLawsMatchScalar) {
  if (!World::has_vector_kernels()) GTEST_SKIP() << "no AVX2 or AVX-512 on this processor";
  SceneMaterials m;
  auto ball = Template::sphere(1e-3, m.grain);
  auto dimer = two_sphere_clump(m);
  auto small = Template::sphere(0.7e-3, m.grain);
  Interaction grains = Interaction::from_restitution(0.5, 0.5);
  grains.set_model("rolling", "epsd").set("rolling_friction", 0.2);
  grains.set_model("twisting", "marshall").set_model("cohesion", "sjkr").set("cohesion_energy_density", 2e4);
  Interaction walls = Interaction::from_restitution(0.5, 0.5);
  walls.set_model("rolling", "cdt")
      .set("rolling_friction", 0.1)
      .set_model("cohesion", "dmt")
      .set("surface_energy", 0.02);
  Interaction linear = Interaction::from_restitution(0.4, 0.3);
  linear.set_model("normal", "hooke").set("normal_stiffness", 2e3).set_model("tangential", "linear");
  linear.set_model("rolling", "epsd").set("rolling_friction", 0.1).set("rolling_damping", 0.3);
  for (const Interaction& between : {grains, linear})
    for (int threads : {1, 2}) {
      if (threads > 1 && !World::has_openmp()) continue;
      auto scalar = lattice(m, ball, 13, 9, 2.2e-3, 0.01, threads, false, dimer, 37, 5, small, 3);
      auto vector = lattice(m, ball, 13, 9, 2.2e-3, 0.01, threads, false, dimer, 37, 5, small, 3);
      for (World* w : {scalar.get(), vector.get()}) {
        w->set_interaction(m.grain, m.grain, between);
        w->set_interaction(m.grain, m.wall, walls);
      }
      scalar->vector_kernels = false;
      for (int k = 0; k < 4; ++k) {
        scalar->step(1000);
        vector->step(1000);
      }
      const auto contacts = vector->contacts();
      std::size_t rolling = 0, cohesive = 0;
      for (const ContactRecord& c : contacts) {
        rolling += c.rolling_torque.squaredNorm() > 0.0;
        cohesive += c.cohesion_force < 0.0;
      }
      EXPECT_GT(contacts.size(), 200u);
      EXPECT_GT(rolling, 100u);
      EXPECT_GT(cohesive, 100u);
      expect_identical(*scalar, *vector);
    }
}

// A material first met in a set_interaction() call between steps changes the layout of the
// material-pair table that the kernels' pair blocks index; the kernels must then use the new
// layout. Layers of spheres of two materials settle; a third material is introduced mid-run (and a
// changed interaction of the second with the first); the vector and scalar paths stay equal.
TEST(VectorKernels, NewMaterialBetweenSteps) {
  if (!World::has_vector_kernels()) GTEST_SKIP() << "no AVX2 or AVX-512 on this processor";
  SceneMaterials m;
  const Material soft = Material::make(4e6, 0.25, 2500.0, "soft");
  const Material extra = Material::make(2e7, 0.3, 3000.0, "extra");
  auto make = [&](bool vector) {
    auto w = std::make_unique<World>(Vec3(0, 0, -9.81));
    w->set_interaction(m.grain, m.grain, Interaction::from_restitution(0.5, 0.5));
    w->set_interaction(m.grain, m.wall, Interaction::from_restitution(0.5, 0.5));
    w->set_interaction(soft, soft, Interaction::from_restitution(0.6, 0.3));
    w->set_interaction(soft, m.grain, Interaction::from_restitution(0.7, 0.4));
    w->set_interaction(soft, m.wall, Interaction::from_restitution(0.6, 0.3));
    const double a = 2.2e-3;
    w->add_box(Vec3::Zero(), Vec3(12 * a, 12 * a, 0.2), m.wall);
    auto hard_ball = Template::sphere(1e-3, m.grain), soft_ball = Template::sphere(1e-3, soft);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-0.01, 0.01);
    for (int k = 0; k < 6; ++k)
      for (int j = 0; j < 12; ++j)
        for (int i = 0; i < 12; ++i)
          w->add_body(k % 2 ? soft_ball : hard_ball, Vec3((i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a), quat_identity(),
                      Vec3(u(rng), u(rng), u(rng)));
    w->set_dt(5e-6);
    w->vector_kernels = vector;
    return w;
  };
  auto scalar = make(false), vector = make(true);
  for (World* w : {scalar.get(), vector.get()}) {
    w->step(2000);
    w->set_interaction(extra, m.grain, Interaction::from_restitution(0.5, 0.5));
    w->set_interaction(soft, m.grain, Interaction::from_restitution(0.3, 0.8));
    w->step(2000);
  }
  EXPECT_GT(vector->contacts().size(), 200u);
  expect_identical(*scalar, *vector);
}

// A one-sphere template with the sphere at its centre of mass but an inertia that is not
// isotropic (given by the user) is not a plain sphere for the body kernel: it turns by the
// general leapfrog. Every fifth body of a settling lattice is one; vector and scalar agree.
TEST(VectorKernels, OneSphereAnisotropicBodies) {
  if (!World::has_vector_kernels()) GTEST_SKIP() << "no AVX2 or AVX-512 on this processor";
  SceneMaterials m;
  auto ball = Template::sphere(1e-3, m.grain);
  MassProperties mp = MassProperties::solid_sphere(1e-3, m.grain.density);
  mp.inertia = mp.inertia * Vec3(0.6, 1.0, 1.5).asDiagonal();
  auto odd = Template::from_spheres({Vec3::Zero()}, {1e-3}, m.grain, mp);
  auto scalar = lattice(m, ball, 12, 4, 2.2e-3, 0.01, 1, false, nullptr, 0, 0, odd, 5);
  auto vector = lattice(m, ball, 12, 4, 2.2e-3, 0.01, 1, false, nullptr, 0, 0, odd, 5);
  scalar->vector_kernels = false;
  scalar->step(3000);
  vector->step(3000);
  EXPECT_GT(vector->contacts().size(), 200u);
  expect_identical(*scalar, *vector);
}
