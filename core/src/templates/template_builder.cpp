// Building clump templates from solids (voxel images, meshes, analytic shapes) and sphere lists,
// the quality report of every generated template, and the text exports for YADE and LIGGGHTS.
// What the report's figures mean is documented in docs/templates.md.
#include "clumpdem/template_builder.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <cerrno>
#include <limits>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "clumpdem/error.hpp"
#include "clumpdem/progress.hpp"
#include "clumpdem/text.hpp"
#include "clumpdem/union_mass.hpp"

namespace clumpdem {

namespace {

// Round-trip text of a double (17 significant digits).
std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

MassProperties scaled(const MassProperties& unit, double density) {
  MassProperties mp = unit;
  mp.mass *= density;
  mp.inertia *= density;
  return mp;
}

// Principal moments, ascending.
Vec3 sorted_moments(const MassProperties& mp) {
  Vec3 m;
  Mat3 axes;
  mp.principal(m, axes);
  std::sort(m.data(), m.data() + 3);
  return m;
}

void check_surface(const SurfaceSamples& s, const char* what) {
  if (s.points.empty()) fail(what, " has no surface samples");
  if (s.normals.size() != s.points.size() || s.areas.size() != s.points.size())
    fail(what, ": surface samples need one normal and one area per point (got ", s.points.size(), " points, ",
         s.normals.size(), " normals, ", s.areas.size(), " areas)");
}

void check_body_material(const Material& m) {
  if (m.is_rigid() || !(m.density > 0.0) || !std::isfinite(m.density))
    fail("material '", m.name, "' is rigid or has no finite positive density: a template needs a body material");
  if (m.id == 0) fail("material was not made with Material::make");
}

void check_accuracy(int accuracy) {
  if (accuracy < 1 || accuracy > 12)
    fail("mass accuracy (the union integration's level h) must be in [1, 12] (got ", accuracy, ")");
}

// ---------------------------------------------------------------------------------------
// Nearest-neighbour queries on samples that stand for small surface patches: each sample is
// a disc (centre p, unit normal n, radius rho = sqrt(area / pi)), and the distance from a point
// q to the sampled surface is taken as the distance to the nearest disc,
//   sqrt(z^2 + max(0, l - rho)^2),  z = (q - p).n,  l = |(q - p) - z n|.
// On a smooth surface this is the distance to the tangent plane (no bias of the order of the
// sample spacing, as the plain nearest-point distance has); near an edge it falls back to the
// distance to the disc's rim. The discs' centres are held in a k-d tree (median splits on
// the longest side, boxes of the centres and the largest rho below every node), so that a
// query costs about log(samples) whatever the spread of the samples and wherever q lies: a
// uniform grid costs the empty cells between q and the surface, which made a mesh with a
// long spike take minutes (regressions/obj/timeout-f2d87e621de0). A disc is never nearer to
// q than |q - p| - rho (the triangle inequality in the plane of z and l), so a node whose box
// is farther than the best distance found plus its rho is skipped.
class DiscCloud {
 public:
  DiscCloud(std::vector<Vec3> p, std::vector<Vec3> n, const std::vector<double>& areas)
      : p_(std::move(p)), n_(std::move(n)) {
    rho_.resize(p_.size());
    for (std::size_t i = 0; i < p_.size(); ++i) rho_[i] = std::sqrt(std::max(areas[i], 0.0) / M_PI);
    order_.resize(p_.size());
    std::iota(order_.begin(), order_.end(), std::size_t{0});
    if (!p_.empty()) {
      nodes_.reserve(2 * (p_.size() / kLeaf + 1));
      nodes_.emplace_back();
      build(0, 0, p_.size());
    }
  }

  bool empty() const { return p_.empty(); }

  // Distance from q to the nearest disc, and that disc's index.
  double nearest(const Vec3& q, std::size_t& which) const {
    double best = std::numeric_limits<double>::infinity();
    which = 0;
    visit(
        q, [&](const Node& node, double box) { return box - node.rho < best; },
        [&](std::size_t i) {
          const double d = disc_distance(q, i);
          if (d < best) {
            best = d;
            which = i;
          }
        });
    return best;
  }

