// Sphere placement (core/src/templates/placement_*.cpp, docs/templates.md): every sphere inside
// the solid to within one voxel, coverage of the image, counts falling as the sparsity grows,
// the spacing rule that defines the sparsity, determinism, the stopping rules and bad input.
// The solids are analytic shapes, so "inside" is checked against the exact surface, not against
// the engine's own voxels.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "clumpdem/shapes.hpp"
#include "clumpdem/sphere_placement.hpp"
#include "clumpdem/union_mass.hpp"
#include "clumpdem/voxel_grid.hpp"
#include "test_util.hpp"

using namespace clumpdem;
using namespace clumpdem_test;

namespace {

using Alg = PlacementOptions::Algorithm;

PlacementOptions opts(Alg a, double sparsity, int max_spheres = 0, double target = 0.0) {
  PlacementOptions o;
  o.algorithm = a;
  o.sparsity = sparsity;
  o.max_spheres = max_spheres;
  o.target_volume_error = target;
  return o;
}

// Distance from p to the ellipsoid with semi-axes a (0 inside): the nearest point is
// x_i = a_i^2 p_i / (t + a_i^2) with t >= 0 the root of sum (a_i p_i / (t + a_i^2))^2 = 1,
// found by bisection (the sum decreases in t).
double ellipsoid_outside(const Vec3& a, const Vec3& p) {
  if (p.cwiseQuotient(a).squaredNorm() <= 1.0) return 0.0;
  auto f = [&](double t) {
    double s = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double v = a[i] * p[i] / (t + a[i] * a[i]);
      s += v * v;
    }
    return s - 1.0;
  };
  double lo = 0.0, hi = p.norm() * a.maxCoeff();
  for (int it = 0; it < 200; ++it) {
    const double m = 0.5 * (lo + hi);
    (f(m) > 0.0 ? lo : hi) = m;
  }
  Vec3 x;
  for (int i = 0; i < 3; ++i) x[i] = a[i] * a[i] * p[i] / (lo + a[i] * a[i]);
  return (p - x).norm();
}

// The largest distance outside the shape of any point of the ball (c, r).
// Sphere: exact. Box: for c inside, r minus the depth of c below the nearest face (the
// distance to a convex polytope is convex, its maximum over the ball is reached on it in the
// direction of one face normal); for c outside, dist(c) + r. Cylinder: the same bound with the
// radial and axial depths (an upper bound). Ellipsoid: the maximum over 400 points of the
// sphere, plus the largest gap between lattice points times the sphere radius (an upper bound).
double outside_excursion(const Shape& s, const Vec3& c, double r) {
  switch (s.kind) {
    case Shape::Kind::sphere:
      return std::max(0.0, c.norm() + r - s.size[0]);
    case Shape::Kind::box: {
      const Vec3 d = c.cwiseAbs() - 0.5 * s.size;
      if (d.maxCoeff() <= 0.0) return std::max(0.0, r + d.maxCoeff());
      return d.cwiseMax(0.0).norm() + r;
    }
    case Shape::Kind::cylinder: {
      const double dr = std::hypot(c.x(), c.y()) - s.size[0], dz = std::abs(c.z()) - 0.5 * s.size[2];
      if (dr <= 0.0 && dz <= 0.0) return std::max(0.0, r + std::max(dr, dz));
      return std::hypot(std::max(dr, 0.0), std::max(dz, 0.0)) + r;
    }
    case Shape::Kind::ellipsoid: {
      const int n = 400;
      const double golden = M_PI * (3.0 - std::sqrt(5.0));
      double worst = 0.0;
      for (int k = 0; k < n; ++k) {
        const double z = 1.0 - (2.0 * k + 1.0) / n, rho = std::sqrt(1.0 - z * z);
        const Vec3 u(rho * std::cos(golden * k), rho * std::sin(golden * k), z);
        worst = std::max(worst, ellipsoid_outside(s.size, c + r * u));
      }
      // Fibonacci points are within about 3.8 / sqrt(n) rad of any direction; the surface
      // of the ball between them bulges by at most r (1 - cos) of that.
      return worst + r * (1.0 - std::cos(3.8 / std::sqrt(static_cast<double>(n))));
    }
  }
  return std::numeric_limits<double>::infinity();
}

std::vector<Vec3> occupied_centres(const VoxelGrid& g) {
  std::vector<Vec3> out;
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j < g.ny; ++j)
      for (int k = 0; k < g.nz; ++k)
        if (g.at(i, j, k)) out.push_back(g.center(i, j, k));
  return out;
}

