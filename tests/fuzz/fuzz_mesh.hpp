// The mesh harnesses (STL, OBJ): the whole path of Template.from_mesh (read, closedness
// check, voxelisation, exact mass properties, surface samples, sphere placement), at a small
// dim (8; from_mesh's default is 16) and mass accuracy (3) so that an execution stays short.
#pragma once

#include "clumpdem/mesh.hpp"
#include "clumpdem/template_builder.hpp"
#include "fuzz_common.hpp"

namespace clumpdem::fuzz {

inline int mesh_input(const char* reader, const std::uint8_t* data, std::size_t size, const char* extension) {
  TempFile file(data, size, extension);
  return run(reader, [&] {
    const TriangleMesh mesh = TriangleMesh::read(file.path());
    BuildOptions options;
    options.mass_accuracy = 3;  // the union's integration, coarse: the inputs are under test, not it
    const TemplatePtr t =
        build_template(solid_from_mesh(mesh, 8, file.path()), Material::make(1e7, 0.3, 2500.0, "fuzz"), options);
    if (!t || t->n_spheres() == 0) std::abort();  // a template or an error, never an empty one
  });
}

}  // namespace clumpdem::fuzz
