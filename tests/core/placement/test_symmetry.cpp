// Symmetric images give symmetric sphere sets (docs/templates.md, "Symmetry"): when the voxel
// image is invariant under a mirror about the centre of its occupied voxels, or under an axis
// exchange, so is the medial placement, sphere for sphere. Images without symmetry keep the
// plain spacing rule for every pair. The symmetry of each test image is checked here on the
// flags, independently of the engine's detection.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "clumpdem/shapes.hpp"
#include "clumpdem/sphere_placement.hpp"
#include "clumpdem/voxel_grid.hpp"

using namespace clumpdem;

namespace {

using Alg = PlacementOptions::Algorithm;

PlacementOptions medial(double sparsity, Alg a = Alg::medial) {
  PlacementOptions o;
  o.algorithm = a;
  o.sparsity = sparsity;
  return o;
}

// A map of the whole grid: image axis a takes index axis from[a], reversed when flip[a].
struct GridMap {
  std::array<int, 3> from{{0, 1, 2}};
  std::array<bool, 3> flip{{false, false, false}};
  std::string describe() const {
    std::string s;
    for (int a = 0; a < 3; ++a) s += std::string(flip[a] ? "-" : "+") + "xyz"[from[a]];
    return s;
  }
};

// Does the map send the grid's occupied set onto itself (the grid must be cubic along the
// exchanged axes)?
bool grid_is_invariant(const VoxelGrid& g, const GridMap& m) {
  const int n[3] = {g.nx, g.ny, g.nz};
  for (int a = 0; a < 3; ++a)
    if (n[m.from[a]] != n[a]) return false;
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j < g.ny; ++j)
      for (int k = 0; k < g.nz; ++k) {
        const int v[3] = {i, j, k};
        int q[3];
        for (int a = 0; a < 3; ++a) q[a] = m.flip[a] ? n[a] - 1 - v[m.from[a]] : v[m.from[a]];
        if (g.at(i, j, k) != g.at(q[0], q[1], q[2])) return false;
      }
  return true;
}

// The same map applied to a point, about the grid centre.
Vec3 map_point(const VoxelGrid& g, const GridMap& m, const Vec3& p) {
  const Vec3 centre = g.origin + 0.5 * g.voxel_size * Vec3(g.nx, g.ny, g.nz);
  const Vec3 d = p - centre;
  Vec3 out;
  for (int a = 0; a < 3; ++a) out[a] = centre[a] + (m.flip[a] ? -1.0 : 1.0) * d[m.from[a]];
  return out;
}

// Number of spheres whose image under m is not a sphere of the set (same radius, centre
// within tol).
int spheres_without_image(const VoxelGrid& g, const SpherePacking& p, const GridMap& m, double tol) {
  // Spheres binned by the voxel that holds their centre; the image is looked for in that
  // voxel and its 26 neighbours (surface centres may sit on a voxel boundary).
  std::map<std::array<long long, 3>, std::vector<std::size_t>> bins;
  auto key = [&](const Vec3& c) {
    const Vec3 q = (c - g.origin) / g.voxel_size;
    return std::array<long long, 3>{
        {std::llround(std::floor(q[0])), std::llround(std::floor(q[1])), std::llround(std::floor(q[2]))}};
  };
  for (std::size_t s = 0; s < p.radii.size(); ++s) bins[key(p.centers[s])].push_back(s);
  int missing = 0;
  for (std::size_t s = 0; s < p.radii.size(); ++s) {
    const Vec3 q = map_point(g, m, p.centers[s]);
    bool found = false;
    const std::array<long long, 3> k = key(q);
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b)
        for (int c = -1; c <= 1; ++c) {
          auto it = bins.find({{k[0] + a, k[1] + b, k[2] + c}});
          if (it != bins.end())
            for (std::size_t t : it->second)
              if ((p.centers[t] - q).norm() <= tol && p.radii[t] == p.radii[s]) found = true;
        }
    if (!found) ++missing;
  }
  return missing;
}

std::vector<GridMap> mirrors() {
  std::vector<GridMap> out;
  for (int a = 0; a < 3; ++a) {
    GridMap m;
    m.flip[a] = true;
    out.push_back(m);
  }
  return out;
}

std::vector<GridMap> axis_exchanges() {
  std::vector<GridMap> out(3);
  out[0].from = {{1, 0, 2}};
  out[1].from = {{2, 1, 0}};
  out[2].from = {{0, 2, 1}};
  return out;
}

}  // namespace

