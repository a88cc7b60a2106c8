// Closed triangle meshes: reading (STL ASCII and binary, OBJ), closure / orientation /
// self-intersection checks, exact mass properties, voxelisation and surface samples.
//
// Geometric decisions (degenerate triangles, triangle-triangle intersection, which triangles a
// voxel column crosses) are taken with exact orientation predicates: a floating-point filter
// with the static error bounds of Shewchuk, "Adaptive precision floating-point arithmetic and
// fast robust geometric predicates", Discrete Comput. Geom. 18 (1997) 305-363, and, where the
// filter cannot decide, an exact evaluation with floating-point expansions (two-sum, FMA
// two-product and grow-expansion from the same paper). The answers are therefore exact for the
// double-precision coordinates as stored, which makes the checks and the voxel parity
// consistent with each other.
#include "clumpdem/mesh.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <string_view>
#include <system_error>
#include <unordered_map>
#include <utility>

#include "clumpdem/error.hpp"

namespace clumpdem {
namespace {

// ---------------------------------------------------------------------------------------------
// Exact orientation predicates (Shewchuk 1997).
// ---------------------------------------------------------------------------------------------
namespace exact {

constexpr double kEpsilon = 0x1p-53;  // half an ulp of 1.0 (Shewchuk's epsilon)
constexpr double kOrient2dBound = (3.0 + 16.0 * kEpsilon) * kEpsilon;
constexpr double kOrient3dBound = (7.0 + 56.0 * kEpsilon) * kEpsilon;

// x + y == a + b exactly, x = fl(a + b) (Knuth).
inline void two_sum(double a, double b, double& x, double& y) {
  x = a + b;
  const double bv = x - a;
  const double av = x - bv;
  y = (a - av) + (b - bv);
}
// x + y == a - b exactly.
inline void two_diff(double a, double b, double& x, double& y) {
  x = a - b;
  const double bv = a - x;
  const double av = x + bv;
  y = (a - av) + (bv - b);
}
// x + y == a * b exactly (fused multiply-add gives the rounding error).
inline void two_prod(double a, double b, double& x, double& y) {
  x = a * b;
  y = std::fma(a, b, -x);
}

// A nonoverlapping expansion: the exact value is the sum of the components, which are sorted by
// increasing magnitude with zeros removed, so the sign is the sign of the last component.
struct Expansion {
  static constexpr int kCapacity = 256;
  int n = 0;
  double c[kCapacity];

