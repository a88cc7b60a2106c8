// Voxel grids (core/src/templates/voxel_grid.cpp): validation, voxel-exact mass properties
// against hand values, the distance transform against brute force, boundary samples.
#include <gtest/gtest.h>

#include <climits>
#include <cmath>
#include <limits>
#include <random>

#include "clumpdem/voxel_grid.hpp"
#include "test_util.hpp"

using namespace clumpdem;
using clumpdem_test::throws_with;

namespace {

VoxelGrid random_grid(std::mt19937& gen, int nx, int ny, int nz, double fill, double a = 0.1) {
  std::bernoulli_distribution occ(fill);
  std::vector<std::uint8_t> v(static_cast<std::size_t>(nx) * ny * nz);
  for (auto& x : v) x = occ(gen) ? 1 : 0;
  v[0] = 1;  // never empty
  return VoxelGrid::make(nx, ny, nz, a, Vec3(0.3, -0.2, 1.0), v);
}

// Brute force: for each occupied voxel, the smallest centre distance to an empty voxel of the
// grid padded by one empty layer.
std::vector<double> brute_edt(const VoxelGrid& g) {
  std::vector<double> out(g.occupied.size(), 0.0);
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j < g.ny; ++j)
      for (int k = 0; k < g.nz; ++k) {
        if (!g.at(i, j, k)) continue;
        double best = std::numeric_limits<double>::infinity();
        for (int p = -1; p <= g.nx; ++p)
          for (int q = -1; q <= g.ny; ++q)
            for (int r = -1; r <= g.nz; ++r) {
              if (g.at(p, q, r)) continue;
              best = std::min(best, double((p - i) * (p - i) + (q - j) * (q - j) + (r - k) * (r - k)));
            }
        out[g.index(i, j, k)] = g.voxel_size * std::sqrt(best);
      }
  return out;
}

}  // namespace

TEST(VoxelGrid, SingleVoxelMassProperties) {
  const double a = 0.01, rho = 2000.0;
  const VoxelGrid g = VoxelGrid::make(1, 1, 1, a, Vec3(1.0, 2.0, 3.0), {1});
  EXPECT_EQ(g.count(), 1u);
  EXPECT_DOUBLE_EQ(g.volume(), a * a * a);
  const MassProperties mp = g.mass_properties(rho);
  const double m = rho * a * a * a;
  EXPECT_DOUBLE_EQ(mp.mass, m);
  EXPECT_TRUE(mp.center_of_mass.isApprox(Vec3(1.005, 2.005, 3.005), 1e-15));
  EXPECT_TRUE(mp.inertia.isApprox(Mat3::Identity() * (m * a * a / 6.0), 1e-14));
}

