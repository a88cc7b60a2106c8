// Analytic shapes (core/src/templates/shapes.cpp): exact mass properties, voxelisation
// convergence and surface samples. References: the textbook moments of inertia; the surface
// area of a triaxial ellipsoid by Legendre's formula with incomplete elliptic integrals (DLMF
// 19.33.2), of spheroids by their elementary closed forms, and Knud Thomsen's approximation
// S ~ 4 pi ((a^p b^p + a^p c^p + b^p c^p) / 3)^(1/p), p = 1.6075, worst relative error 1.061%.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numeric>

#include "clumpdem/shapes.hpp"
#include "test_util.hpp"

using namespace clumpdem;
using clumpdem_test::note;
using clumpdem_test::throws_with;

namespace {

// Legendre: a >= b >= c, cos(phi) = c / a, k^2 = a^2 (b^2 - c^2) / (b^2 (a^2 - c^2)),
// S = 2 pi c^2 + 2 pi a b / sin(phi) (E(phi, k) sin^2(phi) + F(phi, k) cos^2(phi)).
double ellipsoid_area_legendre(double a, double b, double c) {
  // sort descending
  if (a < b) std::swap(a, b);
  if (b < c) std::swap(b, c);
  if (a < b) std::swap(a, b);
  if (a == c) return 4.0 * M_PI * a * a;
  const double phi = std::acos(c / a);
  const double k = std::sqrt(a * a * (b * b - c * c) / (b * b * (a * a - c * c)));
  const double s = std::sin(phi), co = std::cos(phi);
  return 2.0 * M_PI * c * c +
         2.0 * M_PI * a * b / s * (std::ellint_2(k, phi) * s * s + std::ellint_1(k, phi) * co * co);
}

// Oblate spheroid (a = b > c): S = 2 pi a^2 (1 + (1 - e^2) / e atanh(e)), e^2 = 1 - c^2 / a^2.
double oblate_area(double a, double c) {
  const double e = std::sqrt(1.0 - c * c / (a * a));
  return 2.0 * M_PI * a * a * (1.0 + (1.0 - e * e) / e * std::atanh(e));
}
// Prolate spheroid (a > b = c): S = 2 pi b^2 (1 + a / (b e) asin(e)), e^2 = 1 - b^2 / a^2.
double prolate_area(double a, double b) {
  const double e = std::sqrt(1.0 - b * b / (a * a));
  return 2.0 * M_PI * b * b * (1.0 + a / (b * e) * std::asin(e));
}

double thomsen_area(double a, double b, double c) {
  const double p = 1.6075;
  return 4.0 * M_PI * std::pow((std::pow(a * b, p) + std::pow(a * c, p) + std::pow(b * c, p)) / 3.0, 1.0 / p);
}

double sum(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }

// Common checks of a sample set: unit outward normals, points on the surface (the
// closed-set inside test holds at p - tiny n and fails at p + tiny n), and the divergence
// theorem sum (p . n) A / 3 ~ volume.
void check_samples(const Shape& s, const SurfaceSamples& ss, double vol_tol) {
  ASSERT_EQ(ss.points.size(), ss.normals.size());
  ASSERT_EQ(ss.points.size(), ss.areas.size());
  ASSERT_GT(ss.points.size(), 0u);
  const double scale = s.half_extent().maxCoeff();
  double div = 0.0;
  for (std::size_t i = 0; i < ss.points.size(); ++i) {
    EXPECT_NEAR(ss.normals[i].norm(), 1.0, 1e-12);
    EXPECT_GT(ss.areas[i], 0.0);
    EXPECT_TRUE(s.inside(ss.points[i] - 1e-9 * scale * ss.normals[i])) << s.describe() << " sample " << i;
    EXPECT_FALSE(s.inside(ss.points[i] + 1e-9 * scale * ss.normals[i])) << s.describe() << " sample " << i;
    div += ss.points[i].dot(ss.normals[i]) * ss.areas[i];
  }
  EXPECT_NEAR(div / 3.0, s.volume(), vol_tol * s.volume()) << s.describe();
}

}  // namespace

