// Two-way coupling of Bullet rigid bodies with a clumpdem World (bullet_coupling.hpp;
// docs/method.md "Coupling with Bullet rigid bodies"): the shapes' triangulation and the
// coupled step.
#include "clumpdem/bullet_coupling.hpp"

#include <btBulletDynamicsCommon.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <LinearMath/btConvexHullComputer.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>

#include "clumpdem/bullet_mesh_midphase.hpp"
#include "clumpdem/world.hpp"

namespace clumpdem {

namespace {

Vec3 to_vec(const btVector3& v) { return Vec3(v.x(), v.y(), v.z()); }
Quat to_quat(const btQuaternion& q) { return Quat(q.w(), q.x(), q.y(), q.z()); }

[[noreturn]] void refuse(const std::string& what) { throw std::invalid_argument(what); }

// Triangles with vertices welded where exactly equal (so that neighbouring triangles share their
// edges, as the mesh wall's edge and vertex contacts need).
class MeshBuilder {
 public:
  int vertex(const Vec3& p) {
    const auto key = std::make_tuple(p.x(), p.y(), p.z());
    const auto it = index_.find(key);
    if (it != index_.end()) return it->second;
    const int i = static_cast<int>(mesh_.vertices.size());
    mesh_.vertices.push_back(p);
    index_.emplace(key, i);
    return i;
  }
  // Degenerate triangles (two equal vertices, or zero area) are left out.
  void triangle(const Vec3& a, const Vec3& b, const Vec3& c) {
    if (!((b - a).cross(c - a).norm() > 0.0)) return;
    const int ia = vertex(a), ib = vertex(b), ic = vertex(c);
    if (ia == ib || ib == ic || ia == ic) return;
    mesh_.triangles.push_back({ia, ib, ic});
  }
  // Appends another mesh's triangles (its vertices mapped by `transform`).
  void append(const TriangleMesh& m, const btTransform& transform) {
    for (const auto& t : m.triangles) {
      Vec3 p[3];
      for (int k = 0; k < 3; ++k) {
        const Vec3& v = m.vertices[t[k]];
        p[k] = to_vec(transform * btVector3(v.x(), v.y(), v.z()));
      }
      triangle(p[0], p[1], p[2]);
    }
  }
  TriangleMesh take() { return std::move(mesh_); }

