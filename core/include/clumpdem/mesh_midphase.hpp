// The midphase of a triangle-mesh wall (World::add_mesh): which of its triangles a box, given in
// the mesh's own frame, may touch. The mesh keeps its tree while it moves; the World moves the
// sphere's box into the mesh frame instead. The core has the brute-force twin (every triangle
// tested, for the tests and small meshes); plugins/bullet has the default where Bullet is built,
// a Bullet bounding-volume tree (clumpdem/bullet_mesh_midphase.hpp), as for the broadphase.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "clumpdem/aabb.hpp"
#include "clumpdem/types.hpp"

namespace clumpdem {

class MeshMidphase {
 public:
  virtual ~MeshMidphase() = default;
  // Called once, before any query, with the mesh in its own frame (m).
  virtual void build(const std::vector<Vec3>& vertices, const std::vector<std::array<int, 3>>& triangles) = 0;
  // Appends to `out` every triangle whose bounding box overlaps `box` (mesh frame), each once,
  // in any order (the World sorts them). Const and thread-safe: queries may run in parallel.
  virtual void query(const Aabb& box, std::vector<int>& out) const = 0;
  virtual std::string name() const = 0;
};

// Every triangle's box tested against the query box.
class BruteForceMeshMidphase : public MeshMidphase {
 public:
  void build(const std::vector<Vec3>& vertices, const std::vector<std::array<int, 3>>& triangles) override;
  void query(const Aabb& box, std::vector<int>& out) const override;
  std::string name() const override { return "brute_force"; }

 private:
  std::vector<Aabb> boxes_;
};

}  // namespace clumpdem