  // The surface normal near q: the mean of the sample normals within `radius` of q, weighted
  // by (1 - (d / radius)^2)^2 (on a smooth surface this interpolates between the samples,
  // where the nearest sample's normal alone is off by up to half the angle between samples);
  // the nearest sample's normal when none is that close.
  Vec3 normal_near(const Vec3& q, double radius, std::size_t nearest_sample) const {
    Vec3 sum = Vec3::Zero();
    visit(
        q, [radius](const Node&, double box) { return box < radius; },
        [&](std::size_t i) {
          const double d2 = (q - p_[i]).squaredNorm() / (radius * radius);
          if (d2 < 1.0) sum += (1.0 - d2) * (1.0 - d2) * n_[i];
        });
    const double len = sum.norm();
    return len > 0.0 ? Vec3(sum / len) : n_[nearest_sample];
  }

 private:
  static constexpr std::size_t kLeaf = 8;
  struct Node {
    Vec3 lo, hi;                     // box of the disc centres below
    double rho = 0.0;                // largest disc radius below
    std::size_t begin = 0, end = 0;  // the discs below: order_[begin, end)
    std::size_t child = 0;           // children child, child + 1; 0 for a leaf
  };

  void build(std::size_t at, std::size_t begin, std::size_t end) {
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    double rho = 0.0;
    for (std::size_t k = begin; k < end; ++k) {
      lo = lo.cwiseMin(p_[order_[k]]);
      hi = hi.cwiseMax(p_[order_[k]]);
      rho = std::max(rho, rho_[order_[k]]);
    }
    nodes_[at].lo = lo;
    nodes_[at].hi = hi;
    nodes_[at].rho = rho;
    nodes_[at].begin = begin;
    nodes_[at].end = end;
    if (end - begin <= kLeaf) return;
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    const std::size_t mid = begin + (end - begin) / 2;
    // Ties broken by index: the same tree on every run.
    std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                     [&](std::size_t x, std::size_t y) {
                       return p_[x][axis] < p_[y][axis] || (p_[x][axis] == p_[y][axis] && x < y);
                     });
    const std::size_t child = nodes_.size();
    nodes_[at].child = child;
    nodes_.emplace_back();
    nodes_.emplace_back();
    build(child, begin, mid);
    build(child + 1, mid, end);
  }

  // Depth first from the root through the nodes that `enter(node, distance from q to its box)`
  // accepts, the nearer child first; `fn` on every disc of an accepted leaf. Each box distance
  // is computed once, when its node is pushed.
  template <typename Enter, typename Fn>
  void visit(const Vec3& q, Enter&& enter, Fn&& fn) const {
    if (nodes_.empty()) return;
    struct Pending {
      std::size_t node;
      double distance;
    };
    Pending stack[128];  // the depth is log2(samples / kLeaf) + 1 <= 64
    std::size_t top = 0;
    stack[top++] = {0, box_distance(q, nodes_[0])};
    while (top > 0) {
      const Pending at = stack[--top];
      const Node& node = nodes_[at.node];
      if (!enter(node, at.distance)) continue;
      if (node.child == 0) {
        for (std::size_t k = node.begin; k < node.end; ++k) fn(order_[k]);
        continue;
      }
      const Pending left{node.child, box_distance(q, nodes_[node.child])};
      const Pending right{node.child + 1, box_distance(q, nodes_[node.child + 1])};
      const bool left_first = left.distance <= right.distance;
      stack[top++] = left_first ? right : left;
      stack[top++] = left_first ? left : right;
    }
  }

  static double box_distance(const Vec3& q, const Node& node) {
    return (node.lo - q).cwiseMax(q - node.hi).cwiseMax(0.0).norm();
  }

  double disc_distance(const Vec3& q, std::size_t i) const {
    const Vec3 d = q - p_[i];
    const double z = d.dot(n_[i]);
    const double l = std::sqrt(std::max(d.squaredNorm() - z * z, 0.0));
    const double out = std::max(l - rho_[i], 0.0);
    return std::sqrt(z * z + out * out);
  }

