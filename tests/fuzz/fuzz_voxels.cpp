// Fuzz harness: the voxel reader of Template.from_voxels, VoxelGrid::make and
// solid_from_voxels (the grid's checks, its mass properties and its boundary samples), on
// grids up to 16^3. fuzz_voxel_template.cpp takes smaller grids on through sphere placement
// and the quality report. Input layout:
//   byte 0..2  nx, ny, nz: each byte % 17 (0 is tried too: the grid must refuse it)
//   byte 3     flags: bit 0: a raw double follows, the voxel size (NaN, inf, negative, ...),
//              else the voxel size is 1 mm * (1 + (flags >> 2)); bit 1: three raw doubles
//              follow, the origin, else the origin is 0
//   the rest   one bit per voxel in C order, least significant bit first, 1 = occupied
//              (missing bits: empty)
#include <cmath>
#include <vector>

#include "clumpdem/template_builder.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace clumpdem;
  if (size < 4) return 0;
  const int nx = data[0] % 17, ny = data[1] % 17, nz = data[2] % 17;
  const std::uint8_t flags = data[3];
  std::size_t at = 4;
  double voxel_size = 1e-3 * (1 + (flags >> 2));
  Vec3 origin = Vec3::Zero();
  if (flags & 1) fuzz::take_double(data, size, at, voxel_size);
  if (flags & 2)
    for (int a = 0; a < 3; ++a) fuzz::take_double(data, size, at, origin[a]);
  std::vector<std::uint8_t> occupied(static_cast<std::size_t>(nx) * ny * nz, 0);
  for (std::size_t i = 0; i < occupied.size() && at + i / 8 < size; ++i)
    occupied[i] = (data[at + i / 8] >> (i % 8)) & 1;
  return fuzz::run("voxels", [&] {
    const SolidSource s = solid_from_voxels(VoxelGrid::make(nx, ny, nz, voxel_size, origin, std::move(occupied)));
    // A solid or an error, never an empty or non-finite one.
    const MassProperties& m = s.unit_density_mass_properties;
    if (s.surface.points.empty() || !(m.mass > 0.0) || !std::isfinite(m.mass) || !m.center_of_mass.allFinite() ||
        !m.inertia.allFinite())
      std::abort();
  });
}
