// Union-of-spheres mass properties (core/src/templates/union_mass.cpp) against references that
// do not use the octree: closed forms (sphere, lens of two equal spheres:
// V = pi (4r + d)(2r - d)^2 / 12, the textbook volume of the intersection of two equal spheres)
// and, for spheres centred on one line, the exact integral of the axisymmetric profile (1-D
// Gauss-Legendre on each piece where one sphere gives the largest cross-section: exact, since
// the integrands are polynomials there).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "mass/paper_clump.hpp"
#include "clumpdem/union_mass.hpp"
#include "test_util.hpp"

using namespace clumpdem;
using clumpdem_test::note;
using clumpdem_test::throws_with;

namespace {

struct Reference {
  double volume = 0.0;
  Vec3 com = Vec3::Zero();
  Mat3 inertia = Mat3::Zero();  // about com, density 1
};

// Union of spheres centred at p0 + t_i u (u a unit vector), density 1. At abscissa t the
// cross-section is a disk of radius^2 rho2(t) = max_i (r_i^2 - (t - t_i)^2); volume
// int pi rho2, axial moment int t pi rho2, axial inertia int pi rho2^2 / 2, transverse second
// moment int pi rho2^2 / 4 (per transverse axis).
Reference axisymmetric_reference(const Vec3& p0, const Vec3& u, const std::vector<double>& t,
                                 const std::vector<double>& r) {
  // Breakpoints: the ends of every sphere and every pair's profile crossing.
  std::vector<double> bp;
  for (std::size_t i = 0; i < t.size(); ++i) {
    bp.push_back(t[i] - r[i]);
    bp.push_back(t[i] + r[i]);
    for (std::size_t j = 0; j < i; ++j) {
      if (t[i] == t[j]) continue;
      bp.push_back((r[i] * r[i] - r[j] * r[j] - t[i] * t[i] + t[j] * t[j]) / (2.0 * (t[j] - t[i])));
    }
  }
  std::sort(bp.begin(), bp.end());
  double tmin = 1e300, tmax = -1e300;
  for (std::size_t i = 0; i < t.size(); ++i) {
    tmin = std::min(tmin, t[i] - r[i]);
    tmax = std::max(tmax, t[i] + r[i]);
  }
  // 5-point Gauss-Legendre (exact to degree 9).
  const double gx[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640};
  const double gw[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                        0.2369268850561891};
  double v = 0.0, s1 = 0.0, s2 = 0.0, q4 = 0.0;  // int pi rho2, int t pi rho2, int t^2 pi rho2, int pi rho2^2
  for (std::size_t k = 0; k + 1 < bp.size(); ++k) {
    const double a = std::max(bp[k], tmin), b = std::min(bp[k + 1], tmax);
    if (!(b > a)) continue;
    // The active sphere on (a, b) (the one with the largest profile at the midpoint).
    const double mid = 0.5 * (a + b);
    int act = -1;
    double best = 0.0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const double val = r[i] * r[i] - (mid - t[i]) * (mid - t[i]);
      if (val > best) {
        best = val;
        act = static_cast<int>(i);
      }
    }
    if (act < 0) continue;
    for (int g = 0; g < 5; ++g) {
      const double x = mid + 0.5 * (b - a) * gx[g];
      const double w = 0.5 * (b - a) * gw[g];
      const double p2 = r[act] * r[act] - (x - t[act]) * (x - t[act]);
      v += w * M_PI * p2;
      s1 += w * M_PI * p2 * x;
      s2 += w * M_PI * p2 * x * x;
      q4 += w * M_PI * p2 * p2;
    }
  }
  Reference ref;
  ref.volume = v;
  const double tc = s1 / v;
  ref.com = p0 + tc * u;
  const double i_axis = q4 / 2.0;
  const double i_perp = q4 / 4.0 + (s2 - v * tc * tc);
  ref.inertia = i_perp * (Mat3::Identity() - u * u.transpose()) + i_axis * u * u.transpose();
  return ref;
}