  std::vector<Vec3> p_, n_;
  std::vector<double> rho_;
  std::vector<std::size_t> order_;
  std::vector<Node> nodes_;
};

// The union of the member spheres on a uniform grid of cubic cells (size `cell`): a cell
// wholly inside one sphere is flagged; every other cell lists the spheres whose ball, grown by
// `margin`, meets it. Answers "is q inside a member other than s" and the signed distance
// min_i (|p - c_i| - r_i) (negative inside the union, the exact distance to it outside).
class UnionIndex {
 public:
  // Refuses (std::invalid_argument) lists of more than max_memory bytes, counted before they
  // are allocated.
  UnionIndex(const std::vector<Vec3>& c, const std::vector<double>& r, double cell, double margin, double max_memory)
      : c_(c), r_(r), cell_(cell), margin_(margin) {
    lo_ = Vec3::Constant(std::numeric_limits<double>::infinity());
    Vec3 hi = -lo_;
    for (std::size_t i = 0; i < c.size(); ++i) {
      lo_ = lo_.cwiseMin(c[i] - Vec3::Constant(r[i] + margin));
      hi = hi.cwiseMax(c[i] + Vec3::Constant(r[i] + margin));
    }
    for (int a = 0; a < 3; ++a) dims_[a] = static_cast<int>(std::floor((hi[a] - lo_[a]) / cell_)) + 1;
    const std::size_t total = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
    full_.assign(total, 0);
    start_.assign(total + 1, 0);
    // Larger spheres first in every list: a point inside the union is found inside early.
    std::vector<std::size_t> order(c.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return r[x] > r[y]; });
    std::vector<std::size_t> fill;
    for (int pass = 0; pass < 2; ++pass) {
      if (pass == 1) {
        for (std::size_t k = 0; k < total; ++k) start_[k + 1] += start_[k];
        const double bytes = 8.0 * static_cast<double>(start_[total]) + 9.0 * static_cast<double>(total);
        if (!(bytes <= max_memory))
          fail("template generation: the index of the clump's ", c.size(), " spheres for the quality report needs ",
               bytes / 1073741824.0, " GiB (", start_[total], " entries in ", total,
               " cells), more than max_memory = ", max_memory / 1073741824.0,
               " GiB (use a larger sparsity, or raise max_memory)");
        items_.resize(start_[total]);
        fill.assign(start_.begin(), start_.end() - 1);
      }
      for (std::size_t n = 0; n < order.size(); ++n) {
        if ((n & 255) == 0) progress_tick(static_cast<double>(pass * order.size() + n), 2.0 * order.size());
        const std::size_t s = order[n];
        const double reach = r[s] + margin;
        const Vec3& cs = c[s];
        const int i0 = coord(cs[0] - reach, 0), i1 = coord(cs[0] + reach, 0);
        const int j0 = coord(cs[1] - reach, 1), j1 = coord(cs[1] + reach, 1);
        for (int i = i0; i <= i1; ++i) {
          const double x0 = lo_[0] + cell_ * i - cs[0], x1 = x0 + cell_;
          const double nx = x0 > 0.0 ? x0 : (x1 < 0.0 ? -x1 : 0.0), fx = std::max(std::abs(x0), std::abs(x1));
          for (int j = j0; j <= j1; ++j) {
            const double y0 = lo_[1] + cell_ * j - cs[1], y1 = y0 + cell_;
            const double ny = y0 > 0.0 ? y0 : (y1 < 0.0 ? -y1 : 0.0), fy = std::max(std::abs(y0), std::abs(y1));
            const double rest_near = reach * reach - nx * nx - ny * ny;
            if (rest_near < 0.0) continue;
            const double rz = std::sqrt(rest_near);
            const int k0 = coord(cs[2] - rz, 2), k1 = coord(cs[2] + rz, 2);
            // Cells of the column certainly inside the ball (one cell of slack at each end;
            // the others are classified exactly below).
            int kf0 = k1 + 1, kf1 = k1;
            const double rest_far = r[s] * r[s] - fx * fx - fy * fy;
            if (rest_far > 0.0) {
              const double fz = std::sqrt(rest_far);
              kf0 = static_cast<int>(std::floor((cs[2] - fz - lo_[2]) / cell_)) + 2;
              kf1 = static_cast<int>(std::ceil((cs[2] + fz - lo_[2]) / cell_)) - 3;
              kf0 = std::max(kf0, k0);
              kf1 = std::min(kf1, k1);
            }
            for (int k = k0; k <= k1; ++k) {
              const std::size_t id = flat(i, j, k);
              if (k >= kf0 && k <= kf1) {
                if (pass == 0) full_[id] = 1;
                continue;
              }
              const double z0 = lo_[2] + cell_ * k - cs[2], z1 = z0 + cell_;
              const double nz = z0 > 0.0 ? z0 : (z1 < 0.0 ? -z1 : 0.0), fz = std::max(std::abs(z0), std::abs(z1));
              if (fx * fx + fy * fy + fz * fz < r[s] * r[s]) {
                if (pass == 0) full_[id] = 1;
              } else if (nx * nx + ny * ny + nz * nz <= reach * reach) {
                if (pass == 0)
                  ++start_[id + 1];
                else
                  items_[fill[id]++] = s;
              }
            }
          }
        }
      }
    }
  }