TEST(Shapes, ExactMassProperties) {
  const double rho = 700.0;
  {
    const double r = 0.03;
    const MassProperties mp = Shape::sphere(r).mass_properties(rho);
    const MassProperties ref = MassProperties::solid_sphere(r, rho);
    EXPECT_DOUBLE_EQ(mp.mass, ref.mass);
    EXPECT_TRUE(mp.inertia.isApprox(ref.inertia, 1e-14));
    EXPECT_EQ(mp.center_of_mass, Vec3::Zero());
  }
  {
    const Vec3 ax(0.3, 0.2, 0.1);
    const MassProperties mp = Shape::ellipsoid(ax).mass_properties(rho);
    const double m = rho * 4.0 / 3.0 * M_PI * 0.3 * 0.2 * 0.1;
    EXPECT_DOUBLE_EQ(mp.mass, m);
    EXPECT_NEAR(mp.inertia(0, 0), m * (0.04 + 0.01) / 5.0, 1e-15 * m);
    EXPECT_NEAR(mp.inertia(1, 1), m * (0.09 + 0.01) / 5.0, 1e-15 * m);
    EXPECT_NEAR(mp.inertia(2, 2), m * (0.09 + 0.04) / 5.0, 1e-15 * m);
    EXPECT_EQ(mp.inertia(0, 1), 0.0);
  }
  {
    const Vec3 e(0.4, 0.2, 0.1);
    const MassProperties mp = Shape::box(e).mass_properties(rho);
    const double m = rho * 0.4 * 0.2 * 0.1;
    EXPECT_DOUBLE_EQ(mp.mass, m);
    EXPECT_NEAR(mp.inertia(0, 0), m * (0.04 + 0.01) / 12.0, 1e-15 * m);
    EXPECT_NEAR(mp.inertia(1, 1), m * (0.16 + 0.01) / 12.0, 1e-15 * m);
    EXPECT_NEAR(mp.inertia(2, 2), m * (0.16 + 0.04) / 12.0, 1e-15 * m);
  }
  {
    const double r = 0.1, len = 0.5;
    const MassProperties mp = Shape::cylinder(r, len).mass_properties(rho);
    const double m = rho * M_PI * r * r * len;
    EXPECT_DOUBLE_EQ(mp.mass, m);
    EXPECT_NEAR(mp.inertia(0, 0), m * (3 * r * r + len * len) / 12.0, 1e-15 * m);
    EXPECT_NEAR(mp.inertia(1, 1), m * (3 * r * r + len * len) / 12.0, 1e-15 * m);
    EXPECT_NEAR(mp.inertia(2, 2), m * r * r / 2.0, 1e-15 * m);
    EXPECT_NO_THROW(mp.validate());
  }
}

TEST(Shapes, InsideHalfExtentVolumeDescribe) {
  const Shape c = Shape::cylinder(1.0, 4.0);
  EXPECT_TRUE(c.inside(Vec3(0.6, 0.8, 2.0)));  // on the rim: closed set
  EXPECT_FALSE(c.inside(Vec3(0.6, 0.8, 2.0001)));
  EXPECT_EQ(c.half_extent(), Vec3(1.0, 1.0, 2.0));
  EXPECT_DOUBLE_EQ(c.volume(), 4.0 * M_PI);
  const Shape b = Shape::box(Vec3(2, 4, 6));
  EXPECT_EQ(b.half_extent(), Vec3(1, 2, 3));
  EXPECT_TRUE(b.inside(Vec3(1, -2, 3)));
  EXPECT_FALSE(b.inside(Vec3(1.01, 0, 0)));
  const Shape e = Shape::ellipsoid(Vec3(3, 2, 1));
  EXPECT_TRUE(e.inside(Vec3(0, 0, 1)));
  EXPECT_FALSE(e.inside(Vec3(0, 1.5, 0.8)));
  EXPECT_EQ(Shape::ellipsoid(Vec3(0.003, 0.002, 0.001)).describe(), "ellipsoid (0.003, 0.002, 0.001) m");
  EXPECT_EQ(Shape::sphere(0.03).describe(), "sphere radius 0.03 m");
  EXPECT_EQ(Shape::box(Vec3(1, 2, 3)).describe(), "box (1, 2, 3) m");
  EXPECT_EQ(Shape::cylinder(0.5, 2).describe(), "cylinder radius 0.5 m length 2 m");
}

TEST(Shapes, VoxelisationGridLayout) {
  // Box 3 x 2 x 1 at dim 6: voxel 0.5, grid 6 x 4 x 2, all occupied.
  const VoxelGrid g = Shape::box(Vec3(3, 2, 1)).voxelize(6);
  EXPECT_EQ(g.nx, 6);
  EXPECT_EQ(g.ny, 4);
  EXPECT_EQ(g.nz, 2);
  EXPECT_DOUBLE_EQ(g.voxel_size, 0.5);
  EXPECT_TRUE(g.origin.isApprox(Vec3(-1.5, -1.0, -0.5)));
  EXPECT_EQ(g.count(), 48u);
  EXPECT_DOUBLE_EQ(g.volume(), 6.0);
  // Non-commensurate extent: grid just covers (ceil), centred.
  const VoxelGrid h = Shape::box(Vec3(1.0, 0.3, 0.25)).voxelize(10);
  EXPECT_EQ(h.nx, 10);
  EXPECT_EQ(h.ny, 3);
  EXPECT_EQ(h.nz, 3);
  EXPECT_NEAR(h.origin[2], -0.15, 1e-15);
  // dim = 1: a single voxel, occupied (its centre is the shape's centre).
  const VoxelGrid one = Shape::sphere(1.0).voxelize(1);
  EXPECT_EQ(one.nx * one.ny * one.nz, 1);
  EXPECT_EQ(one.count(), 1u);
}

