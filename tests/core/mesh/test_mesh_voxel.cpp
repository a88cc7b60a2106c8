// TriangleMesh::voxelize (grid geometry, exact occupancy where rays run through vertices, edges
// and faces, convergence) and surface_samples; timings on a 20k-triangle mesh.
#include <cstdio>

#include "mesh_fixtures.hpp"

using namespace meshfx;
using clumpdem::TriangleMesh;
using clumpdem::Vec3;
using clumpdem::VoxelGrid;

namespace {

std::size_t occupied_count(const VoxelGrid& g) {
  std::size_t n = 0;
  for (auto o : g.occupied) n += o != 0;
  return n;
}

bool staircase(int i, int j, int k) { return k < 1 + (i + 2 * j) / 3; }  // monotone terrain, heights 1..5
bool notched(int i, int j, int k) {                                      // a block with a notch and a tunnel
  if (i == 2 && k >= 3) return false;
  if (j == 1 && k == 1 && i >= 1) return false;
  return true;
}

}  // namespace

TEST(MeshVoxel, GridCoversTheBoundingBox) {
  const VoxelGrid g = box(Vec3(1, 2, 3), Vec3(3, 3, 3.5)).voxelize(8);
  EXPECT_EQ(g.nx, 8);
  EXPECT_EQ(g.ny, 4);
  EXPECT_EQ(g.nz, 2);
  EXPECT_DOUBLE_EQ(g.voxel_size, 0.25);
  EXPECT_LT((g.origin - Vec3(1, 2, 3)).norm(), 1e-15);
  EXPECT_EQ(occupied_count(g), 64u);
  // Extents that are no multiple of the voxel: the grid is centred on the box.
  const VoxelGrid h = box(Vec3(0, 0, 0), Vec3(1, 0.3, 0.35)).voxelize(10);
  EXPECT_EQ(h.nx, 10);
  EXPECT_EQ(h.ny, 3);
  EXPECT_EQ(h.nz, 4);
  EXPECT_NEAR(h.origin[2], 0.175 - 0.2, 1e-15);
  EXPECT_EQ(occupied_count(h), 10u * 3u * 4u);  // centres at z = 0.025, ..., 0.325: all inside
  // One voxel.
  const VoxelGrid one = box().voxelize(1);
  EXPECT_EQ(one.nx * one.ny * one.nz, 1);
  EXPECT_EQ(occupied_count(one), 1u);
}

TEST(MeshVoxel, ExactOccupancyWhenRaysHitVerticesEdgesAndFaces) {
  // Polycubes on the integer lattice, every unit face split into four triangles about its
  // centre. At dims where voxel centres fall on lattice lines and planes, columns run exactly
  // through vertices and edges, and centres lie exactly on faces. The rule: a centre on the
  // surface is inside iff the solid lies just above it (then +x, then +y), which for a union of
  // lattice cells means: inside iff the cell at floor(centre) is occupied.
  struct Case {
    const char* name;
    bool (*occ)(int, int, int);
    int n;
  };
  for (const Case& c : {Case{"staircase", staircase, 4}, Case{"notched", notched, 4}}) {
    const TriangleMesh m = polycube(c.occ, c.n);
    ASSERT_NO_THROW(m.check_closed()) << c.name;
    auto cell = [&](double x) { return static_cast<int>(std::floor(x)); };
    for (int dim = 1; dim <= 12; ++dim) {
      const VoxelGrid g = m.voxelize(dim);
      std::size_t mismatches = 0, count = 0;
      for (int i = 0; i < g.nx; ++i)
        for (int j = 0; j < g.ny; ++j)
          for (int k = 0; k < g.nz; ++k) {
            const Vec3 p = g.center(i, j, k);
            const int a = cell(p[0]), b = cell(p[1]), d = cell(p[2]);
            const bool expected = a >= 0 && b >= 0 && d >= 0 && a < c.n && b < c.n && d < c.n && c.occ(a, b, d);
            mismatches += expected != g.at(i, j, k);
            count += expected;
          }
      EXPECT_EQ(mismatches, 0u) << c.name << " dim " << dim;
      EXPECT_EQ(occupied_count(g), count) << c.name << " dim " << dim;
    }
  }
}

