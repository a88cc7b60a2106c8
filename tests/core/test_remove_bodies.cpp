// World::remove_bodies: the remaining bodies renumbered compactly, their contact history kept,
// bad input refused with nothing changed, and a run that goes on bit for bit as if the removed
// bodies had never been there (when they touched nothing).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>

#include "clumpdem/world.hpp"
#include "clumpdem/writer.hpp"
#include "scenes.hpp"
#include "test_util.hpp"

using namespace clumpdem;
using namespace clumpdem_test;

namespace {

constexpr double kR = 1e-3;  // sphere radius, m

TemplatePtr clump(const Material& m) {
  MassProperties mp;
  mp.mass = 3.0 * m.density * 4.0 / 3.0 * M_PI * std::pow(0.8 * kR, 3);
  mp.inertia = Vec3(0.4, 0.9, 1.0).asDiagonal() * (mp.mass * kR * kR);
  return Template::from_spheres({Vec3(-kR, 0, 0), Vec3(0, 0, 0), Vec3(kR, 0.2 * kR, 0)}, {0.8 * kR, 0.8 * kR, 0.7 * kR},
                                m, mp);
}

// A floor (z = 0) and two spheres on it, A sliding along x on the floor and B pressed against A
// (an external load) while sliding along y past it: a sphere pair and two wall pairs in sliding
// contact. With `far`, three bodies far above that touch nothing during the test (a clump
// before A, a sphere between A and B, a clump after B); with `touching`, a sphere C (the last
// body) on the other side of A, which A (pushed by B) pushes along.
struct Scene {
  std::unique_ptr<World> world;
  int a = -1, b = -1, c = -1;
  std::vector<int> far;
};

Scene make_scene(const SceneMaterials& m, bool far, bool touching, bool mesh_floor = false) {
  Scene s;
  s.world = std::make_unique<World>(Vec3(0, 0, -9.81));
  World& w = *s.world;
  if (mesh_floor) {  // the floor as a mesh of two triangles, 1 m square, normals up
    TriangleMesh floor;
    floor.vertices = {Vec3(-0.5, -0.5, 0), Vec3(0.5, -0.5, 0), Vec3(0.5, 0.5, 0), Vec3(-0.5, 0.5, 0)};
    floor.triangles = {{0, 1, 2}, {0, 2, 3}};
    w.add_mesh(floor, m.wall);
  } else {
    w.add_plane(Vec3::Zero(), Vec3::UnitZ(), m.wall);
  }
  w.set_interaction(m.grain, m.grain, Interaction::from_restitution(0.5, 0.5));
  w.set_interaction(m.grain, m.wall, Interaction::from_restitution(0.5, 0.5));
  const TemplatePtr sphere = Template::sphere(kR, m.grain), cl = clump(m.grain);
  if (far) s.far.push_back(w.add_body(cl, Vec3(0.0, 0.0, 5.0), Quat(0.9, 0.1, 0.3, -0.2), Vec3(0.1, 0, 0)));
  s.a = w.add_body(sphere, Vec3(0, 0, 1.0001 * kR), quat_identity(), Vec3(0.05, 0, 0));
  if (far) s.far.push_back(w.add_body(sphere, Vec3(0.3, 0.2, 4.0), quat_identity(), Vec3(0, 0, 0.2), Vec3(1, 2, 3)));
  s.b = w.add_body(sphere, Vec3(2.0001 * kR, 0, 1.0001 * kR), quat_identity(), Vec3(0.05, 0.05, 0));
  if (far) s.far.push_back(w.add_body(cl, Vec3(-0.3, 0.1, 3.0), quat_identity(), Vec3::Zero(), Vec3(0, 10, 0)));
  if (touching) s.c = w.add_body(sphere, Vec3(-2.0001 * kR, 0, 1.0001 * kR), quat_identity(), Vec3(0.05, 0.0, 0));
  w.set_external_load(s.b, Vec3(-1e-4, 0, 0), Vec3::Zero());
  w.set_dt(2e-6);
  return s;
}

// The tangential part of a contact's force.
double tangential(const ContactRecord& c) { return (c.force - c.force.dot(c.normal) * c.normal).norm(); }

// The sphere-sphere record of bodies (i, j), or null.
const ContactRecord* pair_record(const std::vector<ContactRecord>&& cs, int i, int j) = delete;
const ContactRecord* pair_record(const std::vector<ContactRecord>& cs, int i, int j) {
  for (const ContactRecord& c : cs)
    if (c.wall < 0 && ((c.body_a == i && c.body_b == j) || (c.body_a == j && c.body_b == i))) return &c;
  return nullptr;
}

void expect_same_bodies(const World& x, int bx, const World& y, int by) {
  EXPECT_EQ(x.body_position()[bx], y.body_position()[by]) << bx << " / " << by;
  EXPECT_EQ(x.body_orientation()[bx], y.body_orientation()[by]) << bx << " / " << by;
  EXPECT_EQ(x.body_velocity()[bx], y.body_velocity()[by]) << bx << " / " << by;
  EXPECT_EQ(x.body_angular_momentum()[bx], y.body_angular_momentum()[by]) << bx << " / " << by;
  EXPECT_EQ(x.body_force()[bx], y.body_force()[by]) << bx << " / " << by;
  EXPECT_EQ(x.body_torque()[bx], y.body_torque()[by]) << bx << " / " << by;
}

struct NullWriter : Writer {
  void begin(const WorldModel&, const WorldState&) override {}
  void write_frame(const WorldModel&, const WorldState&) override {}
};

}  // namespace