TEST(Shapes, VoxelisedVolumesAndInertiasConverge) {
  // Relative errors of the voxel-exact volume and principal moments against the analytic
  // solid at dim 16, 32, 64: decreasing, and below 4% / 1% / 0.5% (volume) and
  // 8% / 2% / 1% (principal moments).
  const Shape shapes[] = {Shape::sphere(0.03), Shape::ellipsoid(Vec3(0.03, 0.02, 0.012))};
  for (const Shape& s : shapes) {
    const MassProperties exact = s.mass_properties(500.0);
    double prev_v = 1e9, prev_i = 1e9;
    for (int dim : {16, 32, 64}) {
      const VoxelGrid g = s.voxelize(dim);
      const MassProperties mp = g.mass_properties(500.0);
      const double ev = std::fabs(g.volume() - s.volume()) / s.volume();
      double ei = 0.0;
      for (int k = 0; k < 3; ++k)
        ei = std::max(ei, std::fabs(mp.inertia(k, k) - exact.inertia(k, k)) / exact.inertia(k, k));
      EXPECT_LT(mp.center_of_mass.norm(), 1e-12);  // the grid is centred on the shape
      EXPECT_LT((mp.inertia - Mat3(mp.inertia.diagonal().asDiagonal())).cwiseAbs().maxCoeff(),
                1e-12 * mp.inertia.maxCoeff());
      std::printf("  [voxelised %s dim=%d] volume rel.err %.3e, principal inertia rel.err %.3e\n", s.describe().c_str(),
                  dim, ev, ei);
      EXPECT_LT(ev, dim == 16 ? 0.04 : dim == 32 ? 0.01 : 0.005);
      EXPECT_LT(ei, dim == 16 ? 0.08 : dim == 32 ? 0.02 : 0.01);
      EXPECT_LT(ev, prev_v);
      EXPECT_LT(ei, prev_i);
      prev_v = ev;
      prev_i = ei;
    }
  }
}

TEST(Shapes, SurfaceAreasExact) {
  for (double spacing : {0.3, 0.05, 0.011}) {
    const double r = 1.3;
    const Shape sp = Shape::sphere(r);
    const SurfaceSamples ss = sp.surface_samples(spacing);
    EXPECT_NEAR(sum(ss.areas), 4.0 * M_PI * r * r, 1e-11 * r * r);
    check_samples(sp, ss, spacing < 0.1 ? 0.02 : 0.3);

    const Vec3 e(2.0, 1.0, 0.5);
    const Shape bx = Shape::box(e);
    const SurfaceSamples sb = bx.surface_samples(spacing);
    EXPECT_NEAR(sum(sb.areas), 2.0 * (2.0 + 0.5 + 1.0), 1e-11);
    check_samples(bx, sb, 1e-12);  // flat faces: the divergence sum is exact

    const double cr = 0.4, len = 1.7;
    const Shape cy = Shape::cylinder(cr, len);
    const SurfaceSamples sc = cy.surface_samples(spacing);
    EXPECT_NEAR(sum(sc.areas), 2.0 * M_PI * cr * cr + 2.0 * M_PI * cr * len, 1e-11);
    check_samples(cy, sc, spacing < 0.1 ? 0.02 : 0.3);
    if (spacing == 0.05) {
      note("sphere_samples_at_0.05", static_cast<double>(ss.points.size()));
      // Roughly uniform: about area / spacing^2 samples.
      EXPECT_NEAR(static_cast<double>(ss.points.size()), 4.0 * M_PI * r * r / (spacing * spacing),
                  0.15 * 4.0 * M_PI * r * r / (spacing * spacing));
    }
  }
}

