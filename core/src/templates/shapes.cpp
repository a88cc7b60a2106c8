// Analytic solids: validated constructors, exact volume and mass properties, inside test,
// voxelisation and surface samples.
#include "clumpdem/shapes.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "clumpdem/error.hpp"
#include "clumpdem/progress.hpp"

namespace clumpdem {

namespace {

void check_length(double v, const char* what, const char* shape) {
  if (!(v > 0.0) || !std::isfinite(v)) fail(shape, " ", what, " must be positive and finite (got ", v, " m)");
}

constexpr double kMaxSamples = 5e7;  // refuse spacings that would give more surface samples

void check_spacing(double spacing, double area) {
  if (!(spacing > 0.0) || !std::isfinite(spacing))
    fail("surface sample spacing must be positive and finite (got ", spacing, " m)");
  if (area / (spacing * spacing) > kMaxSamples)
    fail("surface sample spacing ", spacing, " m is too fine: about ", area / (spacing * spacing), " samples (at most ",
         kMaxSamples, ")");
}

// Number of intervals of about `spacing` on a length (at least 1).
int divisions(double length, double spacing) { return std::max(1, static_cast<int>(std::lround(length / spacing))); }

void push(SurfaceSamples& s, const Vec3& p, const Vec3& n, double area) {
  s.points.push_back(p);
  s.normals.push_back(n);
  s.areas.push_back(area);
}

// Gauss-Legendre nodes and weights on [-1, 1], 5 points (Abramowitz & Stegun, table 25.4).
constexpr int kGauss = 5;
constexpr std::array<double, kGauss> kGaussX = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                                                0.9061798459386640};
constexpr std::array<double, kGauss> kGaussW = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                                0.4786286704993665, 0.2369268850561891};

