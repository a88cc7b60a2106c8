// Mass properties and templates: the sphere's closed forms, the single-sphere clump that must be
// indistinguishable from Template::sphere, and the principal-frame transform of from_spheres.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "clumpdem/mass_properties.hpp"
#include "clumpdem/template.hpp"
#include "clumpdem/world.hpp"
#include "test_util.hpp"

using namespace clumpdem;
using namespace clumpdem_test;

// m = rho 4/3 pi r^3, I = 2/5 m r^2 about every axis; tolerance 1e-14 relative (a few roundings).
TEST(Templates, SphereMassAndInertia) {
  const double r = 0.037, rho = 2650.0;
  const Material mat = Material::make(1e8, 0.25, rho, "quartz");
  const auto t = Template::sphere(r, mat);
  const double m = 4.0 / 3.0 * M_PI * std::pow(r, 3) * rho;
  EXPECT_NEAR(t->mass() / m, 1.0, 1e-14);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(t->principal_inertia()[i] / (0.4 * m * r * r), 1.0, 1e-14);
  ASSERT_EQ(t->n_spheres(), 1);
  EXPECT_EQ(t->sphere_centers()[0], Vec3::Zero());
  EXPECT_EQ(t->sphere_radii()[0], r);
  EXPECT_EQ(t->bounding_radius(), r);
  EXPECT_EQ(t->min_radius(), r);
  EXPECT_EQ(t->input_rotation(), Mat3::Identity());
  EXPECT_EQ(t->material().id, mat.id);

  const MassProperties mp = MassProperties::solid_sphere(r, rho, Vec3(1, 2, 3));
  EXPECT_NEAR(mp.mass / m, 1.0, 1e-14);
  EXPECT_EQ(mp.center_of_mass, Vec3(1, 2, 3));
  EXPECT_NEAR((mp.inertia - 0.4 * m * r * r * Mat3::Identity()).norm() / (0.4 * m * r * r), 0.0, 1e-14);
}

// Parallel-axis theorem and rotation of a tensor, against hand-written closed forms.
TEST(Templates, MassPropertiesShiftAndRotate) {
  MassProperties mp;
  mp.mass = 2.0;
  mp.center_of_mass = Vec3(0.1, -0.2, 0.3);
  mp.inertia = Vec3(1.0, 2.0, 2.5).asDiagonal();
  // About p = com - (0, 0, 0.5): adds m d^2 = 0.5 to Ixx and Iyy only.
  const Mat3 ip = mp.inertia_about(mp.center_of_mass - Vec3(0, 0, 0.5));
  Mat3 expected = mp.inertia;
  expected(0, 0) += 2.0 * 0.25;
  expected(1, 1) += 2.0 * 0.25;
  EXPECT_NEAR((ip - expected).norm(), 0.0, 1e-14);
  // Rotated by 90 degrees about z: Ixx and Iyy swap, the centre turns with it.
  Mat3 rz;
  rz << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const MassProperties rot = mp.rotated(rz);
  EXPECT_NEAR((rot.inertia - Mat3(Vec3(2.0, 1.0, 2.5).asDiagonal())).norm(), 0.0, 1e-14);
  EXPECT_NEAR((rot.center_of_mass - Vec3(0.2, 0.1, 0.3)).norm(), 0.0, 1e-15);
  EXPECT_NO_THROW(mp.validate());
}

namespace {

// A bouncing, sliding, spinning scene: two spheres of template `t` on a floor in a box, with
// friction and damping, so every code path of the step (walls, pairs, torques) is exercised.
std::unique_ptr<World> bouncing_scene(const TemplatePtr& t, const Material& mat, const Material& wall) {
  auto w = std::make_unique<World>(Vec3(0, 0, -9.81));
  w->add_box(Vec3(-0.2, -0.2, 0), Vec3(0.2, 0.2, 0.4), wall);
  w->set_interaction(mat, wall, Interaction::from_restitution(0.6, 0.4));
  w->set_interaction(mat, mat, Interaction::from_restitution(0.8, 0.3, 0.1));
  const double s = std::sqrt(0.5);
  w->add_body(t, Vec3(-0.05, 0.0, 0.05), Quat(s, 0.3, -0.2, s), Vec3(1.0, 0.2, -0.5), Vec3(3, -7, 11));
  w->add_body(t, Vec3(0.05, 0.01, 0.04), quat_identity(), Vec3(-1.5, 0.0, 0.3), Vec3(0, 20, 0));
  w->set_dt(2e-5);
  return w;
}

}  // namespace