  // Whether q lies strictly inside some member other than `skip` (by more than a round-off).
  bool inside_other(const Vec3& q, std::size_t skip) const {
    std::size_t id;
    if (!cell_of(q, id)) return false;
    if (full_[id]) return true;
    for (std::size_t n = start_[id]; n < start_[id + 1]; ++n) {
      const std::size_t s = items_[n];
      if (s == skip) continue;
      const double rr = r_[s] * (1.0 - 1e-12);
      if ((q - c_[s]).squaredNorm() < rr * rr) return true;
    }
    return false;
  }

  // min_i (|p - c_i| - r_i); any negative value once p is known to be inside.
  double signed_distance(const Vec3& p) const {
    std::size_t id;
    double best = std::numeric_limits<double>::infinity();
    if (cell_of(p, id)) {
      if (full_[id]) return -1.0;
      for (std::size_t n = start_[id]; n < start_[id + 1]; ++n) {
        const std::size_t s = items_[n];
        best = std::min(best, (p - c_[s]).norm() - r_[s]);
      }
      // Every member within `margin` of p is in the list.
      if (best <= margin_) return best;
    }
    for (std::size_t s = 0; s < c_.size(); ++s) best = std::min(best, (p - c_[s]).norm() - r_[s]);
    return best;
  }

 private:
  int coord(double x, int a) const {
    return std::min(std::max(static_cast<int>(std::floor((x - lo_[a]) / cell_)), 0), dims_[a] - 1);
  }
  bool cell_of(const Vec3& q, std::size_t& id) const {
    int ci[3];
    for (int a = 0; a < 3; ++a) {
      const double v = std::floor((q[a] - lo_[a]) / cell_);
      if (!(v >= 0.0 && v < dims_[a])) return false;
      ci[a] = static_cast<int>(v);
    }
    id = flat(ci[0], ci[1], ci[2]);
    return true;
  }
  std::size_t flat(int i, int j, int k) const { return (static_cast<std::size_t>(i) * dims_[1] + j) * dims_[2] + k; }
  const std::vector<Vec3>& c_;
  const std::vector<double>& r_;
  double cell_, margin_;
  Vec3 lo_;
  int dims_[3] = {1, 1, 1};
  std::vector<std::uint8_t> full_;
  std::vector<std::size_t> start_, items_;
};

// Points on the outer surface of the union: each member sphere sampled by a spherical
// Fibonacci lattice (Gonzalez 2010, Math. Geosci. 42:49) at about one point per `area` (m^2),
// keeping the points that lie inside no other member; each kept point stands for
// 4 pi r^2 / N of the surface.
SurfaceSamples union_surface_samples(const std::vector<Vec3>& c, const std::vector<double>& r, double area,
                                     const UnionIndex& index) {
  SurfaceSamples out;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  auto lattice = [&](long k, long n) {
    const double z = 1.0 - (2.0 * k + 1.0) / static_cast<double>(n);
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * static_cast<double>(k);
    return Vec3(rho * std::cos(phi), rho * std::sin(phi), z);
  };
  for (std::size_t s = 0; s < c.size(); ++s) {
    if ((s & 255) == 0) progress_tick(static_cast<double>(s), static_cast<double>(c.size()));
    const double sphere_area = 4.0 * M_PI * r[s] * r[s];
    const long n = std::max(12L, static_cast<long>(std::ceil(sphere_area / area)));
    const double w = sphere_area / static_cast<double>(n);
    for (long k = 0; k < n; ++k) {
      const Vec3 u = lattice(k, n);
      const Vec3 q = c[s] + r[s] * u;
      if (index.inside_other(q, s)) continue;
      out.points.push_back(q);
      out.normals.push_back(u);
      out.areas.push_back(w);
    }
  }
  return out;
}

// Surface deviation (RMS, max) and smoothness of a clump against its source surface
// (definitions in docs/templates.md, "Quality report").
struct SurfaceFigures {
  double rms = 0.0, max = 0.0, smoothness = 0.0;
};

