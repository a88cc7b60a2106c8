// Periodic boundaries (World::set_periodic; docs/method.md "Periodic boundaries"): a clump that
// straddles a face has the contacts and the run of the same scene repeated three times without
// periodicity; momentum is conserved in a fully periodic box; a cell repeated 2 x 2 runs as the
// cell does (a wider periodic box settles like the narrow one); bodies are wrapped and their
// crossings counted; threads and vector kernels give the same bits; bad input is refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <tuple>
#include <vector>

#include "clumpdem/world.hpp"
#include "scenes.hpp"

using namespace clumpdem;

namespace {

const Material kGrain = Material::make(1e7, 0.3, 2000.0, "grain");
const Material kFloor = Material::rigid("floor");

struct Placed {
  int tmpl;
  Vec3 x, v, w;
  Quat q;
};

// The straddling scene: x periodic over [0, L); a clump whose member sticks out of the x = 0 face
// touching (through the image) a sphere near x = L, another clump straddling x = L, and spheres
// touching both directly. No gravity.
constexpr double kR = 0.01, kL = 0.1;

std::vector<Placed> straddling_scene() {
  const double y = 0.05, z = 0.05;
  std::vector<Placed> p;
  // Clump 0 (members at x - r0, x, x + r0 of radii 0.8, 0.8, 0.7 r0), COM just inside x = 0,
  // moving out of the cell through x = 0.
  p.push_back({3, Vec3(0.003, y, z), Vec3(-0.4, 0.05, 0.0), Vec3(0, 0, 20), quat_identity()});
  // Sphere touching clump 0's first member (x = -0.007, r = 0.008) through the image: it is at
  // L - 0.007 seen from here.
  p.push_back({0, Vec3(kL - 0.007 - 0.018 + 3e-4, y, z), Vec3(0.1, 0, 0), Vec3(0, 10, 0), quat_identity()});
  // Sphere touching clump 0's last member (x = 0.013, y + 0.002, r = 0.007) directly.
  p.push_back({0, Vec3(0.013 + 0.017 - 2e-4, y + 0.002, z), Vec3(-0.1, 0, 0.02), Vec3(0, 0, 0), quat_identity()});
  // Clump 1 straddling x = L (its last member, x + r0, sticks out), turned, with a sphere
  // touching that member's image near x = 0 from below.
  const Quat turn(std::cos(0.3), 0.0, 0.0, std::sin(0.3));
  p.push_back({3, Vec3(kL - 0.004, y + 0.03, z), Vec3(0.3, 0, 0), Vec3(5, 0, 0), turn});
  p.push_back({2, Vec3(0.0, y + 0.03, z - 0.02), Vec3(0, 0, 0.2), Vec3(0, 0, 0), quat_identity()});
  // A small sphere in free flight out through x = 0.
  p.push_back({1, Vec3(0.005, y + 0.04, z - 0.04), Vec3(-1.0, 0, 0), Vec3(0, 0, 0), quat_identity()});
  return p;
}

std::unique_ptr<World> make_world(const std::vector<Placed>& bodies, const std::vector<double>& copies_x,
                                  bool periodic) {
  auto w = std::make_unique<World>(Vec3::Zero());
  w->set_interaction(kGrain, kGrain, Interaction::from_restitution(0.5, 0.4));
  const auto templates = clumpdem_test::scene_templates(kGrain, kR);
  if (periodic) w->set_periodic(0, 0.0, kL);
  w->skin = 0.002;
  w->allow_initial_overlap = true;
  for (double dx : copies_x)
    for (const Placed& b : bodies) w->add_body(templates[b.tmpl], b.x + Vec3(dx, 0, 0), b.q, b.v, b.w);
  return w;
}

// (member of body `body`, other body mod n, its member, overlap) of body's contacts, sorted.
using Touch = std::tuple<int, int, int, double>;
std::vector<Touch> touches(const World& w, int body, int n) {
  std::vector<Touch> out;
  for (const ContactRecord& c : w.contacts()) {
    if (c.body_b < 0) continue;
    if (c.body_a == body) out.emplace_back(c.sphere_a, c.body_b % n, c.sphere_b, c.overlap);
    if (c.body_b == body) out.emplace_back(c.sphere_b, c.body_a % n, c.sphere_a, c.overlap);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

// The periodic cell against the scene repeated at x - L, x, x + L without periodicity: the middle
// copy's bodies have the same contacts, forces and torques at the start (to round-off: the sums
// run in another order), and the same run over 10 ms, in which clump 0 leaves through x = 0 and
// is wrapped to x < L (its image count -1).
TEST(Periodic, StraddlingClumpMatchesTheSceneRepeated) {
  const auto scene = straddling_scene();
  const int n = static_cast<int>(scene.size());
  auto periodic = make_world(scene, {0.0}, true);
  auto repeated = make_world(scene, {-kL, 0.0, kL}, false);
  periodic->step(0);
  repeated->step(0);
  for (int b = 0; b < n; ++b) {
    const auto tp = touches(*periodic, b, n), tr = touches(*repeated, n + b, n);
    ASSERT_EQ(tp.size(), tr.size()) << "body " << b;
    if (b < n - 1) EXPECT_GE(tp.size(), 1u) << "body " << b << " touches nothing: the scene is not what it should be";
    for (std::size_t k = 0; k < tp.size(); ++k) {
      EXPECT_EQ(std::get<0>(tp[k]), std::get<0>(tr[k]));
      EXPECT_EQ(std::get<1>(tp[k]), std::get<1>(tr[k]));
      EXPECT_EQ(std::get<2>(tp[k]), std::get<2>(tr[k]));
      EXPECT_NEAR(std::get<3>(tp[k]), std::get<3>(tr[k]), 1e-15);
    }
    const double scale = periodic->body_force()[b].norm() + 1e-3;
    EXPECT_LT((periodic->body_force()[b] - repeated->body_force()[n + b]).norm(), 1e-12 * scale) << "body " << b;
    EXPECT_LT((periodic->body_torque()[b] - repeated->body_torque()[n + b]).norm(), 1e-12 * scale * kR)
        << "body " << b;
  }
  // Two of the contacts go through an image: the pairs (0, 1) and (3, 4).
  const PeriodicCell& cell = periodic->periodic();
  int imaged = 0;
  for (std::size_t k = 0; k < periodic->state().sphere_pair_image.size(); ++k)
    imaged += periodic->state().sphere_pairs.touching[k] &&
              periodic->state().sphere_pair_image[k] != PeriodicCell::kNoImage;
  EXPECT_EQ(imaged, 2);

  periodic->run(0.02);
  repeated->run(0.02);
  double largest = 0.0;
  int crossings = 0;
  for (int b = 0; b < n; ++b) {
    // The unwrapped position (x + image L) is the middle copy's.
    const Vec3 d = periodic->body_position()[b] + Vec3(kL * periodic->body_image()[b][0], 0, 0) -
                   repeated->body_position()[n + b];
    crossings += std::abs(periodic->body_image()[b][0]);
    largest = std::max(largest, d.norm());
    EXPECT_LT(d.norm(), 1e-12) << "body " << b;
    EXPECT_LT((periodic->body_velocity()[b] - repeated->body_velocity()[n + b]).norm(), 1e-9) << "body " << b;
    EXPECT_GE(periodic->body_position()[b].x(), 0.0);
    EXPECT_LT(periodic->body_position()[b].x(), kL);
  }
  // The free sphere has left through x = 0 and is reported near x = L, one cell down.
  EXPECT_EQ(periodic->body_image()[n - 1][0], -1);
  EXPECT_GT(periodic->body_position()[n - 1].x(), 0.5 * kL);
  EXPECT_GE(crossings, 1);
  std::printf("largest position difference %.3g m, %d crossings\n", largest, crossings);
}

namespace {

// Spheres and clumps at random, not overlapping (distances through the images), in the cell
// [0, size)^3 periodic along every axis, with random velocities and spins; no walls, no gravity.
std::unique_ptr<World> periodic_gas(int n, double size, unsigned seed) {
  auto w = std::make_unique<World>(Vec3::Zero());
  w->set_interaction(kGrain, kGrain, Interaction::from_restitution(0.7, 0.5));
  for (int a = 0; a < 3; ++a) w->set_periodic(a, 0.0, size);
  const auto templates = clumpdem_test::scene_templates(kGrain, kR);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> placed;
  std::vector<double> radius;
  while (w->n_bodies() < n) {
    const auto& t = templates[rng() % templates.size()];
    const Vec3 x(size * u(rng), size * u(rng), size * u(rng));
    bool ok = true;
    for (std::size_t i = 0; i < placed.size() && ok; ++i)
      ok = w->periodic().nearest(placed[i] - x).norm() > radius[i] + t->bounding_radius() + 0.05 * kR;
    if (!ok) continue;
    const Quat q(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
    w->add_body(t, x, q, Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5),
                Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * (1.0 / kR));
    placed.push_back(x);
    radius.push_back(t->bounding_radius());
  }
  return w;
}

Vec3 momentum(const World& w) {
  Vec3 p = Vec3::Zero();
  for (int b = 0; b < w.n_bodies(); ++b) p += w.templates()[w.body_template()[b]]->mass() * w.body_velocity()[b];
  return p;
}

}  // namespace

// A fully periodic box of colliding spheres and clumps: every contact force acts on both bodies,
// images included, so the total momentum stays what it was (to round-off) while bodies cross the
// faces and collide through them.
TEST(Periodic, MomentumIsConservedInAPeriodicBox) {
  auto w = periodic_gas(150, 0.12, 7);
  const Vec3 p0 = momentum(*w);
  double scale = 0.0;
  for (int b = 0; b < w->n_bodies(); ++b)
    scale += w->templates()[w->body_template()[b]]->mass() * w->body_velocity()[b].norm();
  long imaged_contacts = 0;
  for (int k = 0; k < 40; ++k) {
    w->step(100);
    for (std::size_t q = 0; q < w->state().sphere_pair_image.size(); ++q)
      imaged_contacts += w->state().sphere_pairs.touching[q] &&
                         w->state().sphere_pair_image[q] != PeriodicCell::kNoImage;
  }
  int crossings = 0;
  for (const auto& im : w->body_image()) crossings += std::abs(im[0]) + std::abs(im[1]) + std::abs(im[2]);
  EXPECT_GT(crossings, 20);
  EXPECT_GT(imaged_contacts, 0);
  EXPECT_LT((momentum(*w) - p0).norm(), 1e-13 * scale);
  for (const Vec3& x : w->body_position())
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(x[a], 0.0);
      EXPECT_LT(x[a], 0.12);
    }
  std::printf("crossings %d, contacts through images (summed over samples) %ld, |dp| / sum |p| = %.3g\n", crossings,
              imaged_contacts, (momentum(*w) - p0).norm() / scale);
}

namespace {

// A bed settling on a floor in an x-y periodic cell of side `side`, the same grains repeated
// copies x copies times.
std::unique_ptr<World> periodic_bed(double side, int copies, int threads = 1) {
  auto w = std::make_unique<World>();
  w->threads = threads;
  w->set_interaction(kGrain, kGrain, Interaction::from_restitution(0.5, 0.5));
  w->set_interaction(kGrain, kFloor, Interaction::from_restitution(0.5, 0.5));
  w->set_periodic(0, 0.0, side * copies);
  w->set_periodic(1, 0.0, side * copies);
  w->add_plane(Vec3::Zero(), Vec3::UnitZ(), kFloor);
  const auto templates = clumpdem_test::scene_templates(kGrain, kR);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int per_side = static_cast<int>(side / (3.8 * kR));
  std::vector<Placed> cell;
  for (int layer = 0; layer < 8; ++layer)
    for (int i = 0; i < per_side; ++i)
      for (int j = 0; j < per_side; ++j) {
        const Vec3 x((i + 0.5) * side / per_side + 0.1 * kR * u(rng), (j + 0.5) * side / per_side + 0.1 * kR * u(rng),
                     (1.5 + 2.8 * layer) * kR);
        cell.push_back({static_cast<int>((i + j + layer) % 4), x, Vec3(0.2 * u(rng), 0.2 * u(rng), 0), Vec3::Zero(),
                        Quat(1.0, 0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng))});
      }
  for (int cx = 0; cx < copies; ++cx)
    for (int cy = 0; cy < copies; ++cy)
      for (const Placed& b : cell) w->add_body(templates[b.tmpl], b.x + Vec3(cx * side, cy * side, 0), b.q, b.v, b.w);
  return w;
}

}  // namespace

// The cell repeated 2 x 2 (four times the grains, twice the side) settles as the cell does: every
// copy of a grain follows the grain (to round-off grown over the run), so a wider periodic box
// settles like the narrow one; and the bed leans on no side wall.
TEST(Periodic, AWiderPeriodicBedSettlesLikeTheCell) {
  const double side = 0.12;
  auto cell = periodic_bed(side, 1), wide = periodic_bed(side, 2);
  const int n = cell->n_bodies();
  ASSERT_EQ(wide->n_bodies(), 4 * n);
  cell->run(0.15);
  wide->run(0.15);
  double largest = 0.0, mean_z = 0.0;
  for (int c = 0; c < 4; ++c)
    for (int b = 0; b < n; ++b) {
      const Vec3 d = wide->periodic().nearest(wide->body_position()[c * n + b] - cell->body_position()[b]);
      // The copy is offset by whole cells of the narrow box.
      Vec3 e = d;
      for (int a = 0; a < 2; ++a) e[a] -= side * std::round(d[a] / side);
      largest = std::max(largest, e.norm());
    }
  EXPECT_LT(largest, 1e-9);
  // Round-off grows in a granular flow (the two worlds sum their forces in different orders): on
  // to rest, compared by the bed's mean height.
  cell->run(0.15);
  wide->run(0.15);
  double wide_z = 0.0;
  for (int b = 0; b < n; ++b) mean_z += cell->body_position()[b].z() / n;
  for (int b = 0; b < 4 * n; ++b) wide_z += wide->body_position()[b].z() / (4 * n);
  EXPECT_NEAR(wide_z, mean_z, 1e-3 * mean_z);
  // The grains have fallen from their lattice (the highest from 23 r0) onto the floor and one
  // another.
  double top = 0.0;
  for (int b = 0; b < n; ++b) top = std::max(top, cell->body_position()[b].z());
  EXPECT_LT(top, 12 * kR);
  EXPECT_GT(cell->count_contacts().sphere_sphere, n / 4);
  EXPECT_GE(cell->count_contacts().sphere_wall, 9);
  std::printf("largest difference between copies at 0.15 s %.3g m, mean height at 0.3 s %.6g m (cell), %.6g m (2 x 2)\n",
              largest, mean_z, wide_z);
}

// Threads and vector kernels change nothing: the periodic bed (plain-sphere pairs through images
// take the scalar path, the others the kernels) gives the same bits on 1 and 2 threads and with
// the kernels off.
TEST(Periodic, ThreadsAndKernelsGiveTheSameBits) {
  if (!World::has_openmp()) GTEST_SKIP() << "built without OpenMP";
  std::vector<std::uint64_t> hashes;
  for (const auto& [threads, kernels] : {std::pair{1, true}, std::pair{2, true}, std::pair{1, false}}) {
    auto w = periodic_bed(0.12, 2, threads);
    w->vector_kernels = kernels;
    w->run(0.03);
    hashes.push_back(w->state_hash());
  }
  EXPECT_EQ(hashes[0], hashes[1]);
  EXPECT_EQ(hashes[0], hashes[2]);
}

// A sphere coasting along x crosses the faces again and again: it is reported inside the cell,
// its crossings are counted, and the unwrapped position x + image L is x0 + v t.
TEST(Periodic, BodiesAreWrappedAndTheirCrossingsCounted) {
  World w(Vec3::Zero());
  w.set_interaction(kGrain, kGrain, Interaction::from_restitution(0.5, 0.5));
  w.set_periodic(0, -0.05, 0.05);
  w.add_body(Template::sphere(kR, kGrain), Vec3(0.04, 0, 0), quat_identity(), Vec3(2.0, 0, 0));
  for (int k = 1; k <= 20; ++k) {
    w.run(0.0173);
    const double x = w.body_position()[0].x();
    EXPECT_GE(x, -0.05);
    EXPECT_LT(x, 0.05);
    const double unwrapped = x + w.body_image()[0][0] * 0.1;
    EXPECT_NEAR(unwrapped, 0.04 + 2.0 * w.time(), 1e-12);
  }
  EXPECT_GE(w.body_image()[0][0], 6);
  EXPECT_EQ(w.body_image()[0][1], 0);
}

// Bad input: an unknown axis, an empty or non-finite cell, a plane that is not parallel to a
// periodic axis (either order), a cell too short for the bodies; each refused with the world
// unchanged.
TEST(Periodic, BadInputIsRefused) {
  World w(Vec3::Zero());
  w.set_interaction(kGrain, kGrain, Interaction::from_restitution(0.5, 0.5));
  w.set_interaction(kGrain, kFloor, Interaction::from_restitution(0.5, 0.5));
  EXPECT_THROW(w.set_periodic(3, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(w.set_periodic(-1, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(w.set_periodic(0, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(w.set_periodic(0, 0.0, NAN), std::invalid_argument);
  EXPECT_THROW(w.set_periodic(0, -INFINITY, 0.0), std::invalid_argument);
  EXPECT_FALSE(w.periodic().any());
  w.add_plane(Vec3(0, 0, -1), Vec3(0.1, 0, 1), kFloor);
  EXPECT_THROW(w.set_periodic(0, 0.0, 1.0), std::invalid_argument);
  EXPECT_FALSE(w.periodic().any());
  w.set_periodic(1, 0.0, 1.0);  // the plane is parallel to y
  EXPECT_THROW(w.add_plane(Vec3(0, 0, -1), Vec3(0, 0.2, 1), kFloor), std::invalid_argument);
  EXPECT_EQ(w.n_walls(), 1);
  // Two spheres of radius 0.3 in a cell 1 m long: the reach (0.6 m plus the skin) is more than
  // half the cell.
  w.add_body(Template::sphere(0.3, kGrain), Vec3(0.0, 0.2, 0.0));
  try {
    w.step(1);
    FAIL() << "a cell shorter than twice a body's reach was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("periodic cell along y"), std::string::npos) << e.what();
  }
  EXPECT_EQ(w.step_count(), 0);
  w.clear_periodic(1);
  w.step(1);
  EXPECT_EQ(w.step_count(), 1);
  EXPECT_THROW(w.clear_periodic(5), std::invalid_argument);
}
