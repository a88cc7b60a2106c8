// The two-way coupling with Bullet rigid bodies (clumpdem/bullet_coupling.hpp; docs/method.md
// "Coupling with Bullet rigid bodies"): the shapes' triangulation (exact ones exact, round ones
// within the stated error), the momentum balance between the grains and a Bullet body (to
// round-off), a Bullet box resting on a layer of grains at the Hertz depth that carries its
// weight, the coupled body's energy not growing, and bad input.
#include <btBulletDynamicsCommon.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "clumpdem/bullet_coupling.hpp"
#include "clumpdem/world.hpp"

using namespace clumpdem;

namespace {

Vec3 to_vec3(const btVector3& v) { return Vec3(v.x(), v.y(), v.z()); }

void note(const std::string& key, double value) {
  std::printf("  [measured] %s = %.9g\n", key.c_str(), value);
  ::testing::Test::RecordProperty(key, std::to_string(value));
}

// A Bullet dynamics world and what it needs, destroyed in the right order.
struct Dynamics {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btDefaultMotionState>> states;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
  explicit Dynamics(const btVector3& gravity) { world.setGravity(gravity); }
  ~Dynamics() {
    for (auto& b : bodies) world.removeRigidBody(b.get());
  }
  btRigidBody* add(std::unique_ptr<btCollisionShape> shape, double mass, const btVector3& position,
                   const btQuaternion& rotation = btQuaternion::getIdentity()) {
    btVector3 inertia(0, 0, 0);
    if (mass > 0) shape->calculateLocalInertia(mass, inertia);
    states.push_back(std::make_unique<btDefaultMotionState>(btTransform(rotation, position)));
    btRigidBody::btRigidBodyConstructionInfo info(mass, states.back().get(), shape.get(), inertia);
    bodies.push_back(std::make_unique<btRigidBody>(info));
    shapes.push_back(std::move(shape));
    world.addRigidBody(bodies.back().get());
    return bodies.back().get();
  }
};

// The largest distance by which the triangles' planes fall inside a sphere of radius r about
// `centre` (for vertices on it: r minus the smallest distance from the centre to a plane).
double inscribed_deficit(const TriangleMesh& m, const Vec3& centre, double r) {
  double worst = 0.0;
  for (const auto& t : m.triangles) {
    const Vec3 &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
    const Vec3 n = (b - a).cross(c - a).normalized();
    worst = std::max(worst, r - std::abs(n.dot(a - centre)));
  }
  return worst;
}

const Material kGrain = Material::make(1e7, 0.3, 2000.0, "grain");
const Material kBody = Material::rigid("bullet body");

double total_energy_of(const btRigidBody& b, const btVector3& g) {
  const double m = 1.0 / b.getInvMass();
  const btVector3 v = b.getLinearVelocity(), w = b.getAngularVelocity();
  const btVector3 iw = b.getInvInertiaTensorWorld().inverse() * w;
  return 0.5 * m * v.length2() + 0.5 * w.dot(iw) - m * g.dot(b.getCenterOfMassPosition());
}

}  // namespace

// --- shapes -----------------------------------------------------------------------------------

TEST(BulletShapes, BoxIsTwelveExactTriangles) {
  btBoxShape box(btVector3(0.1, 0.2, 0.3));
  const TriangleMesh m = triangulate_bullet_shape(box);
  EXPECT_EQ(m.triangles.size(), 12u);
  EXPECT_EQ(m.vertices.size(), 8u);
  for (const Vec3& v : m.vertices) EXPECT_EQ(v.cwiseAbs(), Vec3(0.1, 0.2, 0.3));
  EXPECT_NO_THROW(m.check_closed());
  EXPECT_NEAR(m.volume(), 0.048, 1e-15);
  // Bullet's local scaling is applied.
  box.setLocalScaling(btVector3(2, 1, 1));
  EXPECT_NEAR(triangulate_bullet_shape(box).volume(), 0.096, 1e-14);
}