SurfaceFigures surface_figures(const SurfaceSamples& source, const std::vector<Vec3>& c, const std::vector<double>& r,
                               double max_memory) {
  SurfaceFigures f;
  double src_area = 0.0;
  for (double a : source.areas) src_area += a;
  double sphere_area = 0.0;
  for (double x : r) sphere_area += 4.0 * M_PI * x * x;
  // Sample the clump as densely as the source, within 2e7 points over all members and within
  // 256 points per source sample: the members' spheres together have up to about a hundred
  // times the source's area (115 in the tests), but a mesh with a needle (regressions/obj/
  // timeout-f2d87e621de0: 3 spheres of 4 km radius on a 6 m thick spike, 44,000 times the
  // area) would otherwise get millions of samples from a thousand source samples.
  const double src_n = static_cast<double>(source.points.size());
  const double area = std::max({src_area / src_n, sphere_area / 2e7, sphere_area / (256.0 * src_n)});
  const double spacing = std::sqrt(area);
  const double src_spacing = std::sqrt(src_area / static_cast<double>(source.points.size()));
  // The union's index has a cell of 2 spacing over the spheres' bounding box: with spheres
  // much larger than the source's sample spacing (a mesh with a long thin spike) it can be
  // huge; refused up front (a byte and a size_t per cell, and the lists).
  {
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (std::size_t i = 0; i < c.size(); ++i) {
      lo = lo.cwiseMin(c[i] - Vec3::Constant(r[i] + 2.0 * spacing));
      hi = hi.cwiseMax(c[i] + Vec3::Constant(r[i] + 2.0 * spacing));
    }
    double cells = 1.0;
    for (int a = 0; a < 3; ++a) cells *= std::floor((hi[a] - lo[a]) / (2.0 * spacing)) + 1.0;
    // The cells, and the samples: the clump's outer surface about as many as the source's
    // (56 bytes each, and 72 in each nearest-neighbour index).
    const double bytes = 9.0 * cells + 200.0 * static_cast<double>(source.points.size());
    if (!(bytes <= max_memory))
      fail("template generation: comparing the clump of ", r.size(), " spheres with its source surface needs about ",
           bytes / 1073741824.0, " GiB (an index of ", cells, " cells of ", 2.0 * spacing,
           " m over the spheres), more than max_memory = ", max_memory / 1073741824.0,
           " GiB; the spheres are far larger than the source's detail (use a larger dim, or raise max_memory)");
  }
  progress_stage(0.8, 0.82);
  const UnionIndex index(c, r, 2.0 * spacing, 2.0 * spacing, max_memory);
  progress_stage(0.82, 0.84);
  const SurfaceSamples clump = union_surface_samples(c, r, area, index);
  progress_stage(0.84, 1.0);

  const DiscCloud src(source.points, source.normals, source.areas);
  const DiscCloud clp(clump.points, clump.normals, clump.areas);

  double sum_w = 0.0, sum_wd2 = 0.0, sum_a = 0.0, sum_aa2 = 0.0;
  // (a) source samples: outside the union the distance to it is exact, inside it is the
  // distance to the sampled outer surface.
  const double total = static_cast<double>(source.points.size() + clump.points.size());
  for (std::size_t i = 0; i < source.points.size(); ++i) {
    if ((i & 1023) == 0) progress_tick(static_cast<double>(i), total);
    const Vec3& p = source.points[i];
    double d = index.signed_distance(p);
    if (d < 0.0) {
      std::size_t which;
      d = clp.empty() ? -d : clp.nearest(p, which);
    }
    sum_w += source.areas[i];
    sum_wd2 += source.areas[i] * d * d;
    f.max = std::max(f.max, d);
  }
  // (b) the clump's outer surface: distance to the sampled source surface, and the angle
  // between the two outward normals there.
  for (std::size_t i = 0; i < clump.points.size(); ++i) {
    if ((i & 1023) == 0) progress_tick(static_cast<double>(source.points.size() + i), total);
    std::size_t which;
    const double d = src.nearest(clump.points[i], which);
    const Vec3 n_src = src.normal_near(clump.points[i], 2.0 * src_spacing, which);
    const double cosang = std::min(1.0, std::max(-1.0, clump.normals[i].dot(n_src)));
    const double ang = std::acos(cosang);
    sum_w += clump.areas[i];
    sum_wd2 += clump.areas[i] * d * d;
    f.max = std::max(f.max, d);
    sum_a += clump.areas[i];
    sum_aa2 += clump.areas[i] * ang * ang;
  }
  f.rms = sum_w > 0.0 ? std::sqrt(sum_wd2 / sum_w) : 0.0;
  f.smoothness = sum_a > 0.0 ? std::sqrt(sum_aa2 / sum_a) : 0.0;
  return f;
}

