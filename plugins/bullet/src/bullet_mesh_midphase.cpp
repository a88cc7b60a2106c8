// BulletMeshMidphase (clumpdem/bullet_mesh_midphase.hpp).
#include "clumpdem/bullet_mesh_midphase.hpp"

#include <BulletCollision/CollisionShapes/btBvhTriangleMeshShape.h>
#include <BulletCollision/CollisionShapes/btTriangleCallback.h>
#include <BulletCollision/CollisionShapes/btTriangleIndexVertexArray.h>

#include "clumpdem/broadphase.hpp"  // overlaps()
#include "clumpdem/error.hpp"

namespace clumpdem {

struct BulletMeshMidphase::Impl {
  // Bullet reads these arrays in place: they live as long as the shape.
  std::vector<btScalar> coordinates;
  std::vector<int> indices;
  std::vector<Aabb> boxes;  // per triangle, exact
  std::unique_ptr<btTriangleIndexVertexArray> arrays;
  std::unique_ptr<btBvhTriangleMeshShape> shape;
};

BulletMeshMidphase::BulletMeshMidphase() : impl_(std::make_unique<Impl>()) {}
BulletMeshMidphase::~BulletMeshMidphase() = default;

void BulletMeshMidphase::build(const std::vector<Vec3>& vertices, const std::vector<std::array<int, 3>>& triangles) {
  if (triangles.empty()) fail("BulletMeshMidphase needs at least one triangle");
  auto next = std::make_unique<Impl>();
  next->coordinates.reserve(3 * vertices.size());
  for (const Vec3& v : vertices) {
    if (!v.allFinite()) fail("BulletMeshMidphase: vertex ", fmt(v), " is not finite");
    next->coordinates.insert(next->coordinates.end(), {v.x(), v.y(), v.z()});
  }
  for (const auto& t : triangles) {
    for (int k : t)
      if (k < 0 || k >= static_cast<int>(vertices.size()))
        fail("BulletMeshMidphase: vertex index ", k, " out of range");
    next->indices.insert(next->indices.end(), t.begin(), t.end());
    next->boxes.push_back(Aabb{vertices[t[0]].cwiseMin(vertices[t[1]]).cwiseMin(vertices[t[2]]),
                               vertices[t[0]].cwiseMax(vertices[t[1]]).cwiseMax(vertices[t[2]])});
  }
  next->arrays = std::make_unique<btTriangleIndexVertexArray>(
      static_cast<int>(triangles.size()), next->indices.data(), static_cast<int>(3 * sizeof(int)),
      static_cast<int>(vertices.size()), next->coordinates.data(), static_cast<int>(3 * sizeof(btScalar)));
  next->shape = std::make_unique<btBvhTriangleMeshShape>(next->arrays.get(), true);
  impl_ = std::move(next);
}

namespace {

// Collects the proposed triangles that pass the exact box test.
struct Collect : btTriangleCallback {
  const std::vector<Aabb>* boxes;
  const Aabb* box;
  std::vector<int>* out;
  void processTriangle(btVector3*, int, int index) override {
    if (overlaps(*box, (*boxes)[static_cast<std::size_t>(index)])) out->push_back(index);
  }
};

}  // namespace

void BulletMeshMidphase::query(const Aabb& box, std::vector<int>& out) const {
  if (!impl_->shape) fail("BulletMeshMidphase: query before build");
  Collect c;
  c.boxes = &impl_->boxes;
  c.box = &box;
  c.out = &out;
  impl_->shape->processAllTriangles(&c, btVector3(box.lower.x(), box.lower.y(), box.lower.z()),
                                    btVector3(box.upper.x(), box.upper.y(), box.upper.z()));
}

}  // namespace clumpdem