struct Errors {
  double volume, mass, com, inertia;
};

Errors errors_of(const UnionMassProperties& um, const Reference& ref, double density) {
  return Errors{std::fabs(um.volume - ref.volume), std::fabs(um.value.mass - density * ref.volume),
                (um.value.center_of_mass - ref.com).norm(),
                (um.value.inertia - density * ref.inertia).cwiseAbs().maxCoeff()};
}

// Checks bounds >= errors at accuracies 3, 5, 7 (and the coarse 1), that bounds shrink and that
// the errors at 7 are below those at 3; prints the numbers.
void check_convergence(const std::string& name, const std::vector<Vec3>& c, const std::vector<double>& r,
                       double density, const Reference& ref) {
  std::vector<Errors> err, bnd;
  const int levels[] = {1, 3, 5, 7};
  for (int h : levels) {
    const UnionMassProperties um = union_mass_properties(c, r, density, h);
    const Errors e = errors_of(um, ref, density);
    const Errors b{um.volume_error_bound, um.mass_error_bound, um.center_of_mass_error_bound, um.inertia_error_bound};
    std::printf("  [%s h=%d] rel.err/bound: volume %.3e / %.3e  com %.3e / %.3e  inertia %.3e / %.3e  (cells %ld)\n",
                name.c_str(), h, e.volume / ref.volume, b.volume / ref.volume, e.com, b.com,
                e.inertia / (density * ref.inertia.cwiseAbs().maxCoeff()),
                b.inertia / (density * ref.inertia.cwiseAbs().maxCoeff()), um.cells);
    EXPECT_LE(e.volume, b.volume) << name << " h=" << h;
    EXPECT_LE(e.mass, b.mass) << name << " h=" << h;
    EXPECT_LE(e.com, b.com) << name << " h=" << h;
    EXPECT_LE(e.inertia, b.inertia) << name << " h=" << h;
    EXPECT_NEAR(um.value.mass, density * um.volume, 1e-12 * um.value.mass);
    err.push_back(e);
    bnd.push_back(b);
  }
  // Bounds shrink by at least 2x per two levels; errors at h = 7 below those at h = 3.
  for (std::size_t k = 2; k < bnd.size(); ++k) {
    EXPECT_LT(bnd[k].volume, 0.5 * bnd[k - 1].volume) << name;
    EXPECT_LT(bnd[k].com, 0.5 * bnd[k - 1].com) << name;
    EXPECT_LT(bnd[k].inertia, 0.5 * bnd[k - 1].inertia) << name;
  }
  EXPECT_LT(err[3].volume, err[1].volume) << name;
  EXPECT_LT(err[3].inertia, err[1].inertia) << name;
  EXPECT_LE(err[3].com, std::max(err[1].com, 1e-15)) << name;
  // At h = 7 the estimate is good to 1e-3 (relative) in volume and inertia.
  EXPECT_LT(err[3].volume, 1e-3 * ref.volume) << name;
  EXPECT_LT(err[3].inertia, 1e-3 * density * ref.inertia.cwiseAbs().maxCoeff()) << name;
}

}  // namespace

TEST(UnionMass, OneSphereMatchesClosedForm) {
  const double r = 0.03, rho = 500.0;
  const Vec3 c(0.1, -0.2, 0.05);
  const Reference ref = axisymmetric_reference(c, Vec3::UnitX(), {0.0}, {r});
  // The 1-D reference itself against the closed form.
  EXPECT_NEAR(ref.volume, 4.0 / 3.0 * M_PI * r * r * r, 1e-15);
  EXPECT_NEAR(ref.inertia(0, 0), 0.4 * ref.volume * r * r, 1e-18);
  EXPECT_NEAR(ref.inertia(1, 1), 0.4 * ref.volume * r * r, 1e-18);
  check_convergence("one sphere", {c}, {r}, rho, ref);
  // Symmetric grid: the centre of mass of a single sphere is exact (to round-off).
  const UnionMassProperties um = union_mass_properties({c}, {r}, rho, 5);
  EXPECT_LT((um.value.center_of_mass - c).norm(), 1e-15);
  const MassProperties exact = MassProperties::solid_sphere(r, rho, c);
  EXPECT_LE(std::fabs(um.value.mass - exact.mass), um.mass_error_bound);
}