// Largest, over the occupied voxel centres, of the distance from the centre to the union
// (0 for centres inside).
double worst_uncovered(const VoxelGrid& g, const SpherePacking& p) {
  double worst = 0.0;
  for (const Vec3& v : occupied_centres(g)) {
    double d = std::numeric_limits<double>::infinity();
    for (std::size_t s = 0; s < p.radii.size() && d > 0.0; ++s) d = std::min(d, (v - p.centers[s]).norm() - p.radii[s]);
    worst = std::max(worst, d);
  }
  return worst;
}

const char* name(Alg a) { return a == Alg::medial ? "medial" : "surface"; }

}  // namespace

// ---------------------------------------------------------------------------------------
// Inside to within one voxel, against the exact surfaces.

TEST(Placement, EverySphereInsideTheSolidWithinOneVoxel) {
  const std::vector<std::pair<Shape, int>> cases = {
      {Shape::sphere(0.03), 16},
      {Shape::sphere(0.03), 32},
      {Shape::ellipsoid(Vec3(0.03, 0.02, 0.012)), 24},
      {Shape::box(Vec3(0.06, 0.04, 0.025)), 16},
      {Shape::cylinder(0.012, 0.05), 20},
  };
  for (const auto& [shape, dim] : cases) {
    const VoxelGrid g = shape.voxelize(dim);
    const double h = g.voxel_size;
    for (Alg a : {Alg::medial, Alg::surface})
      for (double sp : {20.0, 85.0}) {
        const SpherePacking p = place_spheres(g, opts(a, sp));
        ASSERT_FALSE(p.radii.empty());
        ASSERT_EQ(p.centers.size(), p.radii.size());
        double worst = 0.0;
        for (std::size_t s = 0; s < p.radii.size(); ++s) {
          ASSERT_TRUE(p.radii[s] > 0.0 && std::isfinite(p.radii[s]));
          ASSERT_TRUE(shape.inside(p.centers[s])) << shape.describe() << " " << name(a) << " sphere " << s;
          worst = std::max(worst, outside_excursion(shape, p.centers[s], p.radii[s]));
        }
        EXPECT_LE(worst, h) << shape.describe() << " dim " << dim << " " << name(a) << " sparsity " << sp;
        note(shape.describe() + " dim " + std::to_string(dim) + " " + name(a) + " R=" + std::to_string(int(sp)) +
                 ": largest excursion / voxel",
             worst / h);
      }
  }
}

// ---------------------------------------------------------------------------------------
// Coverage: the medial union holds every occupied voxel centre; the surface union comes within
// one voxel of each (its hole rule), and both stay close to the image's volume.

TEST(Placement, UnionCoversTheImage) {
  const Shape shape = Shape::ellipsoid(Vec3(0.03, 0.02, 0.015));
  const VoxelGrid g = shape.voxelize(20);
  const double h = g.voxel_size;
  for (double sp : {10.0, 50.0, 100.0}) {
    const SpherePacking m = place_spheres(g, opts(Alg::medial, sp));
    EXPECT_LE(worst_uncovered(g, m), 0.0) << "medial, sparsity " << sp;
    const SpherePacking s = place_spheres(g, opts(Alg::surface, sp));
    EXPECT_LE(worst_uncovered(g, s), h * (1.0 + 1e-12)) << "surface, sparsity " << sp;
  }
}

// The voxelised sphere's union against the exact sphere: the medial union's volume is within a
// few per cent (a dim = 16 image itself is 1.5 % off), and so is the surface one's.
TEST(Placement, UnionVolumeNearTheSolid) {
  const Shape shape = Shape::sphere(0.03);
  const VoxelGrid g = shape.voxelize(16);
  for (Alg a : {Alg::medial, Alg::surface})
    for (double sp : {30.0, 85.0}) {
      const SpherePacking p = place_spheres(g, opts(a, sp));
      const UnionMassProperties u = union_mass_properties(p.centers, p.radii, 1.0, 7);
      const double err = u.volume / shape.volume() - 1.0;
      EXPECT_LT(std::abs(err), 0.05) << name(a) << " sparsity " << sp;
      note(std::string("sphere dim 16 ") + name(a) + " R=" + std::to_string(int(sp)) + ": union volume error", err);
    }
}

// ---------------------------------------------------------------------------------------
// Counts fall as the sparsity grows. The medial counts on the paper's example (a sphere on a
// dim = 16 grid; the paper: 1639 spheres at R = 30, 747 at R = 85). The surface method
// represents a voxelised sphere by one or two spheres at any sparsity (that is the right
// answer for a surface method), so its counts are checked on an ellipsoid and a box.