  int sign() const { return n == 0 ? 0 : (c[n - 1] > 0 ? 1 : -1); }
};

// e += b (Grow-Expansion with zero elimination, Shewchuk 1997 theorem 10).
inline void grow(Expansion& e, double b) {
  double q = b;
  int m = 0;
  for (int i = 0; i < e.n; ++i) {
    double s, t;
    two_sum(q, e.c[i], s, t);
    if (t != 0.0) e.c[m++] = t;
    q = s;
  }
  if (q != 0.0) e.c[m++] = q;
  e.n = m;
}
inline void add(Expansion& e, const Expansion& f) {
  for (int i = 0; i < f.n; ++i) grow(e, f.c[i]);
}
inline void negate(Expansion& e) {
  for (int i = 0; i < e.n; ++i) e.c[i] = -e.c[i];
}
// out = e * b.
inline void scale(const Expansion& e, double b, Expansion& out) {
  out.n = 0;
  for (int i = 0; i < e.n; ++i) {
    double p, q;
    two_prod(e.c[i], b, p, q);
    grow(out, q);
    grow(out, p);
  }
}
// out = a * b.
inline void multiply(const Expansion& a, const Expansion& b, Expansion& out) {
  out.n = 0;
  Expansion t;
  for (int j = 0; j < b.n; ++j) {
    scale(a, b.c[j], t);
    add(out, t);
  }
}
// The exact difference a - b as an expansion of at most two components.
inline Expansion difference(double a, double b) {
  Expansion e;
  double x, y;
  two_diff(a, b, x, y);
  if (y != 0.0) e.c[e.n++] = y;
  if (x != 0.0) e.c[e.n++] = x;
  return e;
}

// Sign of (ax - cx)(by - cy) - (ay - cy)(bx - cx), evaluated exactly.
int orient2d_exact(double ax, double ay, double bx, double by, double cx, double cy) {
  const Expansion acx = difference(ax, cx), acy = difference(ay, cy);
  const Expansion bcx = difference(bx, cx), bcy = difference(by, cy);
  Expansion left, right;
  multiply(acx, bcy, left);
  multiply(acy, bcx, right);
  negate(right);
  add(left, right);
  return left.sign();
}

// Sign of det[a - d; b - d; c - d] (Shewchuk's orient3d), evaluated exactly.
int orient3d_exact(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Expansion adx = difference(a[0], d[0]), ady = difference(a[1], d[1]), adz = difference(a[2], d[2]);
  const Expansion bdx = difference(b[0], d[0]), bdy = difference(b[1], d[1]), bdz = difference(b[2], d[2]);
  const Expansion cdx = difference(c[0], d[0]), cdy = difference(c[1], d[1]), cdz = difference(c[2], d[2]);
  // det = adz (bdx cdy - cdx bdy) + bdz (cdx ady - adx cdy) + cdz (adx bdy - bdx ady).
  Expansion det, minor, t, u;
  auto term = [&](const Expansion& z, const Expansion& p, const Expansion& q, const Expansion& r,
                  const Expansion& s) {
    multiply(p, q, minor);
    multiply(r, s, t);
    negate(t);
    add(minor, t);
    multiply(minor, z, u);
    add(det, u);
  };
  term(adz, bdx, cdy, cdx, bdy);
  term(bdz, cdx, ady, adx, cdy);
  term(cdz, adx, bdy, bdx, ady);
  return det.sign();
}

}  // namespace exact

inline int sgn(double v) { return v > 0.0 ? 1 : (v < 0.0 ? -1 : 0); }

// Orientation of the 2-D points a, b, c: +1 counter-clockwise, -1 clockwise, 0 collinear. Exact.
int orient2d(double ax, double ay, double bx, double by, double cx, double cy) {
  const double left = (ax - cx) * (by - cy);
  const double right = (ay - cy) * (bx - cx);
  const double det = left - right;
  const double bound = exact::kOrient2dBound * (std::abs(left) + std::abs(right));
  if (std::abs(det) > bound) return sgn(det);
  return exact::orient2d_exact(ax, ay, bx, by, cx, cy);
}

// Sign of ((b - a) x (c - a)) . (d - a): +1 when d lies on the side the normal of the
// counter-clockwise triangle (a, b, c) points to, -1 on the other side, 0 coplanar. Exact.
int orient3d(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double adx = a[0] - d[0], ady = a[1] - d[1], adz = a[2] - d[2];
  const double bdx = b[0] - d[0], bdy = b[1] - d[1], bdz = b[2] - d[2];
  const double cdx = c[0] - d[0], cdy = c[1] - d[1], cdz = c[2] - d[2];
  const double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
  const double cdxady = cdx * ady, adxcdy = adx * cdy;
  const double adxbdy = adx * bdy, bdxady = bdx * ady;
  const double det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady);
  const double perm = (std::abs(bdxcdy) + std::abs(cdxbdy)) * std::abs(adz) +
                      (std::abs(cdxady) + std::abs(adxcdy)) * std::abs(bdz) +
                      (std::abs(adxbdy) + std::abs(bdxady)) * std::abs(cdz);
  // Shewchuk's determinant is positive when d is *below*; ours is the opposite sign.
  if (std::abs(det) > exact::kOrient3dBound * perm) return -sgn(det);
  return -exact::orient3d_exact(a, b, c, d);
}

// ---------------------------------------------------------------------------------------------
// 2-D and 3-D intersection tests on closed triangles and segments, built on the predicates.
// ---------------------------------------------------------------------------------------------
struct P2 {
  double u, v;
};
// Drops coordinate `axis`; the remaining two in cyclic order.
inline P2 project(const Vec3& p, int axis) { return {p[(axis + 1) % 3], p[(axis + 2) % 3]}; }
inline int orient(const P2& a, const P2& b, const P2& c) { return orient2d(a.u, a.v, b.u, b.v, c.u, c.v); }

// Exactly collinear (zero-area) 3-D triangle: all three coordinate projections are collinear.
bool collinear(const Vec3& a, const Vec3& b, const Vec3& c) {
  for (int axis = 0; axis < 3; ++axis)
    if (orient(project(a, axis), project(b, axis), project(c, axis)) != 0) return false;
  return true;
}

// A coordinate to drop so that the (non-degenerate) triangle projects to a non-degenerate 2-D
// triangle: the largest floating normal component whose exact projected area is non-zero.
int drop_axis(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = ((b - a).cross(c - a)).cwiseAbs();
  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int i, int j) { return n[i] > n[j]; });
  for (int axis : order)
    if (orient(project(a, axis), project(b, axis), project(c, axis)) != 0) return axis;
  return 0;  // degenerate; never reached for triangles that passed the degeneracy check
}

// p collinear with a and b: is it on the closed segment?
inline bool within(const P2& a, const P2& b, const P2& p) {
  return std::min(a.u, b.u) <= p.u && p.u <= std::max(a.u, b.u) && std::min(a.v, b.v) <= p.v &&
         p.v <= std::max(a.v, b.v);
}

// Closed segments p1p2 and q1q2 (non-degenerate) share a point.
bool segments_meet(const P2& p1, const P2& p2, const P2& q1, const P2& q2) {
  const int o1 = orient(p1, p2, q1), o2 = orient(p1, p2, q2);
  const int o3 = orient(q1, q2, p1), o4 = orient(q1, q2, p2);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  if (o1 == 0 && within(p1, p2, q1)) return true;
  if (o2 == 0 && within(p1, p2, q2)) return true;
  if (o3 == 0 && within(q1, q2, p1)) return true;
  if (o4 == 0 && within(q1, q2, p2)) return true;
  return false;
}

// p lies in the closed, non-degenerate triangle abc.
bool in_triangle(const P2& p, const P2& a, const P2& b, const P2& c) {
  const int o1 = orient(a, b, p), o2 = orient(b, c, p), o3 = orient(c, a, p);
  return (o1 >= 0 && o2 >= 0 && o3 >= 0) || (o1 <= 0 && o2 <= 0 && o3 <= 0);
}

struct Tri {
  Vec3 p[3];
  int axis = -1;  // projection axis for in-plane tests, computed on demand
  int plane_axis() {
    if (axis < 0) axis = drop_axis(p[0], p[1], p[2]);
    return axis;
  }
};

// Closed segment s0s1 lying in the plane of t meets the closed triangle t.
bool segment_meets_triangle_in_plane(const Vec3& s0, const Vec3& s1, Tri& t) {
  const int ax = t.plane_axis();
  const P2 a = project(t.p[0], ax), b = project(t.p[1], ax), c = project(t.p[2], ax);
  const P2 p = project(s0, ax), q = project(s1, ax);
  return in_triangle(p, a, b, c) || in_triangle(q, a, b, c) || segments_meet(p, q, a, b) ||
         segments_meet(p, q, b, c) || segments_meet(p, q, c, a);
}

