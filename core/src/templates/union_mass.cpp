// Mass properties of a union of spheres by adaptive octree integration, with guaranteed
// error bounds; and the naive (overlap-counting) sum, for comparison.
//
// Algorithm (union_mass_properties)
// ---------------------------------
// * The integration domain is the CUBE of side L = the largest extent of the union's
//   axis-aligned bounding box, centred on that box (a cube keeps every cell cubic, which makes
//   "cell inside one sphere" as likely as possible; the extra empty space is pruned at once).
//   All work is done in scaled coordinates x' = (x - q) / u, q the cube centre and
//   u = L / 2^h the side of a finest-level ("leaf") cell, so that cell corners are exact
//   dyadic numbers and the cube is [-2^(h-1), 2^(h-1)]^3.
// * Octree: every cell carries the list of the spheres that can meet it (a sub-list of its
//   parent's, kept on one index stack, so the recursion allocates nothing but an occasional
//   growth of that stack). A cell whose farthest corner lies within some sphere is inside the
//   union and counts whole, with the exact moments of a box; a cell that meets no sphere (its
//   nearest point is at distance >= r from every centre) counts nothing; any other cell is
//   split into 8, down to depth h (the paper's accuracy; 2^h leaf cells along the cube).
// * A mixed leaf cell is resolved on a fixed 2 x 2 x 2 sub-grid (kSub below). Each sub-cell
//   is classified the same way: inside one sphere -> exact, whole; outside all spheres ->
//   nothing; otherwise it is UNCERTAIN and takes the value of its centre (inside the union or
//   not: the midpoint rule), and its whole extent enters the error bounds.
//
// Error bounds (all guaranteed, up to a 1e-10 relative allowance for floating-point rounding)
// ------------------------------------------------------------------------------------------
// Let C be the union of the cells and sub-cells certified inside, W the union of the uncertain
// sub-cells, E subset of W those whose centre was inside (the estimate counts C + E), and U the
// true union. Then C subset of U subset of C + W, so for any integrand g:
//   true - estimate = int_{U n W} g - int_E g.
// * Volume (g = 1): the error lies in [-|E|, |W| - |E|], so
//   |V_t - V_e| <= max(|E|, |W| - |E|); mass bound = density times that.
// * Centre of mass: the estimate satisfies int_{C+E} (x - c_e) = 0, hence
//   c_t - c_e = (int_U (x - c_e)) / V_t = (true - estimate of int (x - c_e)) / V_t, and
//   component-wise |int_{U n W}(x_i - c_e,i) - int_E(x_i - c_e,i)| <= int_W |x_i - c_e,i| =: b_i.
//   b_i is bounded two ways and the smaller is taken: by Cauchy-Schwarz,
//   b_i <= sqrt(|W| int_W (x_i - c_e,i)^2) (from the box moments of W, accumulated per box), and
//   by b_i <= int_W |x_i| + |W| |c_e,i| (x measured from the cube centre; int_W |x_i| is
//   in closed form per box). Then |c_t - c_e| <= |b| / V_t with V_t >= |C| (+inf while |C| = 0,
//   which only happens at very coarse accuracies).
// * Inertia (every component): with y = x - c_e and the integrand g_ij = |y|^2 d_ij - y_i y_j,
//   the inertia about c_e has the error int_{U n W} g_ij - int_E g_ij. On the diagonal
//   g_ii >= 0 and the error lies in [-int_E g_ii, int_W g_ii - int_E g_ii]; off the diagonal
//   |g_ij| <= (y_i^2 + y_j^2) / 2, so the error is at most int_W (y_i^2 + y_j^2) / 2. The
//   reported inertia is about c_e while the true one is about c_t; by the parallel-axis
//   theorem I_t(c_t) = I_t(c_e) - m_t (|d|^2 1 - d d^T), d = c_t - c_e, whose components are
//   at most m_t |d|^2 in magnitude, with m_t <= density (|C| + |W|). Hence
//   inertia_error_bound = density * max_ij(bound_ij) + density (|C| + |W|) com_bound^2.
//   (The principal moments are then within 3 times this bound: Weyl's inequality with the
//   row-sum norm of the error matrix.)
// The cost grows like the measure of the boundaries (outer surface and the internal sphere
// boundaries not inside one sphere) times 4^h; `cells` reports the octree leaves evaluated
// (cells counted whole, cells found empty, and mixed cells at depth h).
// Everything is sequential and in a fixed order, so the result is bit-for-bit deterministic.
#include "clumpdem/union_mass.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>

