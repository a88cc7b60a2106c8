// The midphase (issue: per-template sphere trees) must find exactly the member pairs and the
// member-plane candidates that plain loops find, on random clumps and poses; the World's
// contacts with clumps must equal an O(n^2) overlap check minus the buried contacts (rule
// written here independently); a buried member must produce no force; and two 1,600-sphere
// clumps in light contact must cost a few thousand sphere tests, not 2.5 million.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <tuple>
#include <vector>

#include "clumpdem/sphere_tree.hpp"
#include "clumpdem/world.hpp"
#include "contact_sets.hpp"
#include "test_util.hpp"

using namespace clumpdem;
using namespace clumpdem_test;

namespace {

struct Members {
  std::vector<Vec3> centers;
  std::vector<double> radii;
};

// n random member spheres: centres in a ball of radius `extent`, radii in [0.03, 0.3] extent.
Members random_members(int n, double extent, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), ur(0.03, 0.3);
  Members m;
  while (static_cast<int>(m.centers.size()) < n) {
    const Vec3 c(u(rng), u(rng), u(rng));
    if (c.norm() > 1.0) continue;
    m.centers.push_back(extent * c);
    m.radii.push_back(extent * ur(rng));
  }
  return m;
}

Mat3 random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
}

Vec3 random_direction(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vec3 d(g(rng), g(rng), g(rng));
  return d / d.norm();
}

// A template of the given members with the mass properties of a unit-density-ish ball of the
// bounding size (the midphase tests need no exact mass).
TemplatePtr make_template(const Members& m, const Material& mat) {
  double rb = 0.0;
  for (std::size_t k = 0; k < m.centers.size(); ++k) rb = std::max(rb, m.centers[k].norm() + m.radii[k]);
  MassProperties mp = MassProperties::solid_sphere(rb, mat.density);
  return Template::from_spheres(m.centers, m.radii, mat, mp);
}

}  // namespace

// Pair query vs the double loop: 1..300 members each, random poses (overlapping, touching,
// apart) and margins; identical pair sets, and never more tests than the double loop.
TEST(Midphase, PairQueryEqualsBruteForce) {
  std::mt19937_64 rng(20261213u);
  std::uniform_int_distribution<int> un(1, 300);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  long total_pairs = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const Members a = random_members(un(rng), 1.0, rng), b = random_members(un(rng), 0.2 + 1.5 * u01(rng), rng);
    const SphereTree ta(a.centers, a.radii), tb(b.centers, b.radii, 1 + trial % 6);
    const Mat3 rot = random_rotation(rng);
    const Vec3 tr = (3.5 * u01(rng)) * random_direction(rng);
    const double margin = trial % 4 == 0 ? 0.0 : 0.2 * u01(rng);
    std::vector<std::pair<int, int>> tree, brute;
    std::int64_t tests = 0;
    ta.query_pairs(tb, rot, tr, margin, tree, &tests);
    brute_force_pairs(a.centers, a.radii, b.centers, b.radii, rot, tr, margin, brute);
    // Deterministic: the same query again gives the same order.
    std::vector<std::pair<int, int>> again;
    ta.query_pairs(tb, rot, tr, margin, again);
    EXPECT_EQ(again, tree) << "trial " << trial;
    std::sort(tree.begin(), tree.end());
    EXPECT_EQ(tree, brute) << "trial " << trial;
    EXPECT_LE(tests, static_cast<std::int64_t>(a.centers.size() * b.centers.size())) << "trial " << trial;
    total_pairs += static_cast<long>(brute.size());
  }
  note("random_pair_trials_total_pairs", static_cast<double>(total_pairs));
  EXPECT_GT(total_pairs, 1000);
}

// Plane query vs the loop: random clumps, normals, offsets and margins.
TEST(Midphase, PlaneQueryEqualsBruteForce) {
  std::mt19937_64 rng(77u);
  std::uniform_int_distribution<int> un(1, 300);
  std::uniform_real_distribution<double> u(-1.5, 1.5), u01(0.0, 1.0);
  long total = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Members a = random_members(un(rng), 1.0, rng);
    const SphereTree ta(a.centers, a.radii, 1 + trial % 5);
    const Vec3 n = random_direction(rng);
    const double offset = u(rng), margin = trial % 3 == 0 ? 0.0 : 0.2 * u01(rng);
    std::vector<int> tree, brute;
    ta.query_plane(n, offset, margin, tree);
    brute_force_plane(a.centers, a.radii, n, offset, margin, brute);
    std::sort(tree.begin(), tree.end());
    EXPECT_EQ(tree, brute) << "trial " << trial;
    total += static_cast<long>(brute.size());
  }
  EXPECT_GT(total, 1000);
}