// Bodies far from everything removed mid-run: the rest goes on bit for bit as in a world that
// never had them (the sliding pair's friction force unchanged across the removal).
TEST(RemoveBodies, FarBodiesLeaveTheRunBitForBit) {
  SceneMaterials m;
  Scene with = make_scene(m, true, false), without = make_scene(m, false, false);
  with.world->step(3000);
  without.world->step(3000);
  // The far bodies touched nothing; A and B slide against each other and on the floor.
  const std::vector<ContactRecord> before = with.world->contacts();
  for (const ContactRecord& c : before)
    for (int f : with.far) {
      EXPECT_NE(c.body_a, f);
      EXPECT_NE(c.body_b, f);
    }
  const ContactRecord* ab = pair_record(before, with.a, with.b);
  ASSERT_NE(ab, nullptr);
  const double ft = tangential(*ab);
  EXPECT_GT(ft, 0.3 * 0.5 * ab->force.dot(ab->normal));  // sliding: near mu F_n
  note("friction force of the sliding pair before the removal, N", ft);
  EXPECT_EQ(before.size(), 3u);

  const std::vector<int> map = with.world->remove_bodies({with.far[2], with.far[0], with.far[1]});
  ASSERT_EQ(map.size(), 5u);
  EXPECT_EQ(map, (std::vector<int>{-1, 0, -1, 1, -1}));
  ASSERT_EQ(with.world->n_bodies(), 2);
  EXPECT_EQ(with.world->n_spheres(), 2);
  // The forces and the contacts at the removal are those the run had (the history with them).
  for (int b = 0; b < 2; ++b) expect_same_bodies(*with.world, b, *without.world, b);
  const std::vector<ContactRecord> after = with.world->contacts(), ref = without.world->contacts();
  ASSERT_EQ(after.size(), ref.size());
  for (std::size_t k = 0; k < after.size(); ++k) {
    EXPECT_EQ(after[k].body_a, ref[k].body_a);
    EXPECT_EQ(after[k].body_b, ref[k].body_b);
    EXPECT_EQ(after[k].wall, ref[k].wall);
    EXPECT_EQ(after[k].force, ref[k].force);
  }
  const ContactRecord* ab_after = pair_record(after, 0, 1);
  ASSERT_NE(ab_after, nullptr);
  EXPECT_EQ(tangential(*ab_after), ft);

  with.world->step(3000);
  without.world->step(3000);
  for (int b = 0; b < 2; ++b) expect_same_bodies(*with.world, b, *without.world, b);
  EXPECT_EQ(with.world->state_hash(), without.world->state_hash());
  EXPECT_EQ(with.world->time(), without.world->time());
  const std::vector<ContactRecord> end = with.world->contacts();  // held: the record points into it
  const ContactRecord* ab_end = pair_record(end, 0, 1);
  ASSERT_NE(ab_end, nullptr);
  EXPECT_GT(tangential(*ab_end), 0.0);
}

