// Voxel images: validation, voxel-exact mass properties, the exact Euclidean distance
// transform and the boundary faces.
#include "clumpdem/voxel_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "clumpdem/error.hpp"
#include "clumpdem/progress.hpp"

namespace clumpdem {

VoxelGrid VoxelGrid::make(int nx, int ny, int nz, double voxel_size, const Vec3& origin,
                          std::vector<std::uint8_t> occupied) {
  // Shape and size.
  if (nx <= 0 || ny <= 0 || nz <= 0) fail("voxel grid shape must be positive (got ", nx, " x ", ny, " x ", nz, ")");
  if (!(voxel_size > 0.0) || !std::isfinite(voxel_size))
    fail("voxel size must be positive and finite (got ", voxel_size, " m)");
  if (!origin.allFinite()) fail("voxel grid origin must be finite (got ", fmt(origin), ")");
  // nx * ny * nz without overflow (and small enough to index).
  const std::size_t max_n = std::numeric_limits<std::size_t>::max();
  const std::size_t sx = static_cast<std::size_t>(nx), sy = static_cast<std::size_t>(ny),
                    sz = static_cast<std::size_t>(nz);
  if (sx > max_n / sy || sx * sy > max_n / sz)
    fail("voxel grid ", nx, " x ", ny, " x ", nz, " is too large (voxel count overflows)");
  const std::size_t total = sx * sy * sz;
  // A voxel size whose volumes or second moments (up to count h^3 (n h)^2; one voxel's own,
  // h^5 / 6) overflow or underflow a double: refused here, not as an infinite or zero mass later.
  const double extent = static_cast<double>(std::max({nx, ny, nz})) * voxel_size;
  const double cell_volume = voxel_size * voxel_size * voxel_size;
  if (!(cell_volume * voxel_size * voxel_size >= std::numeric_limits<double>::min()) ||
      !std::isfinite(static_cast<double>(total) * cell_volume * extent * extent))
    fail("voxel size ", voxel_size, " m of a ", nx, " x ", ny, " x ", nz,
         " grid: its volume and moments of inertia are not representable as doubles (the size is in metres)");
  if (occupied.size() != total)
    fail("voxel grid occupied flags: expected nx * ny * nz = ", total, " entries, got ", occupied.size());
  // At least one occupied voxel.
  if (std::none_of(occupied.begin(), occupied.end(), [](std::uint8_t v) { return v != 0; }))
    fail("voxel grid is empty (no occupied voxel)");
  VoxelGrid g;
  g.nx = nx;
  g.ny = ny;
  g.nz = nz;
  g.voxel_size = voxel_size;
  g.origin = origin;
  g.occupied = std::move(occupied);
  return g;
}

std::size_t VoxelGrid::count() const {
  return static_cast<std::size_t>(
      std::count_if(occupied.begin(), occupied.end(), [](std::uint8_t v) { return v != 0; }));
}

double VoxelGrid::volume() const { return static_cast<double>(count()) * voxel_size * voxel_size * voxel_size; }

MassProperties VoxelGrid::mass_properties(double density) const {
  if (!(density > 0.0) || !std::isfinite(density))
    fail("density must be positive and finite (got ", density, " kg/m^3)");
  if (count() == 0) fail("voxel grid is empty (no occupied voxel)");
  // Sums over occupied voxels of the integer indices (i + 1/2 etc.), in voxel units about the
  // grid's centre so that the central moments do not cancel badly.
  const double cx = 0.5 * nx, cy = 0.5 * ny, cz = 0.5 * nz;
  double n = 0.0;
  Vec3 s1 = Vec3::Zero();
  Mat3 s2 = Mat3::Zero();
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        if (!occupied[index(i, j, k)]) continue;
        const Vec3 p(i + 0.5 - cx, j + 0.5 - cy, k + 0.5 - cz);
        n += 1.0;
        s1 += p;
        s2 += p * p.transpose();
      }
  // Centre and central second moments of the voxel centres (voxel units).
  const Vec3 c = s1 / n;
  const Mat3 p2 = s2 - n * c * c.transpose();
  // Inertia per unit mass of voxel: point-mass part plus each cube's a^2/6 (a = 1 here).
  Mat3 j = p2.trace() * Mat3::Identity() - p2 + Mat3::Identity() * (n / 6.0);
  const double a = voxel_size;
  const double mvox = density * a * a * a;
  MassProperties mp;
  mp.mass = mvox * n;
  mp.center_of_mass = origin + a * (c + Vec3(cx, cy, cz));
  mp.inertia = mvox * a * a * j;
  return mp;
}