// Round shapes are inscribed polyhedra: vertices on the surface, the facets inside by at most
// r sin^2(pi / N) (sphere, capsule caps) and r (1 - cos(pi / N)) (cylinder, capsule side).
TEST(BulletShapes, RoundShapesAreInscribedWithinTheStatedError) {
  for (const int n : {8, 24, 48}) {
    const double r = 0.1, bound_sphere = r * std::pow(std::sin(M_PI / n), 2),
                 bound_cyl = r * (1.0 - std::cos(M_PI / n));
    btSphereShape sphere(r);
    const TriangleMesh s = triangulate_bullet_shape(sphere, n);
    EXPECT_NO_THROW(s.check_closed());
    for (const Vec3& v : s.vertices) EXPECT_NEAR(v.norm(), r, 1e-15);
    const double ds = inscribed_deficit(s, Vec3::Zero(), r);
    note("sphere_deficit_over_r_N" + std::to_string(n), ds / r);
    EXPECT_LE(ds, bound_sphere);
    EXPECT_GT(ds, 0.5 * bound_sphere);  // the bound is tight, not loose
    const double vs = 4.0 / 3.0 * M_PI * r * r * r;
    note("sphere_volume_error_N" + std::to_string(n), (s.volume() - vs) / vs);
    EXPECT_LT(s.volume(), vs);
    EXPECT_GT(s.volume(), vs * std::pow(1.0 - bound_sphere / r, 3));

    btCylinderShapeZ cyl(btVector3(r, r, 0.3));  // radius r, half height 0.3 along z
    const TriangleMesh c = triangulate_bullet_shape(cyl, n);
    EXPECT_NO_THROW(c.check_closed());
    double dc = 0.0, zmax = 0.0;
    for (const Vec3& v : c.vertices) {
      zmax = std::max(zmax, std::abs(v.z()));
      if (std::abs(v.z()) == 0.3 && v.head<2>().norm() > 0) {
        EXPECT_NEAR(v.head<2>().norm(), r, 1e-15);
      }
    }
    EXPECT_EQ(zmax, 0.3);
    for (const auto& t : c.triangles) {  // side facets: distance from the axis
      const Vec3 &a = c.vertices[t[0]], &b = c.vertices[t[1]], &cc = c.vertices[t[2]];
      const Vec3 nn = (b - a).cross(cc - a).normalized();
      if (std::abs(nn.z()) < 1e-12) dc = std::max(dc, r - std::abs(nn.dot(a)));
    }
    note("cylinder_deficit_over_r_N" + std::to_string(n), dc / r);
    EXPECT_NEAR(dc, bound_cyl, 1e-12);
    const double vc = 0.5 * n * r * r * std::sin(2 * M_PI / n) * 0.6;  // the inscribed prism
    EXPECT_NEAR(c.volume(), vc, 1e-14);

    btCapsuleShapeX cap(r, 0.4);  // radius r, cylinder part 0.4 long along x
    const TriangleMesh k = triangulate_bullet_shape(cap, n);
    EXPECT_NO_THROW(k.check_closed());
    double xmax = 0.0;
    for (const Vec3& v : k.vertices) {
      xmax = std::max(xmax, std::abs(v.x()));
      const double dx = std::max(0.0, std::abs(v.x()) - 0.2);
      EXPECT_NEAR(std::hypot(dx, v.y(), v.z()), r, 1e-15);
    }
    EXPECT_NEAR(xmax, 0.3, 1e-15);
    const double vk = 4.0 / 3.0 * M_PI * r * r * r + M_PI * r * r * 0.4;
    EXPECT_LT(k.volume(), vk);
    EXPECT_GT(k.volume(), vk * (1.0 - 3.0 * bound_sphere / r));
  }
}