#include "clumpdem/error.hpp"
#include "clumpdem/progress.hpp"

namespace clumpdem {

namespace {

constexpr int kSub = 2;  // sub-cells per axis in a mixed leaf cell

struct ScaledSphere {
  double x, y, z, r2;
};

// Validates the sphere list (shared by both functions).
void validate_spheres(const std::vector<Vec3>& centers, const std::vector<double>& radii, double density) {
  if (centers.empty()) fail("union mass properties need at least one sphere (got none)");
  if (centers.size() != radii.size())
    fail("sphere centres and radii differ in number (", centers.size(), " centres, ", radii.size(), " radii)");
  for (std::size_t i = 0; i < centers.size(); ++i) {
    if (!centers[i].allFinite()) fail("sphere ", i, " centre must be finite (got ", fmt(centers[i]), ")");
    if (!(radii[i] > 0.0) || !std::isfinite(radii[i]))
      fail("sphere ", i, " radius must be positive and finite (got ", radii[i], " m)");
  }
  if (!(density > 0.0) || !std::isfinite(density))
    fail("density must be positive and finite (got ", density, " kg/m^3)");
}

// Moments of a union of axis-aligned boxes, in scaled units: volume, first moments,
// second moments (x_i x_j, symmetric, 6 entries xx yy zz xy xz yz), and int |x_i|.
struct Moments {
  double v = 0.0;
  double m1[3] = {0.0, 0.0, 0.0};
  double m2[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  double abs1[3] = {0.0, 0.0, 0.0};

  // Cube with lower corner (x0, y0, z0) and side s: int x_i x_j = V (c_i c_j + d_ij s^2 / 12).
  void add_cube(double x0, double y0, double z0, double s, bool with_abs) {
    const double vol = s * s * s;
    const double cx = x0 + 0.5 * s, cy = y0 + 0.5 * s, cz = z0 + 0.5 * s;
    const double t = s * s / 12.0;
    v += vol;
    m1[0] += vol * cx;
    m1[1] += vol * cy;
    m1[2] += vol * cz;
    m2[0] += vol * (cx * cx + t);
    m2[1] += vol * (cy * cy + t);
    m2[2] += vol * (cz * cz + t);
    m2[3] += vol * cx * cy;
    m2[4] += vol * cx * cz;
    m2[5] += vol * cy * cz;
    if (with_abs) {
      // int_a^b |x| dx = (b |b| - a |a|) / 2, times the cross-section s^2.
      const double area = s * s;
      const double lo[3] = {x0, y0, z0};
      for (int i = 0; i < 3; ++i) {
        const double a = lo[i], b = lo[i] + s;
        abs1[i] += area * 0.5 * (b * std::fabs(b) - a * std::fabs(a));
      }
    }
  }
  // Second central moment int (x_i - p_i)^2 about p (clamped at 0 against round-off).
  double central2(int i, const double p[3]) const {
    return std::max(0.0, m2[i] - 2.0 * p[i] * m1[i] + p[i] * p[i] * v);
  }
};

class OctreeIntegrator {
 public:
  OctreeIntegrator(std::vector<ScaledSphere> spheres, int depth_limit) : spheres_(std::move(spheres)), h_(depth_limit) {
    cand_.resize(4 * spheres_.size() + 64);
  }

