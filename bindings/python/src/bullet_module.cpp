// clumpdem._bullet: Bullet's broadphases and mesh midphase, imported by clumpdem._core on the first
// World(broadphase="bullet" / "bullet_dbvt" / "bullet_sap"), time_broadphase of those names, or
// the first World.add_mesh (its default midphase),
// so that a process which never uses them does not map Bullet's libraries.
#include <pybind11/pybind11.h>

#include <string>

#include "clumpdem/bullet_broadphase.hpp"
#include "clumpdem/bullet_mesh_midphase.hpp"
#include "clumpdem/error.hpp"
#include "handoff.hpp"

namespace py = pybind11;
using namespace clumpdem;

PYBIND11_MODULE(_bullet, m) {
  m.doc() = "clumpdem: Bullet broadphases (private; loaded by clumpdem._core on first use)";
  m.def(
      "make_broadphase",
      [](const std::string& name) {
        std::unique_ptr<BroadPhase> bp;
        if (name == "bullet" || name == "bullet_dbvt")
          bp = std::make_unique<BulletBroadPhase>(BulletBroadPhase::Kind::dbvt);
        else if (name == "bullet_sap")
          bp = std::make_unique<BulletBroadPhase>(BulletBroadPhase::Kind::sweep_and_prune);
        else
          fail("not a Bullet broadphase: '", name, "'");
        return handoff::give(std::move(bp), handoff::broadphase);
      },
      py::arg("name"), "A capsule owning a new BroadPhase (std::unique_ptr) of that name, for clumpdem._core.");
  m.def(
      "make_mesh_midphase",
      [] {
        return handoff::give(std::shared_ptr<MeshMidphase>(std::make_shared<BulletMeshMidphase>()),
                             handoff::mesh_midphase);
      },
      "A capsule owning a new BulletMeshMidphase (std::shared_ptr<MeshMidphase>), for clumpdem._core.");
}
