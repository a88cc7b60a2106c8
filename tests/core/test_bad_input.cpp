// Bad input is refused with std::invalid_argument and a message that says what was wrong;
// a refused call changes nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "clumpdem/contact_law.hpp"
#include "clumpdem/world.hpp"
#include "test_util.hpp"

using namespace clumpdem;
using namespace clumpdem_test;

namespace {
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();
}  // namespace

TEST(BadInput, MaterialValues) {
  // Young's modulus: NaN, negative, zero.
  EXPECT_TRUE(throws_with([] { Material::make(kNaN, 0.3, 1000); }, {"Young's modulus"}));
  EXPECT_TRUE(throws_with([] { Material::make(-1e7, 0.3, 1000); }, {"Young's modulus", "-1e+07"}));
  EXPECT_TRUE(throws_with([] { Material::make(0.0, 0.3, 1000); }, {"Young's modulus"}));
  // Density: NaN, negative, zero, infinite for a deformable material.
  EXPECT_TRUE(throws_with([] { Material::make(1e7, 0.3, kNaN); }, {"density"}));
  EXPECT_TRUE(throws_with([] { Material::make(1e7, 0.3, -5.0); }, {"density", "-5"}));
  EXPECT_TRUE(throws_with([] { Material::make(1e7, 0.3, 0.0); }, {"density"}));
  EXPECT_TRUE(throws_with([] { Material::make(1e7, 0.3, kInf); }, {"density"}));
  // Poisson's ratio: the open interval (-1, 0.5); the end points themselves are refused.
  for (double nu : {-1.0, 0.5, 0.6, -1.5, kNaN, kInf})
    EXPECT_TRUE(throws_with([nu] { Material::make(1e7, nu, 1000); }, {"Poisson's ratio", "(-1, 0.5)"})) << nu;
  EXPECT_NO_THROW(Material::make(1e7, -0.999, 1000));
  EXPECT_NO_THROW(Material::make(1e7, 0.499, 1000));
}

TEST(BadInput, TemplateValues) {
  const Material m = Material::make(1e7, 0.3, 1000, "clay");
  // Radius: NaN, negative, zero, infinite.
  for (double r : {kNaN, -0.01, 0.0, kInf}) EXPECT_TRUE(throws_with([&] { Template::sphere(r, m); }, {"radius"})) << r;
  // A rigid material is for walls only.
  EXPECT_TRUE(throws_with([] { Template::sphere(0.01, Material::rigid("steel wall")); }, {"rigid", "steel wall"}));
  MassProperties mp = MassProperties::solid_sphere(0.01, 1000);
  EXPECT_TRUE(throws_with([&] { Template::from_spheres({}, {}, m, mp); }, {"at least one sphere"}));
  EXPECT_TRUE(throws_with([&] { Template::from_spheres({Vec3::Zero()}, {0.01, 0.02}, m, mp); }, {"radii"}));
  EXPECT_TRUE(throws_with([&] { Template::from_spheres({Vec3(kNaN, 0, 0)}, {0.01}, m, mp); }, {"centre"}));
  EXPECT_TRUE(throws_with([&] { Template::from_spheres({Vec3::Zero()}, {-0.01}, m, mp); }, {"sphere 0", "radius"}));
}

TEST(BadInput, MassPropertiesValues) {
  const Material m = Material::make(1e7, 0.3, 1000, "clay");
  auto make = [&](double mass, const Mat3& inertia) {
    MassProperties mp;
    mp.mass = mass;
    mp.inertia = inertia;
    return mp;
  };
  // Triangle inequality I1 + I2 >= I3: (1, 1, 3) is no physical body (also in a rotated frame).
  const Mat3 bad = Vec3(1.0, 1.0, 3.0).asDiagonal();
  EXPECT_TRUE(
      throws_with([&] { Template::from_spheres({Vec3::Zero()}, {0.1}, m, make(1.0, bad)); }, {"triangle inequality"}));
  const Mat3 q = Eigen::AngleAxisd(0.4, Vec3(1, 1, 0).normalized()).toRotationMatrix();
  EXPECT_TRUE(throws_with([&] { make(1.0, q * bad * q.transpose()).validate(); }, {"triangle inequality"}));
  // The limiting flat plate (1, 2, 3) is allowed.
  EXPECT_NO_THROW(make(1.0, Vec3(1.0, 2.0, 3.0).asDiagonal()).validate());
  // Mass: zero, negative, NaN.
  for (double mass : {0.0, -1.0, kNaN})
    EXPECT_TRUE(throws_with([&] { make(mass, Mat3::Identity()).validate(); }, {"mass"})) << mass;
  // Not positive definite, not symmetric, not finite.
  EXPECT_TRUE(throws_with([&] { make(1.0, Vec3(-1.0, 1.0, 1.0).asDiagonal()).validate(); }, {"positive definite"}));
  Mat3 asym = Mat3::Identity();
  asym(0, 1) = 0.1;
  EXPECT_TRUE(throws_with([&] { make(1.0, asym).validate(); }, {"symmetric"}));
  EXPECT_TRUE(throws_with([&] { make(1.0, Mat3::Constant(kNaN)).validate(); }, {"finite"}));
}