// Shapes symmetric under the three mirrors (and, for the sphere, the axis exchanges) give
// sphere sets with every sphere's image in the set, to 1e-12 m, at several dims and sparsities,
// with both algorithms.
TEST(PlacementSymmetry, SymmetricShapesGiveSymmetricSphereSets) {
  const std::vector<Shape> shapes = {Shape::sphere(0.03), Shape::box(Vec3(0.06, 0.04, 0.02)),
                                     Shape::ellipsoid(Vec3(0.03, 0.02, 0.01)), Shape::cylinder(0.02, 0.05)};
  int checked = 0;
  for (const Shape& shape : shapes)
    for (int dim : {8, 15, 16, 21}) {
      const VoxelGrid g = shape.voxelize(dim);
      std::vector<GridMap> maps;
      for (const GridMap& m : mirrors())
        if (grid_is_invariant(g, m)) maps.push_back(m);
      for (const GridMap& m : axis_exchanges())
        if (grid_is_invariant(g, m)) maps.push_back(m);
      // The voxelisations are exactly mirror-symmetric (the test needs them to be).
      ASSERT_GE(maps.size(), 3u) << shape.describe() << " dim " << dim;
      if (shape.kind == Shape::Kind::sphere) {
        ASSERT_EQ(maps.size(), 6u) << shape.describe() << " dim " << dim;
      }
      for (Alg a : {Alg::medial, Alg::surface})
        for (double sp : {10.0, 30.0, 50.0, 85.0, 100.0}) {
          const SpherePacking p = place_spheres(g, medial(sp, a));
          ASSERT_FALSE(p.radii.empty());
          for (const GridMap& m : maps) {
            EXPECT_EQ(spheres_without_image(g, p, m, 1e-12), 0)
                << shape.describe() << " dim " << dim << " R " << sp << (a == Alg::medial ? " medial" : " surface")
                << " map " << m.describe() << ", " << p.radii.size() << " spheres";
            ++checked;
          }
        }
    }
  EXPECT_GT(checked, 400);
}

// The paper's P(16, 30) and P(16, 85): symmetric under all 48 signed axis permutations
// (generated by the mirrors and exchanges checked here).
TEST(PlacementSymmetry, PaperSphere) {
  const VoxelGrid g = Shape::sphere(0.03).voxelize(16);
  for (double sp : {30.0, 85.0}) {
    const SpherePacking p = place_spheres(g, medial(sp));
    for (const GridMap& m : mirrors()) EXPECT_EQ(spheres_without_image(g, p, m, 1e-12), 0) << m.describe();
    for (const GridMap& m : axis_exchanges()) EXPECT_EQ(spheres_without_image(g, p, m, 1e-12), 0) << m.describe();
    // The centre of mass of the sphere centres sits at the grid centre.
    Vec3 mean = Vec3::Zero();
    for (const Vec3& c : p.centers) mean += c;
    mean /= static_cast<double>(p.centers.size());
    EXPECT_LT((mean - (g.origin + 0.5 * g.voxel_size * Vec3(g.nx, g.ny, g.nz))).norm(), 1e-15);
  }
}

// An image with only some symmetries: a sphere cut by a plane z = const (a mirror in x and y,
// the x-y exchange, none in z). The set is symmetric under those and the result does not use
// the others.
TEST(PlacementSymmetry, PartialSymmetryOnly) {
  const int n = 18;
  std::vector<std::uint8_t> occ(n * n * n, 0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const double x = i + 0.5 - 0.5 * n, y = j + 0.5 - 0.5 * n, z = k + 0.5 - 0.5 * n;
        occ[(i * n + j) * n + k] = x * x + y * y + z * z <= 0.25 * n * n && z <= 4.0;
      }
  // Pad: the cut leaves empty layers at the top; the symmetry is about the occupied box.
  const VoxelGrid g = VoxelGrid::make(n, n, n, 1e-3, Vec3::Zero(), occ);
  GridMap mx, my, ex;
  mx.flip[0] = true;
  my.flip[1] = true;
  ex.from = {{1, 0, 2}};
  ASSERT_TRUE(grid_is_invariant(g, mx) && grid_is_invariant(g, my) && grid_is_invariant(g, ex));
  for (double sp : {30.0, 85.0}) {
    const SpherePacking p = place_spheres(g, medial(sp));
    EXPECT_EQ(spheres_without_image(g, p, mx, 1e-12), 0) << sp;
    EXPECT_EQ(spheres_without_image(g, p, my, 1e-12), 0) << sp;
    EXPECT_EQ(spheres_without_image(g, p, ex, 1e-12), 0) << sp;
  }
}