TEST(UnionMass, CoincidentSpheresEqualOneSphere) {
  const double r = 0.5, rho = 1000.0;
  const Vec3 c(1.0, 2.0, 3.0);
  for (int h : {3, 6}) {
    const UnionMassProperties one = union_mass_properties({c}, {r}, rho, h);
    const UnionMassProperties two = union_mass_properties({c, c}, {r, r}, rho, h);
    EXPECT_EQ(one.volume, two.volume);
    EXPECT_EQ(one.value.mass, two.value.mass);
    EXPECT_EQ(one.value.center_of_mass, two.value.center_of_mass);
    EXPECT_EQ(one.value.inertia, two.value.inertia);
    EXPECT_EQ(one.volume_error_bound, two.volume_error_bound);
    // A smaller sphere inside changes nothing either.
    const UnionMassProperties in = union_mass_properties({c, c + Vec3(0.1, 0, 0)}, {r, 0.2}, rho, h);
    EXPECT_EQ(one.volume, in.volume);
    EXPECT_EQ(one.value.inertia, in.value.inertia);
  }
}

TEST(UnionMass, TwoEqualOverlappingSpheresLens) {
  const double r = 1.0, d = 1.2, rho = 2.0;
  const Vec3 a(-0.6, 0.0, 0.0), b(0.6, 0.0, 0.0);
  const double lens = M_PI * (4.0 * r + d) * (2.0 * r - d) * (2.0 * r - d) / 12.0;
  const double vu = 2.0 * 4.0 / 3.0 * M_PI * r * r * r - lens;
  const Reference ref = axisymmetric_reference(Vec3::Zero(), Vec3::UnitX(), {-0.6, 0.6}, {r, r});
  EXPECT_NEAR(ref.volume, vu, 1e-13);  // the 1-D reference against the closed form
  check_convergence("two equal spheres", {a, b}, {r, r}, rho, ref);
  // Centre of mass at the midpoint by symmetry: the estimate is symmetric too.
  const UnionMassProperties um = union_mass_properties({a, b}, {r, r}, rho, 6);
  EXPECT_LT(um.value.center_of_mass.norm(), 1e-14);
  EXPECT_LE(std::fabs(um.volume - vu), um.volume_error_bound);
  note("lens_union_volume_rel_error_h6", std::fabs(um.volume - vu) / vu);
}

TEST(UnionMass, TwoUnequalOverlappingSpheres) {
  // Centres along a tilted axis so that nothing is aligned with the grid.
  const Vec3 u = Vec3(1.0, 2.0, -0.5).normalized();
  const Vec3 p0(0.3, -0.1, 0.7);
  const std::vector<double> t = {0.0, 0.9}, r = {0.7, 0.4};
  const Reference ref = axisymmetric_reference(p0, u, t, r);
  // Cross-check the 1-D reference by the spherical-cap closed forms: union = A + B - lens,
  // lens = cap of A (height ha) + cap of B (height hb), cap volume pi h^2 (3R - h) / 3.
  const double dd = 0.9, ra = 0.7, rb = 0.4;
  const double xa = (dd * dd + ra * ra - rb * rb) / (2.0 * dd);  // plane of the circle from A
  const double ha = ra - xa, hb = rb - (dd - xa);
  const double cap = M_PI * ha * ha * (3 * ra - ha) / 3.0 + M_PI * hb * hb * (3 * rb - hb) / 3.0;
  EXPECT_NEAR(ref.volume, 4.0 / 3.0 * M_PI * (ra * ra * ra + rb * rb * rb) - cap, 1e-13);
  std::vector<Vec3> c = {p0 + t[0] * u, p0 + t[1] * u};
  check_convergence("two unequal spheres", c, r, 7800.0, ref);
}