TEST(BulletShapes, ConvexHullTriangleMeshAndCompound) {
  // A hull of a cube's corners and an interior point: 12 triangles, the cube's volume.
  btConvexHullShape hull;
  for (int i = 0; i < 8; ++i) hull.addPoint(btVector3(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1), false);
  hull.addPoint(btVector3(0.1, 0.2, 0.3), true);
  const TriangleMesh h = triangulate_bullet_shape(hull);
  EXPECT_EQ(h.triangles.size(), 12u);
  EXPECT_NO_THROW(h.check_closed());
  EXPECT_NEAR(h.volume(), 8.0, 1e-13);
  // A tetrahedron, scaled by 3 along z.
  btConvexHullShape tet;
  for (const btVector3& p : {btVector3(0, 0, 0), btVector3(1, 0, 0), btVector3(0, 1, 0), btVector3(0, 0, 1)})
    tet.addPoint(p, false);
  tet.setLocalScaling(btVector3(1, 1, 3));
  const TriangleMesh t = triangulate_bullet_shape(tet);
  EXPECT_EQ(t.triangles.size(), 4u);
  EXPECT_NEAR(t.volume(), 0.5, 1e-15);

  // A triangle mesh shape (open: two triangles of a square), scaled by 2: its triangles, welded.
  btTriangleMesh tm;
  tm.addTriangle(btVector3(0, 0, 0), btVector3(1, 0, 0), btVector3(1, 1, 0));
  tm.addTriangle(btVector3(0, 0, 0), btVector3(1, 1, 0), btVector3(0, 1, 0));
  btBvhTriangleMeshShape bvh(&tm, true);
  bvh.setLocalScaling(btVector3(2, 2, 2));
  const TriangleMesh b = triangulate_bullet_shape(bvh);
  EXPECT_EQ(b.triangles.size(), 2u);
  EXPECT_EQ(b.vertices.size(), 4u);
  double xmax = 0.0;
  for (const Vec3& v : b.vertices) xmax = std::max(xmax, v.x());
  EXPECT_EQ(xmax, 2.0);

  // A compound of two unit cubes, one shifted and turned: 24 triangles, both volumes, each
  // child's vertices in its child transform.
  btBoxShape cube(btVector3(0.5, 0.5, 0.5));
  btCompoundShape compound;
  compound.addChildShape(btTransform::getIdentity(), &cube);
  compound.addChildShape(btTransform(btQuaternion(btVector3(0, 0, 1), 0.3), btVector3(3, 0, 0)), &cube);
  const TriangleMesh c = triangulate_bullet_shape(compound);
  EXPECT_EQ(c.triangles.size(), 24u);
  EXPECT_NEAR(c.volume(), 2.0, 1e-14);
  Vec3 centroid = Vec3::Zero();
  for (const Vec3& v : c.vertices) centroid += v;
  EXPECT_NEAR((centroid / c.vertices.size() - Vec3(1.5, 0, 0)).norm(), 0.0, 1e-14);
}

TEST(BulletShapes, OtherShapesAndBadInputAreRefused) {
  btConeShape cone(0.1, 0.2);
  try {
    triangulate_bullet_shape(cone);
    FAIL() << "a cone was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Cone"), std::string::npos) << e.what();
  }
  btSphereShape sphere(1.0);
  EXPECT_THROW(triangulate_bullet_shape(sphere, 4), std::invalid_argument);
  btConvexHullShape flat;
  for (const btVector3& p : {btVector3(0, 0, 0), btVector3(1, 0, 0), btVector3(0, 1, 0), btVector3(1, 1, 0)})
    flat.addPoint(p, false);
  EXPECT_THROW(triangulate_bullet_shape(flat), std::invalid_argument);

  World w;
  w.set_dt(1e-5);
  Dynamics d(btVector3(0, 0, 0));
  EXPECT_THROW(BulletCoupling(w, d.world, 1.5e-5), std::invalid_argument);  // not a multiple
  EXPECT_THROW(BulletCoupling(w, d.world, 0.0), std::invalid_argument);
  BulletCoupling coupling(w, d.world, 1e-3);
  EXPECT_EQ(coupling.substeps(), 100);
  btRigidBody* in = d.add(std::make_unique<btSphereShape>(0.1), 1.0, btVector3(0, 0, 0));
  btSphereShape loose_shape(0.1);
  btRigidBody loose(1.0, nullptr, &loose_shape);
  EXPECT_THROW(coupling.couple(&loose, kBody), std::invalid_argument);  // not in the world
  EXPECT_THROW(coupling.couple(nullptr, kBody), std::invalid_argument);
  EXPECT_EQ(coupling.couple(in, kBody), 0);
  EXPECT_THROW(coupling.couple(in, kBody), std::invalid_argument);  // twice
  EXPECT_THROW(coupling.wall(1), std::invalid_argument);
  w.set_dt(3e-5);
  EXPECT_THROW(coupling.step(), std::invalid_argument);  // no longer a multiple
}

