// Voxelising a closed triangle mesh (TriangleMesh::voxelize, clumpdem/mesh.hpp): which voxel
// columns each triangle crosses, decided with the exact predicates of mesh_predicates.cpp.
#include "clumpdem/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "clumpdem/error.hpp"
#include "clumpdem/progress.hpp"
#include "mesh_internal.hpp"

namespace clumpdem {

using namespace mesh_internal;

std::array<int, 3> TriangleMesh::voxel_dims(int dim) const {
  if (dim < 1 || dim > 1024) fail("voxelize: dim must be in [1, 1024] (got ", dim, ")");
  const Aabb box = bounds();
  const Vec3 ext = box.upper - box.lower;
  const double emax = ext.maxCoeff();
  if (!std::isfinite(emax) || !(emax > 0.0)) fail("voxelize: the mesh's bounding box must be finite and non-empty");
  const double h = emax / dim;
  std::array<int, 3> n;
  for (int a = 0; a < 3; ++a) {
    n[a] = ext[a] == emax ? dim : std::max(1, static_cast<int>(std::ceil(ext[a] / h - 1e-9)));
    n[a] = std::min(n[a], dim);
  }
  return n;
}

VoxelGrid TriangleMesh::voxelize(int dim) const {
  const std::array<int, 3> n = voxel_dims(dim);
  check_closed();
  const Aabb box = bounds();
  const double h = (box.upper - box.lower).maxCoeff() / dim;
  const Vec3 centre = 0.5 * (box.lower + box.upper);
  Vec3 origin;
  for (int a = 0; a < 3; ++a) origin[a] = centre[a] - 0.5 * h * n[a];
  const int nx = n[0], ny = n[1], nz = n[2];
  std::vector<double> cx(nx), cy(ny);
  for (int i = 0; i < nx; ++i) cx[i] = origin[0] + h * (i + 0.5);
  for (int j = 0; j < ny; ++j) cy[j] = origin[1] + h * (j + 0.5);

  // Crossings of the vertical line through each column centre (x_i, y_j) with the triangles.
  // A triangle is crossed when the point (x_i + e2, y_j + e3) lies strictly inside its (x, y)
  // projection, for infinitesimals 1 >> e2 >> e3 > 0 (simulation of simplicity: on a projected
  // edge line the sign of an edge function is that of its x-derivative, then its y-derivative),
  // so a line through an edge or vertex is counted once per sheet of surface and vertical
  // triangles never. Each crossing carries +1 (entering, outward normal pointing down) or -1.
  struct Hit {
    int column;
    double z;
    int delta;
  };
  std::vector<Hit> hits;
  auto column_range = [&](double lo, double hi, double o, int count, int& first, int& last) {
    first = static_cast<int>(std::ceil((lo - o) / h - 0.5)) - 1;
    last = static_cast<int>(std::floor((hi - o) / h - 0.5)) + 1;
    first = std::max(first, 0);
    last = std::min(last, count - 1);
  };
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    if ((t & 1023) == 0) progress_tick(static_cast<double>(t), 2.0 * static_cast<double>(triangles.size()));
    const auto& tr = triangles[t];
    Vec3 p0 = vertices[tr[0]], p1 = vertices[tr[1]], p2 = vertices[tr[2]];
    const int s = orient2d(p0[0], p0[1], p1[0], p1[1], p2[0], p2[1]);
    if (s == 0) continue;  // vertical
    const int delta = s > 0 ? -1 : +1;
    if (s < 0) std::swap(p1, p2);  // counter-clockwise in projection
    const double zmin = std::min({p0[2], p1[2], p2[2]}), zmax = std::max({p0[2], p1[2], p2[2]});
    int i0, i1, j0, j1;
    column_range(std::min({p0[0], p1[0], p2[0]}), std::max({p0[0], p1[0], p2[0]}), origin[0], nx, i0, i1);
    column_range(std::min({p0[1], p1[1], p2[1]}), std::max({p0[1], p1[1], p2[1]}), origin[1], ny, j0, j1);
    const Vec3* e[3] = {&p0, &p1, &p2};
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j) {
        const double px = cx[i], py = cy[j];
        bool inside = true;
        double w[3];
        for (int k = 0; k < 3 && inside; ++k) {
          const Vec3& a = *e[k];
          const Vec3& b = *e[(k + 1) % 3];
          int o = orient2d(a[0], a[1], b[0], b[1], px, py);
          if (o == 0) o = a[1] != b[1] ? sgn(a[1] - b[1]) : sgn(b[0] - a[0]);
          inside = o > 0;
          // Barycentric weight of the vertex opposite edge k.
          w[(k + 2) % 3] = (a[0] - px) * (b[1] - py) - (a[1] - py) * (b[0] - px);
        }
        if (!inside) continue;
        const double wsum = w[0] + w[1] + w[2];
        double z = p0[2];
        if (wsum != 0.0) z = p0[2] + (w[1] * (p1[2] - p0[2]) + w[2] * (p2[2] - p0[2])) / wsum;
        z = std::min(std::max(z, zmin), zmax);
        hits.push_back({i * ny + j, z, delta});
      }
  }
  // Group by column (counting sort), then sort each column's crossings by height.
  const std::size_t ncol = static_cast<std::size_t>(nx) * ny;
  std::vector<std::size_t> start(ncol + 1, 0);
  for (const Hit& hh : hits) ++start[hh.column + 1];
  for (std::size_t c = 0; c < ncol; ++c) start[c + 1] += start[c];
  std::vector<std::pair<double, int>> sorted(hits.size());
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (const Hit& hh : hits) sorted[fill[hh.column]++] = {hh.z, hh.delta};
  }
  std::vector<std::uint8_t> occ(ncol * nz, 0);
  for (std::size_t c = 0; c < ncol; ++c) {
    if ((c & 1023) == 0) progress_tick(static_cast<double>(ncol + c), 2.0 * static_cast<double>(ncol));
    auto first = sorted.begin() + static_cast<std::ptrdiff_t>(start[c]);
    auto last = sorted.begin() + static_cast<std::ptrdiff_t>(start[c + 1]);
    std::sort(first, last);
    // A centre exactly on a crossing counts as above it (the query point is raised by an
    // infinitesimal e1 >> e2): surface points belong to the solid when the solid is above them.
    int wind = 0;
    auto it = first;
    for (int k = 0; k < nz; ++k) {
      const double zc = origin[2] + h * (k + 0.5);
      while (it != last && it->first <= zc) wind += (it++)->second;
      occ[c * nz + k] = wind > 0 ? 1 : 0;
    }
    for (; it != last; ++it) wind += it->second;
    if (wind != 0) {
      const int i = static_cast<int>(c / ny), j = static_cast<int>(c % ny);
      throw std::runtime_error("voxelize: the vertical line at x = " + std::to_string(cx[i]) +
                               ", y = " + std::to_string(cy[j]) +
                               " enters and leaves the mesh an unequal number of times (internal error)");
    }
  }
  if (std::find(occ.begin(), occ.end(), std::uint8_t{1}) == occ.end())
    fail("voxelize: no voxel centre of the ", nx, " x ", ny, " x ", nz, " grid (voxel size ", h,
         " m) lies inside the mesh; the solid is thinner than a voxel, use a larger dim (got ", dim, ")");
  return VoxelGrid::make(nx, ny, nz, h, origin, std::move(occ));
}

}  // namespace clumpdem