TEST(Placement, CountsFallAsSparsityGrows) {
  const std::vector<double> sparsities = {20.0, 30.0, 50.0, 85.0};
  auto counts = [&](const VoxelGrid& g, Alg a) {
    std::vector<std::size_t> n;
    for (double sp : sparsities) n.push_back(place_spheres(g, opts(a, sp)).radii.size());
    return n;
  };
  auto strictly_falling = [](const std::vector<std::size_t>& n) {
    for (std::size_t i = 1; i < n.size(); ++i)
      if (!(n[i] < n[i - 1])) return false;
    return true;
  };
  const VoxelGrid sphere16 = Shape::sphere(0.03).voxelize(16);
  const auto m = counts(sphere16, Alg::medial);
  EXPECT_TRUE(strictly_falling(m)) << m[0] << " " << m[1] << " " << m[2] << " " << m[3];
  // Hundreds to about two thousand, as the paper's.
  EXPECT_GT(m[1], 1000u);
  EXPECT_LT(m[1], 2200u);
  EXPECT_GT(m[3], 500u);
  for (std::size_t i = 0; i < m.size(); ++i)
    note("sphere dim 16 medial R=" + std::to_string(int(sparsities[i])) + ": spheres", static_cast<double>(m[i]));

  const auto s_sphere = counts(sphere16, Alg::surface);
  for (std::size_t i = 0; i < s_sphere.size(); ++i) {
    EXPECT_GE(s_sphere[i], 1u);
    EXPECT_LE(s_sphere[i], 4u);
    note("sphere dim 16 surface R=" + std::to_string(int(sparsities[i])) + ": spheres",
         static_cast<double>(s_sphere[i]));
  }
  for (const Shape& shape : {Shape::ellipsoid(Vec3(0.03, 0.02, 0.01)), Shape::box(Vec3(0.06, 0.04, 0.02))}) {
    const auto s = counts(shape.voxelize(16), Alg::surface);
    EXPECT_TRUE(strictly_falling(s)) << shape.describe() << ": " << s[0] << " " << s[1] << " " << s[2] << " " << s[3];
    for (std::size_t i = 0; i < s.size(); ++i)
      note(shape.describe() + " dim 16 surface R=" + std::to_string(int(sparsities[i])) + ": spheres",
           static_cast<double>(s[i]));
  }
}

// The definition of the sparsity for the medial algorithm: any two centres are at least
// (sparsity / 100) times the smaller of their radii apart. This ellipsoid's image is symmetric
// under the three mirrors, and two mirror images of one candidate are accepted together
// (docs/templates.md, "Symmetry"): such pairs are only required to be distinct voxel centres
// (test_symmetry.cpp checks the rule on an image without symmetry too). (The surface
// algorithm's sparsity is a skip distance, which has no pairwise rule to check.)
TEST(Placement, MedialSpacingRule) {
  const VoxelGrid g = Shape::ellipsoid(Vec3(0.03, 0.025, 0.02)).voxelize(16);
  const Vec3 centre = g.origin + 0.5 * g.voxel_size * Vec3(g.nx, g.ny, g.nz);
  auto mirror_images = [&](std::size_t i, std::size_t j, const SpherePacking& p) {
    if (p.radii[i] != p.radii[j]) return false;
    for (int flips = 1; flips < 8; ++flips) {
      Vec3 q = p.centers[i];
      for (int a = 0; a < 3; ++a)
        if ((flips >> a) & 1) q[a] = 2.0 * centre[a] - q[a];
      if ((q - p.centers[j]).norm() < 1e-12) return true;
    }
    return false;
  };
  for (double sp : {30.0, 85.0, 100.0}) {
    const SpherePacking p = place_spheres(g, opts(Alg::medial, sp));
    double worst = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < p.radii.size(); ++i)
      for (std::size_t j = i + 1; j < p.radii.size(); ++j) {
        const double d = (p.centers[i] - p.centers[j]).norm();
        if (mirror_images(i, j, p))
          EXPECT_GE(d, g.voxel_size * (1.0 - 1e-12));
        else
          worst = std::min(worst, d / std::min(p.radii[i], p.radii[j]));
      }
    EXPECT_GE(worst, sp / 100.0 * (1.0 - 1e-12)) << "sparsity " << sp;
    // Radii descend along the list (largest first), and every radius is at least half a voxel.
    for (std::size_t i = 1; i < p.radii.size(); ++i) ASSERT_LE(p.radii[i], p.radii[i - 1]);
    EXPECT_GE(*std::min_element(p.radii.begin(), p.radii.end()), 0.5 * g.voxel_size * (1 - 1e-12));
  }
}

