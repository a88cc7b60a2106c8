// TriangleMesh::check_closed: valid solids pass; holes, non-manifold edges and vertices, flipped
// and inside-out meshes, degenerate triangles, self-intersections and badly nested shells fail
// with a message naming the problem.
#include "mesh_fixtures.hpp"

using namespace meshfx;
using clumpdem::TriangleMesh;
using clumpdem::Vec3;

namespace {

void expect_check_error(const TriangleMesh& m, const std::vector<std::string>& parts) {
  expect_invalid([&] { m.check_closed(); }, parts);
}

// Heights of a monotone terrain (no two columns touch along an edge only).
bool staircase(int i, int j, int k) { return k < 1 + (i + 2 * j) / 3; }

}  // namespace

TEST(MeshCheck, ValidSolidsPass) {
  EXPECT_NO_THROW(box().check_closed());
  EXPECT_NO_THROW(tetrahedron(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)).check_closed());
  EXPECT_NO_THROW(icosphere(3).check_closed());
  EXPECT_NO_THROW(torus(2.0, 0.5, 48, 24).check_closed());
  EXPECT_NO_THROW(polycube(staircase, 4).check_closed());  // many coplanar neighbours
  EXPECT_NO_THROW(transformed(polycube(staircase, 4), some_rotation(), Vec3(1e3, -2e3, 5e2)).check_closed());
  // Two separate solids, a solid with a cavity, and an island inside the cavity.
  EXPECT_NO_THROW(merged({box(), box(Vec3(2, 0, 0), Vec3(3, 1, 1))}).check_closed());
  EXPECT_NO_THROW(
      merged({box(Vec3::Zero(), Vec3::Constant(4)), flipped(box(Vec3::Ones(), Vec3::Constant(3)))}).check_closed());
  EXPECT_NO_THROW(merged({box(Vec3::Zero(), Vec3::Constant(6)), flipped(box(Vec3::Ones(), Vec3::Constant(5))),
                          box(Vec3::Constant(2), Vec3::Constant(4))})
                      .check_closed());
}

TEST(MeshCheck, EmptyAndBadIndices) {
  expect_check_error(TriangleMesh{}, {"no triangles"});
  TriangleMesh m = box();
  m.triangles[3][1] = 8;
  expect_check_error(m, {"index 8 out of range"});
  m = box();
  m.vertices[2][1] = std::nan("");
  expect_check_error(m, {"not finite"});
}

TEST(MeshCheck, OpenMesh) {
  TriangleMesh m = box();
  m.triangles.erase(m.triangles.begin() + 5);
  expect_check_error(m, {"mesh is not closed", "belongs to 1 triangle"});
}

TEST(MeshCheck, NonManifoldEdge) {
  // Two tetrahedra sharing the edge (0,0,0)-(1,0,0): four triangles on it.
  TriangleMesh a = tetrahedron(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1));
  TriangleMesh b = tetrahedron(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, -1, 0), Vec3(0, 0, -1));
  TriangleMesh m = a;
  // Weld b's first two vertices onto a's.
  m.vertices.push_back(b.vertices[2]);
  m.vertices.push_back(b.vertices[3]);
  for (auto t : b.triangles) {
    for (int& k : t) k = k < 2 ? k : k + 2;
    m.triangles.push_back(t);
  }
  expect_check_error(m, {"edge (0, 0, 0)-(1, 0, 0)", "belongs to 4 triangles", "non-manifold"});
}

TEST(MeshCheck, NonManifoldVertex) {
  // Two cubes sharing only the corner (1, 1, 1).
  TriangleMesh a = box(), b = box(Vec3::Ones(), Vec3::Constant(2));
  TriangleMesh m = a;
  for (int i = 1; i < 8; ++i) m.vertices.push_back(b.vertices[i]);
  for (auto t : b.triangles) {
    for (int& k : t) k = k == 0 ? 7 : k + 7;
    m.triangles.push_back(t);
  }
  expect_check_error(m, {"not a manifold", "vertex (1, 1, 1)"});
}

TEST(MeshCheck, FlippedTriangle) {
  TriangleMesh m = box();
  std::swap(m.triangles[4][1], m.triangles[4][2]);
  expect_check_error(m, {"inconsistently oriented", "same direction"});
}

TEST(MeshCheck, InsideOut) {
  expect_check_error(flipped(box()), {"inside out", "negative"});
  expect_check_error(flipped(icosphere(2)), {"inside out"});
  // An inside-out shell that is not a cavity (the total volume is still positive).
  expect_check_error(merged({box(Vec3::Zero(), Vec3::Constant(3)), flipped(box(Vec3(5, 0, 0), Vec3(6, 1, 1)))}),
                     {"inside out", "is not a cavity"});
}