// Closed segment s0s1 meets the closed triangle t; d0, d1 are orient3d of s0, s1 against t.
bool segment_meets_triangle(const Vec3& s0, const Vec3& s1, int d0, int d1, Tri& t) {
  if (d0 * d1 > 0) return false;  // both strictly on one side of the plane
  if (d0 == 0 && d1 == 0) return segment_meets_triangle_in_plane(s0, s1, t);
  // The segment crosses (or touches) the plane at one point; it is in the triangle iff the line
  // passes on the same side of all three edges (signed volumes of equal sign, zeros allowed).
  const int o1 = orient3d(s0, s1, t.p[0], t.p[1]);
  const int o2 = orient3d(s0, s1, t.p[1], t.p[2]);
  const int o3 = orient3d(s0, s1, t.p[2], t.p[0]);
  return (o1 >= 0 && o2 >= 0 && o3 >= 0) || (o1 <= 0 && o2 <= 0 && o3 <= 0);
}

// Two closed triangles with no vertex in common intersect. Two triangles that are not coplanar
// intersect iff an edge of one meets the other (the ends of the common segment on the line of
// the two planes are points of the boundary of one of them); coplanar ones iff two edges meet
// or one contains a vertex of the other.
bool triangles_intersect(Tri& a, Tri& b) {
  int sb[3], sa[3];
  for (int k = 0; k < 3; ++k) sb[k] = orient3d(a.p[0], a.p[1], a.p[2], b.p[k]);
  if ((sb[0] > 0 && sb[1] > 0 && sb[2] > 0) || (sb[0] < 0 && sb[1] < 0 && sb[2] < 0)) return false;
  for (int k = 0; k < 3; ++k) sa[k] = orient3d(b.p[0], b.p[1], b.p[2], a.p[k]);
  if ((sa[0] > 0 && sa[1] > 0 && sa[2] > 0) || (sa[0] < 0 && sa[1] < 0 && sa[2] < 0)) return false;
  if (sb[0] == 0 && sb[1] == 0 && sb[2] == 0) {
    const int ax = a.plane_axis();
    P2 pa[3], pb[3];
    for (int k = 0; k < 3; ++k) pa[k] = project(a.p[k], ax), pb[k] = project(b.p[k], ax);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (segments_meet(pa[i], pa[(i + 1) % 3], pb[j], pb[(j + 1) % 3])) return true;
    return in_triangle(pa[0], pb[0], pb[1], pb[2]) || in_triangle(pb[0], pa[0], pa[1], pa[2]);
  }
  for (int k = 0; k < 3; ++k)
    if (segment_meets_triangle(a.p[k], a.p[(k + 1) % 3], sa[k], sa[(k + 1) % 3], b)) return true;
  for (int k = 0; k < 3; ++k)
    if (segment_meets_triangle(b.p[k], b.p[(k + 1) % 3], sb[k], sb[(k + 1) % 3], a)) return true;
  return false;
}

// x (in the plane of t, apex v = t.p[0]) lies in the closed angular sector of t at v.
bool in_sector(Tri& t, const Vec3& x) {
  const int ax = t.plane_axis();
  const P2 v = project(t.p[0], ax), c = project(t.p[1], ax), d = project(t.p[2], ax), p = project(x, ax);
  const int o = orient(v, c, d);
  return orient(v, c, p) * o >= 0 && orient(v, p, d) * o >= 0;
}

// Triangles t1 = (v, a, b) and t2 = (v, c, d) sharing exactly the vertex v (first in both)
// meet in more than v. If they do, the far end of their common set is a point of edge ab in t2,
// of edge cd in t1, or lies on an edge from v that is contained in the other plane and points
// into the other triangle's sector at v.
bool triangles_intersect_beyond_vertex(Tri& t1, Tri& t2) {
  const Vec3 &v = t1.p[0], &a = t1.p[1], &b = t1.p[2], &c = t2.p[1], &d = t2.p[2];
  const int sa = orient3d(v, c, d, a), sb = orient3d(v, c, d, b);
  const int sc = orient3d(v, a, b, c), sd = orient3d(v, a, b, d);
  if (sa * sb > 0 && sc * sd > 0) return false;
  if (segment_meets_triangle(a, b, sa, sb, t2)) return true;
  if (segment_meets_triangle(c, d, sc, sd, t1)) return true;
  if (sa == 0 && in_sector(t2, a)) return true;
  if (sb == 0 && in_sector(t2, b)) return true;
  if (sc == 0 && in_sector(t1, c)) return true;
  if (sd == 0 && in_sector(t1, d)) return true;
  return false;
}

// Triangles (u, w, a) and (u, w, b) sharing the edge uw overlap beyond it: only when they are
// coplanar and a, b lie on the same side of uw (a fold of zero dihedral angle).
bool triangles_fold(Tri& t1, const Vec3& b) {
  if (orient3d(t1.p[0], t1.p[1], t1.p[2], b) != 0) return false;
  const int ax = t1.plane_axis();
  const P2 u = project(t1.p[0], ax), w = project(t1.p[1], ax);
  return orient(u, w, project(t1.p[2], ax)) == orient(u, w, project(b, ax));
}

// ---------------------------------------------------------------------------------------------
// Small helpers.
// ---------------------------------------------------------------------------------------------
std::string tri_text(const TriangleMesh& m, int t) {
  const auto& tr = m.triangles[static_cast<std::size_t>(t)];
  return fmt(m.vertices[tr[0]]) + " " + fmt(m.vertices[tr[1]]) + " " + fmt(m.vertices[tr[2]]);
}