std::string mass_source_name(BuildOptions::MassSource m) {
  switch (m) {
    case BuildOptions::MassSource::solid:
      return "solid";
    case BuildOptions::MassSource::union_of_spheres:
      return "union";
  }
  fail("mass source ", static_cast<int>(m), " is unknown (expected solid or union)");
}

std::FILE* open_for_writing(const std::string& path, const char* what) {
  check_no_nul(path, (std::string(what) + ": file name").c_str());
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) fail(what, ": cannot write '", printable_name(path), "': ", std::strerror(errno));
  return f;
}

void close_written(std::FILE* f, const std::string& path, const char* what) {
  const bool bad = std::ferror(f) != 0;
  if (std::fclose(f) != 0 || bad) fail(what, ": writing '", printable_name(path), "' failed");
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Resource limits.

void BuildOptions::validate() const {
  placement.validate();
  check_accuracy(mass_accuracy);
  if (!(max_memory > 0.0)) fail("max_memory must be a positive number of bytes (got ", max_memory, ")");
}

double estimate_build_memory(int nx, int ny, int nz, double occupied, const BuildOptions& o) {
  const double n = static_cast<double>(nx) * ny * nz;
  const double occ = std::min(std::max(occupied, 0.0), n);
  // The flags (and one copy of them), the distance transform (a double per voxel), and per
  // occupied voxel a medial candidate (56 bytes) or, for the surface algorithm, the hole
  // candidates, their centres and bins (64 bytes) with two more size_t per voxel.
  double bytes = 2.0 * n + 8.0 * n;
  if (o.placement.algorithm == PlacementOptions::Algorithm::medial)
    bytes += 56.0 * occ;
  else
    bytes += 16.0 * n + 64.0 * occ;
  // The stopping rule's samples: a byte each, 8 per voxel over the padded grid (1 above 2^28).
  if (o.placement.target_volume_error > 0.0) {
    const double padded = (nx + 2.0) * (ny + 2.0) * (nz + 2.0);
    bytes += padded * 8.0 <= 268435456.0 ? 8.0 * padded : padded;
  }
  // Surface samples of the source (about 24 per occupied voxel on the boundary, 56 bytes each,
  // twice: the samples and the comparison's copy).
  bytes += 2.0 * 56.0 * 24.0 * std::pow(occ, 2.0 / 3.0);
  return bytes;
}

void check_build_memory(const std::string& what, int nx, int ny, int nz, double occupied, const BuildOptions& o) {
  const double bytes = estimate_build_memory(nx, ny, nz, occupied, o);
  if (!(bytes <= o.max_memory))
    fail(what, ": the ", nx, " x ", ny, " x ", nz, " voxel grid (about ", occupied, " occupied voxels) needs about ",
         bytes / 1073741824.0,
         " GiB to build a template (estimate), more than "
         "max_memory = ",
         o.max_memory / 1073741824.0, " GiB; use a smaller dim or raise max_memory");
}

// ---------------------------------------------------------------------------------------
// Solids.

SolidSource solid_from_voxels(const VoxelGrid& grid, const BuildOptions& options) {
  options.validate();
  SolidSource s;
  // make() validates (shape, voxel size, origin, size of the flags, at least one voxel).
  s.grid = VoxelGrid::make(grid.nx, grid.ny, grid.nz, grid.voxel_size, grid.origin, grid.occupied);
  check_build_memory("voxel image", grid.nx, grid.ny, grid.nz, static_cast<double>(s.grid.count()), options);
  progress_stage(0.0, 0.15);
  s.unit_density_mass_properties = s.grid.mass_properties(1.0);
  s.surface = s.grid.boundary_samples();
  s.provenance = {
      {"source", "voxels"},
      {"shape", std::to_string(grid.nx) + " x " + std::to_string(grid.ny) + " x " + std::to_string(grid.nz)},
      {"voxel_size", num(grid.voxel_size)},
      {"dim", std::to_string(std::max({grid.nx, grid.ny, grid.nz}))}};
  return s;
}

SolidSource solid_from_shape(const Shape& shape, int dim, const BuildOptions& options) {
  if (dim < 1) fail("dim (voxels across the bounding box) must be >= 1 (got ", dim, ")");
  options.validate();
  const MassProperties unit = shape.mass_properties(1.0);
  const std::array<int, 3> n = shape.voxel_dims(dim);
  const double h = 2.0 * shape.half_extent().maxCoeff() / dim;
  check_build_memory(shape.describe() + " at dim " + std::to_string(dim), n[0], n[1], n[2], unit.mass / (h * h * h),
                     options);
  SolidSource s;
  progress_stage(0.0, 0.1);
  s.grid = shape.voxelize(dim);
  s.unit_density_mass_properties = unit;
  progress_stage(0.1, 0.15);
  s.surface = shape.surface_samples(0.5 * s.grid.voxel_size);
  check_surface(s.surface, "shape");
  s.provenance = {{"source", "shape"},
                  {"shape", shape.describe()},
                  {"dim", std::to_string(dim)},
                  {"voxel_size", num(s.grid.voxel_size)}};
  return s;
}

SolidSource solid_from_mesh(const TriangleMesh& mesh, int dim, const std::string& source_name,
                            const BuildOptions& options) {
  if (dim < 1) fail("dim (voxels across the bounding box) must be >= 1 (got ", dim, ")");
  options.validate();
  if (mesh.triangles.empty()) fail("mesh '", printable_name(source_name), "' has no triangles");
  const std::array<int, 3> n = mesh.voxel_dims(dim);
  const Aabb box = mesh.bounds();
  const double h = (box.upper - box.lower).maxCoeff() / dim;
  const double n_all = static_cast<double>(n[0]) * n[1] * n[2];
  check_build_memory("mesh '" + printable_name(source_name) + "' at dim " + std::to_string(dim), n[0], n[1], n[2],
                     std::min(std::abs(mesh.volume()) / (h * h * h), n_all), options);
  SolidSource s;
  progress_stage(0.0, 0.1);
  s.grid = mesh.voxelize(dim);  // checks that the mesh is closed first
  s.unit_density_mass_properties = mesh.mass_properties(1.0);
  progress_stage(0.1, 0.15);
  s.surface = mesh.surface_samples(0.5 * s.grid.voxel_size);
  check_surface(s.surface, "mesh");
  s.provenance = {{"source", "mesh"},
                  {"mesh", printable_name(source_name)},
                  {"triangles", std::to_string(mesh.triangles.size())},
                  {"dim", std::to_string(dim)},
                  {"voxel_size", num(s.grid.voxel_size)}};
  return s;
}

// ---------------------------------------------------------------------------------------
// Templates.

TemplatePtr build_template(const SolidSource& solid, const Material& material, const BuildOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  // Input, before any expensive work.
  check_body_material(material);
  options.validate();
  const std::string mass_source = mass_source_name(options.mass_source);
  solid.unit_density_mass_properties.validate();
  check_surface(solid.surface, "source solid");
  const VoxelGrid& g = solid.grid;
  check_build_memory("template generation", g.nx, g.ny, g.nz, static_cast<double>(g.count()), options);

  // Spheres, in the frame of the grid (stages 0.15 to 0.6).
  const SpherePacking packing = place_spheres(solid.grid, options.placement);
  if (packing.radii.empty()) throw std::runtime_error("sphere placement produced no sphere");

  // Both mass properties; the template takes the chosen one.
  const double rho = material.density;
  progress_stage(0.6, 0.8);
  const UnionMassProperties um = union_mass_properties(packing.centers, packing.radii, rho, options.mass_accuracy);
  const MassProperties solid_mp = scaled(solid.unit_density_mass_properties, rho);
  const MassProperties& chosen = options.mass_source == BuildOptions::MassSource::solid ? solid_mp : um.value;
  const TemplatePtr base = Template::from_spheres(packing.centers, packing.radii, material, chosen);

  QualityReport rep;
  rep.valid = true;
  rep.n_spheres = static_cast<int>(packing.radii.size());
  rep.source_volume = solid.unit_density_mass_properties.mass;
  rep.clump_volume = um.volume;
  rep.clump_volume_error_bound = um.volume_error_bound;
  rep.volume_error = (rep.clump_volume - rep.source_volume) / rep.source_volume;
  rep.source_principal_inertia = sorted_moments(solid_mp);
  rep.clump_principal_inertia = sorted_moments(um.value);
  for (int a = 0; a < 3; ++a)
    rep.inertia_error[a] =
        (rep.clump_principal_inertia[a] - rep.source_principal_inertia[a]) / rep.source_principal_inertia[a];
  progress_stage(0.8, 1.0);
  const SurfaceFigures sf = surface_figures(solid.surface, packing.centers, packing.radii, options.max_memory);
  rep.surface_deviation_rms = sf.rms;
  rep.surface_deviation_max = sf.max;
  rep.smoothness = sf.smoothness;
  rep.mass_source = mass_source;
  rep.mass_accuracy = options.mass_accuracy;

  std::map<std::string, std::string> prov = solid.provenance;
  const PlacementOptions& po = options.placement;
  prov["algorithm"] = algorithm_name(po.algorithm);
  prov["sparsity"] = num(po.sparsity);
  prov["max_spheres"] = std::to_string(po.max_spheres);
  prov["target_volume_error"] = num(po.target_volume_error);
  prov["mass_source"] = mass_source;
  prov["mass_properties"] = mass_source;
  prov["mass_accuracy"] = std::to_string(options.mass_accuracy);
  if (prov.find("source") == prov.end()) prov["source"] = "voxels";

  rep.generation_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ProgressScope::finish();
  return base->with_metadata(std::move(prov), rep);
}

TemplatePtr template_from_sphere_union(const std::vector<Vec3>& centers, const std::vector<double>& radii,
                                       const Material& material, int mass_accuracy) {
  const auto t0 = std::chrono::steady_clock::now();
  check_body_material(material);
  check_accuracy(mass_accuracy);
  if (centers.empty()) fail("a template needs at least one sphere");
  if (centers.size() != radii.size()) fail("got ", centers.size(), " sphere centres but ", radii.size(), " radii");
  const UnionMassProperties um = union_mass_properties(centers, radii, material.density, mass_accuracy);
  const TemplatePtr base = Template::from_spheres(centers, radii, material, um.value);

  // No source solid: the source fields stay zero (docs/templates.md).
  QualityReport rep;
  rep.valid = true;
  rep.n_spheres = static_cast<int>(radii.size());
  rep.clump_volume = um.volume;
  rep.clump_volume_error_bound = um.volume_error_bound;
  rep.clump_principal_inertia = sorted_moments(um.value);
  rep.mass_source = "union";
  rep.mass_accuracy = mass_accuracy;
  std::map<std::string, std::string> prov = {{"source", "spheres"},
                                             {"mass_source", "union"},
                                             {"mass_properties", "union"},
                                             {"mass_accuracy", std::to_string(mass_accuracy)}};
  rep.generation_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return base->with_metadata(std::move(prov), rep);
}

// ---------------------------------------------------------------------------------------
// Text exports (body frame: centre of mass at the origin, principal axes along x, y, z).

void write_yade_clumps(const Template& t, const std::string& path) {
  // ymport.textClumps: whitespace-separated "x y z r clumpId", lines whose first word starts
  // with '#' skipped (no blank lines: it reads the first word of every line).
  std::FILE* f = open_for_writing(path, "write_yade_clumps");
  std::fprintf(f, "#format x_y_z_r_clumpId\n");
  std::fprintf(f, "# clumpdem template: %d spheres, body frame (centre of mass at the origin, principal axes), m\n",
               t.n_spheres());
  std::fprintf(f, "# mass %.17g kg, principal inertia %.17g %.17g %.17g kg m^2\n", t.mass(), t.principal_inertia()[0],
               t.principal_inertia()[1], t.principal_inertia()[2]);
  const auto& c = t.sphere_centers();
  const auto& r = t.sphere_radii();
  for (std::size_t i = 0; i < r.size(); ++i)
    std::fprintf(f, "%.17g %.17g %.17g %.17g 0\n", c[i][0], c[i][1], c[i][2], r[i]);
  close_written(f, path, "write_yade_clumps");
}

void write_liggghts_multisphere(const Template& t, const std::string& path) {
  // fix particletemplate/multisphere ... spheres file <path> scale 1.0: one "x y z r" per line;
  // LIGGGHTS skips empty lines and '#' comments (its input parser), and the number of sphere
  // lines must equal nspheres.
  std::FILE* f = open_for_writing(path, "write_liggghts_multisphere");
  const Vec3& I = t.principal_inertia();
  std::fprintf(f, "# clumpdem template: nspheres %d, body frame (centre of mass at the origin, principal axes), m\n",
               t.n_spheres());
  std::fprintf(f, "# mass %.17g inertia_tensor %.17g 0 0 %.17g 0 %.17g (kg, kg m^2; use with use_density)\n", t.mass(),
               I[0], I[1], I[2]);
  const auto& c = t.sphere_centers();
  const auto& r = t.sphere_radii();
  for (std::size_t i = 0; i < r.size(); ++i)
    std::fprintf(f, "%.17g %.17g %.17g %.17g\n", c[i][0], c[i][1], c[i][2], r[i]);
  close_written(f, path, "write_liggghts_multisphere");
}

}  // namespace clumpdem