TEST(MeshCheck, DegenerateTriangle) {
  // Tetrahedron with the edge a-b split at its midpoint m on one side only; the zero-area
  // triangle (a, b, m) closes the surface.
  const Vec3 a(0, 0, 0), b(2, 0, 0), c(0, 2, 0), d(0, 0, 2), mid(1, 0, 0);
  TriangleMesh m;
  m.vertices = {a, b, c, d, mid};
  // Outward faces of (a, b, c, d): (a,c,b), (a,b,d), (a,d,c), (b,c,d); split (a,b,d) at mid.
  m.triangles = {{0, 2, 1}, {0, 4, 3}, {4, 1, 3}, {0, 3, 2}, {1, 2, 3}, {0, 1, 4}};
  expect_check_error(m, {"degenerate triangle", "zero area", "(2, 0, 0)"});
  // A repeated index.
  TriangleMesh r = box();
  r.triangles[0][1] = r.triangles[0][0];
  expect_check_error(r, {"degenerate triangle"});
}

TEST(MeshCheck, TwoInterpenetratingCubes) {
  expect_check_error(merged({box(), box(Vec3::Constant(0.5), Vec3::Constant(1.5))}), {"self-intersects", "triangles"});
  // Touching counts as intersecting: two cubes sharing a face position but not its vertices.
  expect_check_error(merged({box(), box(Vec3(1, 0, 0), Vec3(2, 1, 1))}), {"self-intersects"});
  // And merely touching at one corner point.
  expect_check_error(merged({box(), box(Vec3::Ones(), Vec3::Constant(2))}), {"self-intersects"});
}

TEST(MeshCheck, VertexPulledThroughTheOppositeFace) {
  TriangleMesh s = icosphere(2);
  int top = 0;
  for (int i = 0; i < static_cast<int>(s.vertices.size()); ++i)
    if (s.vertices[i][2] > s.vertices[top][2]) top = i;
  s.vertices[top] = Vec3(0.01, 0.02, -1.3);
  ASSERT_GT(s.volume(), 0.0);
  expect_check_error(s, {"self-intersects"});

  // A slab with a 4 x 4 grid on its top; the centre top vertex pushed below the bottom.
  TriangleMesh slab = polycube([](int, int, int k) { return k == 0; }, 4);
  int centre = -1;
  for (int i = 0; i < static_cast<int>(slab.vertices.size()); ++i)
    if (slab.vertices[i] == Vec3(2, 2, 1)) centre = i;
  ASSERT_GE(centre, 0);
  slab.vertices[centre] = Vec3(2, 2, -0.5);
  expect_check_error(slab, {"self-intersects"});
}

TEST(MeshCheck, FanWrappingTwiceAroundAVertex) {
  // A vertex whose eight triangles wind twice around it (a helical fan), closed by a cone to
  // a second apex: only triangles sharing the apex v (or w) cross each other.
  TriangleMesh m;
  m.vertices.push_back(Vec3(0, 0, 0));  // v
  const int n = 8;
  for (int k = 0; k < n; ++k) {
    const double a = 4 * M_PI * k / n;
    m.vertices.push_back(Vec3(std::cos(a), std::sin(a), 0.1 * k));
  }
  m.vertices.push_back(Vec3(0, 0, -5));  // w
  for (int k = 0; k < n; ++k) {
    const int p = 1 + k, q = 1 + (k + 1) % n;
    m.triangles.push_back({0, p, q});
    m.triangles.push_back({n + 1, q, p});
  }
  m = outward(m);
  expect_check_error(m, {"self-intersects"});
}

TEST(MeshCheck, FlatAndFoldedShells) {
  // A pillow of two triangles back to back: closed but flat.
  TriangleMesh p;
  p.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  p.triangles = {{0, 1, 2}, {0, 2, 1}};
  expect_check_error(p, {"no volume"});
  expect_check_error(merged({box(Vec3(0, 0, 5), Vec3(1, 1, 6)), p}), {"self-intersects"});  // coincident triangles
  // A flat "tetrahedron" with its fourth vertex in the plane of the others.
  expect_check_error(merged({box(Vec3(0, 0, 5), Vec3(1, 1, 6)),
                             tetrahedron(Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 2, 0), Vec3(0.5, 0.5, 0))}),
                     {"self-intersects"});
}

TEST(MeshCheck, NestedShells) {
  // A cube inside another, both outward: the inner volume would count twice.
  expect_check_error(merged({box(Vec3::Zero(), Vec3::Constant(3)), box(Vec3::Ones(), Vec3::Constant(2))}),
                     {"overlapping shells", "same orientation"});
  // A cavity inside a cavity lies in empty space: inside out.
  expect_check_error(merged({box(Vec3::Zero(), Vec3::Constant(7)), flipped(box(Vec3::Ones(), Vec3::Constant(6))),
                             flipped(box(Vec3::Constant(2), Vec3::Constant(5)))}),
                     {"inside out", "not a cavity"});
}
