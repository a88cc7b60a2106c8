// Exact predicates and triangle tests of the mesh files (mesh_internal.hpp).
//
// Geometric decisions (degenerate triangles, triangle-triangle intersection, which triangles a
// voxel column crosses) are taken with exact orientation predicates: a floating-point filter
// with the static error bounds of Shewchuk, "Adaptive precision floating-point arithmetic and
// fast robust geometric predicates", Discrete Comput. Geom. 18 (1997) 305-363, and, where the
// filter cannot decide, an exact evaluation with floating-point expansions (two-sum, FMA
// two-product and grow-expansion from the same paper). The answers are therefore exact for the
// double-precision coordinates as stored, which makes the checks and the voxel parity
// consistent with each other.
#include "mesh_internal.hpp"

#include <algorithm>
#include <cmath>

namespace clumpdem::mesh_internal {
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
  auto term = [&](const Expansion& z, const Expansion& p, const Expansion& q, const Expansion& r, const Expansion& s) {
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

}  // namespace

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
namespace {

struct P2 {
  double u, v;
};
// Drops coordinate `axis`; the remaining two in cyclic order.
inline P2 project(const Vec3& p, int axis) { return {p[(axis + 1) % 3], p[(axis + 2) % 3]}; }
inline int orient(const P2& a, const P2& b, const P2& c) { return orient2d(a.u, a.v, b.u, b.v, c.u, c.v); }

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

// Closed segment s0s1 lying in the plane of t meets the closed triangle t.
bool segment_meets_triangle_in_plane(const Vec3& s0, const Vec3& s1, Tri& t) {
  const int ax = t.plane_axis();
  const P2 a = project(t.p[0], ax), b = project(t.p[1], ax), c = project(t.p[2], ax);
  const P2 p = project(s0, ax), q = project(s1, ax);
  return in_triangle(p, a, b, c) || in_triangle(q, a, b, c) || segments_meet(p, q, a, b) || segments_meet(p, q, b, c) ||
         segments_meet(p, q, c, a);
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

// x (in the plane of t, apex v = t.p[0]) lies in the closed angular sector of t at v.
bool in_sector(Tri& t, const Vec3& x) {
  const int ax = t.plane_axis();
  const P2 v = project(t.p[0], ax), c = project(t.p[1], ax), d = project(t.p[2], ax), p = project(x, ax);
  const int o = orient(v, c, d);
  return orient(v, c, p) * o >= 0 && orient(v, p, d) * o >= 0;
}

}  // namespace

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

}  // namespace clumpdem::mesh_internal