 private:
  TriangleMesh mesh_;
  std::map<std::tuple<double, double, double>, int> index_;
};

// A surface of revolution about axis `up` (0, 1, 2): a pole at the top, rings (height z along the
// axis, radius rho > 0) from top to bottom, a pole at the bottom, `segments` vertices per ring.
// Outward normals for a profile running from +axis to -axis.
TriangleMesh revolve(int up, double top, const std::vector<std::pair<double, double>>& rings, double bottom,
                     int segments) {
  const int a = up, e1 = (up + 1) % 3, e2 = (up + 2) % 3;  // e1 x e2 = a (right-handed)
  auto point = [&](double z, double rho, int i) {
    const double phi = 2.0 * M_PI * static_cast<double>(i % segments) / static_cast<double>(segments);
    Vec3 p = Vec3::Zero();
    p[a] = z;
    p[e1] = rho * std::cos(phi);
    p[e2] = rho * std::sin(phi);
    return p;
  };
  MeshBuilder b;
  const Vec3 top_pole = point(top, 0.0, 0), bottom_pole = point(bottom, 0.0, 0);
  for (int i = 0; i < segments; ++i) {
    const auto& r0 = rings.front();
    b.triangle(top_pole, point(r0.first, r0.second, i), point(r0.first, r0.second, i + 1));
    for (std::size_t j = 0; j + 1 < rings.size(); ++j) {
      const auto &u = rings[j], &l = rings[j + 1];
      const Vec3 ui = point(u.first, u.second, i), ui1 = point(u.first, u.second, i + 1);
      const Vec3 li = point(l.first, l.second, i), li1 = point(l.first, l.second, i + 1);
      b.triangle(ui, li, li1);
      b.triangle(ui, li1, ui1);
    }
    const auto& rn = rings.back();
    b.triangle(bottom_pole, point(rn.first, rn.second, i + 1), point(rn.first, rn.second, i));
  }
  return b.take();
}

// The rings of a cap of a sphere of radius r centred at height z0, at polar angles pi/2 k / bands
// from the cap's pole: sign +1, the upper cap from its pole down to the equator (k = 1 .. bands);
// sign -1, the lower cap from the equator (k = bands, left out unless `equator`) down to its pole.
void cap_rings(double r, double z0, int bands, int sign, bool equator, std::vector<std::pair<double, double>>& rings) {
  for (int j = 1; j <= bands; ++j) {
    const int k = sign > 0 ? j : bands + 1 - j;
    if (sign < 0 && k == bands && !equator) continue;
    const double theta = 0.5 * M_PI * static_cast<double>(k) / static_cast<double>(bands);
    rings.emplace_back(z0 + sign * r * std::cos(theta), r * std::sin(theta));
  }
}

TriangleMesh convex_hull(const std::vector<btVector3>& points, const std::string& what) {
  if (points.size() < 4) refuse(what + " has " + std::to_string(points.size()) + " points: a hull needs 4 or more");
  std::vector<btScalar> coords;
  for (const btVector3& p : points) coords.insert(coords.end(), {p.x(), p.y(), p.z()});
  btConvexHullComputer hull;
  hull.compute(coords.data(), static_cast<int>(3 * sizeof(btScalar)), static_cast<int>(points.size()), 0.0, 0.0);
  if (hull.faces.size() < 4) refuse(what + " is flat (its convex hull has no volume)");
  Vec3 centroid = Vec3::Zero();
  for (int i = 0; i < hull.vertices.size(); ++i) centroid += to_vec(hull.vertices[i]);
  centroid /= static_cast<double>(hull.vertices.size());
  MeshBuilder b;
  for (int f = 0; f < hull.faces.size(); ++f) {
    std::vector<Vec3> poly;
    const btConvexHullComputer::Edge* first = &hull.edges[hull.faces[f]];
    const btConvexHullComputer::Edge* e = first;
    do {
      poly.push_back(to_vec(hull.vertices[e->getTargetVertex()]));
      e = e->getNextEdgeOfFace();
    } while (e != first && poly.size() <= static_cast<std::size_t>(hull.vertices.size()));
    // The face's polygon fanned from its first vertex, each triangle facing away from the centroid.
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
      const Vec3 &p0 = poly[0], &p1 = poly[k], &p2 = poly[k + 1];
      if ((p1 - p0).cross(p2 - p0).dot((p0 + p1 + p2) / 3.0 - centroid) >= 0.0)
        b.triangle(p0, p1, p2);
      else
        b.triangle(p0, p2, p1);
    }
  }
  return b.take();
}

// The unit quaternion of a rotation by the vector phi, and the rotation vector from p to q
// (q = rotation_quat(phi) p, angle in [0, pi]).
Quat rotation_quat(const Vec3& phi) {
  const double angle = phi.norm();
  if (!(angle > 0.0)) return quat_identity();
  const double s = std::sin(0.5 * angle) / angle;
  return Quat(std::cos(0.5 * angle), s * phi.x(), s * phi.y(), s * phi.z());
}
Vec3 rotation_between(const Quat& p, const Quat& q) {
  Quat r = quat_mul(q, quat_conj(p));
  if (r[0] < 0.0) r = -r;
  const Vec3 v(r[1], r[2], r[3]);
  const double s = v.norm();
  if (!(s > 0.0)) return Vec3::Zero();
  return (2.0 * std::atan2(s, r[0]) / s) * v;
}

struct TriangleCollector : btInternalTriangleIndexCallback {
  MeshBuilder* builder = nullptr;
  void internalProcessTriangleIndex(btVector3* t, int, int) override {
    builder->triangle(to_vec(t[0]), to_vec(t[1]), to_vec(t[2]));
  }
};

}  // namespace

