// An axis-aligned bounding box: shared by the broadphase and the template factory's meshes,
// so that neither needs the other's header.
#pragma once

#include "clumpdem/types.hpp"

namespace clumpdem {

// An axis-aligned bounding box, m.
struct Aabb {
  Vec3 lower;
  Vec3 upper;
};

}  // namespace clumpdem
