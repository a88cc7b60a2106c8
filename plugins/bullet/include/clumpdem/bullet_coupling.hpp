// Two-way coupling of Bullet rigid bodies with a clumpdem World (docs/method.md "Coupling with
// Bullet rigid bodies"). Each coupled body's collision shape is triangulated in its centre-of-mass
// frame and added to the World as a mesh wall. One coupled step (BulletCoupling::step), from
// Bullet's state at t_k (pose x_k, q_k, velocities v_k, w_k):
//   1. each wall moves rigidly over [t_k, t_k + H] at constant velocity and angular velocity from
//      its pose to the body's predicted one, x_k + H v_k and exp(H w_k) q_k (Bullet's step without
//      that step's accelerations), while the World runs H / dt steps, the wall's load summed with
//      the trapezoid weights of velocity Verlet;
//   2. the time-averaged force and torque (about the COM) go to each btRigidBody
//      (applyCentralForce, applyTorque) and Bullet steps once by H (its joints, motors, gravity
//      and other bodies with it).
// The load is applied in the same step it was computed over (no lag), so the scheme is
// dissipative for a body on a bed of stiffness K while H sqrt(K / M) < 0.8; the wall trails
// Bullet's pose by H^2 times the body's acceleration over a step (nothing at rest). The impulse
// the grains receive is minus the impulse applied to the body, to round-off.
//
// This header names Bullet's btDiscreteDynamicsWorld, btRigidBody and btCollisionShape (forward
// declared): code that creates them must be compiled with BT_USE_DOUBLE_PRECISION (the
// double-precision Bullet this plugin links); the target clumpdem::bullet_coupling carries
// that definition, Bullet's include directory and BulletDynamics/BulletCollision/LinearMath.
#pragma once

#include <vector>

#include "clumpdem/material.hpp"
#include "clumpdem/mesh.hpp"
#include "clumpdem/types.hpp"

class btDiscreteDynamicsWorld;
class btRigidBody;
class btCollisionShape;

namespace clumpdem {

class World;

// A Bullet collision shape as triangles in the shape's own frame (for a btRigidBody's shape:
// the body's centre-of-mass frame), with Bullet's local scaling applied, outward normals
// ((b - a) x (c - a)) for the closed shapes:
//   btBoxShape: 12 triangles, exact (the half extents with the margin, i.e. as constructed);
//   btSphereShape, btCapsuleShape (X/Y/Z), btCylinderShape (X/Y/Z): N = `resolution` segments
//     around the axis, N / 2 bands from pole to pole on a sphere (N / 4 on each capsule cap),
//     fans at the poles and on the cylinder's caps; vertices on the exact surface (inscribed
//     polyhedra): the facets lie at most r sin^2(pi / N) inside a sphere (capsule caps) and
//     r (1 - cos(pi / N)) inside a cylinder's side (docs/method.md, measured values);
//   btConvexHullShape: the convex hull of its scaled points (btConvexHullComputer), exact, without
//     Bullet's collision margin;
//   btBvhTriangleMeshShape / btTriangleMeshShape: its triangles, exact (open meshes allowed);
//   btCompoundShape: its children, recursively, in the child transforms.
// Any other shape type, or resolution < 8, is a std::invalid_argument naming it.
TriangleMesh triangulate_bullet_shape(const btCollisionShape& shape, int resolution = 24);

class BulletCoupling {
 public:
  // Couples `world` with `dynamics` at Bullet step bullet_dt (s): every step() runs Bullet once by
  // bullet_dt (stepSimulation(bullet_dt, 0): one step, no interpolation) and the World
  // bullet_dt / world.dt() steps, which must be a whole number (within 1e-9 relative) >= 1.
  // Both are referenced, not owned; they must outlive the coupling and be at the same time.
  BulletCoupling(World& world, btDiscreteDynamicsWorld& dynamics, double bullet_dt);
  ~BulletCoupling();
  BulletCoupling(const BulletCoupling&) = delete;
  BulletCoupling& operator=(const BulletCoupling&) = delete;

  // Couples a body of `dynamics`: its shape triangulated (triangulate_bullet_shape) and added to
  // the World as a mesh wall of `material` at the body's centre-of-mass pose (Bullet's
  // BVH midphase, contacts two-sided). Returns the index of the coupled body (0, 1, ...);
  // wall(index) is its wall id. A body not in `dynamics`, or coupled twice, is refused.
  int couple(btRigidBody* body, const Material& material, int resolution = 24);

  // One coupled step (see the top of this file): the World and Bullet both advance by bullet_dt.
  // Advance a coupled pair with this alone (a World::step or stepSimulation between coupled steps
  // moves one side without the other). Throws
  // std::invalid_argument when world.dt() no longer divides bullet_dt.
  void step();
  void step(long n) {
    for (long i = 0; i < n; ++i) step();
  }

  double bullet_dt() const { return bullet_dt_; }
  // World steps per Bullet step (bullet_dt / world.dt()).
  long substeps() const;
  int n_coupled() const { return static_cast<int>(bodies_.size()); }
  int wall(int index) const { return body(index).wall; }
  btRigidBody* rigid_body(int index) const { return body(index).body; }
  // The time-averaged load of the last interval on the body, applied in the last Bullet step:
  // force, N, and torque about the wall's moving centre of mass, N m.
  Vec3 force(int index) const { return body(index).force; }
  Vec3 torque(int index) const { return body(index).torque; }
  // Totals since couple(): the impulse the grains put on the wall (trapezoid sums of the World's
  // evaluations, times dt), N s; its angular impulse about the moving centre of mass, and about
  // the world origin, N m s; and what was applied to the btRigidBody (force x bullet_dt and
  // torque x bullet_dt summed over the Bullet steps).
  Vec3 dem_impulse(int index) const { return body(index).dem_impulse; }
  Vec3 dem_angular_impulse_com(int index) const { return body(index).dem_angular_com; }
  Vec3 dem_angular_impulse_origin(int index) const { return body(index).dem_angular_origin; }
  Vec3 applied_impulse(int index) const { return body(index).applied_impulse; }
  Vec3 applied_angular_impulse(int index) const { return body(index).applied_angular; }
  long steps() const { return steps_; }

 private:
  struct Coupled {
    btRigidBody* body = nullptr;
    int wall = -1, mesh = -1;  // wall id; index into World::meshes()
    Vec3 force = Vec3::Zero(), torque = Vec3::Zero();
    Vec3 dem_impulse = Vec3::Zero(), dem_angular_com = Vec3::Zero(), dem_angular_origin = Vec3::Zero();
    Vec3 applied_impulse = Vec3::Zero(), applied_angular = Vec3::Zero();
  };
  const Coupled& body(int index) const;
  World& world_;
  btDiscreteDynamicsWorld& dynamics_;
  double bullet_dt_;
  long steps_ = 0;
  std::vector<Coupled> bodies_;
};

}  // namespace clumpdem