TEST(Shapes, EllipsoidSurfaceAreaConverged) {
  // Triaxial (vs Legendre and Thomsen), oblate and prolate (vs elementary closed forms), at
  // coarse and fine spacings: the quadrature sum is converged in every case.
  struct Case {
    Vec3 axes;
    double exact;
  };
  const Case cases[] = {
      {Vec3(3.0, 2.0, 1.0), ellipsoid_area_legendre(3.0, 2.0, 1.0)},
      {Vec3(0.25, 1.0, 0.5), ellipsoid_area_legendre(1.0, 0.5, 0.25)},
      {Vec3(1.0, 1.0, 0.1), oblate_area(1.0, 0.1)},
      {Vec3(0.2, 1.0, 0.2), prolate_area(1.0, 0.2)},
      {Vec3(1.0, 0.05, 0.02), ellipsoid_area_legendre(1.0, 0.05, 0.02)},
      {Vec3(0.01, 0.01, 1.0), prolate_area(1.0, 0.01)},
      {Vec3(0.004, 0.4, 0.3), ellipsoid_area_legendre(0.4, 0.3, 0.004)},
  };
  // The references agree with each other where they overlap.
  EXPECT_NEAR(ellipsoid_area_legendre(1.0, 1.0, 0.1), oblate_area(1.0, 0.1), 1e-11);
  EXPECT_NEAR(ellipsoid_area_legendre(1.0, 0.2, 0.2), prolate_area(1.0, 0.2), 1e-11);
  for (const Case& c : cases) {
    const Shape e = Shape::ellipsoid(c.axes);
    const double th = thomsen_area(c.axes[0], c.axes[1], c.axes[2]);
    EXPECT_NEAR(th, c.exact, 0.01061 * c.exact);
    for (double frac : {2.0, 0.1, 0.02}) {
      const double spacing = frac * c.axes.maxCoeff();
      const SurfaceSamples ss = e.surface_samples(spacing);
      const double a = sum(ss.areas);
      EXPECT_NEAR(a, c.exact, 1e-11 * c.exact) << e.describe() << " spacing " << spacing;
      if (frac == 0.02) {
        // Samples about a quarter of the smallest semi-axis apart for the divergence check
        // (a consistency check of points, normals and areas: the parametric-centre points
        // make it second order in patch size over the rim's curvature radius c^2 / a, which
        // the flattest cases do not resolve at this spacing; hence 3%).
        if (c.axes.minCoeff() >= 0.015 * c.axes.maxCoeff()) {
          const SurfaceSamples fine = e.surface_samples(0.25 * c.axes.minCoeff());
          check_samples(e, fine, 0.03);
        }
        std::printf("  [ellipsoid %s] %zu samples, area rel.err %.2e (Thomsen %.2e)\n", e.describe().c_str(),
                    ss.points.size(), std::fabs(a - c.exact) / c.exact, std::fabs(th - c.exact) / c.exact);
      }
    }
  }
}

TEST(Shapes, BadInput) {
  EXPECT_TRUE(throws_with([] { Shape::sphere(0.0); }, {"sphere radius", "positive"}));
  EXPECT_TRUE(throws_with([] { Shape::sphere(-1.0); }, {"sphere radius", "-1"}));
  EXPECT_TRUE(throws_with([] { Shape::sphere(NAN); }, {"sphere radius", "finite"}));
  EXPECT_TRUE(throws_with([] { Shape::ellipsoid(Vec3(1, -1, 1)); }, {"ellipsoid semi-axes", "positive"}));
  EXPECT_TRUE(throws_with([] { Shape::ellipsoid(Vec3(1, INFINITY, 1)); }, {"ellipsoid semi-axes", "finite"}));
  EXPECT_TRUE(throws_with([] { Shape::box(Vec3(1, 1, 0)); }, {"box edges", "positive"}));
  EXPECT_TRUE(throws_with([] { Shape::box(Vec3(NAN, 1, 1)); }, {"box edges"}));
  EXPECT_TRUE(throws_with([] { Shape::cylinder(0.0, 1.0); }, {"cylinder radius"}));
  EXPECT_TRUE(throws_with([] { Shape::cylinder(1.0, -2.0); }, {"cylinder length"}));
  const Shape s = Shape::sphere(1.0);
  EXPECT_TRUE(throws_with([&] { s.voxelize(0); }, {"dim", "[1, 1024]", "0"}));
  EXPECT_TRUE(throws_with([&] { s.voxelize(1025); }, {"dim", "1025"}));
  EXPECT_TRUE(throws_with([&] { s.surface_samples(0.0); }, {"spacing", "positive"}));
  EXPECT_TRUE(throws_with([&] { s.surface_samples(NAN); }, {"spacing"}));
  EXPECT_TRUE(throws_with([&] { s.surface_samples(1e-6); }, {"spacing", "too fine"}));
  EXPECT_TRUE(throws_with([&] { s.mass_properties(0.0); }, {"density"}));
}