// Ramanujan's approximation of the perimeter of an ellipse with semi-axes a, b (only used to
// choose sample counts).
double ellipse_perimeter(double a, double b) {
  return M_PI * (3.0 * (a + b) - std::sqrt((3.0 * a + b) * (a + 3.0 * b)));
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Constructors and simple queries.

Shape Shape::sphere(double radius) {
  check_length(radius, "radius", "sphere");
  Shape s;
  s.kind = Kind::sphere;
  s.size = Vec3::Constant(radius);
  return s;
}

Shape Shape::ellipsoid(const Vec3& semi_axes) {
  for (int i = 0; i < 3; ++i) {
    if (!(semi_axes[i] > 0.0) || !std::isfinite(semi_axes[i]))
      fail("ellipsoid semi-axes must be positive and finite (got ", fmt(semi_axes), " m)");
  }
  Shape s;
  s.kind = Kind::ellipsoid;
  s.size = semi_axes;
  return s;
}

Shape Shape::box(const Vec3& edges) {
  for (int i = 0; i < 3; ++i) {
    if (!(edges[i] > 0.0) || !std::isfinite(edges[i]))
      fail("box edges must be positive and finite (got ", fmt(edges), " m)");
  }
  Shape s;
  s.kind = Kind::box;
  s.size = edges;
  return s;
}

Shape Shape::cylinder(double radius, double length) {
  check_length(radius, "radius", "cylinder");
  check_length(length, "length", "cylinder");
  Shape s;
  s.kind = Kind::cylinder;
  s.size = Vec3(radius, radius, length);
  return s;
}

bool Shape::inside(const Vec3& p) const {
  switch (kind) {
    case Kind::sphere:
      return p.squaredNorm() <= size[0] * size[0];
    case Kind::ellipsoid:
      return p.cwiseQuotient(size).squaredNorm() <= 1.0;
    case Kind::box:
      return std::fabs(p[0]) <= 0.5 * size[0] && std::fabs(p[1]) <= 0.5 * size[1] && std::fabs(p[2]) <= 0.5 * size[2];
    case Kind::cylinder:
      return p[0] * p[0] + p[1] * p[1] <= size[0] * size[0] && std::fabs(p[2]) <= 0.5 * size[2];
  }
  return false;
}

Vec3 Shape::half_extent() const {
  switch (kind) {
    case Kind::sphere:
    case Kind::ellipsoid:
      return size;
    case Kind::box:
      return 0.5 * size;
    case Kind::cylinder:
      return Vec3(size[0], size[1], 0.5 * size[2]);
  }
  return size;
}

double Shape::volume() const {
  switch (kind) {
    case Kind::sphere:
    case Kind::ellipsoid:
      return 4.0 / 3.0 * M_PI * size[0] * size[1] * size[2];
    case Kind::box:
      return size[0] * size[1] * size[2];
    case Kind::cylinder:
      return M_PI * size[0] * size[0] * size[2];
  }
  return 0.0;
}

// Textbook moments of inertia of homogeneous solids (e.g. Goldstein, Classical Mechanics).
MassProperties Shape::mass_properties(double density) const {
  if (!(density > 0.0) || !std::isfinite(density))
    fail("density must be positive and finite (got ", density, " kg/m^3)");
  MassProperties mp;
  mp.mass = density * volume();
  mp.center_of_mass = Vec3::Zero();
  const double m = mp.mass;
  const double a = size[0], b = size[1], c = size[2];
  Vec3 d = Vec3::Zero();
  switch (kind) {
    case Kind::sphere:
    case Kind::ellipsoid:  // I_x = m (b^2 + c^2) / 5 (a sphere: 2/5 m r^2)
      d = Vec3(b * b + c * c, a * a + c * c, a * a + b * b) * (m / 5.0);
      break;
    case Kind::box:  // I_x = m (b^2 + c^2) / 12, edges a, b, c
      d = Vec3(b * b + c * c, a * a + c * c, a * a + b * b) * (m / 12.0);
      break;
    case Kind::cylinder:  // I_x = I_y = m (3 r^2 + L^2) / 12, I_z = m r^2 / 2
      d = Vec3(m * (3.0 * a * a + c * c) / 12.0, m * (3.0 * a * a + c * c) / 12.0, 0.5 * m * a * a);
      break;
  }
  mp.inertia = Mat3(d.asDiagonal());
  return mp;
}

// ---------------------------------------------------------------------------------------
// Voxelisation: cubic voxels of size (largest extent) / dim, n_axis = ceil(extent / size)
// voxels per axis (1e-9 slack against round-off), the grid centred on the shape, a voxel
// occupied when its centre is inside.
std::array<int, 3> Shape::voxel_dims(int dim) const {
  if (dim < 1 || dim > 1024) fail("voxelisation dim must be in [1, 1024] (got ", dim, ")");
  const Vec3 extent = 2.0 * half_extent();
  const double vs = extent.maxCoeff() / dim;
  std::array<int, 3> n;
  for (int a = 0; a < 3; ++a) n[a] = std::max(1, static_cast<int>(std::ceil(extent[a] / vs - 1e-9)));
  return n;
}

VoxelGrid Shape::voxelize(int dim) const {
  const std::array<int, 3> n = voxel_dims(dim);
  const double vs = 2.0 * half_extent().maxCoeff() / dim;
  const Vec3 origin = -0.5 * vs * Vec3(n[0], n[1], n[2]);
  std::vector<std::uint8_t> occ(static_cast<std::size_t>(n[0]) * n[1] * n[2], 0);
  std::size_t idx = 0;
  for (int i = 0; i < n[0]; ++i, progress_tick(i, n[0]))
    for (int j = 0; j < n[1]; ++j)
      for (int k = 0; k < n[2]; ++k, ++idx) occ[idx] = inside(origin + vs * Vec3(i + 0.5, j + 0.5, k + 0.5)) ? 1 : 0;
  return VoxelGrid::make(n[0], n[1], n[2], vs, origin, std::move(occ));
}

// ---------------------------------------------------------------------------------------
// Surface samples.
//
// sphere:    bands of equal colatitude width, a point at each band's mid-height, points evenly
//            spread in longitude; areas exact (a zone of height dz has area 2 pi r dz).
// box:       each face cut into a grid of about spacing x spacing cells, a point at each cell
//            centre; areas exact.
// cylinder:  the side cut into rings and arcs, the caps into concentric annuli (area-median
//            radius) and arcs; areas exact.
// ellipsoid: parametric (theta, phi) patches, the polar axis the smallest semi-axis for
//            oblate-like shapes (a_mid^2 >= a_max a_min), else the largest; bands of about
//            equal meridian arc length and about spacing arcs per band; the point is the
//            patch's parametric centre, the normal the gradient (x/a^2, y/b^2, z/c^2), and the
//            area the patch integral of |r_theta x r_phi| by composite 5-point Gauss-Legendre
//            quadrature. The surface area has no elementary closed form; the quadrature uses at
//            least 32 ceil(a_max / a_min) sub-intervals over [0, pi] in theta and
//            32 ceil(equatorial ratio) over [0, 2 pi] in phi (each capped at 4096): the
//            integrand is analytic with its nearest complex singularity about a_min / a_max
//            away (theta: the rim or the tips) and (smaller / larger equatorial semi-axis) away
//            (phi), so the composite rule converges geometrically; the sum of the areas matches
//            Legendre's elliptic-integral formula to ~1e-13 relative for aspect ratios up to
//            ~100 (checked in tests/core/mass), and degrades slowly beyond ~4096 / 32.
SurfaceSamples Shape::surface_samples(double spacing) const {
  SurfaceSamples s;
  switch (kind) {
    case Kind::sphere: {
      const double r = size[0];
      check_spacing(spacing, 4.0 * M_PI * r * r);
      // Bands of equal colatitude width (about spacing along the meridian), exact band area
      // 2 pi r (z0 - z1), the point at the band's mid-height (the centroid height of a zone).
      const int nb = divisions(M_PI * r, spacing);
      for (int i = 0; i < nb; ++i) {
        const double z0 = r * std::cos(M_PI * i / nb), z1 = r * std::cos(M_PI * (i + 1) / nb);
        const double zm = 0.5 * (z0 + z1);
        const double rho = std::sqrt(std::max(0.0, r * r - zm * zm));
        const int nphi = divisions(2.0 * M_PI * rho, spacing);
        const double area = 2.0 * M_PI * r * (z0 - z1) / nphi;
        const double shift = (i % 2) ? 0.5 : 0.0;
        for (int j = 0; j < nphi; ++j) {
          const double phi = 2.0 * M_PI * (j + 0.5 + shift) / nphi;
          const Vec3 p(rho * std::cos(phi), rho * std::sin(phi), zm);
          push(s, p, p / p.norm(), area);
        }
      }
      break;
    }
    case Kind::box: {
      const Vec3 e = size;
      check_spacing(spacing, 2.0 * (e[0] * e[1] + e[1] * e[2] + e[0] * e[2]));
      for (int ax = 0; ax < 3; ++ax) {
        const int u = (ax + 1) % 3, v = (ax + 2) % 3;
        const int nu = divisions(e[u], spacing), nv = divisions(e[v], spacing);
        const double area = e[u] * e[v] / (static_cast<double>(nu) * nv);
        for (int side = -1; side <= 1; side += 2) {
          Vec3 n = Vec3::Zero();
          n[ax] = side;
          for (int i = 0; i < nu; ++i)
            for (int j = 0; j < nv; ++j) {
              Vec3 p;
              p[ax] = 0.5 * side * e[ax];
              p[u] = -0.5 * e[u] + e[u] * (i + 0.5) / nu;
              p[v] = -0.5 * e[v] + e[v] * (j + 0.5) / nv;
              push(s, p, n, area);
            }
        }
      }
      break;
    }
    case Kind::cylinder: {
      const double r = size[0], len = size[2];
      check_spacing(spacing, 2.0 * M_PI * r * r + 2.0 * M_PI * r * len);
      // Side.
      const int nz = divisions(len, spacing), nphi = divisions(2.0 * M_PI * r, spacing);
      const double side_area = 2.0 * M_PI * r * len / (static_cast<double>(nz) * nphi);
      for (int i = 0; i < nz; ++i) {
        const double z = -0.5 * len + len * (i + 0.5) / nz;
        const double shift = (i % 2) ? 0.5 : 0.0;
        for (int j = 0; j < nphi; ++j) {
          const double phi = 2.0 * M_PI * (j + 0.5 + shift) / nphi;
          const Vec3 n(std::cos(phi), std::sin(phi), 0.0);
          push(s, Vec3(r * n[0], r * n[1], z), n, side_area);
        }
      }
      // Caps: annuli of equal width, points at the area-median radius.
      const int nr = divisions(r, spacing);
      for (int cap = -1; cap <= 1; cap += 2) {
        const Vec3 n(0.0, 0.0, cap);
        for (int i = 0; i < nr; ++i) {
          const double r0 = r * i / nr, r1 = r * (i + 1) / nr;
          const double rm = std::sqrt(0.5 * (r0 * r0 + r1 * r1));
          const int na = divisions(2.0 * M_PI * rm, spacing);
          const double area = M_PI * (r1 * r1 - r0 * r0) / na;
          if (na == 1) {
            push(s, Vec3(0.0, 0.0, 0.5 * cap * len), n, area);
            continue;
          }
          for (int j = 0; j < na; ++j) {
            const double phi = 2.0 * M_PI * (j + 0.5) / na;
            push(s, Vec3(rm * std::cos(phi), rm * std::sin(phi), 0.5 * cap * len), n, area);
          }
        }
      }
      break;
    }
    case Kind::ellipsoid: {
      // Semi-axes sorted, amax >= amid >= amin (ties by axis index).
      std::array<int, 3> order = {0, 1, 2};
      std::sort(order.begin(), order.end(),
                [&](int x, int y) { return size[x] > size[y] || (size[x] == size[y] && x < y); });
      const double amax = size[order[0]], amid = size[order[1]], amin = size[order[2]];
      // Rough area (Knud Thomsen, p = 1.6075) for the sample-count check only.
      const double pp = 1.6075;
      const double rough =
          4.0 * M_PI *
          std::pow((std::pow(amax * amid, pp) + std::pow(amax * amin, pp) + std::pow(amid * amin, pp)) / 3.0, 1.0 / pp);
      check_spacing(spacing, rough);
      // Local parametrisation X = a sin(t) cos(p), Y = b sin(t) sin(p), Z = c cos(t), with
      // perm[l] the global axis of local axis l. The polar axis is the smallest semi-axis
      // (oblate-like shapes, amid^2 >= amax amin) or the largest (prolate-like): then the
      // theta direction needs ~amax/amin resolution and phi only ~amax/amid or ~amid/amin.
      std::array<int, 3> perm;
      if (amid * amid >= amax * amin)
        perm = {order[0], order[1], order[2]};
      else
        perm = {order[1], order[2], order[0]};
      const double a = size[perm[0]], b = size[perm[1]], c = size[perm[2]];
      const double a2 = a * a, b2 = b * b, c2 = c * c;
      // |r_theta x r_phi| = sin(t) sqrt(b^2 c^2 sin^2(t) cos^2(p) + a^2 c^2 sin^2(t) sin^2(p) + a^2 b^2 cos^2(t)).
      auto jac = [&](double t, double p) {
        const double st = std::sin(t), ct = std::cos(t), sp = std::sin(p), cp = std::cos(p);
        return st * std::sqrt(st * st * (b2 * c2 * cp * cp + a2 * c2 * sp * sp) + a2 * b2 * ct * ct);
      };
      // Bands of about equal meridian arc length (meridian of the mean equatorial radius).
      const double re = std::sqrt(0.5 * (a2 + b2));
      constexpr int kArc = 4096;
      std::vector<double> arc(kArc + 1, 0.0);
      for (int i = 0; i < kArc; ++i) {
        const double t = M_PI * (i + 0.5) / kArc;
        arc[i + 1] =
            arc[i] + M_PI / kArc * std::sqrt(re * re * std::cos(t) * std::cos(t) + c2 * std::sin(t) * std::sin(t));
      }
      const int nb = divisions(arc[kArc], spacing);
      std::vector<double> tb(nb + 1);
      tb[0] = 0.0;
      tb[nb] = M_PI;
      for (int i = 1, k = 0; i < nb; ++i) {
        const double target = arc[kArc] * i / nb;
        while (arc[k + 1] < target) ++k;
        const double f = (target - arc[k]) / (arc[k + 1] - arc[k]);
        tb[i] = M_PI * (k + f) / kArc;
      }
      // Quadrature resolution (sub-intervals over the full theta and phi ranges).
      const int kt = static_cast<int>(std::min(4096.0, 32.0 * std::ceil(amax / amin)));
      const int kp = static_cast<int>(std::min(4096.0, 32.0 * std::ceil(std::max(a, b) / std::min(a, b))));
      for (int i = 0; i < nb; ++i) {
        const double t0 = tb[i], t1 = tb[i + 1], tm = 0.5 * (t0 + t1);
        const int nphi = divisions(ellipse_perimeter(a * std::sin(tm), b * std::sin(tm)), spacing);
        const int st = std::max(1, static_cast<int>(std::ceil(kt * (t1 - t0) / M_PI)));
        const int sp = std::max(1, (kp + nphi - 1) / nphi);
        const double shift = (i % 2) ? 0.5 : 0.0;
        for (int j = 0; j < nphi; ++j) {
          const double p0 = 2.0 * M_PI * (j + shift) / nphi, p1 = 2.0 * M_PI * (j + 1 + shift) / nphi;
          const double pm = 0.5 * (p0 + p1);
          // Patch area by composite Gauss-Legendre in theta and phi.
          double area = 0.0;
          const double ht = (t1 - t0) / st, hp = (p1 - p0) / sp;
          for (int it = 0; it < st; ++it)
            for (int ip = 0; ip < sp; ++ip) {
              const double tc = t0 + (it + 0.5) * ht, pc = p0 + (ip + 0.5) * hp;
              double sub = 0.0;
              for (int gt = 0; gt < kGauss; ++gt)
                for (int gp = 0; gp < kGauss; ++gp)
                  sub += kGaussW[gt] * kGaussW[gp] * jac(tc + 0.5 * ht * kGaussX[gt], pc + 0.5 * hp * kGaussX[gp]);
              area += sub * 0.25 * ht * hp;
            }
          // Point at the parametric centre, normal from the gradient (x/a^2, y/b^2, z/c^2).
          const Vec3 local(a * std::sin(tm) * std::cos(pm), b * std::sin(tm) * std::sin(pm), c * std::cos(tm));
          Vec3 p, g;
          for (int l = 0; l < 3; ++l) p[perm[l]] = local[l];
          for (int l = 0; l < 3; ++l) g[l] = p[l] / (size[l] * size[l]);
          push(s, p, g / g.norm(), area);
        }
      }
      break;
    }
  }
  return s;
}

std::string Shape::describe() const {
  std::ostringstream os;
  os.precision(6);
  switch (kind) {
    case Kind::sphere:
      os << "sphere radius " << size[0] << " m";
      break;
    case Kind::ellipsoid:
      os << "ellipsoid " << fmt(size) << " m";
      break;
    case Kind::box:
      os << "box " << fmt(size) << " m";
      break;
    case Kind::cylinder:
      os << "cylinder radius " << size[0] << " m length " << size[2] << " m";
      break;
  }
  return os.str();
}

}  // namespace clumpdem