TEST(MeshVoxel, StepWithFacesThroughVoxelCentres) {
  // An L-shaped prism: [0,4] x [0,4] x [0,2.5] plus [1.5,4] x [0,4] x [2.5,4]. With dim 4 the
  // centres are at 0.5, 1.5, 2.5, 3.5: the face z = 2.5 (solid below) and the face x = 1.5
  // (solid at +x) pass through centres. Expected: column x = 0.5 holds z = 0.5, 1.5 (2 x 4),
  // x = 1.5 is full (the solid is at +x), x = 2.5, 3.5 are full: 8 + 16 + 32 = 56.
  const double xs[6] = {0, 4, 4, 1.5, 1.5, 0}, zs[6] = {0, 0, 4, 4, 2.5, 2.5};
  TriangleMesh m;
  for (int y = 0; y <= 4; y += 4)
    for (int k = 0; k < 6; ++k) m.vertices.emplace_back(xs[k], y, zs[k]);
  // Caps: the L hexagon in four triangles (the orientation of the whole is fixed by outward()).
  const int cap[4][3] = {{0, 1, 4}, {1, 2, 3}, {1, 3, 4}, {0, 4, 5}};
  for (const auto& t : cap) {
    m.triangles.push_back({t[0], t[2], t[1]});              // y = 0, normal -y
    m.triangles.push_back({6 + t[0], 6 + t[1], 6 + t[2]});  // y = 4, normal +y
  }
  for (int k = 0; k < 6; ++k) {
    const int a = k, b = (k + 1) % 6;
    m.triangles.push_back({a, b, 6 + b});
    m.triangles.push_back({a, 6 + b, 6 + a});
  }
  m = outward(m);
  ASSERT_NO_THROW(m.check_closed());
  EXPECT_DOUBLE_EQ(m.volume(), 4 * (4 * 2.5 + 2.5 * 1.5));
  const VoxelGrid g = m.voxelize(4);
  EXPECT_EQ(occupied_count(g), 56u);
  EXPECT_FALSE(g.at(0, 0, 2));
  EXPECT_TRUE(g.at(1, 0, 2));
  EXPECT_TRUE(g.at(1, 3, 3));
  EXPECT_FALSE(g.at(0, 3, 3));
}

TEST(MeshVoxel, CavityIsEmpty) {
  const TriangleMesh m = merged({box(Vec3::Zero(), Vec3::Constant(4)), flipped(box(Vec3::Ones(), Vec3::Constant(3)))});
  EXPECT_EQ(occupied_count(m.voxelize(4)), 64u - 8u);
  EXPECT_EQ(occupied_count(m.voxelize(8)), 512u - 64u);
  EXPECT_DOUBLE_EQ(m.volume(), 64.0 - 8.0);
}

TEST(MeshVoxel, VolumeConvergesForSphereAndTorus) {
  const TriangleMesh sphere = transformed(icosphere(4, 1.0), some_rotation(), Vec3(0.1, 0.2, 0.3));
  const TriangleMesh ring = transformed(torus(1.0, 0.35, 96, 48), some_rotation(), Vec3(-2, 0, 1));
  for (const TriangleMesh* m : {&sphere, &ring}) {
    // The error is not monotone in dim (voxel centres cross the surface irregularly) but falls
    // at least like 1 / dim: within 0.5 / dim here (measured: 4.7e-2, 1.7e-2, 7.8e-3, 1.1e-3
    // for the sphere, 5.0e-2, 6.2e-3, 7.1e-4, 7.8e-4 for the torus).
    const double exact = m->volume();
    double first = 0, last = 0;
    for (int dim : {8, 16, 32, 64}) {
      const VoxelGrid g = m->voxelize(dim);
      const double err = std::abs(g.volume() - exact) / exact;
      std::printf("  voxel volume dim %3d: relative error %.2e\n", dim, err);
      EXPECT_LT(err, 0.5 / dim) << "dim " << dim;
      (dim == 8 ? first : last) = err;
    }
    EXPECT_LT(last, first / 10);
    EXPECT_LT(last, 0.005);
  }
}

TEST(MeshVoxel, BadInput) {
  expect_invalid([] { box().voxelize(0); }, {"dim", "[1, 1024]", "got 0"});
  expect_invalid([] { box().voxelize(1025); }, {"dim", "1025"});
  expect_invalid([] { box().voxelize(-3); }, {"dim"});
  TriangleMesh open = box();
  open.triangles.pop_back();
  expect_invalid([&] { open.voxelize(8); }, {"not closed"});  // check_closed runs first
  expect_invalid([] { flipped(box()).voxelize(8); }, {"inside out"});
  // Thin walls and no centre inside them.
  const TriangleMesh shell =
      merged({box(Vec3::Zero(), Vec3::Constant(4)), flipped(box(Vec3::Constant(0.1), Vec3::Constant(3.9)))});
  expect_invalid([&] { shell.voxelize(2); }, {"no voxel centre", "larger dim"});
  EXPECT_GT(occupied_count(shell.voxelize(40)), 0u);
}