// --- coupled dynamics ----------------------------------------------------------------------------

// No gravity: a block of 18 grains, spinning and off centre, hits a free Bullet cube (isotropic
// inertia) and bounces off. The grains' momentum change is minus the impulse the coupling recorded
// on the wall, the cube's is the impulse applied to it, and the two (with the last interval's
// cancel to round-off; likewise the angular impulses. The kinetic energy
// does not grow.
TEST(BulletCoupling, MomentumBalanceToRoundOff) {
  World w(Vec3::Zero());
  w.set_interaction(kGrain, kGrain, Interaction::from_restitution(0.8, 0.4));
  w.set_interaction(kGrain, kBody, Interaction::from_restitution(0.8, 0.4));
  const double r = 0.005;
  const TemplatePtr t = Template::sphere(r, kGrain);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 2; ++k)
        w.add_body(t, Vec3(-0.07 - 2.1 * r * k, 0.02 + 2.1 * r * (i - 1), 0.01 + 2.1 * r * (j - 1)), quat_identity(),
                   Vec3(1.0, 0.1 * j, 0.0), Vec3(0, 0, 20.0 * i));
  w.set_dt(2e-5);
  Dynamics d(btVector3(0, 0, 0));
  btRigidBody* cube = d.add(std::make_unique<btBoxShape>(btVector3(0.05, 0.05, 0.05)), 0.5, btVector3(0, 0, 0),
                            btQuaternion(btVector3(1, 1, 0).normalized(), 0.2));
  cube->setAngularVelocity(btVector3(0, 0, 1.0));
  BulletCoupling coupling(w, d.world, 1e-3);
  const int wall = coupling.wall(coupling.couple(cube, kBody));
  EXPECT_EQ(wall, 0);

  auto grains_momentum = [&] {
    Vec3 p = Vec3::Zero();
    for (int b = 0; b < w.n_bodies(); ++b) p += t->mass() * w.body_velocity()[b];
    return p;
  };
  auto grains_angular_momentum = [&] {  // about the origin
    Vec3 l = Vec3::Zero();
    for (int b = 0; b < w.n_bodies(); ++b)
      l += w.body_angular_momentum()[b] + t->mass() * w.body_position()[b].cross(w.body_velocity()[b]);
    return l;
  };
  auto grains_energy = [&] { return w.kinetic_energy(); };
  const double m_cube = 1.0 / cube->getInvMass();
  auto cube_momentum = [&] { return Vec3(m_cube * to_vec3(cube->getLinearVelocity())); };
  const Vec3 p0 = grains_momentum(), l0 = grains_angular_momentum(), q0 = cube_momentum();
  const Vec3 s0 = Vec3(to_vec3(cube->getAngularVelocity()));
  const double e0 = grains_energy() + total_energy_of(*cube, btVector3(0, 0, 0));
  coupling.step(80);
  const Vec3 dp = grains_momentum() - p0, dq = cube_momentum() - q0;
  const Vec3 impulse = coupling.dem_impulse(0);
  note("impulse_on_cube_N_s", impulse.norm());
  EXPECT_GT(impulse.norm(), 0.5 * p0.norm());  // the grains did hit it and bounce
  EXPECT_GT(impulse.x(), 0.0);
  const double scale = impulse.norm();
  // Each side against the coupling's record, and the two sides together.
  EXPECT_LT((dp + impulse).norm(), 1e-13 * scale);
  EXPECT_LT((dq - coupling.applied_impulse(0)).norm(), 1e-13 * scale);
  const double balance = (dp + dq).norm() / scale;
  note("linear_momentum_balance_relative", balance);
  EXPECT_LT(balance, 1e-13);
  // Angular: the grains' change about the origin is minus the recorded angular impulse; the torque
  // impulse applied (about the COM) is the recorded one; the cube's spin
  // (isotropic inertia, no gyroscopic term) changes by what was applied.
  const Vec3 dl = grains_angular_momentum() - l0;
  const double ang_scale = coupling.dem_angular_impulse_origin(0).norm();
  const double ang_balance = (dl + coupling.dem_angular_impulse_origin(0)).norm() / ang_scale;
  note("grain_angular_momentum_balance_relative", ang_balance);
  EXPECT_LT(ang_balance, 1e-12);
  const Vec3 torque_impulse = coupling.dem_angular_impulse_com(0);
  EXPECT_GT(torque_impulse.norm(), 1e-3 * ang_scale);
  EXPECT_LT((coupling.applied_angular_impulse(0) - torque_impulse).norm(), 1e-13 * torque_impulse.norm());
  const double inertia = m_cube * 0.01 / 6.0;
  const Vec3 dspin = inertia * (Vec3(to_vec3(cube->getAngularVelocity())) - s0);
  const double spin_balance = (dspin - coupling.applied_angular_impulse(0)).norm() / torque_impulse.norm();
  note("cube_spin_balance_relative", spin_balance);
  EXPECT_LT(spin_balance, 1e-10);
  // Energy: the collision (restitution 0.8) loses some, the coupling adds none.
  const double e1 = grains_energy() + total_energy_of(*cube, btVector3(0, 0, 0));
  note("kinetic_energy_after_over_before", e1 / e0);
  EXPECT_LT(e1, e0);
  EXPECT_GT(e1, 0.3 * e0);
}

