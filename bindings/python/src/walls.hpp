// The World's wall bindings of clumpdem._core (walls.cpp): add_mesh, the wall motions, the
// walls' loads and poses. Called by module.cpp on its World class.
#pragma once

#include <pybind11/pybind11.h>

#include "clumpdem/world.hpp"

void bind_walls(pybind11::class_<clumpdem::World>& world);