// World with random clumps (1..60 overlapping members), bodies overlapping each other and the
// walls: contacts() equal to the O(n^2) check minus the buried contacts, at the start and
// along a short run.
TEST(Midphase, WorldClumpContactsEqualBruteForce) {
  std::mt19937_64 rng(4242u);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Material grain = Material::make(1e7, 0.3, 2000.0, "grain");
  const Material wall = Material::rigid("wall");
  std::vector<TemplatePtr> templates = {Template::sphere(0.01, grain)};
  for (int n : {2, 7, 25, 60}) templates.push_back(make_template(random_members(n, 0.015, rng), grain));
  World w(Vec3(0, 0, -9.81));
  w.allow_initial_overlap = true;  // bodies start overlapping each other and the walls
  w.filter_buried_contacts = true;
  const double size = 0.15;
  w.add_box(Vec3::Zero(), Vec3::Constant(size), wall);
  w.set_interaction(grain, grain, Interaction::from_restitution(0.6, 0.5));
  w.set_interaction(grain, wall, Interaction::from_restitution(0.5, 0.4));
  int attempts = 0;
  while (w.n_bodies() < 80 && attempts++ < 10000) {
    const TemplatePtr& t = templates[rng() % templates.size()];
    const Vec3 x(size * u01(rng), size * u01(rng), size * u01(rng));
    const Quat q(u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) - 0.5);
    try {
      w.add_body(t, x, q, Vec3(u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) - 0.5) * 0.2);
    } catch (const std::invalid_argument&) {
      // a member centre outside the box
    }
  }
  ASSERT_EQ(w.n_bodies(), 80);
  w.set_dt(2e-6);
  w.check_time_step = false;  // smallest member 0.45 mm; the contact sets are what is tested
  long samples = 0, buried = 0;
  for (int k = 0; k < 6; ++k) {
    w.step(k == 0 ? 0 : 50);
    const auto bf = brute_force_contacts(w, true);
    const auto en = engine_contacts(w);
    samples += static_cast<long>(bf.size());
    buried += static_cast<long>(brute_force_contacts(w, false).size() - bf.size());
    EXPECT_EQ(en.size(), bf.size()) << "step " << w.step_count();
    for (const auto& [key, d] : bf) {
      auto it = en.find(key);
      if (it == en.end()) {
        ADD_FAILURE() << "missed contact at step " << w.step_count() << ", overlap " << d << " key " << std::get<0>(key)
                      << " " << std::get<1>(key) << " " << std::get<2>(key) << " " << std::get<3>(key) << " "
                      << std::get<4>(key);
        continue;
      }
      EXPECT_NEAR(it->second, d, 1e-15);
    }
    for (const auto& [key, d] : en)
      if (!bf.count(key)) ADD_FAILURE() << "spurious contact at step " << w.step_count() << ", overlap " << d;
  }
  note("world_clump_contact_samples", static_cast<double>(samples));
  note("world_clump_buried_samples", static_cast<double>(buried));
  EXPECT_GT(samples, 100);
  EXPECT_GT(buried, 0);  // the filter is exercised
}

// A clump of a big sphere (R) with a small member fully inside it, pressed against a wall deep
// enough that the small member crosses the wall too, and pressed by a foreign sphere from the
// other side that reaches the small member: the forces are the big sphere's alone, bit for
// bit those of a plain sphere of radius R.
TEST(Midphase, BuriedMemberProducesNoForce) {
  const Material grain = Material::make(1e7, 0.3, 2000.0, "grain");
  const Material rigid = Material::rigid("wall");
  const double big = 0.01, small = 0.003, delta = 0.0015;
  const TemplatePtr plain = Template::sphere(big, grain);
  const TemplatePtr clump = Template::from_spheres({Vec3::Zero(), Vec3(0, 0, -0.006)}, {big, small}, grain,
                                                   MassProperties::solid_sphere(big, grain.density));
  ASSERT_EQ(clump->sphere_centers()[1], Vec3(0, 0, -0.006));
  ASSERT_EQ(clump->mass(), plain->mass());
  auto scene = [&](const TemplatePtr& t, bool wall, bool other, bool filter = true) {
    auto w = std::make_unique<World>(Vec3::Zero());
    w->allow_initial_overlap = true;  // the bodies start overlapping by design
    w->filter_buried_contacts = filter;
    if (wall) w->add_plane(Vec3::Zero(), Vec3(0, 0, 1), rigid);
    w->set_interaction(grain, rigid, Interaction::from_restitution(0.5, 0.3));
    w->set_interaction(grain, grain, Interaction::from_restitution(0.5, 0.3));
    w->add_body(t, Vec3(0, 0, wall ? big - delta : 0.0));
    if (other) w->add_body(plain, Vec3(0, 0, (wall ? big - delta : 0.0) + 2 * big - delta) * (wall ? 1.0 : -1.0));
    w->step(0);
    return w;
  };
  // Against the wall: the small member's surface point nearest the wall is at depth 0.009 < R.
  {
    auto wc = scene(clump, true, false), wp = scene(plain, true, false);
    ASSERT_EQ(wc->contacts().size(), 1u);
    EXPECT_EQ(wc->contacts()[0].sphere_a, 0);
    EXPECT_EQ(wc->body_force()[0], wp->body_force()[0]);
    const double es = grain.young_modulus / (1 - grain.poisson_ratio * grain.poisson_ratio);
    const double hertz = 4.0 / 3.0 * es * std::sqrt(big) * std::pow(delta, 1.5);
    EXPECT_NEAR(wc->body_force()[0].z(), hertz, 1e-12 * hertz);
    EXPECT_EQ(wc->body_torque()[0], Vec3::Zero());
  }
  // Without the filter (the default for now) the buried member pushes too.
  {
    auto wc = scene(clump, true, false, false), wp = scene(plain, true, false);
    EXPECT_EQ(wc->contacts().size(), 2u);
    EXPECT_GT(wc->body_force()[0].z(), wp->body_force()[0].z());
  }
  // Against a foreign sphere below (no wall): the foreign sphere reaches the small member.
  {
    auto wc = scene(clump, false, true), wp = scene(plain, false, true);
    ASSERT_EQ(wc->contacts().size(), 1u);
    EXPECT_EQ(wc->contacts()[0].sphere_a, 0);
    EXPECT_EQ(wc->body_force()[0], wp->body_force()[0]);
    EXPECT_EQ(wc->body_force()[1], wp->body_force()[1]);
  }
}