// from_spheres of one sphere with the sphere's own mass properties (given about a centre away
// from the origin, so the template has to shift it back to 0) must give bit-identical motion:
// EXPECT_EQ on every double after every step of a 5000-step scene.
TEST(Templates, SingleSphereClumpIsBitIdenticalToSphere) {
  const double r = 0.01, rho = 2000.0;
  const Material mat = Material::make(5e7, 0.3, rho, "ball");
  const Material wall = Material::rigid("wall");
  const Vec3 c(0.3, -1.25, 0.5);  // exactly representable, so c - c = 0 exactly
  const auto ts = Template::sphere(r, mat);
  const auto tc = Template::from_spheres({c}, {r}, mat, MassProperties::solid_sphere(r, rho, c));
  ASSERT_EQ(tc->sphere_centers()[0], Vec3::Zero());
  ASSERT_EQ(tc->mass(), ts->mass());
  ASSERT_EQ(tc->principal_inertia(), ts->principal_inertia());
  auto a = bouncing_scene(ts, mat, wall);
  auto b = bouncing_scene(tc, mat, wall);
  bool had_contact = false;
  for (int k = 0; k < 5000; ++k) {
    a->step();
    b->step();
    had_contact = had_contact || !a->contacts().empty();
    for (int i = 0; i < 2; ++i) {
      ASSERT_EQ(a->body_position()[i], b->body_position()[i]) << "step " << k;
      ASSERT_EQ(a->body_orientation()[i], b->body_orientation()[i]) << "step " << k;
      ASSERT_EQ(a->body_velocity()[i], b->body_velocity()[i]) << "step " << k;
      ASSERT_EQ(a->body_angular_velocity()[i], b->body_angular_velocity()[i]) << "step " << k;
      ASSERT_EQ(a->body_angular_momentum()[i], b->body_angular_momentum()[i]) << "step " << k;
    }
  }
  EXPECT_TRUE(had_contact);
}