// ---------------------------------------------------------------------------------------
// Determinism: the same input gives bitwise the same spheres in the same order.

TEST(Placement, SameInputSameSpheres) {
  const VoxelGrid g = Shape::ellipsoid(Vec3(0.03, 0.02, 0.015)).voxelize(20);
  for (Alg a : {Alg::medial, Alg::surface})
    for (const PlacementOptions& o : {opts(a, 30.0), opts(a, 70.0, 0, 0.1), opts(a, 50.0, 7)}) {
      const SpherePacking p = place_spheres(g, o);
      const VoxelGrid copy = VoxelGrid::make(g.nx, g.ny, g.nz, g.voxel_size, g.origin, g.occupied);
      const SpherePacking q = place_spheres(copy, o);
      ASSERT_EQ(p.radii.size(), q.radii.size()) << name(a);
      for (std::size_t i = 0; i < p.radii.size(); ++i) {
        ASSERT_EQ(p.radii[i], q.radii[i]) << name(a) << " sphere " << i;
        ASSERT_EQ(p.centers[i], q.centers[i]) << name(a) << " sphere " << i;
      }
    }
}

// ---------------------------------------------------------------------------------------
// Stopping rules.

TEST(Placement, MaxSpheresIsRespected) {
  const VoxelGrid g = Shape::sphere(0.03).voxelize(16);
  for (Alg a : {Alg::medial, Alg::surface}) {
    const SpherePacking full = place_spheres(g, opts(a, 20.0));
    for (int cap : {1, 2, 50}) {
      const SpherePacking p = place_spheres(g, opts(a, 20.0, cap));
      EXPECT_EQ(p.radii.size(), std::min<std::size_t>(cap, full.radii.size())) << name(a) << " cap " << cap;
      // The budget cuts the same sequence short.
      for (std::size_t i = 0; i < p.radii.size(); ++i) {
        ASSERT_EQ(p.radii[i], full.radii[i]);
        ASSERT_EQ(p.centers[i], full.centers[i]);
      }
    }
  }
}

TEST(Placement, TargetVolumeErrorStopsEarlier) {
  const VoxelGrid g = Shape::sphere(0.03).voxelize(24);
  const double image_volume = g.volume();
  for (Alg a : {Alg::medial, Alg::surface}) {
    const std::size_t n_full = place_spheres(g, opts(a, 10.0)).radii.size();
    std::size_t previous = 0;
    for (double target : {0.25, 0.1, 0.05}) {
      const SpherePacking p = place_spheres(g, opts(a, 10.0, 0, target));
      const std::size_t n = p.radii.size();
      EXPECT_GE(n, previous) << name(a) << ": a tighter target needs at least as many spheres";
      EXPECT_LE(n, n_full);
      previous = n;
      // The measure it stops on bounds the union's volume error against the image (on 8
      // samples per voxel, hence a small slack).
      const UnionMassProperties u = union_mass_properties(p.centers, p.radii, 1.0, 7);
      const double err = std::abs(u.volume / image_volume - 1.0);
      if (n < n_full) {
        EXPECT_LE(err, target + 0.02) << name(a) << " target " << target;
      }
      note(std::string(name(a)) + " target " + std::to_string(target) + ": spheres", static_cast<double>(n));
    }
    // The loosest target stops far earlier than the full placement (medial).
    if (a == Alg::medial) {
      EXPECT_LT(place_spheres(g, opts(a, 10.0, 0, 0.25)).radii.size(), n_full / 10);
    }
  }
}

// ---------------------------------------------------------------------------------------
// Odd images: one voxel, a wall one voxel thick, a grid whose occupied voxels touch its border.