void check_indices(const TriangleMesh& m) {
  const long long nv = static_cast<long long>(m.vertices.size());
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int i = m.triangles[t][k];
      if (i < 0 || i >= nv)
        fail("mesh triangle ", t, " has vertex index ", i, " out of range (", nv, " vertices)");
    }
}

// Volume, first and second moments of the solid relative to a reference point `r`, as sums of
// signed tetrahedra (r, a, b, c): for the tetrahedron (0, a, b, c) with D = a . (b x c),
// volume D/6, int x dV = D/24 (a + b + c), int x x^T dV = D/120 (a a^T + b b^T + c c^T + s s^T),
// s = a + b + c (Tonon 2004, J. Math. Stat. 1:8; Blow & Binstock 2004, "How to find the inertia
// tensor (or other mass properties) of a 3D solid body represented by a triangle mesh").
struct Moments {
  double volume = 0.0;
  Vec3 first = Vec3::Zero();
  Mat3 second = Mat3::Zero();
};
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

// ---------------------------------------------------------------------------------------------
// Reading.
// ---------------------------------------------------------------------------------------------
inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

// A finite decimal number filling the whole token.
bool parse_number(std::string_view t, double& v) {
  if (!t.empty() && t[0] == '+') t.remove_prefix(1);  // from_chars does not take a leading '+'
  if (t.empty()) return false;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  return r.ec == std::errc() && r.ptr == t.data() + t.size() && std::isfinite(v);
}

bool parse_integer(std::string_view t, long long& v) {
  if (!t.empty() && t[0] == '+') t.remove_prefix(1);
  if (t.empty()) return false;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

// Whitespace-separated tokens with line numbers.
struct Scanner {
  std::string_view s;
  std::size_t pos = 0;
  int line = 1;
  int token_line = 1;
  bool next(std::string_view& tok) {
    while (pos < s.size() && is_space(s[pos])) {
      if (s[pos] == '\n') ++line;
      ++pos;
    }
    if (pos >= s.size()) return false;
    const std::size_t start = pos;
    while (pos < s.size() && !is_space(s[pos])) ++pos;
    tok = s.substr(start, pos - start);
    token_line = line;
    return true;
  }
};

// Triangle soup with vertices welded where their coordinates are exactly equal (-0 == +0).
class Welder {
 public:
  explicit Welder(TriangleMesh& m) : mesh_(m) {}
  int index(const Vec3& p) {
    Key k;
    for (int i = 0; i < 3; ++i) {
      const double c = p[i] + 0.0;  // -0.0 becomes +0.0
      std::memcpy(&k[i], &c, sizeof c);
    }
    auto [it, inserted] = map_.try_emplace(k, static_cast<int>(mesh_.vertices.size()));
    if (inserted) mesh_.vertices.push_back(p);
    return it->second;
  }

 private:
  using Key = std::array<std::uint64_t, 3>;
  struct Hash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = 1469598103934665603ull;
      for (std::uint64_t x : k) {
        h ^= x + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
      }
      return static_cast<std::size_t>(h);
    }
  };
  TriangleMesh& mesh_;
  std::unordered_map<Key, int, Hash> map_;
};

[[noreturn]] void file_fail(const std::string& path, const std::string& what) {
  fail("mesh file '", path, "': ", what);
}

std::uint32_t le32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
float lefloat(const unsigned char* p) {
  const std::uint32_t u = le32(p);
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

TriangleMesh read_binary_stl(const std::string& path, const std::string& data) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  const std::uint64_t count = le32(bytes + 80);
  TriangleMesh m;
  Welder weld(m);
  m.triangles.reserve(count);
  for (std::uint64_t t = 0; t < count; ++t) {
    const unsigned char* rec = bytes + 84 + 50 * t;
    std::array<int, 3> tri;
    for (int k = 0; k < 3; ++k) {
      Vec3 p;
      for (int i = 0; i < 3; ++i) p[i] = lefloat(rec + 12 + 12 * k + 4 * i);
      if (!p.allFinite())
        file_fail(path, "binary STL triangle " + std::to_string(t) + " has a non-finite coordinate");
      tri[k] = weld.index(p);
    }
    m.triangles.push_back(tri);
  }
  return m;
}