// The same with the floor a mesh wall: the sphere-mesh contacts' history renumbered.
TEST(RemoveBodies, FarBodiesLeaveTheRunBitForBitOnAMesh) {
  SceneMaterials m;
  Scene with = make_scene(m, true, false, true), without = make_scene(m, false, false, true);
  with.world->step(3000);
  without.world->step(3000);
  ASSERT_EQ(with.world->state().mesh_contacts.size(), 2u);
  for (const ContactRecord& c : with.world->contacts())
    for (int f : with.far) EXPECT_NE(c.body_a, f);
  EXPECT_GT(with.world->state().mesh_contacts.list.xi[0].norm(), 0.0);
  with.world->remove_bodies({with.far[1], with.far[0], with.far[2]});
  EXPECT_EQ(with.world->state().mesh_contacts.list.key, without.world->state().mesh_contacts.list.key);
  EXPECT_EQ(with.world->state().mesh_contacts.list.xi, without.world->state().mesh_contacts.list.xi);
  EXPECT_EQ(with.world->state().mesh_candidates.key, without.world->state().mesh_candidates.key);
  with.world->step(3000);
  without.world->step(3000);
  for (int b = 0; b < 2; ++b) expect_same_bodies(*with.world, b, *without.world, b);
  EXPECT_EQ(with.world->state_hash(), without.world->state_hash());
  EXPECT_EQ(with.world->wall_force(0), without.world->wall_force(0));
}

// Periodic boundaries along x: A and B touch through the cell's face (B's image presses on A)
// and the far bodies cross the faces; removing them leaves the rest bit for bit as in a world
// that never had them (the pairs' images and the bodies' cell counts compacted).
TEST(RemoveBodies, FarBodiesLeaveThePeriodicRunBitForBit) {
  SceneMaterials m;
  const double half = 10e-3;  // the cell is -half <= x < half
  auto build = [&](bool far) {
    auto w = std::make_unique<World>(Vec3(0, 0, -9.81));
    w->add_plane(Vec3::Zero(), Vec3::UnitZ(), m.wall);
    w->set_interaction(m.grain, m.grain, Interaction::from_restitution(0.5, 0.5));
    w->set_interaction(m.grain, m.wall, Interaction::from_restitution(0.5, 0.5));
    w->set_periodic(0, -half, half);
    const TemplatePtr sphere = Template::sphere(kR, m.grain), cl = clump(m.grain);
    std::vector<int> ids;
    if (far) ids.push_back(w->add_body(cl, Vec3(9e-3, 0.0, 5.0), quat_identity(), Vec3(0.5, 0, 0)));
    const int a = w->add_body(sphere, Vec3(half - 1.0001 * kR, 0, 1.0001 * kR), quat_identity(), Vec3(0.05, 0, 0));
    if (far) ids.push_back(w->add_body(sphere, Vec3(-9.5e-3, 0.2, 4.0), quat_identity(), Vec3(-0.4, 0, 0.2)));
    const int b = w->add_body(sphere, Vec3(-half + 1.0001 * kR, 0, 1.0001 * kR), quat_identity(), Vec3(0.05, 0.05, 0));
    w->set_external_load(b, Vec3(-1e-4, 0, 0), Vec3::Zero());
    w->set_dt(2e-6);
    return std::make_tuple(std::move(w), ids, a, b);
  };
  auto [with, far, a, b] = build(true);
  auto [without, none, a0, b0] = build(false);
  with->step(3000);
  without->step(3000);
  const std::vector<ContactRecord> records = with->contacts();  // held: the record points into it
  const ContactRecord* ab = pair_record(records, a, b);
  ASSERT_NE(ab, nullptr) << "A and B must touch through the face";
  EXPECT_GT(tangential(*ab), 0.0);
  for (const ContactRecord& c : with->contacts())
    for (int f : far) EXPECT_NE(c.body_a, f);
  int crossed = 0;  // the far bodies have crossed the faces
  for (int f : far) crossed += std::abs(with->body_image()[f][0]);
  EXPECT_GT(crossed, 0);
  with->remove_bodies(far);
  ASSERT_EQ(with->n_bodies(), 2);
  EXPECT_EQ(with->state().sphere_pair_image, without->state().sphere_pair_image);
  EXPECT_EQ(with->body_image(), without->body_image());
  with->step(3000);
  without->step(3000);
  for (int k = 0; k < 2; ++k) expect_same_bodies(*with, k, *without, k);
  EXPECT_EQ(with->body_image(), without->body_image());
  EXPECT_EQ(with->state_hash(), without->state_hash());
  (void)a0, (void)b0, (void)none;
}