// Two 1,600-sphere clumps (radius 1/8 on a cubic lattice inside the unit ball) in light
// contact: the tree query makes a few thousand sphere tests at most (the double loop: 2.56e6)
// and finds the same pairs; the World's contacts equal the brute force's.
TEST(Midphase, LargeClumpsCostFewTests) {
  Members m;
  const double r = 0.125, h = 0.12;
  for (int i = -8; i <= 8; ++i)
    for (int j = -8; j <= 8; ++j)
      for (int k = -8; k <= 8; ++k) {
        const Vec3 c(h * i, h * j, h * k);
        if (c.norm() + r <= 1.0) {
          m.centers.push_back(c);
          m.radii.push_back(r);
        }
      }
  note("large_clump_members", static_cast<double>(m.centers.size()));
  ASSERT_GT(m.centers.size(), 1500u);
  ASSERT_LT(m.centers.size(), 1800u);
  double xmax = 0.0;
  for (const Vec3& c : m.centers) xmax = std::max(xmax, c.x() + r);
  const SphereTree tree(m.centers, m.radii);
  const double skin = 0.2 * r;
  // Light contact along x (overlap 0.01), slightly turned.
  const Mat3 rot = Eigen::AngleAxisd(0.01, Vec3(0, 0, 1)).toRotationMatrix();
  const Vec3 tr(2 * xmax - 0.01, 0.003, -0.002);
  std::vector<std::pair<int, int>> found, brute;
  std::int64_t tests = 0;
  tree.query_pairs(tree, rot, tr, skin, found, &tests);
  brute_force_pairs(m.centers, m.radii, m.centers, m.radii, rot, tr, skin, brute);
  std::sort(found.begin(), found.end());
  EXPECT_EQ(found, brute);
  note("large_clump_pairs_within_skin", static_cast<double>(brute.size()));
  note("large_clump_tree_tests", static_cast<double>(tests));
  note("large_clump_brute_force_tests", static_cast<double>(m.centers.size() * m.centers.size()));
  EXPECT_GT(brute.size(), 0u);
  EXPECT_LT(tests, 20000);
  // Against a plane touching the clump: a few leaves' worth of tests.
  std::vector<int> members;
  std::int64_t plane_tests = 0;
  tree.query_plane(Vec3(0, 0, 1), xmax - 0.01, skin, members, &plane_tests);
  note("large_clump_plane_tests", static_cast<double>(plane_tests));
  EXPECT_GT(members.size(), 0u);
  EXPECT_LT(plane_tests, 2000);

  // The same pair in a World: contacts equal the brute force minus buried ones.
  const Material grain = Material::make(1e7, 0.3, 2000.0, "grain");
  const TemplatePtr t = make_template(m, grain);
  World w(Vec3::Zero());
  w.filter_buried_contacts = true;
  w.set_interaction(grain, grain, Interaction::from_restitution(0.6, 0.5));
  w.add_body(t, Vec3::Zero());
  w.add_body(t, Vec3(2 * xmax - 0.01, 0.003, -0.002), matrix_to_quat(rot));
  w.step(0);
  const auto bf = brute_force_contacts(w, true);
  const auto en = engine_contacts(w);
  note("large_clump_world_contacts", static_cast<double>(en.size()));
  note("large_clump_world_buried", static_cast<double>(brute_force_contacts(w, false).size() - bf.size()));
  EXPECT_GT(bf.size(), 0u);
  EXPECT_EQ(en.size(), bf.size());
  for (const auto& [key, d] : bf) EXPECT_EQ(en.count(key), 1u);
}