  // Integrates over the cube [-2^(h-1), 2^(h-1)]^3.
  void run() {
    const double side = std::ldexp(1.0, h_);
    const double lo = -0.5 * side;
    // Root: classify against every sphere.
    const std::size_t n = spheres_.size();
    if (cand_.size() < n) cand_.resize(n);
    std::size_t count = 0;
    bool full = false;
    for (std::size_t i = 0; i < n; ++i) {
      const int c = classify(spheres_[i], lo, lo, lo, side);
      if (c == 2) {
        full = true;
        break;
      }
      if (c == 1) cand_[count++] = static_cast<int>(i);
    }
    if (full) {
      certain_.add_cube(lo, lo, lo, side, false);
      ++cells_;
    } else if (count == 0) {
      ++cells_;
    } else {
      visit(0, lo, lo, lo, 0, count);
    }
  }

  Moments certain_;    // C: cells certified inside
  Moments estimated_;  // E: uncertain sub-cells whose centre is inside
  Moments uncertain_;  // W: all uncertain sub-cells
  long cells_ = 0;

 private:
  // 0: the cube [x0, x0 + s]^3 misses the sphere (up to a null set); 2: it lies inside the
  // sphere; 1: mixed.
  static int classify(const ScaledSphere& sp, double x0, double y0, double z0, double s) {
    double near2 = 0.0, far2 = 0.0;
    const double lo[3] = {x0 - sp.x, y0 - sp.y, z0 - sp.z};
    for (int a = 0; a < 3; ++a) {
      const double dl = lo[a], dh = lo[a] + s;
      const double nd = dl > 0.0 ? dl : (dh < 0.0 ? dh : 0.0);
      const double fd = std::max(std::fabs(dl), std::fabs(dh));
      near2 += nd * nd;
      far2 += fd * fd;
    }
    if (far2 <= sp.r2) return 2;
    if (near2 < sp.r2) return 1;
    return 0;
  }

  // A mixed cell at `depth` with lower corner (x0, y0, z0); its candidate spheres are
  // cand_[begin, begin + count).
  void visit(int depth, double x0, double y0, double z0, std::size_t begin, std::size_t count) {
    if (depth == h_) {
      leaf(x0, y0, z0, begin, count);
      return;
    }
    const double half = std::ldexp(1.0, h_ - depth - 1);
    const std::size_t child_begin = begin + count;
    if (cand_.size() < child_begin + count) cand_.resize(2 * (child_begin + count));
    for (int child = 0; child < 8; ++child) {
      const double cx0 = x0 + ((child & 4) ? half : 0.0);
      const double cy0 = y0 + ((child & 2) ? half : 0.0);
      const double cz0 = z0 + ((child & 1) ? half : 0.0);
      std::size_t n = 0;
      bool full = false;
      for (std::size_t k = 0; k < count; ++k) {
        if (depth < 3 && (k & 4095) == 4095) progress_tick(done_, 1.0);  // long lists near the root
        const int idx = cand_[begin + k];
        const int c = classify(spheres_[static_cast<std::size_t>(idx)], cx0, cy0, cz0, half);
        if (c == 2) {
          full = true;
          break;
        }
        if (c == 1) cand_[child_begin + n++] = idx;
      }
      if (full) {
        certain_.add_cube(cx0, cy0, cz0, half, false);
        ++cells_;
      } else if (n == 0) {
        ++cells_;
      } else {
        visit(depth + 1, cx0, cy0, cz0, child_begin, n);
        if (depth + 1 < 3) continue;  // its children counted the progress
      }
      // Progress: the fraction of the cube's volume done, counted down to depth 3.
      if (depth < 3) {
        done_ += std::ldexp(1.0, -3 * (depth + 1));
        progress_tick(done_, 1.0);
      }
    }
  }
  double done_ = 0.0;