namespace {

// Felzenszwalb & Huttenlocher, "Distance transforms of sampled functions", Theory of
// Computing 8 (2012): the 1-D squared distance transform as the lower envelope of parabolas
// d(q) = min_p ((q - p)^2 + f(p)). f is given in `f` (n values, +inf allowed), the result is
// written to `d`; v, z are work arrays of sizes n and n + 1.
void edt_1d(const double* f, double* d, int n, int* v, double* z) {
  const double inf = std::numeric_limits<double>::infinity();
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f[q] == inf) continue;  // a parabola at infinity never enters the envelope
    if (k < 0) {
      k = 0;
      v[0] = q;
      z[0] = -inf;
      z[1] = inf;
      continue;
    }
    double s;
    for (;;) {
      const int p = v[k];
      s = ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * (q - p));
      if (s <= z[k] && k > 0) {
        --k;
        continue;
      }
      break;
    }
    if (s <= z[k]) {  // k == 0 and the new parabola dominates everywhere
      v[0] = q;
      z[0] = -inf;
      z[1] = inf;
      continue;
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = inf;
  }
  if (k < 0) {
    for (int q = 0; q < n; ++q) d[q] = inf;
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[j + 1] < q) ++j;
    const double dq = q - v[j];
    d[q] = dq * dq + f[v[j]];
  }
}

}  // namespace

std::vector<double> VoxelGrid::distance_transform() const {
  // Squared distances (voxel units) computed in place in the result: +inf at occupied voxels,
  // 0 at empty ones (the feature set), then one 1-D transform per line along z, y and x. Each
  // line is padded with one empty voxel at both ends, which is exactly the grid padded by an
  // empty layer: after the z pass the padding layers in x and y are still all zero, and the
  // padding in z never enters the y and x passes of interior voxels.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> g(occupied.size(), 0.0);
  for (std::size_t i = 0; i < occupied.size(); ++i)
    if (occupied[i]) g[i] = inf;
  const int nmax = std::max(nx, std::max(ny, nz)) + 2;
  std::vector<double> f(nmax), d(nmax), z(nmax + 1);
  std::vector<int> v(nmax);
  // One padded line of n voxels starting at g[start], stride `stride`.
  auto line = [&](std::size_t start, std::size_t stride, int n) {
    f[0] = 0.0;
    f[n + 1] = 0.0;
    for (int q = 0; q < n; ++q) f[q + 1] = g[start + q * stride];
    edt_1d(f.data(), d.data(), n + 2, v.data(), z.data());
    for (int q = 0; q < n; ++q) g[start + q * stride] = d[q + 1];
  };
  const double rows = static_cast<double>(nx) + nx + ny;  // progress: one tick per row of lines
  for (int i = 0; i < nx; ++i, progress_tick(i, rows))
    for (int j = 0; j < ny; ++j) line(index(i, j, 0), 1, nz);
  for (int i = 0; i < nx; ++i, progress_tick(nx + i, rows))
    for (int k = 0; k < nz; ++k) line(index(i, 0, k), static_cast<std::size_t>(nz), ny);
  for (int j = 0; j < ny; ++j, progress_tick(2.0 * nx + j, rows))
    for (int k = 0; k < nz; ++k) line(index(0, j, k), static_cast<std::size_t>(ny) * nz, nx);
  // Square root, metres (empty voxels stay 0).
  for (double& x : g) x = voxel_size * std::sqrt(x);
  return g;
}

SurfaceSamples VoxelGrid::boundary_samples() const {
  SurfaceSamples s;
  const double a = voxel_size;
  const double area = a * a;
  static const int dirs[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
  // One sample per face between an occupied voxel and an empty one (or the outside).
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        if (!occupied[index(i, j, k)]) continue;
        const Vec3 c = center(i, j, k);
        for (const auto& dd : dirs) {
          if (at(i + dd[0], j + dd[1], k + dd[2])) continue;
          const Vec3 n(dd[0], dd[1], dd[2]);
          s.points.push_back(c + 0.5 * a * n);
          s.normals.push_back(n);
          s.areas.push_back(area);
        }
      }
  return s;
}

}  // namespace clumpdem