TEST(Placement, OddImages) {
  const double h = 0.001;
  {
    const VoxelGrid one = VoxelGrid::make(1, 1, 1, h, Vec3::Zero(), {1});
    for (Alg a : {Alg::medial, Alg::surface}) {
      const SpherePacking p = place_spheres(one, opts(a, 30.0));
      ASSERT_EQ(p.radii.size(), 1u) << name(a);
      EXPECT_NEAR(p.radii[0], 0.5 * h, 1e-15);
      EXPECT_NEAR((p.centers[0] - Vec3::Constant(0.5 * h)).norm(), 0.0, 1e-15);
    }
  }
  {
    // A plate 12 x 10 x 1 voxels: the blurred surface is lost, the hole rule fills it. Medial
    // spheres stay within half a voxel of the slab z in [h, 2h], the surface ones within one.
    std::vector<std::uint8_t> occ(12 * 10 * 3, 0);
    for (int i = 0; i < 12; ++i)
      for (int j = 0; j < 10; ++j) occ[(i * 10 + j) * 3 + 1] = 1;
    const VoxelGrid plate = VoxelGrid::make(12, 10, 3, h, Vec3::Zero(), occ);
    for (Alg a : {Alg::medial, Alg::surface}) {
      const SpherePacking p = place_spheres(plate, opts(a, 50.0));
      ASSERT_FALSE(p.radii.empty()) << name(a);
      EXPECT_LE(worst_uncovered(plate, p), h) << name(a);
      const double slack = a == Alg::medial ? 0.5 * h : h;
      for (std::size_t s = 0; s < p.radii.size(); ++s) {
        EXPECT_LE(p.centers[s].z() + p.radii[s], 2.0 * h + slack * (1 + 1e-12)) << name(a);
        EXPECT_GE(p.centers[s].z() - p.radii[s], h - slack * (1 + 1e-12)) << name(a);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------
// A dim = 64 image with both algorithms (how fast: benchmarks/shapes.cpp, docs/performance.md).

TEST(Placement, Dim64) {
  const VoxelGrid g = Shape::sphere(0.03).voxelize(64);
  for (Alg a : {Alg::medial, Alg::surface}) {
    const SpherePacking p = place_spheres(g, opts(a, 30.0));
    EXPECT_GT(p.radii.size(), 1u) << name(a);
    note(std::string("sphere dim 64 ") + name(a) + " R=30: spheres", static_cast<double>(p.radii.size()));
  }
}

// ---------------------------------------------------------------------------------------
// Bad input: clear std::invalid_argument messages.

TEST(Placement, BadOptionsAreRefused) {
  const VoxelGrid g = Shape::sphere(0.03).voxelize(8);
  auto refuse = [&](PlacementOptions o, std::initializer_list<std::string> parts) {
    EXPECT_TRUE(throws_with([&] { o.validate(); }, parts));
    EXPECT_TRUE(throws_with([&] { place_spheres(g, o); }, parts));
  };
  for (double bad : {0.0, -1.0, 100.0000001, 1e9, std::nan(""), std::numeric_limits<double>::infinity()}) {
    PlacementOptions o;
    o.sparsity = bad;
    refuse(o, {"sparsity", "(0, 100]"});
  }
  {
    PlacementOptions o;
    o.max_spheres = -1;
    refuse(o, {"max_spheres", ">= 0", "-1"});
  }
  for (double bad : {-0.01, 1.0, 2.0, std::nan("")}) {
    PlacementOptions o;
    o.target_volume_error = bad;
    refuse(o, {"target_volume_error", "[0, 1)"});
  }
  {
    PlacementOptions o;
    o.algorithm = static_cast<Alg>(7);
    refuse(o, {"algorithm", "medial or surface"});
    EXPECT_TRUE(throws_with([] { algorithm_name(static_cast<Alg>(7)); }, {"algorithm"}));
  }
  // Valid edges: sparsity 100 and a tiny one, target 0 (off).
  for (double ok : {100.0, 1e-3}) {
    PlacementOptions o;
    o.sparsity = ok;
    EXPECT_NO_THROW(o.validate());
  }
  EXPECT_EQ(algorithm_name(Alg::medial), "medial");
  EXPECT_EQ(algorithm_name(Alg::surface), "surface");
}

TEST(Placement, BadGridsAreRefused) {
  VoxelGrid g = Shape::sphere(0.03).voxelize(8);
  const PlacementOptions o;
  {
    VoxelGrid b = g;
    std::fill(b.occupied.begin(), b.occupied.end(), 0);
    EXPECT_TRUE(throws_with([&] { place_spheres(b, o); }, {"no occupied voxel"}));
  }
  {
    VoxelGrid b = g;
    b.occupied.pop_back();
    EXPECT_TRUE(throws_with([&] { place_spheres(b, o); }, {"flags"}));
  }
  {
    VoxelGrid b = g;
    b.voxel_size = -1.0;
    EXPECT_TRUE(throws_with([&] { place_spheres(b, o); }, {"voxel size"}));
  }
  {
    VoxelGrid b = g;
    b.origin[1] = std::nan("");
    EXPECT_TRUE(throws_with([&] { place_spheres(b, o); }, {"origin"}));
  }
  {
    VoxelGrid b = g;
    b.nx = 0;
    EXPECT_TRUE(throws_with([&] { place_spheres(b, o); }, {"shape"}));
  }
}