TriangleMesh read_ascii_stl(const std::string& path, const std::string& data) {
  Scanner sc{data};
  std::string_view tok;
  auto where = [&]() { return "ASCII STL line " + std::to_string(sc.token_line) + ": "; };
  auto expect = [&](const char* word, const char* context) {
    if (!sc.next(tok))
      file_fail(path, "ASCII STL ends unexpectedly (expected '" + std::string(word) + "' " + context + ")");
    if (!iequals(tok, word))
      file_fail(path, where() + "expected '" + word + "' " + context + ", found '" + std::string(tok) + "'");
  };
  auto number = [&](const char* context) {
    if (!sc.next(tok)) file_fail(path, std::string("ASCII STL ends unexpectedly in ") + context);
    double v;
    if (!parse_number(tok, v))
      file_fail(path, where() + "malformed number '" + std::string(tok) + "' in " + context);
    return v;
  };

  TriangleMesh m;
  Welder weld(m);
  expect("solid", "at the start");
  bool in_solid = true;
  int keyword_line = sc.token_line;  // line of the last 'solid' / 'endsolid': the rest is a name
  while (true) {
    if (!sc.next(tok)) {
      if (in_solid) file_fail(path, "ASCII STL ends unexpectedly (missing 'endsolid')");
      break;
    }
    if (!in_solid) {
      if (iequals(tok, "solid")) {  // the next solid of a multi-solid file
        in_solid = true;
        keyword_line = sc.token_line;
      } else if (sc.token_line != keyword_line) {
        file_fail(path, where() + "unexpected '" + std::string(tok) + "' after 'endsolid'");
      }
      continue;
    }
    if (iequals(tok, "endsolid")) {
      in_solid = false;
      keyword_line = sc.token_line;
      continue;
    }
    if (!iequals(tok, "facet")) {
      if (sc.token_line == keyword_line) continue;  // a word of the solid's name
      file_fail(path, where() + "expected 'facet' or 'endsolid', found '" + std::string(tok) + "'");
    }
    keyword_line = -1;
    expect("normal", "after 'facet'");
    for (int i = 0; i < 3; ++i) number("the facet normal");
    expect("outer", "after the facet normal");
    expect("loop", "after 'outer'");
    std::vector<int> loop;
    while (true) {
      if (!sc.next(tok)) file_fail(path, "ASCII STL ends unexpectedly inside a facet");
      if (iequals(tok, "endloop")) break;
      if (!iequals(tok, "vertex"))
        file_fail(path, where() + "expected 'vertex' or 'endloop', found '" + std::string(tok) + "'");
      Vec3 p;
      for (int i = 0; i < 3; ++i) p[i] = number("a vertex");
      loop.push_back(weld.index(p));
    }
    if (loop.size() < 3)
      file_fail(path, where() + "facet has " + std::to_string(loop.size()) + " vertices (needs 3)");
    for (std::size_t k = 1; k + 1 < loop.size(); ++k) m.triangles.push_back({loop[0], loop[k], loop[k + 1]});
    expect("endfacet", "after 'endloop'");
  }
  return m;
}

TriangleMesh read_stl(const std::string& path, const std::string& data) {
  const std::uint64_t size = data.size();
  std::size_t first = 0;
  while (first < data.size() && is_space(data[first])) ++first;
  const bool solid_header = data.size() - first >= 5 && iequals(std::string_view(data).substr(first, 5), "solid");
  if (size >= 84) {
    const std::uint64_t count = le32(reinterpret_cast<const unsigned char*>(data.data()) + 80);
    const std::uint64_t expected = 84 + 50 * count;
    // The size test comes first: binary files whose 80-byte header begins with "solid" exist.
    if (size == expected) return read_binary_stl(path, data);
    if (!solid_header) {
      if (size < expected)
        file_fail(path, "truncated binary STL: the header announces " + std::to_string(count) +
                            " triangles (" + std::to_string(expected) + " bytes) but the file has " +
                            std::to_string(size) + " bytes");
      file_fail(path, "binary STL size mismatch: the header announces " + std::to_string(count) +
                          " triangles (" + std::to_string(expected) + " bytes) but the file has " +
                          std::to_string(size) + " bytes");
    }
  } else if (!solid_header) {
    file_fail(path, "truncated binary STL: " + std::to_string(size) +
                        " bytes, shorter than the 84-byte header (and not an ASCII STL)");
  }
  // ASCII. A file with a "solid" header but binary content is most likely a truncated binary STL.
  const bool binary_bytes = std::any_of(data.begin(), data.end(), [](char c) {
    const unsigned char u = static_cast<unsigned char>(c);
    return u == 0 || (u < 32 && !is_space(c));
  });
  if (binary_bytes) {
    std::string why = "the header starts with 'solid' but the content is binary; ";
    if (size >= 84) {
      const std::uint64_t count = le32(reinterpret_cast<const unsigned char*>(data.data()) + 80);
      why += "as a binary STL it is truncated or the wrong size (the header announces " + std::to_string(count) +
             " triangles, " + std::to_string(84 + 50 * count) + " bytes, the file has " + std::to_string(size) +
             " bytes)";
    } else {
      why += "as a binary STL it is truncated (shorter than the 84-byte header)";
    }
    file_fail(path, why);
  }
  return read_ascii_stl(path, data);
}

TriangleMesh read_obj(const std::string& path, const std::string& data) {
  TriangleMesh m;
  struct PendingFace {
    std::vector<long long> idx;  // 0-based after resolving negative indices; checked at the end
    int line;
  };
  std::vector<PendingFace> faces;
  int line_no = 0;
  std::size_t pos = 0;
  while (pos < data.size()) {
    std::size_t end = data.find('\n', pos);
    if (end == std::string::npos) end = data.size();
    std::string_view line(data.data() + pos, end - pos);
    pos = end + 1;
    ++line_no;
    const std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    Scanner sc{line};
    std::string_view key;
    if (!sc.next(key)) continue;
    auto where = [&]() { return "OBJ line " + std::to_string(line_no) + ": "; };
    if (key == "v") {
      Vec3 p;
      for (int i = 0; i < 3; ++i) {
        std::string_view tok;
        if (!sc.next(tok)) file_fail(path, where() + "vertex needs three coordinates");
        if (!parse_number(tok, p[i]))
          file_fail(path, where() + "malformed number '" + std::string(tok) + "' in a vertex");
      }
      m.vertices.push_back(p);  // further values (w, colours) are ignored
    } else if (key == "f") {
      PendingFace f;
      f.line = line_no;
      std::string_view tok;
      while (sc.next(tok)) {
        const std::string_view first = tok.substr(0, tok.find('/'));  // "a", "a/b", "a//c", "a/b/c"
        long long i;
        if (!parse_integer(first, i))
          file_fail(path, where() + "malformed face index '" + std::string(tok) + "'");
        if (i == 0) file_fail(path, where() + "face index 0 is invalid (OBJ indices start at 1)");
        const long long nv = static_cast<long long>(m.vertices.size());
        if (i < 0) {
          if (-i > nv)
            file_fail(path, where() + "face index " + std::to_string(i) + " out of range (only " +
                                std::to_string(nv) + " vertices defined so far)");
          f.idx.push_back(nv + i);
        } else {
          f.idx.push_back(i - 1);
        }
      }
      if (f.idx.size() < 3)
        file_fail(path, where() + "face has " + std::to_string(f.idx.size()) + " vertices (needs at least 3)");
      faces.push_back(std::move(f));
    }
    // vt, vn, vp, g, o, s, usemtl, mtllib, l, p and anything else: ignored.
  }
  const long long nv = static_cast<long long>(m.vertices.size());
  for (const auto& f : faces) {
    for (long long i : f.idx)
      if (i >= nv)
        file_fail(path, "OBJ line " + std::to_string(f.line) + ": face index " + std::to_string(i + 1) +
                            " out of range (" + std::to_string(nv) + " vertices)");
    for (std::size_t k = 1; k + 1 < f.idx.size(); ++k)  // polygons fanned from their first vertex
      m.triangles.push_back({static_cast<int>(f.idx[0]), static_cast<int>(f.idx[k]), static_cast<int>(f.idx[k + 1])});
  }
  return m;
}