// A removed body that touched a remaining one: the forces are evaluated again, and the other
// contacts keep their tangential springs, bit for bit; the sliding pair goes on sliding at
// mu F_n. (The tangential force alone cannot tell a kept spring from a fresh one here: the
// tangential damping of a fresh contact would reach mu F_n too; the slots are compared.)
TEST(RemoveBodies, TouchingBodyRemovedOthersKeepTheirHistory) {
  SceneMaterials m;
  Scene s = make_scene(m, false, true);
  World& w = *s.world;
  w.step(2000);
  const std::vector<ContactRecord> before = w.contacts();
  ASSERT_NE(pair_record(before, s.a, s.c), nullptr) << "C must touch A at the removal";
  const ContactRecord* ab = pair_record(before, s.a, s.b);
  ASSERT_NE(ab, nullptr);
  const double ft = tangential(*ab);
  ASSERT_GT(ft, 0.0);
  // The springs themselves, by slot: every remaining slot's history equal to what it was.
  const PairList sp = w.state().sphere_pairs, wp = w.state().wall_pairs;
  w.remove_bodies({s.c});
  ASSERT_EQ(w.n_bodies(), 2);
  auto find_xi = [](const PairList& l, std::uint64_t key) {
    const auto it = std::find(l.key.begin(), l.key.end(), key);
    EXPECT_NE(it, l.key.end()) << key;
    return it == l.key.end() ? Vec3(Vec3::Constant(NAN)) : l.xi[it - l.key.begin()];
  };
  const std::uint64_t ab_key = (static_cast<std::uint64_t>(s.a) << 32) | static_cast<std::uint64_t>(s.b);
  EXPECT_EQ(find_xi(w.state().sphere_pairs, ab_key), find_xi(sp, ab_key));
  EXPECT_GT(find_xi(sp, ab_key).norm(), 0.0);
  for (int b : {s.a, s.b}) {
    const std::uint64_t key = static_cast<std::uint64_t>(b) << 32;  // sphere b, wall 0
    EXPECT_EQ(find_xi(w.state().wall_pairs, key), find_xi(wp, key));
    EXPECT_GT(find_xi(wp, key).norm(), 0.0);
  }
  // A and B keep their numbers 0 and 1 (C was last); no slot of C is left.
  EXPECT_EQ(s.a, 0);
  EXPECT_EQ(s.b, 1);
  for (std::uint64_t key : w.state().sphere_pairs.key) EXPECT_LT(key & 0xffffffffu, 2u);
  for (std::uint64_t key : w.state().wall_pairs.key) EXPECT_LT(key >> 32, 2u);
  w.step(1);
  const std::vector<ContactRecord> after = w.contacts();  // held: the record points into it
  const ContactRecord* ab_after = pair_record(after, 0, 1);
  ASSERT_NE(ab_after, nullptr);
  const double fn = ab_after->force.dot(ab_after->normal);
  note("friction force of the sliding pair before the removal / mu F_n", ft / (0.5 * ab->force.dot(ab->normal)));
  note("friction force of the sliding pair after the removal / mu F_n", tangential(*ab_after) / (0.5 * fn));
  EXPECT_NEAR(ft / (0.5 * ab->force.dot(ab->normal)), 1.0, 1e-6);
  EXPECT_NEAR(tangential(*ab_after) / (0.5 * fn), 1.0, 1e-6);
}

