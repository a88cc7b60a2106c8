// clumpdem._ode: ODE's broadphases, imported by clumpdem._core on the first
// World(broadphase="ode" / "ode_hash" / "ode_sap") or time_broadphase of those names, so that
// a process which never uses them does not map libode.
#include <pybind11/pybind11.h>

#include <string>

#include "clumpdem/error.hpp"
#include "clumpdem/ode_broadphase.hpp"
#include "handoff.hpp"

namespace py = pybind11;
using namespace clumpdem;

PYBIND11_MODULE(_ode, m) {
  m.doc() = "clumpdem: ODE broadphases (private; loaded by clumpdem._core on first use)";
  m.def(
      "make_broadphase",
      [](const std::string& name) {
        std::unique_ptr<BroadPhase> bp;
        if (name == "ode" || name == "ode_hash")
          bp = std::make_unique<OdeBroadPhase>(OdeBroadPhase::Kind::hash);
        else if (name == "ode_sap")
          bp = std::make_unique<OdeBroadPhase>(OdeBroadPhase::Kind::sweep_and_prune);
        else
          fail("not an ODE broadphase: '", name, "'");
        return handoff::give(std::move(bp), handoff::broadphase);
      },
      py::arg("name"), "A capsule owning a new BroadPhase (std::unique_ptr) of that name, for clumpdem._core.");
}