// Member spheres and an inertia given in a rotated, shifted input frame. The body frame is
// built here from known principal moments (1, 2, 2.5) k and a known rotation Q, so the
// eigenvalues are known exactly; tolerances 1e-12 (relative to the scale of each quantity),
// a few hundred roundings of an eigen-solver on a 3x3 matrix.
TEST(Templates, FromSpheresFindsPrincipalFrame) {
  const Material mat = Material::make(1e7, 0.3, 1000.0, "clay");
  const double k = 3e-4;
  const Vec3 moments(1.0 * k, 2.0 * k, 2.5 * k);
  const Mat3 q = Eigen::AngleAxisd(0.7, Vec3(1, 2, -0.5).normalized()).toRotationMatrix();
  const Vec3 com(0.4, -0.1, 0.25);
  const std::vector<Vec3> body_centers = {Vec3(0.02, 0, 0), Vec3(-0.02, 0.005, 0), Vec3(0, -0.01, 0.004)};
  const std::vector<double> radii = {0.012, 0.01, 0.008};
  std::vector<Vec3> input_centers;
  for (const Vec3& c : body_centers) input_centers.push_back(q * c + com);
  MassProperties mp;
  mp.mass = 0.05;
  mp.center_of_mass = com;
  mp.inertia = q * Mat3(moments.asDiagonal()) * q.transpose();
  const auto t = Template::from_spheres(input_centers, radii, mat, mp);

  // Principal moments = the eigenvalues (the set; the template orders them ascending).
  Vec3 got = t->principal_inertia();
  std::sort(got.data(), got.data() + 3);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(got[i] / moments[i], 1.0, 1e-12);
  // input_rotation is a proper rotation.
  const Mat3& r = t->input_rotation();
  EXPECT_NEAR((r.transpose() * r - Mat3::Identity()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  // It diagonalises the input inertia: R^T I R = diag(principal_inertia).
  const Mat3 diag = r.transpose() * mp.inertia * r;
  EXPECT_NEAR((diag - Mat3(t->principal_inertia().asDiagonal())).norm() / k, 0.0, 1e-12);
  // input_rotation * body centre + input centre of mass reproduces the input centres.
  EXPECT_NEAR((t->input_center_of_mass() - com).norm(), 0.0, 1e-15);
  ASSERT_EQ(t->n_spheres(), 3);
  double bound = 0.0;
  for (int i = 0; i < 3; ++i) {
    const Vec3 back = r * t->sphere_centers()[i] + t->input_center_of_mass();
    EXPECT_NEAR((back - input_centers[i]).norm(), 0.0, 1e-14) << "sphere " << i;
    // Body-frame distances from the centre of mass are those of the construction.
    EXPECT_NEAR(t->sphere_centers()[i].norm(), body_centers[i].norm(), 1e-14);
    bound = std::max(bound, body_centers[i].norm() + radii[i]);
  }
  EXPECT_EQ(t->sphere_radii(), radii);
  EXPECT_NEAR(t->bounding_radius(), bound, 1e-14);
  EXPECT_EQ(t->min_radius(), 0.008);
  EXPECT_EQ(t->mass(), 0.05);
}

// An inertia that is already diagonal keeps its frame: no permutation into ascending order, no
// sign flips (so a user's axes are the body axes).
TEST(Templates, DiagonalInertiaKeepsFrame) {
  const Material mat = Material::make(1e7, 0.3, 1000.0, "clay");
  MassProperties mp;
  mp.mass = 1.0;
  mp.inertia = Vec3(0.3, 0.1, 0.25).asDiagonal();
  mp.center_of_mass = Vec3(0.5, 0, 0);
  const auto t = Template::from_spheres({Vec3(0.4, 0, 0), Vec3(0.6, 0, 0)}, {0.1, 0.1}, mat, mp);
  EXPECT_EQ(t->principal_inertia(), Vec3(0.3, 0.1, 0.25));
  EXPECT_EQ(t->input_rotation(), Mat3::Identity());
  EXPECT_NEAR((t->sphere_centers()[0] - Vec3(-0.1, 0, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((t->sphere_centers()[1] - Vec3(0.1, 0, 0)).norm(), 0.0, 1e-15);
}

// ---------------------------------------------------------------------------------------
// Resource limits and progress of template generation (template_builder.hpp, progress.hpp).
#include "clumpdem/progress.hpp"
#include "clumpdem/template_builder.hpp"

namespace {

Material rock() { return Material::make(1e8, 0.25, 2650.0, "rock"); }

template <typename F>
std::string invalid_message(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no std::invalid_argument)";
}

// The 172-byte OBJ of issue 12: a unit cube with one vertex moved to z = 9e5.
const char* kSpikeObj =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 900000\nv 0 1 1\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

}  // namespace

TEST(TemplateLimits, LargeSphereClumpRefusedUpFrontWithTheEstimate) {
  const Shape s = Shape::sphere(0.01);
  BuildOptions o;
  // Refused before anything is allocated: the message carries the estimate, not a bad_alloc.
  const std::string msg = invalid_message([&] { solid_from_shape(s, 1024, o); });
  EXPECT_NE(msg.find("1024 x 1024 x 1024 voxel grid"), std::string::npos) << msg;
  EXPECT_NE(msg.find("more than max_memory = 2 GiB"), std::string::npos) << msg;
  // The estimate in the message is the function's.
  const double est = estimate_build_memory(1024, 1024, 1024, M_PI / 6 * 1024.0 * 1024 * 1024, o);
  EXPECT_GT(est, 40e9);
  std::ostringstream gib;
  gib.precision(6);
  gib << est / 1073741824.0 << " GiB";
  EXPECT_NE(msg.find(gib.str()), std::string::npos) << msg << " / " << gib.str();
  // dim 400 too (the 90-second case), and a lower limit refuses a small one.
  EXPECT_NE(invalid_message([&] { solid_from_shape(s, 400, o); }).find("400 x 400 x 400"), std::string::npos);
  o.max_memory = 1e6;
  EXPECT_NE(invalid_message([&] { solid_from_shape(s, 40, o); }).find("max_memory = 0.000931323 GiB"),
            std::string::npos);
  o.max_memory = 0.0;
  EXPECT_NE(invalid_message([&] { solid_from_shape(s, 8, o); }).find("max_memory must be a positive"),
            std::string::npos);
  // A raised limit lets dim 400 through the check (not built here).
  o.max_memory = 8.0 * 1073741824.0;
  EXPECT_NO_THROW(check_build_memory("x", 400, 400, 400, M_PI / 6 * 64e6, o));
}

// The spike (17 GB before): the quality report's work is bounded by the source's
// samples (the clump sampled at most 256 times per source sample), so it is built, with an
// absurd volume in its report; under a smaller max_memory the surface comparison's index is
// refused before it is allocated, with the estimate.
TEST(TemplateLimits, SpikeMeshBoundedOrRefusedBeforeItsIndexIsAllocated) {
  const TriangleMesh m = TriangleMesh::parse(kSpikeObj, "obj", "spike.obj");
  BuildOptions o;
  // At dim 8 (0.8 s; dim 16 takes 4.6 s in Release, 32 s under ASan).
  const TemplatePtr t = build_template(solid_from_mesh(m, 8, "spike.obj", o), rock(), o);
  EXPECT_GT(t->report().volume_error, 1e6);
  o.max_memory = 1e8;
  const SolidSource solid = solid_from_mesh(m, 16, "spike.obj", o);
  const std::string msg = invalid_message([&] { build_template(solid, rock(), o); });
  EXPECT_NE(msg.find("comparing the clump of"), std::string::npos) << msg;
  EXPECT_NE(msg.find("more than max_memory = 0.0931323 GiB"), std::string::npos) << msg;
}

TEST(TemplateLimits, ProgressIsReportedAndCanCancel) {
  const Shape s = Shape::sphere(0.01);
  BuildOptions o;
  std::vector<double> seen;
  {
    ProgressScope scope(
        [&](double f) {
          seen.push_back(f);
          return true;
        },
        "test", 0.0);  // report at every tick
    build_template(solid_from_shape(s, 24, o), rock(), o);
  }
  ASSERT_GE(seen.size(), 10u);
  EXPECT_EQ(seen.front(), 0.0);
  EXPECT_EQ(seen.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  // Fractions strictly inside (0, 1) from every stage.
  EXPECT_GT(std::count_if(seen.begin(), seen.end(), [](double f) { return f > 0.0 && f < 0.15; }), 0);
  EXPECT_GT(std::count_if(seen.begin(), seen.end(), [](double f) { return f >= 0.4 && f < 0.6; }), 0);
  EXPECT_GT(std::count_if(seen.begin(), seen.end(), [](double f) { return f > 0.8 && f < 1.0; }), 0);

  // Returning false cancels at once: the callback is not called again.
  for (double stop_at : {0.05, 0.3, 0.5, 0.9}) {
    int after = 0;
    bool stopped = false;
    try {
      ProgressScope scope(
          [&](double f) {
            if (stopped) ++after;
            stopped = stopped || f >= stop_at;
            return !stopped;
          },
          "generating the test clump", 0.0);
      build_template(solid_from_shape(s, 24, o), rock(), o);
      ADD_FAILURE() << "not cancelled at " << stop_at;
    } catch (const Cancelled& e) {
      EXPECT_STREQ(e.what(), "generating the test clump cancelled (by the progress callback)");
    }
    EXPECT_TRUE(stopped);
    EXPECT_EQ(after, 0);
  }
  // Without a scope nothing is reported and the result is the same.
  const auto a = build_template(solid_from_shape(s, 12, o), rock(), o);
  TemplatePtr b;
  {
    ProgressScope scope([](double) { return true; }, "x", 0.0);
    b = build_template(solid_from_shape(s, 12, o), rock(), o);
  }
  EXPECT_EQ(a->sphere_radii(), b->sphere_radii());
  EXPECT_EQ(a->mass(), b->mass());
}

TEST(TemplateLimits, VoxelGridChecks) {
  BuildOptions o;
  const std::string empty = invalid_message([&] { solid_from_voxels(VoxelGrid{}, o); });
  EXPECT_NE(empty.find("positive"), std::string::npos) << empty;
  VoxelGrid g;
  g.nx = g.ny = g.nz = 2;
  g.voxel_size = 1.0;
  g.occupied.assign(8, 0);
  EXPECT_NE(invalid_message([&] { solid_from_voxels(g, o); }).find("occupied"), std::string::npos);
  g.occupied.assign(7, 1);
  EXPECT_NE(invalid_message([&] { solid_from_voxels(g, o); }).find("8"), std::string::npos);
  EXPECT_NE(invalid_message([&] {
              check_build_memory("image", 100000, 100000, 100000, 0.0, o);
            }).find("image: the 100000 x 100000 x 100000 voxel grid"),
            std::string::npos);
}