TriangleMesh triangulate_bullet_shape(const btCollisionShape& shape, int resolution) {
  if (resolution < 8)
    refuse("triangulate_bullet_shape: resolution must be >= 8 (got " + std::to_string(resolution) + ")");
  const int n = resolution;
  switch (shape.getShapeType()) {
    case BOX_SHAPE_PROXYTYPE: {
      const btVector3 h = static_cast<const btBoxShape&>(shape).getHalfExtentsWithMargin();
      std::vector<btVector3> corners;
      for (int i = 0; i < 8; ++i)
        corners.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
      return convex_hull(corners, "btBoxShape");
    }
    case SPHERE_SHAPE_PROXYTYPE: {
      const double r = static_cast<const btSphereShape&>(shape).getRadius();
      std::vector<std::pair<double, double>> rings;
      const int bands = std::max(2, n / 4);  // per hemisphere: n / 2 from pole to pole
      cap_rings(r, 0.0, bands, +1, false, rings);
      cap_rings(r, 0.0, bands, -1, false, rings);
      return revolve(2, r, rings, -r, n);
    }
    case CAPSULE_SHAPE_PROXYTYPE: {
      const auto& c = static_cast<const btCapsuleShape&>(shape);
      const double r = c.getRadius(), hh = c.getHalfHeight();
      std::vector<std::pair<double, double>> rings;
      const int bands = std::max(2, n / 4);
      cap_rings(r, hh, bands, +1, false, rings);
      cap_rings(r, -hh, bands, -1, hh > 0.0, rings);
      return revolve(c.getUpAxis(), hh + r, rings, -hh - r, n);
    }
    case CYLINDER_SHAPE_PROXYTYPE: {
      const auto& c = static_cast<const btCylinderShape&>(shape);
      const int up = c.getUpAxis();
      const double r = c.getRadius(), hh = c.getHalfExtentsWithMargin()[up];
      return revolve(up, hh, {{hh, r}, {-hh, r}}, -hh, n);
    }
    case CONVEX_HULL_SHAPE_PROXYTYPE: {
      const auto& h = static_cast<const btConvexHullShape&>(shape);
      std::vector<btVector3> points;
      for (int i = 0; i < h.getNumPoints(); ++i) points.push_back(h.getScaledPoint(i));
      return convex_hull(points, "btConvexHullShape");
    }
    case TRIANGLE_MESH_SHAPE_PROXYTYPE: {
      // btBvhTriangleMeshShape and btTriangleMeshShape: every triangle of the mesh interface
      // (which holds the shape's local scaling).
      const auto& m = static_cast<const btTriangleMeshShape&>(shape);
      MeshBuilder b;
      TriangleCollector collect;
      collect.builder = &b;
      const btScalar big = 1e300;
      m.getMeshInterface()->InternalProcessAllTriangles(&collect, btVector3(-big, -big, -big),
                                                        btVector3(big, big, big));
      TriangleMesh mesh = b.take();
      if (mesh.triangles.empty()) refuse("btTriangleMeshShape has no (non-degenerate) triangles");
      return mesh;
    }
    case COMPOUND_SHAPE_PROXYTYPE: {
      const auto& c = static_cast<const btCompoundShape&>(shape);
      if (c.getNumChildShapes() == 0) refuse("btCompoundShape has no children");
      MeshBuilder b;
      for (int i = 0; i < c.getNumChildShapes(); ++i)
        b.append(triangulate_bullet_shape(*c.getChildShape(i), resolution), c.getChildTransform(i));
      return b.take();
    }
    default:
      refuse(std::string("triangulate_bullet_shape: shape '") + shape.getName() +
             "' is not supported (box, sphere, capsule, cylinder, convex hull, triangle mesh and compound shapes are)");
  }
}

// --- BulletCoupling ------------------------------------------------------------------------------

BulletCoupling::BulletCoupling(World& world, btDiscreteDynamicsWorld& dynamics, double bullet_dt)
    : world_(world), dynamics_(dynamics), bullet_dt_(bullet_dt) {
  if (!(bullet_dt > 0.0) || !std::isfinite(bullet_dt)) {
    std::ostringstream os;
    os << "BulletCoupling: bullet_dt must be > 0 and finite (got " << bullet_dt << " s)";
    refuse(os.str());
  }
  substeps();  // bullet_dt a whole multiple of the World's step
}

BulletCoupling::~BulletCoupling() = default;

long BulletCoupling::substeps() const {
  const double h = world_.dt();
  const double ratio = bullet_dt_ / h;
  const double n = std::round(ratio);
  if (!(n >= 1.0) || !(n < 1e12) || std::abs(n * h - bullet_dt_) > 1e-9 * bullet_dt_) {
    std::ostringstream os;
    os.precision(12);
    os << "BulletCoupling: bullet_dt " << bullet_dt_ << " s must be a whole multiple (>= 1) of the World's step " << h
       << " s (ratio " << ratio << "); set the World's dt or bullet_dt to fit";
    refuse(os.str());
  }
  return static_cast<long>(n);
}

const BulletCoupling::Coupled& BulletCoupling::body(int index) const {
  if (index < 0 || index >= n_coupled())
    refuse("BulletCoupling: no coupled body " + std::to_string(index) + " (there are " + std::to_string(n_coupled()) +
           ")");
  return bodies_[static_cast<std::size_t>(index)];
}

