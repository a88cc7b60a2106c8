// Fuzz harness: Wavefront OBJ files through TriangleMesh::read.
#include "fuzz_mesh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return clumpdem::fuzz::mesh_input("obj", data, size, ".obj");
}
