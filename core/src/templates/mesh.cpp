// Closed triangle meshes (clumpdem/mesh.hpp), one file a job: mesh_read.cpp (STL ASCII and
// binary, OBJ), mesh_check.cpp (closure / orientation / self-intersection checks),
// mesh_voxelize.cpp (voxelisation) and mesh_predicates.cpp (the exact predicates these decide
// with); mesh_internal.hpp declares what they share. This file: bounds, volume, exact mass
// properties and surface samples.
#include "clumpdem/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "clumpdem/error.hpp"
#include "mesh_internal.hpp"

namespace clumpdem {
namespace mesh_internal {

void check_indices(const TriangleMesh& m) {
  const long long nv = static_cast<long long>(m.vertices.size());
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int i = m.triangles[t][k];
      if (i < 0 || i >= nv) fail("mesh triangle ", t, " has vertex index ", i, " out of range (", nv, " vertices)");
    }
}

// Volume, first and second moments of the solid relative to a reference point `r`, as sums of
// signed tetrahedra (r, a, b, c): for the tetrahedron (0, a, b, c) with D = a . (b x c),
// volume D/6, int x dV = D/24 (a + b + c), int x x^T dV = D/120 (a a^T + b b^T + c c^T + s s^T),
// s = a + b + c (Tonon 2004, J. Math. Stat. 1:8; Blow & Binstock 2004, "How to find the inertia
// tensor (or other mass properties) of a 3D solid body represented by a triangle mesh").
Moments moments(const TriangleMesh& m, const Vec3& r, bool want_second) {
  double v = 0.0;
  Vec3 f = Vec3::Zero();
  Mat3 s2 = Mat3::Zero();
  for (const auto& t : m.triangles) {
    const Vec3 a = m.vertices[t[0]] - r, b = m.vertices[t[1]] - r, c = m.vertices[t[2]] - r;
    const double det = a.dot(b.cross(c));
    v += det;
    if (!want_second) continue;
    const Vec3 s = a + b + c;
    f += det * s;
    s2 += det * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  Moments out;
  out.volume = v / 6.0;
  out.first = f / 24.0;
  out.second = s2 / 120.0;
  return out;
}

// Reference point for the tetrahedra: the centre of the bounding box (exact for boxes, and
// close to the centroid so the sums do not cancel).
Vec3 reference_point(const TriangleMesh& m) {
  const Aabb b = m.bounds();
  return 0.5 * (b.lower + b.upper);
}

}  // namespace mesh_internal

using namespace mesh_internal;

Aabb TriangleMesh::bounds() const {
  // Of the vertices the triangles use (an OBJ may list stray ones); of all vertices otherwise.
  Aabb b{Vec3::Constant(std::numeric_limits<double>::infinity()),
         Vec3::Constant(-std::numeric_limits<double>::infinity())};
  bool any = false;
  const int nv = static_cast<int>(vertices.size());
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k)
      if (t[k] >= 0 && t[k] < nv) {
        b.lower = b.lower.cwiseMin(vertices[t[k]]);
        b.upper = b.upper.cwiseMax(vertices[t[k]]);
        any = true;
      }
  if (!any) {
    if (vertices.empty()) fail("mesh has no vertices: its bounding box is undefined");
    for (const Vec3& v : vertices) {
      b.lower = b.lower.cwiseMin(v);
      b.upper = b.upper.cwiseMax(v);
    }
  }
  return b;
}

double TriangleMesh::volume() const {
  if (triangles.empty()) return 0.0;
  check_indices(*this);
  return moments(*this, reference_point(*this), false).volume;
}

MassProperties TriangleMesh::mass_properties(double density) const {
  if (!(density > 0.0) || !std::isfinite(density))
    fail("mesh mass properties: density must be positive and finite (got ", density, " kg/m^3)");
  if (triangles.empty()) fail("mesh mass properties: the mesh has no triangles");
  check_indices(*this);
  for (const Vec3& v : vertices)
    if (!v.allFinite()) fail("mesh mass properties: the mesh has a non-finite vertex ", fmt(v));
  const Vec3 r = reference_point(*this);
  const Moments mo = moments(*this, r, true);
  if (!(mo.volume > 0.0))
    fail("mesh mass properties: signed volume ", mo.volume,
         " m^3 is not positive (the mesh is inside out, open or flat)");
  const Vec3 d = mo.first / mo.volume;                           // centre of mass relative to r
  const Mat3 cov = mo.second - mo.volume * (d * d.transpose());  // int (x-c)(x-c)^T dV
  MassProperties mp;
  mp.mass = density * mo.volume;
  mp.center_of_mass = r + d;
  Mat3 inertia = density * (cov.trace() * Mat3::Identity() - cov);
  mp.inertia = 0.5 * (inertia + inertia.transpose());
  return mp;
}

SurfaceSamples TriangleMesh::surface_samples(double spacing) const {
  if (!(spacing > 0.0) || !std::isfinite(spacing))
    fail("surface samples: spacing must be positive and finite (got ", spacing, " m)");
  check_indices(*this);
  // Each triangle is cut into n^2 congruent sub-triangles (edges split in n equal parts,
  // n = ceil(longest edge / spacing)), one sample at the centroid of each.
  std::vector<long long> parts(triangles.size(), 0);
  double total = 0.0;
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const Vec3 &a = vertices[triangles[t][0]], &b = vertices[triangles[t][1]], &c = vertices[triangles[t][2]];
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    if (!std::isfinite(longest)) fail("surface samples: triangle ", t, " has a non-finite vertex");
    if ((b - a).cross(c - a).norm() == 0.0) continue;  // zero area: no samples
    const double nd = std::max(1.0, std::ceil(longest / spacing));
    total += nd * nd;
    if (total > 2e8)
      fail("surface samples: spacing ", spacing, " m is too small for this mesh (more than 2e8 samples)");
    parts[t] = static_cast<long long>(nd);
  }
  SurfaceSamples out;
  out.points.reserve(static_cast<std::size_t>(total));
  out.normals.reserve(static_cast<std::size_t>(total));
  out.areas.reserve(static_cast<std::size_t>(total));
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const long long nd = parts[t];
    if (nd == 0) continue;
    const Vec3 &a = vertices[triangles[t][0]], &b = vertices[triangles[t][1]], &c = vertices[triangles[t][2]];
    const Vec3 u = b - a, v = c - a;
    const Vec3 cr = u.cross(v);
    const Vec3 normal = cr.normalized();
    const double area = 0.5 * cr.norm() / static_cast<double>(nd * nd);
    const double inv = 1.0 / (3.0 * static_cast<double>(nd));
    for (long long i = 0; i < nd; ++i)
      for (long long j = 0; i + j < nd; ++j) {
        // Upward sub-triangle (i, j), (i+1, j), (i, j+1): centroid at ((3i+1), (3j+1)) / 3n.
        const double ui = static_cast<double>(3 * i), vj = static_cast<double>(3 * j);
        out.points.push_back(a + (ui + 1) * inv * u + (vj + 1) * inv * v);
        out.normals.push_back(normal);
        out.areas.push_back(area);
        if (i + j + 2 <= nd) {
          // Downward sub-triangle (i+1, j), (i, j+1), (i+1, j+1): centroid ((3i+2), (3j+2)) / 3n.
          out.points.push_back(a + (ui + 2) * inv * u + (vj + 2) * inv * v);
          out.normals.push_back(normal);
          out.areas.push_back(area);
        }
      }
  }
  return out;
}

}  // namespace clumpdem
