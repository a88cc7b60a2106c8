// A motor-driven Bullet wheel rolling on a bed of clumpdem grains (two-way coupling,
// clumpdem/bullet_coupling.hpp; docs/method.md "Coupling with Bullet rigid bodies").
// Bullet: a wheel (btCylinderShape, axis y) on a hinge to a small chassis; the chassis slides in
// the x-z plane (a btGeneric6DofConstraint to the world) and the hinge's motor turns the wheel.
// clumpdem: a bed of ~800 spheres in a box; the wheel is coupled (a moving mesh wall), the
// chassis is not (Bullet only). Usage: bullet_coupling [--short] (--short: 0.2 s of rolling instead of 1 s).
#include <btBulletDynamicsCommon.h>
#include <clumpdem/bullet_coupling.hpp>
#include <clumpdem/world.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>

using namespace clumpdem;

int main(int argc, char** argv) {
  const bool short_run = argc > 1 && std::strcmp(argv[1], "--short") == 0;
  const double g = 9.81, r = 0.004, wheel_radius = 0.04, wheel_half_width = 0.015;
  const Material grain = Material::make(1e7, 0.3, 2000.0, "grain"), steel = Material::rigid("steel");

  // The bed: four layers of spheres dropped into a 0.3 m x 0.06 m box and settled.
  World world(Vec3(0, 0, -g));
  world.overlap_warning = 0.1;  // the soft grains under the wheel overlap up to about 5 %
  // Friction 0.5 and rolling resistance (cdt, mu_r 0.1): a bed that carries a wheel.
  Interaction contact = Interaction::from_restitution(0.3, 0.5);
  contact.set_model("rolling", "cdt").set("rolling_friction", 0.1);
  world.set_interaction(grain, grain, contact);
  world.set_interaction(grain, steel, contact);
  world.add_box(Vec3(-0.15, -0.03, 0.0), Vec3(0.15, 0.03, 0.5), steel);
  const TemplatePtr sphere = Template::sphere(r, grain);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-0.1 * r, 0.1 * r);
  const double pitch = 2.2 * r;
  for (int k = 0; k < 4; ++k)
    for (double x = -0.15 + 1.2 * r; x < 0.15 - 1.2 * r; x += pitch)
      for (double y = -0.03 + 1.2 * r; y < 0.03 - 1.2 * r; y += pitch)
        world.add_body(sphere, Vec3(x + jitter(rng), y + jitter(rng), 1.2 * r + k * pitch));
  world.set_dt(2.5e-5);
  world.run(0.25);
  // The bed's surface: the mean top of the grains within a diameter of the highest.
  double highest = 0.0, bed_top = 0.0;
  int top_grains = 0;
  for (const Vec3& x : world.body_position()) highest = std::max(highest, x.z() + r);
  for (const Vec3& x : world.body_position())
    if (x.z() + r > highest - 2 * r) bed_top += x.z() + r, ++top_grains;
  bed_top /= top_grains;
  std::printf("bed: %d grains, surface at z = %.4f m (highest grain top %.4f m)\n", world.n_bodies(), bed_top, highest);

  // Bullet: the wheel resting on the bed, hinged to the chassis; the chassis on a planar joint.
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher(&config);
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld dynamics(&dispatcher, &broadphase, &solver, &config);
  dynamics.setGravity(btVector3(0, 0, -g));
  const btVector3 axle(-0.08, 0.0, highest + wheel_radius);  // just above the highest grain
  auto make_body = [&](btCollisionShape* shape, double mass) {
    btVector3 inertia(0, 0, 0);
    shape->calculateLocalInertia(mass, inertia);
    auto* state = new btDefaultMotionState(btTransform(btQuaternion::getIdentity(), axle));
    auto* body = new btRigidBody(btRigidBody::btRigidBodyConstructionInfo(mass, state, shape, inertia));
    dynamics.addRigidBody(body);
    return body;
  };
  btCylinderShape wheel_shape(btVector3(wheel_radius, wheel_half_width, wheel_radius));  // axis y
  btBoxShape chassis_shape(btVector3(0.01, 0.01, 0.01));
  btRigidBody* wheel = make_body(&wheel_shape, 0.15);
  btRigidBody* chassis = make_body(&chassis_shape, 0.05);
  // The chassis moves in x and z only, without turning.
  btGeneric6DofConstraint planar(*chassis, btTransform::getIdentity(), true);
  planar.setLinearLowerLimit(btVector3(1, 0, 1));  // lower > upper: free
  planar.setLinearUpperLimit(btVector3(0, 0, 0));
  planar.setAngularLowerLimit(btVector3(0, 0, 0));
  planar.setAngularUpperLimit(btVector3(0, 0, 0));
  dynamics.addConstraint(&planar);
  // The hinge about y through the wheel's centre, its motor at 5 rad/s about +y (the
  // hinge counts its angle from the wheel to the chassis, hence the sign): 0.2 m/s rolling in +x.
  btHingeConstraint hinge(*chassis, *wheel, btVector3(0, 0, 0), btVector3(0, 0, 0), btVector3(0, 1, 0),
                          btVector3(0, 1, 0));
  const double bullet_dt = 1e-3, motor_speed = -5.0, motor_torque = 0.5;
  hinge.enableAngularMotor(true, motor_speed, motor_torque * bullet_dt);
  dynamics.addConstraint(&hinge, true);  // no Bullet collision between the two

  BulletCoupling coupling(world, dynamics, bullet_dt);
  coupling.couple(wheel, steel, 32);
  std::printf("coupled: wheel as wall %d (%zu triangles), %ld clumpdem steps per Bullet step\n", coupling.wall(0),
              world.meshes()[0].triangles.size(), coupling.substeps());

  const long steps = short_run ? 200 : 1000;
  // Every tenth of the run: the distance rolled, the mean speed and spin over the last tenth, the
  // slip 1 - v / (w R), the sinkage below the bed's surface and the grains' force on the wheel.
  const double x0 = wheel->getCenterOfMassPosition().x();
  double x_last = x0, angle = 0.0, angle_last = 0.0;
  for (long k = 1; k <= steps; ++k) {
    coupling.step();
    angle += wheel->getAngularVelocity().y() * bullet_dt;
    if (k % (steps / 10) == 0) {
      const btVector3 p = wheel->getCenterOfMassPosition();
      const double span = (steps / 10) * bullet_dt, v = (p.x() - x_last) / span, w = (angle - angle_last) / span;
      const double slip = w != 0.0 ? 1.0 - v / (w * wheel_radius) : 0.0;
      const Vec3 f = coupling.force(0);
      std::printf(
          "t = %.3f s  x = %+.4f m  v = %+.4f m/s  w = %+.3f rad/s  slip = %+.3f  sinkage = %.4f m  "
          "F = (%+.3f, %+.3f, %+.3f) N\n",
          k * bullet_dt, p.x() - x0, v, w, slip, bed_top + wheel_radius - p.z(), f.x(), f.y(), f.z());
      x_last = p.x();
      angle_last = angle;
    }
  }
  const double weight = (1.0 / wheel->getInvMass() + 1.0 / chassis->getInvMass()) * g;
  std::printf("wheel + chassis weight %.3f N; grains' vertical force on the wheel %.3f N\n", weight,
              coupling.force(0).z());

  dynamics.removeConstraint(&hinge);
  dynamics.removeConstraint(&planar);
  for (btRigidBody* b : {wheel, chassis}) {
    dynamics.removeRigidBody(b);
    delete b->getMotionState();
    delete b;
  }
}