int BulletCoupling::couple(btRigidBody* rb, const Material& material, int resolution) {
  if (rb == nullptr) refuse("BulletCoupling::couple: the body is null");
  if (dynamics_.getCollisionObjectArray().findLinearSearch(rb) == dynamics_.getNumCollisionObjects())
    refuse("BulletCoupling::couple: the body is not in the btDiscreteDynamicsWorld (addRigidBody it first)");
  for (const Coupled& c : bodies_)
    if (c.body == rb)
      refuse("BulletCoupling::couple: the body is coupled already (wall " + std::to_string(c.wall) + ")");
  if (rb->getCollisionShape() == nullptr) refuse("BulletCoupling::couple: the body has no collision shape");
  const TriangleMesh mesh = triangulate_bullet_shape(*rb->getCollisionShape(), resolution);
  const btTransform& pose = rb->getCenterOfMassTransform();
  Coupled c;
  c.body = rb;
  c.mesh = static_cast<int>(world_.meshes().size());
  c.wall = world_.add_mesh(mesh, material, 1.0, to_vec(pose.getOrigin()), to_quat(pose.getRotation()), false,
                           std::make_shared<BulletMeshMidphase>());
  if (world_.mesh_wall_ids().at(static_cast<std::size_t>(c.mesh)) != c.wall)
    throw std::logic_error("BulletCoupling::couple: the new mesh wall is not the World's last mesh");
  // Bullet does not see the grains, so nothing would wake a sleeping body they push.
  rb->setActivationState(DISABLE_DEACTIVATION);
  bodies_.push_back(c);
  return n_coupled() - 1;
}

void BulletCoupling::step() {
  const long n = substeps();
  const double h = world_.dt(), H = bullet_dt_;
  // 1. Each wall from its pose now to where the body's velocities carry it in one Bullet step
  // (x + H v, exp(H w) q: Bullet's step without the accelerations of the step), at constant
  // velocity and angular velocity about the wall's centre of mass.
  for (Coupled& c : bodies_) {
    const MeshWall& m = world_.meshes()[static_cast<std::size_t>(c.mesh)];
    const Vec3 position = m.position;  // copies: set_wall_motion may place the walls
    const Quat orientation = m.orientation;
    const btTransform& pose = c.body->getCenterOfMassTransform();
    const Vec3 target = to_vec(pose.getOrigin()) + H * to_vec(c.body->getLinearVelocity());
    const Vec3 spin = H * to_vec(c.body->getAngularVelocity());
    const Quat turned = quat_mul(rotation_quat(spin), to_quat(pose.getRotation()));
    const Vec3 phi = rotation_between(orientation, turned);
    world_.set_wall_motion(c.wall, (target - position) / H, phi / H, position);
  }
  // 2. The World's steps over the interval, each wall's load summed with velocity Verlet's weights
  // (h/2 at both ends of the interval, h between: the half kicks the grains received). step(0)
  // evaluates the forces at the interval's start with the new motions (the first half kick's).
  std::vector<Vec3> sum_f(bodies_.size(), Vec3::Zero()), sum_tc(bodies_.size(), Vec3::Zero()),
      sum_to(bodies_.size(), Vec3::Zero());
  auto accumulate = [&](double weight) {
    for (std::size_t i = 0; i < bodies_.size(); ++i) {
      const Coupled& c = bodies_[i];
      const Vec3 f = world_.wall_force(c.wall), to = world_.wall_torque(c.wall, Vec3::Zero());
      const Vec3& com = world_.meshes()[static_cast<std::size_t>(c.mesh)].position;
      sum_f[i] += weight * f;
      sum_to[i] += weight * to;
      sum_tc[i] += weight * (to - com.cross(f));  // about the wall's centre of mass at that evaluation
    }
  };
  world_.step(0);
  accumulate(0.5);
  for (long k = 1; k <= n; ++k) {
    world_.step(1);
    accumulate(k == n ? 0.5 : 1.0);
  }
  // 3. The averages to the bodies; Bullet steps once.
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    Coupled& c = bodies_[i];
    c.dem_impulse += h * sum_f[i];
    c.dem_angular_com += h * sum_tc[i];
    c.dem_angular_origin += h * sum_to[i];
    c.force = (h / H) * sum_f[i];
    c.torque = (h / H) * sum_tc[i];
    c.body->applyCentralForce(btVector3(c.force.x(), c.force.y(), c.force.z()));
    c.body->applyTorque(btVector3(c.torque.x(), c.torque.y(), c.torque.z()));
    c.applied_impulse += H * c.force;
    c.applied_angular += H * c.torque;
  }
  dynamics_.stepSimulation(H, 0);
  ++steps_;
}

}  // namespace clumpdem
