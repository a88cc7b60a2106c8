// Fuzz harness: voxel grids from bytes through the whole path of Template.from_voxels
// (VoxelGrid::make, solid_from_voxels, build_template at mass accuracy 3, so that an
// execution stays short). Input layout:
//   byte 0..2  nx, ny, nz: each byte % 9 (0 is tried too: the grid must refuse it); at most 8,
//              as the quality report's surface figures take most of the time (88 % at 16^3)
//   byte 3     flags: bit 0 set: bytes 4..11 are the voxel size as a raw double (NaN, inf,
//              negative, ...), else the voxel size is 1 mm * (1 + (flags >> 2));
//              bit 1: the surface algorithm instead of the medial one; bit 2: no cap on
//              the number of spheres (else at most 8, which keeps the quality report short)
//   the rest   one byte per voxel in C order, nonzero = occupied (missing bytes: empty)
#include <vector>

#include "clumpdem/template_builder.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace clumpdem;
  if (size < 4) return 0;
  const int nx = data[0] % 9, ny = data[1] % 9, nz = data[2] % 9;
  const std::uint8_t flags = data[3];
  std::size_t at = 4;
  double voxel_size = 1e-3 * (1 + (flags >> 2));
  if (flags & 1) fuzz::take_double(data, size, at, voxel_size);
  std::vector<std::uint8_t> occupied(static_cast<std::size_t>(nx) * ny * nz, 0);
  for (std::size_t i = 0; i < occupied.size() && at + i < size; ++i) occupied[i] = data[at + i] != 0;
  return fuzz::run("voxel_template", [&] {
    const VoxelGrid grid = VoxelGrid::make(nx, ny, nz, voxel_size, Vec3::Zero(), std::move(occupied));
    BuildOptions options;
    options.mass_accuracy = 3;  // the union's integration, coarse: the inputs are under test, not it
    options.placement.max_spheres = (flags & 4) ? 0 : 8;  // few spheres (a short report) unless asked
    options.placement.algorithm =
        (flags & 2) ? PlacementOptions::Algorithm::surface : PlacementOptions::Algorithm::medial;
    const TemplatePtr t = build_template(solid_from_voxels(grid), Material::make(1e7, 0.3, 2500.0, "fuzz"), options);
    if (!t || t->n_spheres() == 0) std::abort();
  });
}
