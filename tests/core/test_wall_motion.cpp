// Moving walls (World::set_wall_motion, set_wall_vibration, set_wall_path; docs/method.md "Moving
// walls"): a sphere on a conveyor reaches the rolling speed of the closed form, a plane and a
// mesh floor moving alike give the same run, a drum's pose stays exact over 10^6 steps, a fast
// piston's contacts do not depend on the skin, vibration and path poses and velocities, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "clumpdem/world.hpp"

using namespace clumpdem;

namespace {

const Material kGrain = Material::make(1e7, 0.3, 2500.0, "grain");
const Material kSteel = Material::make(2e11, 0.3, 7800.0, "steel");

TriangleMesh square(double half, double z = 0.0) {
  TriangleMesh m;
  m.vertices = {{-half, -half, z}, {half, -half, z}, {half, half, z}, {-half, half, z}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

}  // namespace

// A sphere at rest on a floor that starts moving at V along itself is dragged by friction until
// it rolls: angular momentum about the contact point is conserved, so v = V / (1 + m a^2 / I),
// a = r - d / 2 the lever arm of the contact point (d the overlap). The plane and a mesh floor
// give the same run, at two time steps.
TEST(WallMotion, ConveyorDragsASphereToTheRollingSpeed) {
  const double r = 0.01, speed = 1.0;
  for (const double dt : {1e-5, 5e-6}) {
    std::vector<Vec3> finals;
    for (const bool mesh : {false, true}) {
      World w;
      w.set_interaction(kGrain, kSteel, Interaction::from_restitution(0.5, 0.3));
      const int floor = mesh ? w.add_mesh(square(10.0), kSteel) : w.add_plane(Vec3::Zero(), Vec3::UnitZ(), kSteel);
      const TemplatePtr t = Template::sphere(r, kGrain);
      w.add_body(t, Vec3(0, 0, r - 1.7e-5));
      w.set_dt(dt);
      w.run(0.05);
      w.set_wall_motion(floor, Vec3(speed, 0, 0), Vec3::Zero(), Vec3::Zero());
      w.run(0.4);
      const auto c = w.contacts();
      ASSERT_EQ(c.size(), 1u);
      const double a = r - 0.5 * c[0].overlap;
      const double expected = speed / (1.0 + t->mass() * a * a / t->principal_inertia()[0]);
      EXPECT_NEAR(w.body_velocity()[0].x(), expected, 1e-9 * expected) << "dt " << dt << " mesh " << mesh;
      // The contact point moves with the belt: no slip.
      const Vec3 omega = w.body_angular_velocity()[0];
      EXPECT_NEAR(w.body_velocity()[0].x() + omega.cross(c[0].point - w.body_position()[0]).x(), speed, 1e-9);
      EXPECT_NEAR(w.wall_kinematics(floor).displacement.x(), 0.4, 1e-12);
      finals.push_back(w.body_position()[0]);
    }
    EXPECT_LT((finals[0] - finals[1]).norm(), 1e-9) << "dt " << dt;
  }
}

// A drum's pose is in closed form: after 10^6 steps of 1e-5 s at 30 rpm its orientation is the
// rotation by w t about the axis, and the axis itself has not moved (to round-off).
TEST(WallMotion, DrumPoseHasNoDriftOver1e6Steps) {
  World w(Vec3::Zero());
  w.set_interaction(kGrain, kSteel, Interaction::from_restitution(0.5, 0.3));
  TriangleMesh m;
  const int n = 24;
  for (int k = 0; k < n; ++k) {
    const double phi = 2 * M_PI * k / n;
    m.vertices.emplace_back(0.05 * std::cos(phi), -0.015, 0.05 * std::sin(phi));
    m.vertices.emplace_back(0.05 * std::cos(phi), 0.015, 0.05 * std::sin(phi));
  }
  for (int k = 0; k < n; ++k) {
    const int a = 2 * k, b = 2 * k + 1, c = 2 * ((k + 1) % n), d = c + 1;
    m.triangles.push_back({a, c, b});
    m.triangles.push_back({b, c, d});
  }
  const Vec3 centre(0.2, 0.0, 0.3);
  const int drum = w.add_mesh(m, kSteel, 1.0, centre);
  w.add_body(Template::sphere(0.001, kGrain), Vec3(5, 5, 5));  // far away
  const double omega = M_PI;                                   // 30 rpm about y
  w.set_wall_motion(drum, Vec3::Zero(), Vec3(0, omega, 0), centre);
  w.set_dt(1e-5);
  w.step(1000000);
  const double angle = omega * w.time();
  const MeshWall& mesh = w.meshes()[0];
  EXPECT_LT((mesh.position - centre).norm(), 1e-15);
  EXPECT_NEAR(mesh.orientation[0], std::cos(0.5 * angle), 1e-12);
  EXPECT_NEAR(mesh.orientation[2], std::sin(0.5 * angle), 1e-12);
  EXPECT_EQ(mesh.orientation[1], 0.0);
  EXPECT_EQ(mesh.orientation[3], 0.0);
  // The surface velocity of a point on the rim.
  const Vec3 rim = centre + Vec3(0.05, 0, 0);
  EXPECT_LT((w.wall_kinematics(drum).velocity_at(rim) - Vec3(0, 0, -0.05 * omega)).norm(), 1e-15);
}

// A plane driven fast at a column of spheres (a piston at 0.5 m/s: 5 um per step, the default
// skin of 2 mm in 400 steps)
// gives the same run whatever the skin: the wall's motion since the last rebuild counts in the
// skin test, so no contact is missed.
TEST(WallMotion, FastPistonContactsDoNotDependOnTheSkin) {
  auto run = [](double skin, long* rebuilds) {  // the bodies' state (the lists' candidates differ)
    World w(Vec3::Zero());
    w.set_interaction(kGrain, kSteel, Interaction::from_restitution(0.8, 0.3));
    w.set_interaction(kGrain, kGrain, Interaction::from_restitution(0.8, 0.3));
    const int piston = w.add_plane(Vec3(0, 0, -0.05), Vec3::UnitZ(), kSteel);
    const TemplatePtr t = Template::sphere(0.01, kGrain);
    for (int k = 0; k < 4; ++k) w.add_body(t, Vec3(0.001 * k, 0.0005 * k, 0.025 * k));
    w.skin = skin;
    w.set_dt(1e-5);
    w.set_wall_motion(piston, Vec3(0, 0, 0.5), Vec3::Zero(), Vec3::Zero());
    w.step(20000);
    *rebuilds = w.neighbor_rebuilds();
    EXPECT_GT(w.body_position()[0].z(), 0.0);  // pushed up by the piston
    std::vector<Vec3> state = w.body_position();
    state.insert(state.end(), w.body_velocity().begin(), w.body_velocity().end());
    return state;
  };
  long coarse = 0, fine = 0;
  const std::vector<Vec3> a = run(0.0, &coarse), b = run(1e-7, &fine);
  EXPECT_EQ(a, b);
  EXPECT_GT(fine, 10 * coarse);
  EXPECT_GT(coarse, 50);  // the piston's motion triggers rebuilds
}

// The vibration's pose and velocity at a time; the path's at knots, between them and outside.
TEST(WallMotion, VibrationAndPathKinematics) {
  World w(Vec3::Zero());
  w.set_interaction(kGrain, kSteel, Interaction::from_restitution(0.5, 0.3));
  const int tray = w.add_plane(Vec3(0, 0, 0), Vec3::UnitZ(), kSteel);
  const int plate = w.add_mesh(square(0.1, 0.5), kSteel);
  w.add_body(Template::sphere(0.01, kGrain), Vec3(0, 0, 0.2));
  w.set_dt(1e-4);
  w.step(10);
  const Vec3 amp(0, 0, 0.002);
  const double f = 50.0, phase = 0.3;
  w.set_wall_vibration(tray, amp, f, phase);
  const Quat turn(std::cos(0.25), std::sin(0.25), 0, 0);  // 0.5 rad about x
  w.set_wall_path(plate, {0.0, 0.01, 0.02}, {Vec3::Zero(), Vec3(0.01, 0, 0), Vec3(0.01, 0, 0)},
                  {quat_identity(), quat_identity(), turn}, Vec3(0, 0, 0.5));
  w.step(150);  // tau = 0.015 s
  const double tau = 150 * 1e-4;
  const double arg = 2 * M_PI * f * tau + phase;
  EXPECT_NEAR(w.walls()[0].point.z(), 0.002 * (std::sin(arg) - std::sin(phase)), 1e-15);
  EXPECT_NEAR(w.wall_kinematics(tray).velocity.z(), 0.002 * 2 * M_PI * f * std::cos(arg), 1e-12);
  // Halfway along the second segment: the displacement held, a quarter turn of the 0.5 rad.
  const WallKinematics k = w.wall_kinematics(plate);
  EXPECT_NEAR(k.displacement.x(), 0.01, 1e-15);
  EXPECT_NEAR(2.0 * std::atan2(k.rotation[1], k.rotation[0]), 0.25, 1e-12);
  EXPECT_NEAR(k.angular_velocity.x(), 0.5 / 0.01, 1e-9);
  EXPECT_EQ(k.velocity, Vec3::Zero());
  w.step(100);  // past the last knot: held
  EXPECT_EQ(w.wall_kinematics(plate).angular_velocity, Vec3::Zero());
  EXPECT_NEAR(2.0 * std::atan2(w.meshes()[0].orientation[1], w.meshes()[0].orientation[0]), 0.5, 1e-12);
  // Stopped: at rest where it is.
  const Vec3 here = w.walls()[0].point;
  w.set_wall_motion(tray, Vec3::Zero(), Vec3::Zero(), Vec3::Zero());
  w.step(10);
  EXPECT_EQ(w.walls()[0].point, here);
  EXPECT_EQ(w.wall_kinematics(tray).velocity, Vec3::Zero());
}

TEST(WallMotion, BadInputIsRefused) {
  World w;
  w.add_plane(Vec3::Zero(), Vec3::UnitZ(), kSteel);
  EXPECT_THROW(w.set_wall_motion(1, Vec3::Zero(), Vec3::Zero(), Vec3::Zero()), std::invalid_argument);
  EXPECT_THROW(w.set_wall_motion(0, Vec3(NAN, 0, 0), Vec3::Zero(), Vec3::Zero()), std::invalid_argument);
  EXPECT_THROW(w.set_wall_vibration(0, Vec3(0, 0, 1), -1.0), std::invalid_argument);
  EXPECT_THROW(w.set_wall_vibration(0, Vec3(0, 0, INFINITY), 1.0), std::invalid_argument);
  EXPECT_THROW(w.set_wall_path(0, {}, {}, {}, Vec3::Zero()), std::invalid_argument);
  EXPECT_THROW(
      w.set_wall_path(0, {0.0, 0.0}, {Vec3::Zero(), Vec3::Zero()}, {quat_identity(), quat_identity()}, Vec3::Zero()),
      std::invalid_argument);
  EXPECT_THROW(w.set_wall_path(0, {0.0}, {Vec3::Zero()}, {Quat(0, 0, 0, 0)}, Vec3::Zero()), std::invalid_argument);
  EXPECT_THROW(w.set_wall_path(0, {0.0, 1.0}, {Vec3::Zero()}, {quat_identity()}, Vec3::Zero()), std::invalid_argument);
  EXPECT_EQ(w.wall_kinematics(0).velocity, Vec3::Zero());
}
