// BulletMeshMidphase against the core's brute-force twin: the same triangles for every query
// box (random triangle soups and query boxes, inside, across and outside the mesh's bounds), and
// the same trajectory, bit for bit, for grains falling into a mesh groove.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <random>
#include <vector>

#include "clumpdem/bullet_mesh_midphase.hpp"
#include "clumpdem/world.hpp"

using namespace clumpdem;

TEST(BulletMeshMidphase, SameTrianglesAsBruteForce) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0), size(0.001, 0.2);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<Vec3> v;
    std::vector<std::array<int, 3>> t;
    const int n = 200 + 600 * trial;
    for (int i = 0; i < n; ++i) {
      const Vec3 c(u(rng), u(rng), 0.3 * u(rng));
      const double s = size(rng);
      const int base = static_cast<int>(v.size());
      for (int k = 0; k < 3; ++k) v.push_back(c + s * Vec3(u(rng), u(rng), u(rng)));
      t.push_back({base, base + 1, base + 2});
    }
    BruteForceMeshMidphase brute;
    BulletMeshMidphase bullet;
    brute.build(v, t);
    bullet.build(v, t);
    EXPECT_EQ(bullet.name(), "bullet_bvh");
    long found = 0;
    for (int q = 0; q < 300; ++q) {
      const Vec3 c(1.5 * u(rng), 1.5 * u(rng), 0.5 * u(rng));
      const Vec3 e = Vec3::Constant(q % 3 == 0 ? 0.002 : 0.05 + 0.2 * (u(rng) + 1.0));
      std::vector<int> a, b;
      brute.query(Aabb{c - e, c + e}, a);
      bullet.query(Aabb{c - e, c + e}, b);
      std::sort(a.begin(), a.end());
      std::sort(b.begin(), b.end());
      ASSERT_EQ(a, b) << "trial " << trial << " query " << q;
      found += static_cast<long>(a.size());
    }
    EXPECT_GT(found, 100);  // the queries do meet triangles
  }
}

TEST(BulletMeshMidphase, SameTrajectoryAsBruteForce) {
  auto run = [](std::shared_ptr<MeshMidphase> midphase) {
    const Material grain = Material::make(1e7, 0.3, 2500.0, "grain"), steel = Material::make(2e11, 0.3, 7800.0, "s");
    World w;
    w.set_interaction(grain, steel, Interaction::from_restitution(0.5, 0.5));
    w.set_interaction(grain, grain, Interaction::from_restitution(0.5, 0.5));
    // A groove of 2 x 40 triangles along y, faces at +-0.4 rad.
    TriangleMesh m;
    const int n = 20;
    for (int j = 0; j <= n; ++j)
      for (const double x : {-0.1, 0.0, 0.1})
        m.vertices.emplace_back(x, -0.1 + 0.2 * j / n, 0.1 * std::tan(0.4) * (x != 0));
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < 2; ++i) {
        const int a = 3 * j + i, b = a + 1, c = a + 3, d = c + 1;
        m.triangles.push_back({a, b, d});
        m.triangles.push_back({a, d, c});
      }
    w.add_mesh(m, steel, 1.0, Vec3::Zero(), quat_identity(), false, std::move(midphase));
    const TemplatePtr ball = Template::sphere(0.01, grain);
    for (int k = 0; k < 20; ++k)
      w.add_body(ball, Vec3(-0.05 + 0.022 * (k % 5), -0.08 + 0.03 * (k / 5), 0.05 + 0.001 * k));
    w.set_dt(1e-5);
    w.step(30000);
    EXPECT_GT(w.count_contacts().sphere_wall, 10);
    return w.state_hash();
  };
  EXPECT_EQ(run(std::make_shared<BulletMeshMidphase>()), run(nullptr));
}