TEST(MeshSamples, CubeSamples) {
  const TriangleMesh m = box(Vec3(-1, 0, 2), Vec3(0, 1, 3));
  const auto s = m.surface_samples(0.3);
  // Each triangle's longest edge sqrt(2) -> 5 parts, 25 sub-triangles.
  ASSERT_EQ(s.points.size(), 12u * 25u);
  ASSERT_EQ(s.normals.size(), s.points.size());
  ASSERT_EQ(s.areas.size(), s.points.size());
  double area = 0, flux = 0;
  Vec3 sum_n = Vec3::Zero();
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    area += s.areas[i];
    sum_n += s.areas[i] * s.normals[i];
    flux += s.areas[i] * s.points[i].dot(s.normals[i]) / 3.0;  // divergence theorem: volume
    EXPECT_NEAR(s.normals[i].norm(), 1.0, 1e-15);
    const Vec3 p = s.points[i] - Vec3(-0.5, 0.5, 2.5);
    EXPECT_NEAR(p.cwiseAbs().maxCoeff(), 0.5, 1e-15);  // on the surface
    // Outward: the normal is the axis of the face the point is on.
    int axis;
    p.cwiseAbs().maxCoeff(&axis);
    EXPECT_NEAR(s.normals[i][axis], p[axis] > 0 ? 1.0 : -1.0, 1e-15);
  }
  EXPECT_NEAR(area, 6.0, 1e-13);
  EXPECT_LT(sum_n.norm(), 1e-13);
  EXPECT_NEAR(flux, 1.0, 1e-13);
  // A spacing above every edge: one sample per triangle, at its centroid.
  EXPECT_EQ(m.surface_samples(10.0).points.size(), 12u);
}

TEST(MeshSamples, SphereSamplesAreSpacedAndIntegrateExactly) {
  const TriangleMesh m = icosphere(2, 2.0);
  const double spacing = 0.1;
  const auto s = m.surface_samples(spacing);
  double area = 0, flux = 0, mesh_area = 0;
  for (const auto& t : m.triangles)
    mesh_area += 0.5 * (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]).norm();
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    area += s.areas[i];
    flux += s.areas[i] * s.points[i].dot(s.normals[i]) / 3.0;
    EXPECT_GT(s.points[i].dot(s.normals[i]), 0.0);  // outward
  }
  EXPECT_NEAR(area, mesh_area, 1e-12 * mesh_area);
  EXPECT_NEAR(flux, m.volume(), 1e-12 * m.volume());
  // About `spacing` apart: the mean area per sample is at most that of a triangle of edge spacing.
  EXPECT_LT(area / s.points.size(), std::sqrt(3.0) / 4.0 * spacing * spacing);
  EXPECT_GT(area / s.points.size(), 0.25 * std::sqrt(3.0) / 4.0 * spacing * spacing);
  expect_invalid([&] { m.surface_samples(0.0); }, {"spacing"});
  expect_invalid([&] { m.surface_samples(-1.0); }, {"spacing"});
  expect_invalid([&] { m.surface_samples(1e-9); }, {"too small"});
}

// Large meshes are checked and voxelised correctly; how fast is measured by the shapes benchmark
// (benchmarks/shapes.cpp, figures in docs/performance.md), not here.
TEST(MeshLarge, TwentyThousandTriangles) {
  const TriangleMesh m = transformed(icosphere(5, 0.01), some_rotation(), Vec3(0.5, 0.25, -1.0));
  ASSERT_EQ(m.triangles.size(), 20480u);
  m.check_closed();
  const VoxelGrid g = m.voxelize(64);
  EXPECT_NEAR(g.volume(), m.volume(), 0.01 * m.volume());

  // A flat-faced mesh with many coplanar neighbours (exact predicates on the slow path).
  const TriangleMesh flat = polycube([](int, int, int) { return true; }, 30);
  EXPECT_EQ(flat.triangles.size(), 21600u);
  flat.check_closed();
  EXPECT_NEAR(flat.volume(), 30.0 * 30.0 * 30.0, 1e-9);
}