  // A mixed leaf cell (side 1): kSub^3 sub-cells, each certified or sampled at its centre.
  void leaf(double x0, double y0, double z0, std::size_t begin, std::size_t count) {
    ++cells_;
    const double s = 1.0 / kSub;
    for (int a = 0; a < kSub; ++a)
      for (int b = 0; b < kSub; ++b)
        for (int c = 0; c < kSub; ++c) {
          const double sx = x0 + a * s, sy = y0 + b * s, sz = z0 + c * s;
          const double mx = sx + 0.5 * s, my = sy + 0.5 * s, mz = sz + 0.5 * s;
          bool full = false, touched = false, centre_in = false;
          for (std::size_t k = 0; k < count; ++k) {
            const ScaledSphere& sp = spheres_[static_cast<std::size_t>(cand_[begin + k])];
            const int cl = classify(sp, sx, sy, sz, s);
            if (cl == 2) {
              full = true;
              break;
            }
            if (cl == 1) {
              touched = true;
              if (!centre_in) {
                const double dx = mx - sp.x, dy = my - sp.y, dz = mz - sp.z;
                if (dx * dx + dy * dy + dz * dz <= sp.r2) centre_in = true;
              }
            }
          }
          if (full) {
            certain_.add_cube(sx, sy, sz, s, false);
          } else if (touched) {
            uncertain_.add_cube(sx, sy, sz, s, true);
            if (centre_in) estimated_.add_cube(sx, sy, sz, s, false);
          }
        }
  }

  std::vector<ScaledSphere> spheres_;
  int h_;
  std::vector<int> cand_;  // candidate-list stack
};

}  // namespace

UnionMassProperties union_mass_properties(const std::vector<Vec3>& centers, const std::vector<double>& radii,
                                          double density, int accuracy) {
  validate_spheres(centers, radii, density);
  if (accuracy < 1 || accuracy > 12) fail("union mass accuracy must be in [1, 12] (got ", accuracy, ")");

  // The cube: side L = the largest extent of the bounding box, centred on the box.
  Vec3 lo = centers[0] - Vec3::Constant(radii[0]);
  Vec3 hi = centers[0] + Vec3::Constant(radii[0]);
  for (std::size_t i = 1; i < centers.size(); ++i) {
    lo = lo.cwiseMin(centers[i] - Vec3::Constant(radii[i]));
    hi = hi.cwiseMax(centers[i] + Vec3::Constant(radii[i]));
  }
  const Vec3 q = 0.5 * (lo + hi);
  const double side = (hi - lo).maxCoeff();
  if (!std::isfinite(side) || !(side > 0.0)) fail("the spheres' bounding box must be finite (got extent ", side, " m)");
  const double u = std::ldexp(side, -accuracy);  // leaf cell side, m

  // Spheres in scaled coordinates (leaf cell = 1).
  std::vector<ScaledSphere> scaled(centers.size());
  for (std::size_t i = 0; i < centers.size(); ++i) {
    const Vec3 c = (centers[i] - q) / u;
    const double r = radii[i] / u;
    scaled[i] = ScaledSphere{c[0], c[1], c[2], r * r};
  }

  // Integrate.
  OctreeIntegrator integ(std::move(scaled), accuracy);
  integ.run();
  const Moments& cm = integ.certain_;
  const Moments& em = integ.estimated_;
  const Moments& wm = integ.uncertain_;

  // Estimate (scaled units): volume, centre, second moments about the centre.
  Moments est = cm;
  est.v += em.v;
  for (int i = 0; i < 3; ++i) est.m1[i] += em.m1[i];
  for (int i = 0; i < 6; ++i) est.m2[i] += em.m2[i];
  if (!(est.v > 0.0))
    fail("union mass integration at accuracy ", accuracy,
         " found no volume: the spheres are too small for the grid; raise the accuracy");
  const double c[3] = {est.m1[0] / est.v, est.m1[1] / est.v, est.m1[2] / est.v};
  // Central second moments P_ij = int (x_i - c_i)(x_j - c_j).
  const double pxx = est.m2[0] - est.v * c[0] * c[0];
  const double pyy = est.m2[1] - est.v * c[1] * c[1];
  const double pzz = est.m2[2] - est.v * c[2] * c[2];
  const double pxy = est.m2[3] - est.v * c[0] * c[1];
  const double pxz = est.m2[4] - est.v * c[0] * c[2];
  const double pyz = est.m2[5] - est.v * c[1] * c[2];
  Mat3 j;  // inertia per unit density, scaled units
  j << pyy + pzz, -pxy, -pxz, -pxy, pxx + pzz, -pyz, -pxz, -pyz, pxx + pyy;

  // Back to SI.
  const double u3 = u * u * u, u5 = u3 * u * u;
  UnionMassProperties out;
  out.volume = est.v * u3;
  out.value.mass = density * out.volume;
  out.value.center_of_mass = q + u * Vec3(c[0], c[1], c[2]);
  out.value.inertia = density * u5 * j;
  out.cells = integ.cells_;

  // Volume and mass bounds: max(|E|, |W| - |E|).
  constexpr double kRound = 1e-10;  // relative allowance for floating-point rounding
  const double vb = std::max(em.v, wm.v - em.v);
  out.volume_error_bound = vb * u3 + kRound * out.volume;
  out.mass_error_bound = density * out.volume_error_bound;

  // Centre-of-mass bound: |b| / V_t, V_t >= |C|.
  double b2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double cs = std::sqrt(wm.v * wm.central2(i, c));
    const double tri = wm.abs1[i] + wm.v * std::fabs(c[i]);
    const double bi = std::min(cs, tri);
    b2 += bi * bi;
  }
  const double com_bound_scaled = cm.v > 0.0 ? std::sqrt(b2) / cm.v : std::numeric_limits<double>::infinity();
  out.center_of_mass_error_bound = u * com_bound_scaled + kRound * (out.value.center_of_mass.norm() + side);