TEST(UnionMass, ChainOfThreeSpheres) {
  const Vec3 u = Vec3(0.2, -0.3, 1.0).normalized();
  const Vec3 p0(-1.0, 0.5, 0.25);
  const std::vector<double> t = {0.0, 0.35, 0.8}, r = {0.3, 0.25, 0.35};
  const Reference ref = axisymmetric_reference(p0, u, t, r);
  std::vector<Vec3> c;
  for (double ti : t) c.push_back(p0 + ti * u);
  check_convergence("chain of three", c, r, 1.0, ref);
}

TEST(UnionMass, BoundsHoldOnRandomCollinearClusters) {
  // Random clusters of 1-5 spheres on random lines (overlapping, nested or apart), at every
  // accuracy from 2 to 8: the reported bounds always cover the true errors.
  std::mt19937 gen(2024);
  std::uniform_real_distribution<double> uni(-1.0, 1.0), rad(0.05, 0.6);
  std::uniform_int_distribution<int> count(1, 5);
  double worst_ratio = 0.0;  // largest error / bound seen (must stay <= 1)
  for (int rep = 0; rep < 12; ++rep) {
    const Vec3 u = Vec3(uni(gen), uni(gen), uni(gen)).normalized();
    const Vec3 p0(uni(gen), uni(gen), uni(gen));
    std::vector<double> t, r;
    const int n = count(gen);
    for (int i = 0; i < n; ++i) {
      t.push_back(uni(gen));
      r.push_back(rad(gen));
    }
    const Reference ref = axisymmetric_reference(p0, u, t, r);
    std::vector<Vec3> c;
    for (double ti : t) c.push_back(p0 + ti * u);
    for (int h = 2; h <= 8; h += 2) {
      const UnionMassProperties um = union_mass_properties(c, r, 3.0, h);
      const Errors e = errors_of(um, ref, 3.0);
      EXPECT_LE(e.volume, um.volume_error_bound) << "rep " << rep << " h " << h;
      EXPECT_LE(e.mass, um.mass_error_bound) << "rep " << rep << " h " << h;
      EXPECT_LE(e.com, um.center_of_mass_error_bound) << "rep " << rep << " h " << h;
      EXPECT_LE(e.inertia, um.inertia_error_bound) << "rep " << rep << " h " << h;
      worst_ratio = std::max({worst_ratio, e.volume / um.volume_error_bound, e.com / um.center_of_mass_error_bound,
                              e.inertia / um.inertia_error_bound});
    }
  }
  note("random_collinear_worst_error_over_bound", worst_ratio);
}

TEST(UnionMass, CoarseEstimatesWithinBoundsOfFineOnes) {
  // A non-collinear random cluster has no closed form; the true value lies within the bound
  // of every estimate, so estimates at two accuracies differ by at most the sum of bounds.
  std::mt19937 gen(99);
  std::uniform_real_distribution<double> pos(-0.6, 0.6), rad(0.1, 0.4);
  std::vector<Vec3> c;
  std::vector<double> r;
  for (int i = 0; i < 40; ++i) {
    c.emplace_back(pos(gen), pos(gen), pos(gen));
    r.push_back(rad(gen));
  }
  const UnionMassProperties fine = union_mass_properties(c, r, 1.0, 9);
  for (int h : {3, 5, 7}) {
    const UnionMassProperties um = union_mass_properties(c, r, 1.0, h);
    EXPECT_LE(std::fabs(um.volume - fine.volume), um.volume_error_bound + fine.volume_error_bound);
    EXPECT_LE((um.value.center_of_mass - fine.value.center_of_mass).norm(),
              um.center_of_mass_error_bound + fine.center_of_mass_error_bound);
    EXPECT_LE((um.value.inertia - fine.value.inertia).cwiseAbs().maxCoeff(),
              um.inertia_error_bound + fine.inertia_error_bound);
    std::printf("  [random 40 h=%d] |V - V9|/V = %.2e (bound %.2e), |I - I9|/I = %.2e (bound %.2e)\n", h,
                std::fabs(um.volume - fine.volume) / fine.volume, um.volume_error_bound / fine.volume,
                (um.value.inertia - fine.value.inertia).cwiseAbs().maxCoeff() / fine.value.inertia.maxCoeff(),
                um.inertia_error_bound / fine.value.inertia.maxCoeff());
  }
}