// A layer of 3 x 3 grains on a floor and a Bullet box on them (gravity on both sides). At rest each
// grain carries M g / 9 from the box and its own weight on the floor: Hertz overlaps
// F = 4/3 E* sqrt(r) d^1.5 (rigid box and floor) at the top and bottom, so the box's centre comes
// to rest at 2 r - d_top - d_bottom + its half height, and the averaged contact force is M g.
// Also: dropped from 2 mm above, the box's energy (kinetic + potential) never exceeds its initial
// value, and at rest it does not grow.
struct LayerScene {
  static constexpr double r = 0.005, half_height = 0.01, box_mass = 0.5, g = 9.81;
  World w{Vec3(0, 0, -g)};
  Dynamics d{btVector3(0, 0, -g)};
  TemplatePtr t = Template::sphere(r, kGrain);
  btRigidBody* box = nullptr;
  std::unique_ptr<BulletCoupling> coupling;
  LayerScene(double drop, double bullet_dt, double dem_dt) {
    w.set_interaction(kGrain, kGrain, Interaction::from_restitution(0.5, 0.5));
    w.set_interaction(kGrain, kBody, Interaction::from_restitution(0.5, 0.5));
    w.add_plane(Vec3::Zero(), Vec3::UnitZ(), kBody);
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j) w.add_body(t, Vec3(0.012 * i, 0.012 * j, r));
    w.set_dt(dem_dt);
    w.run(0.05);  // the grains settle on the floor
    box = d.add(std::make_unique<btBoxShape>(btVector3(0.03, 0.03, half_height)), box_mass,
                btVector3(0, 0, 2 * r + half_height + drop));
    coupling = std::make_unique<BulletCoupling>(w, d.world, bullet_dt);
    coupling->couple(box, kBody);
  }
  double z() const { return box->getCenterOfMassPosition().z(); }
  double energy() const { return total_energy_of(*box, btVector3(0, 0, -g)); }
};

TEST(BulletCoupling, BoxRestsOnGrainsAtTheDepthThatCarriesItsWeight) {
  LayerScene s(0.0, 1e-3, 2e-5);
  s.coupling->step(600);
  const double g = LayerScene::g, r = LayerScene::r, M = LayerScene::box_mass;
  const double es = 1e7 / (1.0 - 0.3 * 0.3);  // E* of a grain and a rigid wall
  auto overlap = [&](double f) { return std::pow(f / (4.0 / 3.0 * es * std::sqrt(r)), 2.0 / 3.0); };
  const double top = M * g / 9.0, bottom = top + s.t->mass() * g;
  const double predicted = 2 * r - overlap(top) - overlap(bottom) + LayerScene::half_height;
  const double depth = 2 * r + LayerScene::half_height - s.z();  // how far the box sank into the layer
  const double predicted_depth = overlap(top) + overlap(bottom);
  note("rest_depth_m", depth);
  note("predicted_depth_m", predicted_depth);
  note("rest_depth_relative_error", (depth - predicted_depth) / predicted_depth);
  EXPECT_NEAR(s.z(), predicted, 1e-3 * predicted_depth);
  EXPECT_LT(s.box->getLinearVelocity().length(), 1e-5);
  const Vec3 f = s.coupling->force(0);
  note("rest_force_over_weight", f.z() / (M * g));
  EXPECT_NEAR(f.z(), M * g, 1e-4 * M * g);
  EXPECT_LT(f.head<2>().norm(), 1e-6 * M * g);
}