// Out-of-range and repeated ids, and a writer that has begun: std::invalid_argument, nothing
// changed.
TEST(RemoveBodies, BadInputChangesNothing) {
  SceneMaterials m;
  Scene s = make_scene(m, true, true);
  World& w = *s.world;
  w.step(100);
  const std::uint64_t hash = w.state_hash();
  const int n = w.n_bodies(), ns = w.n_spheres();
  const std::vector<ContactRecord> cs = w.contacts();
  EXPECT_TRUE(throws_with([&] { w.remove_bodies({0, -1}); }, {"remove_bodies", "no body -1", "entry 1"}));
  EXPECT_TRUE(throws_with([&] { w.remove_bodies({n}); }, {"no body 6", "6 bodies"}));
  EXPECT_TRUE(throws_with([&] { w.remove_bodies({2, 3, 2}); }, {"body 2 is given more than once", "entry 2"}));
  auto writer = std::make_shared<NullWriter>();
  w.add_writer(writer, 1.0);
  w.step(1);  // the writer begins
  const std::uint64_t hash_w = w.state_hash();
  EXPECT_TRUE(throws_with([&] { w.remove_bodies({1}); }, {"writer has begun", "close_writers"}));
  EXPECT_EQ(w.state_hash(), hash_w);
  EXPECT_NE(hash, hash_w);
  EXPECT_EQ(w.n_bodies(), n);
  EXPECT_EQ(w.n_spheres(), ns);
  EXPECT_EQ(w.contacts().size(), cs.size());
  // An empty list changes nothing and maps every body to itself.
  w.close_writers();
  const std::vector<int> map = w.remove_bodies({});
  ASSERT_EQ(static_cast<int>(map.size()), n);
  for (int b = 0; b < n; ++b) EXPECT_EQ(map[b], b);
  EXPECT_EQ(w.state_hash(), hash_w);
}

// Every body removed: an empty world (stepping refused as for a new one), to which bodies can be
// added again and run.
TEST(RemoveBodies, RemoveAll) {
  SceneMaterials m;
  Scene s = make_scene(m, true, true);
  World& w = *s.world;
  w.step(200);
  std::vector<int> all(w.n_bodies());
  for (int b = 0; b < w.n_bodies(); ++b) all[b] = b;
  std::shuffle(all.begin(), all.end(), std::mt19937(3));
  w.remove_bodies(all);
  EXPECT_EQ(w.n_bodies(), 0);
  EXPECT_EQ(w.n_spheres(), 0);
  EXPECT_TRUE(w.contacts().empty());
  EXPECT_EQ(w.state().sphere_pairs.size(), 0u);
  EXPECT_EQ(w.state().wall_pairs.size(), 0u);
  EXPECT_EQ(w.wall_force(0), Vec3::Zero());
  EXPECT_TRUE(throws_with([&] { w.step(1); }, {"no bodies"}));
  const int b = w.add_body(Template::sphere(kR, m.grain), Vec3(0, 0, 2 * kR));
  EXPECT_EQ(b, 0);
  w.step(500);
  EXPECT_LT(w.body_position()[0].z(), 2 * kR);
  EXPECT_GT(w.body_position()[0].z(), 0.0);
}