TEST(UnionMass, NaiveSumDoubleCountsTheLens) {
  const double r = 0.02, d = 0.015, rho = 500.0;
  const std::vector<Vec3> c = {Vec3(0, 0, 0), Vec3(d, 0, 0)};
  const std::vector<double> rr = {r, r};
  const double lens = M_PI * (4.0 * r + d) * (2.0 * r - d) * (2.0 * r - d) / 12.0;
  const MassProperties naive = naive_sphere_sum_mass_properties(c, rr, rho);
  // The naive sum is exactly the two spheres: the union plus the lens once more.
  EXPECT_NEAR(naive.mass, rho * 2.0 * 4.0 / 3.0 * M_PI * r * r * r, 1e-15);
  const double v_union = 2.0 * 4.0 / 3.0 * M_PI * r * r * r - lens;
  EXPECT_NEAR(naive.mass / rho - v_union, lens, 1e-18);
  EXPECT_NEAR(naive.center_of_mass[0], d / 2.0, 1e-15);
  EXPECT_NEAR(naive.inertia(0, 0), naive.mass * 0.4 * r * r, 1e-15 * naive.inertia(0, 0));
  EXPECT_NEAR(naive.inertia(1, 1), naive.mass * (0.4 * r * r + d * d / 4.0), 1e-12 * naive.inertia(1, 1));
  // The union differs from the naive sum by the lens, within the union's bound.
  const UnionMassProperties um = union_mass_properties(c, rr, rho, 7);
  EXPECT_LE(std::fabs((naive.mass - um.value.mass) - rho * lens), um.mass_error_bound);
  EXPECT_GT(naive.mass - um.value.mass, 10.0 * um.mass_error_bound);
  note("naive_minus_union_mass_over_lens_mass", (naive.mass - um.value.mass) / (rho * lens));
}

