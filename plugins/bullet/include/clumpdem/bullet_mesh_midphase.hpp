// The midphase of a mesh wall backed by Bullet (double-precision build): the triangles in a
// btBvhTriangleMeshShape (a bounding-volume tree over btTriangleIndexVertexArray, quantized
// node boxes) queried with processAllTriangles. Bullet's boxes are conservative, so each
// triangle it proposes is then tested against its exact box: the triangles reported are exactly
// BruteForceMeshMidphase's. Bullet's types stay in the source file (pimpl).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "clumpdem/mesh_midphase.hpp"

namespace clumpdem {

class BulletMeshMidphase : public MeshMidphase {
 public:
  BulletMeshMidphase();
  ~BulletMeshMidphase() override;
  void build(const std::vector<Vec3>& vertices, const std::vector<std::array<int, 3>>& triangles) override;
  void query(const Aabb& box, std::vector<int>& out) const override;
  std::string name() const override { return "bullet_bvh"; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace clumpdem