TEST(BadInput, InteractionValues) {
  // Restitution in (0, 1]: negative, zero, above one, NaN.
  for (double e : {-0.5, 0.0, 1.1, kNaN})
    EXPECT_TRUE(throws_with([e] { Interaction::from_restitution(e, 0.3); }, {"restitution", "(0, 1]"})) << e;
  EXPECT_NO_THROW(Interaction::from_restitution(1.0, 0.3));
  // Friction >= 0 and finite.
  for (double mu : {-0.1, kNaN, kInf})
    EXPECT_TRUE(throws_with([mu] { Interaction::from_restitution(0.5, mu); }, {"friction"})) << mu;
  EXPECT_TRUE(throws_with([] { Interaction::from_damping_ratio(-0.1, 0.3); }, {"damping ratio"}));
  EXPECT_TRUE(throws_with([] { Interaction::from_damping_ratio(0.1, -0.3); }, {"friction"}));
  EXPECT_TRUE(throws_with([] { Interaction::from_damping_ratio(0.1, 0.3, kNaN); }, {"tangential damping"}));
  // Two rigid materials can never touch.
  World w;
  EXPECT_TRUE(throws_with([&] { w.set_interaction(Material::rigid("a"), Material::rigid("b"), Interaction()); },
                          {"both rigid"}));
}

namespace {
struct Fixture {
  Material grain = Material::make(1e7, 0.3, 1000, "grain");
  Material steel = Material::rigid("steel");
  TemplatePtr ball = Template::sphere(0.01, grain);
};
}  // namespace

// A body whose member sphere centre is outside a wall is refused, and the world is unchanged.
TEST(BadInput, BodyOutsideBoxLeavesWorldUnchanged) {
  Fixture f;
  World w;
  w.add_box(Vec3::Zero(), Vec3::Constant(1.0), f.steel);
  w.add_body(f.ball, Vec3::Constant(0.5));
  // A two-sphere clump whose centre of mass is inside but one member is outside.
  MassProperties mp;
  mp.mass = 0.01;
  mp.inertia = Vec3(1e-6, 2e-6, 2e-6).asDiagonal();
  const auto dumbbell = Template::from_spheres({Vec3(-0.05, 0, 0), Vec3(0.05, 0, 0)}, {0.01, 0.01}, f.grain, mp);
  const int nb = w.n_bodies(), ns = w.n_spheres();
  const std::size_t nt = w.templates().size(), nm = w.materials().size();
  EXPECT_TRUE(throws_with([&] { w.add_body(f.ball, Vec3(1.5, 0.5, 0.5)); }, {"outside wall"}));
  EXPECT_TRUE(throws_with([&] { w.add_body(f.ball, Vec3(0.5, -0.001, 0.5)); }, {"outside wall"}));
  EXPECT_TRUE(throws_with([&] { w.add_body(dumbbell, Vec3(0.98, 0.5, 0.5)); }, {"sphere 1", "outside wall"}));
  EXPECT_TRUE(throws_with([&] { w.add_body(f.ball, Vec3(kNaN, 0.5, 0.5)); }, {"position"}));
  EXPECT_TRUE(throws_with([&] { w.add_body(f.ball, Vec3::Constant(0.5), Quat::Zero()); }, {"orientation"}));
  EXPECT_TRUE(
      throws_with([&] { w.add_body(f.ball, Vec3::Constant(0.5), quat_identity(), Vec3(kInf, 0, 0)); }, {"velocity"}));
  EXPECT_TRUE(throws_with([&] { w.add_body(nullptr, Vec3::Constant(0.5)); }, {"template"}));
  EXPECT_EQ(w.n_bodies(), nb);
  EXPECT_EQ(w.n_spheres(), ns);
  EXPECT_EQ(w.templates().size(), nt);
  EXPECT_EQ(w.materials().size(), nm);
  EXPECT_EQ(w.body_position().size(), static_cast<std::size_t>(nb));
  EXPECT_EQ(w.sphere_position().size(), static_cast<std::size_t>(ns));
  // The world still runs afterwards.
  w.set_interaction(f.grain, f.steel, Interaction::from_restitution(0.5, 0.3));
  EXPECT_NO_THROW(w.step(10));
}

