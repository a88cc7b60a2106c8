// Templates from sphere lists: moving the input changes nothing but the recorded transform,
// and the template's frame is principal and centred.
#include <gtest/gtest.h>

#include <random>

#include "clumpdem/template_builder.hpp"
#include "clumpdem/union_mass.hpp"

using namespace clumpdem;

namespace {
// An asymmetric clump of 6 overlapping spheres.
void asymmetric_clump(std::vector<Vec3>& c, std::vector<double>& r) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  c.clear();
  r.clear();
  for (int i = 0; i < 6; ++i) {
    c.push_back(Vec3(2.0 * u(rng), u(rng), 0.5 * u(rng)) * 1e-3);
    r.push_back((0.6 + 0.3 * u(rng)) * 1e-3);
  }
}
}  // namespace

TEST(TemplateInvariance, MovedInputChangesOnlyTheTransform) {
  const Material rock = Material::make(1e7, 0.25, 2650.0, "rock");
  std::vector<Vec3> c;
  std::vector<double> r;
  asymmetric_clump(c, r);
  const int accuracy = 8;
  const TemplatePtr a = template_from_sphere_union(c, r, rock, accuracy);

  // The same spheres rotated about an oblique axis and translated.
  const Mat3 rot = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3 shift(0.3, -0.2, 0.05);
  std::vector<Vec3> moved;
  for (const Vec3& p : c) moved.push_back(rot * p + shift);
  const TemplatePtr b = template_from_sphere_union(moved, r, rock, accuracy);

  // Mass and principal moments agree within the integration bounds (both sides).
  const UnionMassProperties ua = union_mass_properties(c, r, rock.density, accuracy);
  const UnionMassProperties ub = union_mass_properties(moved, r, rock.density, accuracy);
  EXPECT_NEAR(a->mass(), b->mass(), ua.mass_error_bound + ub.mass_error_bound);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(a->principal_inertia()[k], b->principal_inertia()[k],
                3 * (ua.inertia_error_bound + ub.inertia_error_bound));
  // Body-frame centres agree up to the sign of each principal axis (moments are distinct).
  const double tol = 0.02 * 1e-3;  // 2 % of the sphere size: axes from integrated inertia
  for (int k = 0; k < 3; ++k) {
    const double sign = a->sphere_centers()[0][k] * b->sphere_centers()[0][k] >= 0 ? 1.0 : -1.0;
    for (std::size_t i = 0; i < c.size(); ++i)
      EXPECT_NEAR(a->sphere_centers()[i][k], sign * b->sphere_centers()[i][k], tol) << "sphere " << i << " axis " << k;
  }
  // The recorded transforms take the body frame back to each input frame.
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_LT((a->input_rotation() * a->sphere_centers()[i] + a->input_center_of_mass() - c[i]).norm(), 1e-15);
    EXPECT_LT((b->input_rotation() * b->sphere_centers()[i] + b->input_center_of_mass() - moved[i]).norm(), 1e-15);
  }
}

TEST(TemplateInvariance, FrameIsPrincipalAndCentred) {
  const Material rock = Material::make(1e7, 0.25, 2650.0, "rock");
  std::vector<Vec3> c;
  std::vector<double> r;
  asymmetric_clump(c, r);
  const TemplatePtr t = template_from_sphere_union(c, r, rock, 8);
  // Integrating the template's own spheres: centre of mass at the origin, inertia diagonal,
  // both within the integration's guaranteed bounds.
  const UnionMassProperties u = union_mass_properties(t->sphere_centers(), t->sphere_radii(), rock.density, 8);
  EXPECT_LE(u.value.center_of_mass.norm(), u.center_of_mass_error_bound * 2);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (i != j) EXPECT_LE(std::abs(u.value.inertia(i, j)), 2 * u.inertia_error_bound);
  EXPECT_LE(t->principal_inertia()[0], t->principal_inertia()[1]);
  EXPECT_LE(t->principal_inertia()[1], t->principal_inertia()[2]);
}