TEST(BulletCoupling, CoupledBodyEnergyDoesNotGrow) {
  LayerScene s(0.002, 1e-3, 2e-5);
  const double e0 = s.energy(), scale = LayerScene::box_mass * LayerScene::g * 0.002;
  double worst = -1e300, e_settled = 0.0, worst_late = -1e300;
  for (int k = 1; k <= 1000; ++k) {
    s.coupling->step();
    const double e = s.energy();
    worst = std::max(worst, e - e0);
    if (k == 400) e_settled = e;
    if (k > 400) worst_late = std::max(worst_late, e - e_settled);
  }
  note("max_energy_gain_over_drop_energy", worst / scale);
  note("energy_lost_over_drop_energy", (e0 - s.energy()) / scale);
  note("max_energy_gain_at_rest_over_drop_energy", worst_late / scale);
  EXPECT_LE(worst, 1e-9 * scale);
  EXPECT_GT(e0 - s.energy(), 0.5 * scale);  // the drop's energy went into the grains
  EXPECT_LE(worst_late, 1e-6 * scale);
}

// The stability bound of the Bullet step (docs/method.md): for a body of mass M on a bed of
// stiffness K the scheme is dissipative while H sqrt(K / M) < 0.81 (the linear recurrence's
// roots), and grows beyond. The layer's K under the box is the Hertz stiffness 3/2 F / d of the
// two contacts of each grain in series, times 9: at H = 2e-3 (omega H = 0.67) the dropped box
// settles, at H = 4e-3 (1.35) its energy grows.
TEST(BulletCoupling, BulletStepStabilityBound) {
  const double g = LayerScene::g, r = LayerScene::r, M = LayerScene::box_mass;
  const double es = 1e7 / (1.0 - 0.3 * 0.3);
  auto overlap = [&](double f) { return std::pow(f / (4.0 / 3.0 * es * std::sqrt(r)), 2.0 / 3.0); };
  const double top = M * g / 9.0, bottom = top + Template::sphere(r, kGrain)->mass() * g;
  const double k_top = 1.5 * top / overlap(top), k_bottom = 1.5 * bottom / overlap(bottom);
  const double omega = std::sqrt(9.0 / (1.0 / k_top + 1.0 / k_bottom) / M);
  note("bed_omega_rad_s", omega);
  for (const double H : {2e-3, 4e-3}) {
    LayerScene s(0.002, H, 2e-5);
    const double e0 = s.energy(), scale = M * g * 0.002;
    double worst = -1e300;
    for (int k = 0; k < static_cast<int>(std::lround(0.6 / H)); ++k) {
      s.coupling->step();
      worst = std::max(worst, s.energy() - e0);
    }
    note("omega_H_" + std::to_string(H), omega * H);
    note("max_energy_gain_over_drop_energy_H_" + std::to_string(H), worst / scale);
    if (omega * H < 0.81) {
      EXPECT_LE(worst, 0.0);
      EXPECT_LT(s.box->getLinearVelocity().length(), 1e-6);
    } else {
      EXPECT_GT(worst, 10.0 * scale);  // unstable: the box is thrown off the layer
    }
  }
}