// ---------------------------------------------------------------------------------------------
// Closure checks.
// ---------------------------------------------------------------------------------------------
struct DirectedEdge {
  int a, b;  // from a to b
  int tri;
  bool operator<(const DirectedEdge& o) const {
    return a != o.a ? a < o.a : (b != o.b ? b < o.b : tri < o.tri);
  }
};

// Union-find over vertices.
struct DisjointSets {
  std::vector<int> parent;
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// Signed solid angle of triangle (a, b, c) seen from the origin, positive when the origin lies
// on the side opposite to the normal (b - a) x (c - a); for a closed outward surface the sum over
// its triangles is 4 pi times the winding number (1 inside, 0 outside):
// tan(omega / 2) = a . (b x c) / (|a||b||c| + (a.b)|c| + (a.c)|b| + (b.c)|a|)
// (Van Oosterom & Strackee, IEEE Trans. Biomed. Eng. 30 (1983) 125).
double solid_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double num = a.dot(b.cross(c));
  const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
  return 2.0 * std::atan2(num, den);
}

}  // namespace

// =============================================================================================
// TriangleMesh
// =============================================================================================

TriangleMesh TriangleMesh::read(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) file_fail(path, "no such file");
  if (ec) file_fail(path, "cannot be accessed (" + ec.message() + ")");
  if (!fs::is_regular_file(st)) file_fail(path, "not a regular file");
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".stl" && ext != ".obj")
    file_fail(path, "unknown extension '" + ext + "' (expected .stl or .obj)");

  std::ifstream in(path, std::ios::binary);
  if (!in) file_fail(path, "cannot be opened for reading");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) file_fail(path, "read error");
  if (data.empty()) file_fail(path, "the file is empty");

  TriangleMesh m = ext == ".obj" ? read_obj(path, data) : read_stl(path, data);
  if (m.triangles.empty()) file_fail(path, "no triangles");
  return m;
}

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
  const Vec3 d = mo.first / mo.volume;                        // centre of mass relative to r
  const Mat3 cov = mo.second - mo.volume * (d * d.transpose());  // int (x-c)(x-c)^T dV
  MassProperties mp;
  mp.mass = density * mo.volume;
  mp.center_of_mass = r + d;
  Mat3 inertia = density * (cov.trace() * Mat3::Identity() - cov);
  mp.inertia = 0.5 * (inertia + inertia.transpose());
  return mp;
}