// The symmetry is about the occupied voxels, not the grid: the same solid padded unevenly gives
// the same spheres, moved by the padding.
TEST(PlacementSymmetry, UnevenPaddingMovesTheSpheresOnly) {
  const VoxelGrid g = Shape::ellipsoid(Vec3(0.03, 0.02, 0.015)).voxelize(16);
  const int px = 3, py = 0, pz = 5;  // voxels added before, and 1 after, along each axis
  const int nx = g.nx + px + 1, ny = g.ny + py + 1, nz = g.nz + pz + 1;
  std::vector<std::uint8_t> occ(static_cast<std::size_t>(nx) * ny * nz, 0);
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j < g.ny; ++j)
      for (int k = 0; k < g.nz; ++k) occ[((i + px) * ny + (j + py)) * nz + (k + pz)] = g.at(i, j, k);
  const Vec3 shift = g.voxel_size * Vec3(px, py, pz);
  const VoxelGrid padded = VoxelGrid::make(nx, ny, nz, g.voxel_size, g.origin - shift, occ);
  for (double sp : {30.0, 85.0}) {
    const SpherePacking a = place_spheres(g, medial(sp));
    const SpherePacking b = place_spheres(padded, medial(sp));
    ASSERT_EQ(a.radii.size(), b.radii.size()) << sp;
    for (std::size_t s = 0; s < a.radii.size(); ++s) {
      ASSERT_EQ(a.radii[s], b.radii[s]) << s;
      ASSERT_LT((a.centers[s] - b.centers[s]).norm(), 1e-12) << s;
    }
  }
}

// The spacing rule with symmetry: spheres of different orbits obey s min(r_i, r_j); two
// images of one candidate (which the rule accepts together) may be closer, but are distinct
// voxel centres. On an image without symmetry every pair obeys the rule.
TEST(PlacementSymmetry, SpacingRuleBetweenOrbits) {
  const VoxelGrid sym = Shape::ellipsoid(Vec3(0.03, 0.025, 0.02)).voxelize(16);
  std::vector<GridMap> maps;
  for (int flips = 1; flips < 8; ++flips) {
    GridMap m;
    for (int a = 0; a < 3; ++a) m.flip[a] = (flips >> a) & 1;
    ASSERT_TRUE(grid_is_invariant(sym, m));
    maps.push_back(m);
  }
  // The same ellipsoid with one surface voxel off the axes removed (the top one of the column
  // (nx/2 + 2, ny/2 + 1)): no symmetry left, the occupied bounding box unchanged.
  VoxelGrid asym = sym;
  {
    const int i = sym.nx / 2 + 2, j = sym.ny / 2 + 1;
    int k = sym.nz - 1;
    while (!sym.at(i, j, k)) --k;
    asym.occupied[asym.index(i, j, k)] = 0;
  }
  for (const GridMap& m : maps) ASSERT_FALSE(grid_is_invariant(asym, m));

  for (double sp : {30.0, 85.0, 100.0}) {
    for (const VoxelGrid* g : std::vector<const VoxelGrid*>{&sym, &asym}) {
      const SpherePacking p = place_spheres(*g, medial(sp));
      const double h = g->voxel_size;
      double worst = std::numeric_limits<double>::infinity(), worst_images = worst;
      int image_pairs = 0;
      for (std::size_t i = 0; i < p.radii.size(); ++i)
        for (std::size_t j = i + 1; j < p.radii.size(); ++j) {
          const double d = (p.centers[i] - p.centers[j]).norm();
          bool images = false;
          if (g == &sym && p.radii[i] == p.radii[j])
            for (const GridMap& m : maps)
              images = images || (map_point(*g, m, p.centers[i]) - p.centers[j]).norm() < 1e-12;
          if (images) {
            worst_images = std::min(worst_images, d);
            ++image_pairs;
          } else {
            worst = std::min(worst, d / std::min(p.radii[i], p.radii[j]));
          }
        }
      EXPECT_GE(worst, sp / 100.0 * (1.0 - 1e-12)) << "sparsity " << sp << (g == &sym ? " symmetric" : " asymmetric");
      if (g == &sym) {
        EXPECT_GT(image_pairs, 0);
        EXPECT_GE(worst_images, h * (1.0 - 1e-12));
      }
    }
  }
}