// lost_body_ids follows the renumbering; the removed lost bodies are forgotten.
TEST(RemoveBodies, LostBodiesRenumbered) {
  SceneMaterials m;
  World w(Vec3(0, 0, -9.81));
  w.add_plane(Vec3::Zero(), Vec3::UnitZ(), m.wall);
  w.set_interaction(m.grain, m.grain, Interaction::from_restitution(0.5, 0.5));
  w.set_interaction(m.grain, m.wall, Interaction::from_restitution(0.5, 0.5));
  const TemplatePtr t = Template::sphere(kR, m.grain);
  for (int k = 0; k < 5; ++k) w.add_body(t, Vec3(0.01 * k, 0, 0.01));
  w.set_domain(Vec3(-1, -1, -1), Vec3(0.025, 1, 1), LostBodies::freeze);
  w.guard_interval = 1;
  w.set_dt(1e-5);
  w.step(2);
  (void)w.take_new_warnings();
  EXPECT_EQ(w.lost_body_ids(), (std::vector<int>{3, 4}));
  EXPECT_TRUE(w.model().frozen(3) && w.model().frozen(4));
  const Vec3 p4 = w.body_position()[4];
  w.remove_bodies({0, 3});
  EXPECT_EQ(w.body_position()[2], p4);
  EXPECT_EQ(w.lost_body_ids(), (std::vector<int>{2}));
  EXPECT_TRUE(w.model().frozen(2));
  EXPECT_FALSE(w.model().frozen(0) || w.model().frozen(1));
  const Vec3 frozen_at = w.body_position()[2];
  EXPECT_EQ(frozen_at.x(), 0.04);
  w.step(10);
  EXPECT_EQ(w.body_position()[2], frozen_at);  // still frozen
  EXPECT_LT(w.body_position()[1].z(), 0.01);
}

// Removing, then stepping, gives the same bits on 1 and 2 threads (a scene above the size at
// which the passes run in parallel, clumps among the spheres, many contacts at the removal).
TEST(RemoveBodies, DeterministicAcrossThreads) {
  SceneMaterials m;
  auto run = [&](int threads) {
    auto w = std::make_unique<World>(Vec3(0, 0, -9.81));
    const double a = 2.05 * kR;
    const int nx = 13, nz = 9;
    w->add_box(Vec3::Zero(), Vec3(nx * a, nx * a, 0.1), m.wall);
    w->set_interaction(m.grain, m.grain, Interaction::from_restitution(0.5, 0.5));
    w->set_interaction(m.grain, m.wall, Interaction::from_restitution(0.5, 0.5));
    const TemplatePtr sphere = Template::sphere(kR, m.grain), small = Template::sphere(0.8 * kR, m.grain),
                      cl = clump(m.grain);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-0.1, 0.1);
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < nx; ++j)
        for (int i = 0; i < nx; ++i) {
          const Vec3 p((i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a + 0.2 * kR);
          w->add_body((i + j + k) % 11 == 0 ? small : sphere, p, quat_identity(), Vec3(u(rng), u(rng), u(rng)));
        }
    w->add_body(cl, Vec3(nx * a / 2, nx * a / 2, (nz + 2) * a), quat_identity());
    w->set_dt(2e-6);
    w->threads = threads;
    w->step(1500);
    // Every 7th body and those in a slab.
    std::vector<int> ids;
    for (int b = 0; b < w->n_bodies(); ++b)
      if (b % 7 == 3 || std::abs(w->body_position()[b].x() - 0.5 * nx * a) < 0.5 * a) ids.push_back(b);
    const long touching = w->count_contacts().sphere_sphere;
    w->remove_bodies(ids);
    w->step(1500);
    return std::make_tuple(w->state_hash(), static_cast<int>(ids.size()), touching, w->n_bodies());
  };
  const auto one = run(1), two = run(2);
  EXPECT_GT(std::get<1>(one), 100);
  note("sphere-sphere contacts at the removal", static_cast<double>(std::get<2>(one)));
  EXPECT_GT(std::get<2>(one), 100);
  EXPECT_EQ(std::get<3>(one), 13 * 13 * 9 + 1 - std::get<1>(one));
  EXPECT_GE(std::get<3>(one), 1024);  // the parallel passes run
  EXPECT_EQ(std::get<0>(one), std::get<0>(two));
  EXPECT_EQ(std::get<1>(one), std::get<1>(two));
}