  // Inertia bound: diagonal max(int_E g_ii, int_W g_ii - int_E g_ii), off-diagonal
  // int_W (y_i^2 + y_j^2) / 2, plus the shift from c_e to c_t.
  const double w2[3] = {wm.central2(0, c), wm.central2(1, c), wm.central2(2, c)};
  const double e2[3] = {em.central2(0, c), em.central2(1, c), em.central2(2, c)};
  double ib = 0.0;
  for (int i = 0; i < 3; ++i) {
    const int a = (i + 1) % 3, b = (i + 2) % 3;
    const double wg = w2[a] + w2[b], eg = e2[a] + e2[b];
    ib = std::max(ib, std::max(eg, wg - eg));
    ib = std::max(ib, 0.5 * (w2[a] + w2[b]));  // off-diagonal (a, b)
  }
  const double com_b = u * com_bound_scaled;
  const double mass_hi = density * (cm.v + wm.v) * u3;
  out.inertia_error_bound =
      density * u5 * ib + mass_hi * com_b * com_b + kRound * out.value.inertia.cwiseAbs().maxCoeff();
  return out;
}

MassProperties naive_sphere_sum_mass_properties(const std::vector<Vec3>& centers, const std::vector<double>& radii,
                                                double density) {
  validate_spheres(centers, radii, density);
  // Mass and centre of mass of the spheres counted separately.
  MassProperties out;
  Vec3 first = Vec3::Zero();
  for (std::size_t i = 0; i < centers.size(); ++i) {
    const double m = density * 4.0 / 3.0 * M_PI * radii[i] * radii[i] * radii[i];
    out.mass += m;
    first += m * centers[i];
  }
  out.center_of_mass = first / out.mass;
  // Inertia: 2/5 m r^2 about each centre plus the parallel-axis term m (|d|^2 1 - d d^T).
  for (std::size_t i = 0; i < centers.size(); ++i) {
    const double m = density * 4.0 / 3.0 * M_PI * radii[i] * radii[i] * radii[i];
    const Vec3 d = centers[i] - out.center_of_mass;
    out.inertia += Mat3::Identity() * (0.4 * m * radii[i] * radii[i]) +
                   m * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
  }
  return out;
}

}  // namespace clumpdem