TEST(UnionMass, InvariantUnderTranslationAndRotation) {
  // A random cluster of 25 overlapping spheres.
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> pos(-0.5, 0.5), rad(0.15, 0.35);
  std::vector<Vec3> c;
  std::vector<double> r;
  for (int i = 0; i < 25; ++i) {
    c.emplace_back(pos(gen), pos(gen), pos(gen));
    r.push_back(rad(gen));
  }
  const Mat3 rot = Eigen::AngleAxisd(0.7, Vec3(1, -2, 3).normalized()).toRotationMatrix();
  const Vec3 shift(3.3, -1.7, 12.9);
  std::vector<Vec3> c2;
  for (const Vec3& p : c) c2.push_back(rot * p + shift);
  for (int h : {4, 6}) {
    const UnionMassProperties a = union_mass_properties(c, r, 1000.0, h);
    const UnionMassProperties b = union_mass_properties(c2, r, 1000.0, h);
    EXPECT_LE(std::fabs(a.value.mass - b.value.mass), a.mass_error_bound + b.mass_error_bound);
    EXPECT_LE((rot * a.value.center_of_mass + shift - b.value.center_of_mass).norm(),
              a.center_of_mass_error_bound + b.center_of_mass_error_bound);
    // Every component of the rotated tensor (rotating an error matrix whose components are at
    // most e gives components at most |E|_2 <= 3 e), and the principal moments (Weyl: within 3x
    // the component bound each).
    const Mat3 ia = rot * a.value.inertia * rot.transpose();
    EXPECT_LE((ia - b.value.inertia).cwiseAbs().maxCoeff(), 3.0 * a.inertia_error_bound + b.inertia_error_bound);
    Vec3 ma, mb;
    Mat3 axa, axb;
    a.value.principal(ma, axa);
    b.value.principal(mb, axb);
    for (int k = 0; k < 3; ++k)
      EXPECT_LE(std::fabs(ma[k] - mb[k]), 3.0 * (a.inertia_error_bound + b.inertia_error_bound));
    EXPECT_NO_THROW(a.value.validate());
    std::printf("  [invariance h=%d] |dm|/m = %.2e (bound %.2e), principal dI/I = %.2e (bound %.2e)\n", h,
                std::fabs(a.value.mass - b.value.mass) / a.value.mass,
                (a.mass_error_bound + b.mass_error_bound) / a.value.mass,
                (ma - mb).cwiseAbs().maxCoeff() / ma.maxCoeff(),
                3.0 * (a.inertia_error_bound + b.inertia_error_bound) / ma.maxCoeff());
  }
}

TEST(UnionMass, DyadicTranslationChangesNothing) {
  // Dyadic centres and radii, shifted by a dyadic offset: the scaled problem is bit-identical.
  const std::vector<Vec3> c = {Vec3(0.25, 0.0, -0.125), Vec3(-0.375, 0.5, 0.0), Vec3(0.0, -0.25, 0.5)};
  const std::vector<double> r = {0.5, 0.375, 0.4375};
  const Vec3 shift(4.0, -2.5, 0.75);
  std::vector<Vec3> c2;
  for (const Vec3& p : c) c2.push_back(p + shift);
  const UnionMassProperties a = union_mass_properties(c, r, 3.0, 6);
  const UnionMassProperties b = union_mass_properties(c2, r, 3.0, 6);
  EXPECT_EQ(a.volume, b.volume);
  EXPECT_EQ(a.value.inertia, b.value.inertia);
  EXPECT_EQ(a.volume_error_bound, b.volume_error_bound);
  EXPECT_EQ(a.cells, b.cells);
  EXPECT_LT((a.value.center_of_mass + shift - b.value.center_of_mass).norm(), 1e-14);
}

TEST(UnionMass, DeterministicRepeatedCalls) {
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> pos(-1.0, 1.0);
  std::vector<Vec3> c;
  std::vector<double> r;
  for (int i = 0; i < 60; ++i) {
    c.emplace_back(pos(gen), pos(gen), pos(gen));
    r.push_back(0.3 + 0.1 * pos(gen));
  }
  const UnionMassProperties a = union_mass_properties(c, r, 1.0, 6);
  const UnionMassProperties b = union_mass_properties(c, r, 1.0, 6);
  EXPECT_EQ(a.volume, b.volume);
  EXPECT_EQ(a.value.center_of_mass, b.value.center_of_mass);
  EXPECT_EQ(a.value.inertia, b.value.inertia);
  EXPECT_EQ(a.inertia_error_bound, b.inertia_error_bound);
}