// The wall follows the predicted pose: in free fall (no contact yet) Bullet's step carries the
// box H^2 g below where its velocity alone would, so the wall trails by that (docs/method.md
// "Ordering and lag"), re-targeted every step (it does not accumulate); at rest it is at
// Bullet's pose. Two runs are the same bit for bit (the World's state hash, Bullet's pose).
TEST(BulletCoupling, WallFollowsThePredictedPoseDeterministically) {
  const double H = 1e-3, g = LayerScene::g;
  std::vector<std::uint64_t> hashes;
  std::vector<double> heights;
  for (int run = 0; run < 2; ++run) {
    LayerScene s(0.002, H, 2e-5);
    const int mesh = 0;
    for (int k = 1; k <= 10; ++k) {  // 10 ms of free fall: 0.49 mm < 2 mm
      s.coupling->step();
      const double trail = s.w.meshes()[mesh].position.z() - s.z();
      EXPECT_NEAR(trail, H * H * g, 1e-12) << "step " << k;
    }
    EXPECT_EQ(s.w.count_contacts().sphere_wall, 9);  // the grains on the floor only
    s.coupling->step(590);
    const Vec3 offset = s.w.meshes()[mesh].position - to_vec3(s.box->getCenterOfMassPosition());
    note("rest_wall_offset_m", offset.norm());
    EXPECT_LT(offset.norm(), 1e-12);
    hashes.push_back(s.w.state_hash());
    heights.push_back(s.z());
  }
  EXPECT_EQ(hashes[0], hashes[1]);
  EXPECT_EQ(heights[0], heights[1]);
}

// A Bullet box moving at constant speed (mass 1e12 kg, no gravity in Bullet) drags a sphere
// resting on it as a mesh floor given the same motion once by set_wall_motion does
// (WallMotion.ConveyorDragsASphereToTheRollingSpeed): both reach the rolling speed
// V / (1 + m a^2 / I). The coupling sets the motion anew every Bullet step, which re-evaluates
// the forces at each interval's start (docs/method.md "Details"); the trajectories differ by that.
TEST(BulletCoupling, MovingBodyDragsASphereAsAPrescribedWall) {
  const double r = 0.01, speed = 1.0, H = 1e-3, dt = 1e-5;
  std::vector<Vec3> finals;
  for (const bool coupled : {false, true}) {
    World w;
    w.set_interaction(kGrain, kBody, Interaction::from_restitution(0.5, 0.3));
    w.set_dt(dt);
    const TemplatePtr t = Template::sphere(r, kGrain);
    Dynamics d(btVector3(0, 0, 0));
    btRigidBody* box = d.add(std::make_unique<btBoxShape>(btVector3(10, 10, 0.05)), 1e12, btVector3(0, 0, -0.05));
    std::unique_ptr<BulletCoupling> c;
    int wall = -1;
    if (coupled) {
      c = std::make_unique<BulletCoupling>(w, d.world, H);
      wall = c->wall(c->couple(box, kBody));
    } else {
      wall = w.add_mesh(triangulate_bullet_shape(*box->getCollisionShape()), kBody, 1.0, Vec3(0, 0, -0.05));
    }
    w.add_body(t, Vec3(0, 0, r - 1.7e-5));
    if (coupled) {
      c->step(50);
      box->setLinearVelocity(btVector3(speed, 0, 0));
      c->step(400);
    } else {
      w.run(0.05);
      w.set_wall_motion(wall, Vec3(speed, 0, 0), Vec3::Zero(), Vec3(0, 0, -0.05));
      w.run(0.4);
    }
    const auto cs = w.contacts();
    ASSERT_EQ(cs.size(), 1u);
    const double a = r - 0.5 * cs[0].overlap;
    const double expected = speed / (1.0 + t->mass() * a * a / t->principal_inertia()[0]);
    note(std::string("rolling_speed_relative_error_") + (coupled ? "coupled" : "prescribed"),
         (w.body_velocity()[0].x() - expected) / expected);
    EXPECT_NEAR(w.body_velocity()[0].x(), expected, 1e-9 * expected);
    finals.push_back(w.body_position()[0]);
  }
  note("coupled_minus_prescribed_position_m", (finals[1] - finals[0]).norm());
  EXPECT_LT((finals[1] - finals[0]).norm(), 1e-7);
  EXPECT_GT(finals[0].x(), 0.1);
}