// Checks, in this order: triangles present, indices in range, finite vertices; no triangle of
// exactly zero area (collinear vertices, exact test); every undirected edge used by exactly two
// triangles, in opposite directions; every vertex a single fan of triangles (manifold vertex);
// positive total signed volume; no two triangles intersecting except in their shared vertices /
// edge (exact test, see below); and shells (connected components) nested consistently: an
// outward shell must not lie inside another solid, an inside-out shell (a cavity) must lie inside
// exactly one. Triangle pairs are tested as follows, on the candidates of a sweep along the
// longest axis of the bounding box over the triangles' boxes:
//  * no shared vertex: closed triangle-triangle intersection (touching counts);
//  * one shared vertex v: any common point other than v (an edge of one crossing the other, or
//    coplanar sectors at v overlapping, even along a ray);
//  * a shared edge: coplanar and folded onto each other;
//  * three shared vertices: coincident triangles.
void TriangleMesh::check_closed() const {
  if (triangles.empty()) fail("mesh is not closed: it has no triangles");
  check_indices(*this);
  for (std::size_t i = 0; i < vertices.size(); ++i)
    if (!vertices[i].allFinite()) fail("mesh vertex ", i, " is not finite: ", fmt(vertices[i]));
  const int nt = static_cast<int>(triangles.size());
  const int nv = static_cast<int>(vertices.size());

  // Degenerate triangles.
  for (int t = 0; t < nt; ++t) {
    const auto& tr = triangles[t];
    if (tr[0] == tr[1] || tr[1] == tr[2] || tr[0] == tr[2] ||
        collinear(vertices[tr[0]], vertices[tr[1]], vertices[tr[2]]))
      fail("mesh has a degenerate triangle (zero area): triangle ", t, " ", tri_text(*this, t));
  }

  // Edges: sorted by undirected key; each group must be one a->b and one b->a.
  std::vector<DirectedEdge> undirected;
  undirected.reserve(3 * static_cast<std::size_t>(nt));
  for (int t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = triangles[t][k], b = triangles[t][(k + 1) % 3];
      undirected.push_back({std::min(a, b), std::max(a, b), t});
    }
  std::sort(undirected.begin(), undirected.end());
  auto edge_text = [&](int a, int b) { return fmt(vertices[a]) + "-" + fmt(vertices[b]); };
  for (std::size_t i = 0; i < undirected.size();) {
    std::size_t j = i;
    while (j < undirected.size() && undirected[j].a == undirected[i].a && undirected[j].b == undirected[i].b) ++j;
    const int a = undirected[i].a, b = undirected[i].b;
    const std::size_t uses = j - i;
    if (uses == 1)
      fail("mesh is not closed: edge ", edge_text(a, b), " belongs to 1 triangle (triangle ", undirected[i].tri,
           "); the surface has a hole there");
    if (uses > 2)
      fail("mesh is not closed: edge ", edge_text(a, b), " belongs to ", uses,
           " triangles (non-manifold edge)");
    // Two uses: directions must be opposite.
    auto forward = [&](std::size_t e) {
      const auto& tr = triangles[undirected[e].tri];
      for (int k = 0; k < 3; ++k)
        if (tr[k] == a && tr[(k + 1) % 3] == b) return true;
      return false;
    };
    if (forward(i) == forward(i + 1)) {
      if (undirected[i].tri == undirected[i + 1].tri)
        fail("mesh is not closed: edge ", edge_text(a, b), " is used twice by triangle ", undirected[i].tri);
      fail("mesh is inconsistently oriented: edge ", edge_text(a, b), " is used in the same direction by triangles ",
           undirected[i].tri, " and ", undirected[i + 1].tri, " (a flipped triangle)");
    }
    i = j;
  }

  // Manifold vertices: the triangles around each vertex form one fan. Walk around each vertex
  // from triangle to triangle across the edges at that vertex.
  std::vector<DirectedEdge> directed;
  directed.reserve(3 * static_cast<std::size_t>(nt));
  for (int t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) directed.push_back({triangles[t][k], triangles[t][(k + 1) % 3], t});
  std::sort(directed.begin(), directed.end());
  auto triangle_with_edge = [&](int a, int b) {
    const auto it = std::lower_bound(directed.begin(), directed.end(), DirectedEdge{a, b, -1});
    return it->tri;  // exists: the edge check passed
  };
  {
    std::vector<int> corners_at(nv, 0);
    for (const auto& tr : triangles)
      for (int k = 0; k < 3; ++k) ++corners_at[tr[k]];
    std::vector<char> seen(3 * static_cast<std::size_t>(nt), 0);
    std::vector<char> vertex_done(nv, 0);
    for (int t0 = 0; t0 < nt; ++t0)
      for (int k0 = 0; k0 < 3; ++k0) {
        const int v = triangles[t0][k0];
        if (vertex_done[v]) continue;
        vertex_done[v] = 1;
        int count = 0, t = t0, k = k0;
        do {
          seen[3 * static_cast<std::size_t>(t) + k] = 1;
          ++count;
          const int c = triangles[t][(k + 2) % 3];  // triangle t = (v, b, c) has edge c -> v
          t = triangle_with_edge(v, c);            // the neighbour across it has v -> c
          k = triangles[t][0] == v ? 0 : (triangles[t][1] == v ? 1 : 2);
        } while (t != t0 && count <= corners_at[v]);
        if (count != corners_at[v])
          fail("mesh is not a manifold: vertex ", fmt(vertices[v]), " joins ", corners_at[v],
               " triangles that form more than one fan (surfaces touching at a point)");
      }
  }

  // Orientation: positive volume.
  const Vec3 r = reference_point(*this);
  const double vol = moments(*this, r, false).volume;
  if (!(vol > 0.0)) {
    if (vol < 0.0) fail("mesh is inside out: its signed volume ", vol, " m^3 is negative (normals point inwards)");
    fail("mesh encloses no volume (signed volume 0)");
  }

  // Self-intersection: sweep along the longest axis over the triangles' boxes.
  {
    std::vector<Vec3> lo(nt), hi(nt);
    for (int t = 0; t < nt; ++t) {
      const auto& tr = triangles[t];
      lo[t] = vertices[tr[0]].cwiseMin(vertices[tr[1]]).cwiseMin(vertices[tr[2]]);
      hi[t] = vertices[tr[0]].cwiseMax(vertices[tr[1]]).cwiseMax(vertices[tr[2]]);
    }
    const Aabb box = bounds();
    int axis = 0;
    (box.upper - box.lower).maxCoeff(&axis);
    const int ax1 = (axis + 1) % 3, ax2 = (axis + 2) % 3;
    std::vector<int> order(nt);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int i, int j) {
      return lo[i][axis] != lo[j][axis] ? lo[i][axis] < lo[j][axis] : i < j;
    });
    auto make_tri = [&](int t, int first) {
      Tri g;
      for (int k = 0; k < 3; ++k) g.p[k] = vertices[triangles[t][(first + k) % 3]];
      return g;
    };
    for (int ii = 0; ii < nt; ++ii) {
      const int i = order[ii];
      const double reach = hi[i][axis];
      for (int jj = ii + 1; jj < nt && lo[order[jj]][axis] <= reach; ++jj) {
        const int j = order[jj];
        if (lo[j][ax1] > hi[i][ax1] || lo[i][ax1] > hi[j][ax1] || lo[j][ax2] > hi[i][ax2] || lo[i][ax2] > hi[j][ax2])
          continue;
        const auto &ti = triangles[i], &tj = triangles[j];
        int shared = 0, si = -1, sj = -1;  // position of a shared vertex in ti / tj
        int unshared_i = -1, unshared_j = -1;
        for (int a = 0; a < 3; ++a) {
          bool found = false;
          for (int b = 0; b < 3; ++b)
            if (ti[a] == tj[b]) {
              ++shared, si = a, sj = b, found = true;
            }
          if (!found) unshared_i = a;
        }
        for (int b = 0; b < 3; ++b)
          if (tj[b] != ti[0] && tj[b] != ti[1] && tj[b] != ti[2]) unshared_j = b;
        bool hit = false;
        if (shared == 0) {
          Tri a = make_tri(i, 0), b = make_tri(j, 0);
          hit = triangles_intersect(a, b);
        } else if (shared == 1) {
          Tri a = make_tri(i, si), b = make_tri(j, sj);
          hit = triangles_intersect_beyond_vertex(a, b);
        } else if (shared == 2) {
          // ti rotated so that its unshared vertex is last: (u, w, a); b is tj's unshared vertex.
          Tri a = make_tri(i, (unshared_i + 1) % 3);
          hit = triangles_fold(a, vertices[tj[unshared_j]]);
        } else {
          hit = true;  // coincident
        }
        if (hit)
          fail("mesh self-intersects: triangles ", std::min(i, j), " and ", std::max(i, j), " intersect (",
               tri_text(*this, std::min(i, j)), " and ", tri_text(*this, std::max(i, j)), ")");
      }
    }
  }

  // Shells: outward ones must lie outside every other solid, inside-out ones (cavities) inside
  // exactly one. Winding number of the other shells at a point of each shell by solid angles.
  DisjointSets sets(static_cast<std::size_t>(nv));
  for (const auto& tr : triangles) sets.unite(tr[0], tr[1]), sets.unite(tr[1], tr[2]);
  std::vector<int> comp_of_root(nv, -1);
  std::vector<int> tri_comp(nt);
  int ncomp = 0;
  for (int t = 0; t < nt; ++t) {
    const int root = sets.find(triangles[t][0]);
    if (comp_of_root[root] < 0) comp_of_root[root] = ncomp++;
    tri_comp[t] = comp_of_root[root];
  }
  if (ncomp > 1) {
    std::vector<double> cvol(ncomp, 0.0);
    std::vector<Vec3> clo(ncomp, Vec3::Constant(std::numeric_limits<double>::infinity()));
    std::vector<Vec3> chi(ncomp, Vec3::Constant(-std::numeric_limits<double>::infinity()));
    std::vector<int> first_tri(ncomp, -1);
    for (int t = 0; t < nt; ++t) {
      const int c = tri_comp[t];
      const auto& tr = triangles[t];
      const Vec3 a = vertices[tr[0]] - r, b = vertices[tr[1]] - r, cc = vertices[tr[2]] - r;
      cvol[c] += a.dot(b.cross(cc)) / 6.0;
      for (int k = 0; k < 3; ++k) {
        clo[c] = clo[c].cwiseMin(vertices[tr[k]]);
        chi[c] = chi[c].cwiseMax(vertices[tr[k]]);
      }
      if (first_tri[c] < 0) first_tri[c] = t;
    }
    std::vector<std::vector<int>> comp_tris(ncomp);
    for (int t = 0; t < nt; ++t) comp_tris[tri_comp[t]].push_back(t);
    for (int c = 0; c < ncomp; ++c) {
      const auto& tr = triangles[first_tri[c]];
      const Vec3 p = (vertices[tr[0]] + vertices[tr[1]] + vertices[tr[2]]) / 3.0;
      double winding = 0.0;
      for (int d = 0; d < ncomp; ++d) {
        if (d == c || (p.array() < clo[d].array()).any() || (p.array() > chi[d].array()).any()) continue;
        double omega = 0.0;
        for (int t : comp_tris[d]) {
          const auto& q = triangles[t];
          omega += solid_angle(vertices[q[0]] - p, vertices[q[1]] - p, vertices[q[2]] - p);
        }
        winding += omega / (4.0 * M_PI);
      }
      const long w = std::lround(winding);
      const std::string where = fmt(vertices[tr[0]]);
      if (cvol[c] > 0.0 && w != 0)
        fail("mesh has overlapping shells: the shell through vertex ", where,
             " lies inside another shell with the same orientation (nested solids)");
      if (cvol[c] < 0.0 && w != 1) {
        if (w == 0)
          fail("mesh is inside out: the shell through vertex ", where,
               " has inward normals (negative volume) but is not a cavity inside another shell");
        fail("mesh has overlapping shells: the cavity through vertex ", where,
             " lies inside more than one solid shell");
      }
    }
  }
}

VoxelGrid TriangleMesh::voxelize(int dim) const {
  if (dim < 1 || dim > 1024) fail("voxelize: dim must be in [1, 1024] (got ", dim, ")");
  check_closed();
  const Aabb box = bounds();
  const Vec3 ext = box.upper - box.lower;
  const double emax = ext.maxCoeff();
  const double h = emax / dim;
  int n[3];
  for (int a = 0; a < 3; ++a) {
    n[a] = ext[a] == emax ? dim : std::max(1, static_cast<int>(std::ceil(ext[a] / h - 1e-9)));
    n[a] = std::min(n[a], dim);
  }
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
  for (const auto& tr : triangles) {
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