// The paper's kind of clump: ~1600 spheres of radius 1/16 of the body's diameter filling a
// sphere (centres on a 16^3 grid), at accuracy 3, 5, 7.
TEST(UnionMass, PaperSizedClumpCostAndBounds) {
  std::vector<Vec3> c;
  std::vector<double> rr;
  clumpdem_test::paper_clump(0.03, c, rr);  // the paper's bodies: radius 0.03 m
  note("paper_clump_spheres", static_cast<double>(c.size()));
  ASSERT_GT(c.size(), 1400u);
  ASSERT_LT(c.size(), 1900u);
  UnionMassProperties prev;
  for (int h : {3, 5, 7}) {
    const UnionMassProperties um = union_mass_properties(c, rr, 500.0, h);
    Vec3 m;
    Mat3 ax;
    um.value.principal(m, ax);
    std::printf(
        "  [paper clump h=%d] cells %ld, mass %.6e kg (rel bound %.2e), |com| %.2e m "
        "(bound %.2e), principal (%.6e, %.6e, %.6e) (component bound %.2e)\n",
        h, um.cells, um.value.mass, um.mass_error_bound / um.value.mass, um.value.center_of_mass.norm(),
        um.center_of_mass_error_bound, m[0], m[1], m[2], um.inertia_error_bound);
    if (h > 3) {
      // The finer estimate lies within both bounds of the coarser one.
      EXPECT_LE(std::fabs(um.value.mass - prev.value.mass), prev.mass_error_bound + um.mass_error_bound);
      EXPECT_LE((um.value.inertia - prev.value.inertia).cwiseAbs().maxCoeff(),
                prev.inertia_error_bound + um.inertia_error_bound);
      EXPECT_LT(um.mass_error_bound, prev.mass_error_bound);
    }
    prev = um;
  }
  // The cost, as the leaf cells evaluated (deterministic; 265,392 when written; the seconds are
  // measured by benchmarks/shapes.cpp).
  note("paper_clump_cells_h7", static_cast<double>(prev.cells));
  EXPECT_LT(prev.cells, 300000);
}

TEST(UnionMass, BadInput) {
  const std::vector<Vec3> c = {Vec3::Zero()};
  const std::vector<double> r = {1.0};
  EXPECT_TRUE(throws_with([&] { union_mass_properties(c, r, 1.0, 0); }, {"accuracy", "[1, 12]", "0"}));
  EXPECT_TRUE(throws_with([&] { union_mass_properties(c, r, 1.0, 13); }, {"accuracy", "13"}));
  EXPECT_TRUE(throws_with([&] { union_mass_properties({}, {}, 1.0, 5); }, {"at least one sphere"}));
  EXPECT_TRUE(throws_with([&] { union_mass_properties(c, {1.0, 2.0}, 1.0, 5); }, {"differ in number"}));
  EXPECT_TRUE(throws_with([&] { union_mass_properties({Vec3(NAN, 0, 0)}, r, 1.0, 5); }, {"sphere 0", "finite"}));
  EXPECT_TRUE(throws_with([&] { union_mass_properties(c, {0.0}, 1.0, 5); }, {"radius", "positive"}));
  EXPECT_TRUE(throws_with([&] { union_mass_properties(c, {-1.0}, 1.0, 5); }, {"radius", "positive"}));
  EXPECT_TRUE(throws_with([&] { union_mass_properties(c, {INFINITY}, 1.0, 5); }, {"radius", "finite"}));
  EXPECT_TRUE(throws_with([&] { union_mass_properties(c, r, 0.0, 5); }, {"density"}));
  EXPECT_TRUE(throws_with([&] { union_mass_properties(c, r, NAN, 5); }, {"density"}));
  EXPECT_TRUE(throws_with([&] { naive_sphere_sum_mass_properties({}, {}, 1.0); }, {"at least one sphere"}));
  // Two tiny spheres far apart at accuracy 1: no sample point falls inside.
  const std::vector<Vec3> far = {Vec3(-0.5, 0, 0), Vec3(0.5, 0, 0)};
  EXPECT_TRUE(throws_with([&] { union_mass_properties(far, {1e-3, 1e-3}, 1.0, 1); }, {"raise the accuracy"}));
  EXPECT_NO_THROW(union_mass_properties(far, {1e-3, 1e-3}, 1.0, 9));
  EXPECT_TRUE(throws_with([&] { naive_sphere_sum_mass_properties(c, r, -2.0); }, {"density"}));
}
