// The mesh harnesses (STL, OBJ): read the file as Template.from_mesh does, then take it
// through what from_mesh does with it before sphere placement (closedness check,
// voxelisation at a small dim, exact mass properties, surface samples).
#pragma once

#include "clumpdem/mesh.hpp"
#include "clumpdem/template_builder.hpp"
#include "fuzz_common.hpp"

namespace clumpdem::fuzz {

inline int mesh_input(const char* reader, const std::uint8_t* data, std::size_t size, const char* extension) {
  TempFile file(data, size, extension);
  return run(reader, [&] {
    const TriangleMesh mesh = TriangleMesh::read(file.path());
    const SolidSource solid = solid_from_mesh(mesh, 8, file.path());
    if (solid.grid.count() == 0) std::abort();  // from_mesh promises a non-empty solid or an error
  });
}

}  // namespace clumpdem::fuzz