// A box (or plane) that would leave an existing body outside is refused as a whole.
TEST(BadInput, WallThatLeavesBodyOutside) {
  Fixture f;
  World w;
  w.add_body(f.ball, Vec3(0.5, 0.5, 2.0));
  EXPECT_TRUE(throws_with([&] { w.add_box(Vec3::Zero(), Vec3::Constant(1.0), f.steel); }, {"outside the box"}));
  EXPECT_EQ(w.walls().size(), 0u);  // not even the first planes of the box
  EXPECT_TRUE(throws_with([&] { w.add_plane(Vec3(0, 0, 2.5), Vec3(0, 0, 1), f.steel); }, {"outside the plane"}));
  EXPECT_EQ(w.walls().size(), 0u);
  EXPECT_TRUE(throws_with([&] { w.add_box(Vec3::Constant(1.0), Vec3::Zero(), f.steel); }, {"lower < upper"}));
  EXPECT_TRUE(throws_with([&] { w.add_plane(Vec3::Zero(), Vec3::Zero(), f.steel); }, {"normal"}));
  EXPECT_NO_THROW(w.add_box(Vec3::Zero(), Vec3::Constant(3.0), f.steel));
  EXPECT_EQ(w.walls().size(), 6u);
}

// A material pair that can meet but has no interaction: refused at step(), naming the materials.
TEST(BadInput, UnknownMaterialPairNamedAtStep) {
  const Material sand = Material::make(1e7, 0.3, 1600, "sand");
  const Material rubber = Material::make(5e6, 0.45, 1100, "rubber");
  const Material glass = Material::rigid("glass wall");
  {
    World w(Vec3::Zero());
    w.add_body(Template::sphere(0.01, sand), Vec3(0, 0, 0));
    w.add_body(Template::sphere(0.01, rubber), Vec3(0.1, 0, 0));
    EXPECT_TRUE(throws_with([&] { w.step(); }, {"no interaction", "sand", "rubber", "set_interaction"}));
    w.set_interaction(sand, rubber, Interaction::from_restitution(0.5, 0.3));
    // One body of each material: sand-sand and rubber-rubber can never meet, so none needed.
    EXPECT_NO_THROW(w.step());
    w.add_plane(Vec3(0, 0, -1), Vec3::UnitZ(), glass);
    EXPECT_TRUE(throws_with([&] { w.step(); }, {"no interaction", "glass wall"}));
  }
  {
    // Two bodies of one material do need the pair.
    World w(Vec3::Zero());
    w.add_body(Template::sphere(0.01, sand), Vec3(0, 0, 0));
    w.add_body(Template::sphere(0.02, sand), Vec3(0.1, 0, 0));
    EXPECT_TRUE(throws_with([&] { w.step(); }, {"'sand' and 'sand'"}));
  }
  {
    // A single body, no walls: nothing can meet, so no interaction is required.
    World w(Vec3::Zero());
    w.add_body(Template::sphere(0.01, sand), Vec3(0, 0, 0), quat_identity(), Vec3(1, 0, 0));
    EXPECT_NO_THROW(w.step(3));
    EXPECT_EQ(w.step_count(), 3);
  }
}

// A time step above the bound is refused, with a message naming the bound and check_time_step;
// with check_time_step = false the same world runs.
TEST(BadInput, TimeStepAboveBound) {
  const double r = 0.01, rho = 1000.0, E = 1e7, nu = 0.3;
  const Material m = Material::make(E, nu, rho, "soft");
  World w(Vec3::Zero());
  w.add_body(Template::sphere(r, m), Vec3::Zero());
  // The bound computed here: 0.2 x Rayleigh time pi r sqrt(rho / G) / (0.1631 nu + 0.8766).
  const double g = E / (2 * (1 + nu));
  const double bound = 0.2 * M_PI * r * std::sqrt(rho / g) / (0.1631 * nu + 0.8766);
  EXPECT_NEAR(w.stability_bound() / bound, 1.0, 1e-14);
  EXPECT_NEAR(w.dt() / (0.5 * bound), 1.0, 1e-14);  // the default step: half the bound
  w.set_dt(1.5 * bound);
  std::ostringstream os;
  os.precision(4);
  os << bound;
  EXPECT_TRUE(throws_with([&] { w.step(); }, {"stability bound", os.str(), "check_time_step", "Rayleigh", "soft"}));
  EXPECT_EQ(w.step_count(), 0);
  w.check_time_step = false;
  EXPECT_NO_THROW(w.step(5));
  EXPECT_EQ(w.step_count(), 5);
  // Other step inputs.
  EXPECT_TRUE(throws_with([&] { w.set_dt(-1e-6); }, {"time step"}));
  EXPECT_TRUE(throws_with([&] { w.set_dt(0.0); }, {"time step"}));
  EXPECT_TRUE(throws_with([&] { w.set_dt(kNaN); }, {"time step"}));
  EXPECT_TRUE(throws_with([&] { w.step(-1); }, {"step count"}));
  EXPECT_TRUE(throws_with([&] { w.run(-1.0); }, {"duration"}));
  World empty;
  EXPECT_TRUE(throws_with([&] { empty.step(); }, {"no bodies"}));
  EXPECT_TRUE(throws_with([] { World bad(Vec3(0, 0, kNaN)); }, {"gravity"}));
}