TEST(VoxelGrid, TwoByOneByOneBlock) {
  // Occupied voxels (1,0,0), (2,0,0) of a 3 x 2 x 1 grid: a 2a x a x a box,
  // I_x = m (a^2 + a^2) / 12, I_y = I_z = m ((2a)^2 + a^2) / 12.
  const double a = 0.5, rho = 3.0;
  std::vector<std::uint8_t> occ(6, 0);
  VoxelGrid tmp;
  tmp.nx = 3;
  tmp.ny = 2;
  tmp.nz = 1;
  occ[tmp.index(1, 0, 0)] = 1;
  occ[tmp.index(2, 0, 0)] = 1;
  const VoxelGrid g = VoxelGrid::make(3, 2, 1, a, Vec3::Zero(), occ);
  const MassProperties mp = g.mass_properties(rho);
  const double m = 2.0 * rho * a * a * a;
  EXPECT_DOUBLE_EQ(mp.mass, m);
  EXPECT_TRUE(mp.center_of_mass.isApprox(Vec3(2 * a, 0.5 * a, 0.5 * a), 1e-15));
  Mat3 ref = Mat3::Zero();
  ref(0, 0) = m * 2.0 * a * a / 12.0;
  ref(1, 1) = ref(2, 2) = m * 5.0 * a * a / 12.0;
  EXPECT_LT((mp.inertia - ref).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(VoxelGrid, DistanceTransformMatchesBruteForce) {
  std::mt19937 gen(11);
  int grids = 0;
  for (double fill : {0.3, 0.7, 0.95, 1.0}) {
    for (int rep = 0; rep < 4; ++rep) {
      std::uniform_int_distribution<int> n(1, 8);
      const VoxelGrid g = random_grid(gen, n(gen), n(gen), n(gen), fill, 0.25);
      const std::vector<double> d = g.distance_transform();
      const std::vector<double> b = brute_edt(g);
      ASSERT_EQ(d.size(), g.occupied.size());
      for (std::size_t i = 0; i < d.size(); ++i) EXPECT_NEAR(d[i], b[i], 1e-12) << "voxel " << i;
      ++grids;
    }
  }
  // A full 9 x 9 x 9 cube: the centre voxel is 5 voxels from the outside.
  const VoxelGrid full = VoxelGrid::make(9, 9, 9, 1.0, Vec3::Zero(), std::vector<std::uint8_t>(729, 1));
  EXPECT_DOUBLE_EQ(full.distance_transform()[full.index(4, 4, 4)], 5.0);
  EXPECT_DOUBLE_EQ(full.distance_transform()[full.index(0, 3, 8)], 1.0);
  EXPECT_EQ(grids, 16);
  // A larger, elongated random grid, and a single voxel (1 voxel from the outside).
  const VoxelGrid big = random_grid(gen, 14, 5, 11, 0.85, 0.01);
  const std::vector<double> db = big.distance_transform(), bb = brute_edt(big);
  for (std::size_t i = 0; i < db.size(); ++i) EXPECT_NEAR(db[i], bb[i], 1e-14) << "voxel " << i;
  EXPECT_DOUBLE_EQ(VoxelGrid::make(1, 1, 1, 0.5, Vec3::Zero(), {1}).distance_transform()[0], 0.5);
}

TEST(VoxelGrid, BoundarySamples) {
  // A full 3 x 4 x 5 box of voxels: 2 (12 + 20 + 15) = 94 faces.
  const double a = 0.2;
  const VoxelGrid g = VoxelGrid::make(3, 4, 5, a, Vec3(1, 1, 1), std::vector<std::uint8_t>(60, 1));
  const SurfaceSamples s = g.boundary_samples();
  ASSERT_EQ(s.points.size(), 94u);
  double area = 0.0;
  Vec3 flux = Vec3::Zero();
  const Vec3 centre = g.origin + 0.5 * a * Vec3(3, 4, 5);
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    area += s.areas[i];
    flux += s.areas[i] * s.normals[i];
    EXPECT_GT((s.points[i] - centre).dot(s.normals[i]), 0.0);  // outward
  }
  EXPECT_NEAR(area, 94.0 * a * a, 1e-14);
  EXPECT_LT(flux.norm(), 1e-14);
  // Any grid: divergence theorem sum (p . n) A / 3 = volume, and zero net flux.
  std::mt19937 gen(5);
  for (int rep = 0; rep < 5; ++rep) {
    const VoxelGrid r = random_grid(gen, 6, 5, 7, 0.5);
    const SurfaceSamples rs = r.boundary_samples();
    double div = 0.0;
    Vec3 f = Vec3::Zero();
    for (std::size_t i = 0; i < rs.points.size(); ++i) {
      div += rs.points[i].dot(rs.normals[i]) * rs.areas[i];
      f += rs.areas[i] * rs.normals[i];
    }
    EXPECT_NEAR(div / 3.0, r.volume(), 1e-12);
    EXPECT_LT(f.norm(), 1e-12);
  }
}

TEST(VoxelGrid, BadInput) {
  const Vec3 o = Vec3::Zero();
  EXPECT_TRUE(throws_with(
      [&] {
        VoxelGrid::make(2, 1, 1, 1.0, o, {0, 0});
      },
      {"voxel grid is empty (no occupied voxel)"}));
  EXPECT_TRUE(throws_with([&] { VoxelGrid::make(1, 1, 1, 0.0, o, {1}); }, {"voxel size", "positive"}));
  EXPECT_TRUE(throws_with([&] { VoxelGrid::make(1, 1, 1, -0.5, o, {1}); }, {"voxel size", "-0.5"}));
  EXPECT_TRUE(throws_with([&] { VoxelGrid::make(1, 1, 1, NAN, o, {1}); }, {"voxel size", "finite"}));
  EXPECT_TRUE(throws_with([&] { VoxelGrid::make(1, 1, 1, INFINITY, o, {1}); }, {"voxel size"}));
  EXPECT_TRUE(throws_with([&] { VoxelGrid::make(2, 2, 2, 1.0, o, {1, 1, 1}); }, {"expected", "8", "got 3"}));
  EXPECT_TRUE(throws_with([&] { VoxelGrid::make(0, 1, 1, 1.0, o, {}); }, {"shape must be positive"}));
  EXPECT_TRUE(throws_with([&] { VoxelGrid::make(1, -3, 1, 1.0, o, {1}); }, {"shape must be positive"}));
  EXPECT_TRUE(throws_with([&] { VoxelGrid::make(1, 1, 1, 1.0, Vec3(NAN, 0, 0), {1}); }, {"origin", "finite"}));
  EXPECT_TRUE(throws_with([&] { VoxelGrid::make(INT_MAX, INT_MAX, INT_MAX, 1.0, o, {1}); }, {"too large"}));
  // Sizes whose volume or moments of inertia overflow or underflow (an infinite or zero mass
  // later).
  for (double h : {1e200, 1e103, 1e-70, 1e-200})
    EXPECT_TRUE(throws_with([&] { VoxelGrid::make(3, 3, 3, h, o, std::vector<std::uint8_t>(27, 1)); },
                            {"voxel size", "not representable"}))
        << h;
  EXPECT_NO_THROW(VoxelGrid::make(3, 3, 3, 1e-9, o, std::vector<std::uint8_t>(27, 1)).mass_properties(1.0));
  EXPECT_NO_THROW(VoxelGrid::make(3, 3, 3, 1e50, o, std::vector<std::uint8_t>(27, 1)).mass_properties(1.0));
  const VoxelGrid g = VoxelGrid::make(1, 1, 1, 1.0, o, {1});
  EXPECT_TRUE(throws_with([&] { g.mass_properties(-1.0); }, {"density"}));
}
