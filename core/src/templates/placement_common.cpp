// Filling a voxel image with spheres (method.md section 5). The two algorithms, the precise
// meaning of the sparsity and the stopping rules are documented in docs/templates.md; the
// comments here say how the code does what that page promises.
//
// This file: the options and the entry point, place_spheres. placement_medial.cpp and
// placement_surface.cpp: the two algorithms. placement_common.hpp: what they share (the
// stopping rules, the image's symmetries).
#include "clumpdem/sphere_placement.hpp"

#include <cmath>
#include <string>

#include "clumpdem/error.hpp"
#include "placement_common.hpp"

namespace clumpdem {

void PlacementOptions::validate() const {
  if (algorithm != Algorithm::medial && algorithm != Algorithm::surface)
    fail("placement algorithm ", static_cast<int>(algorithm), " is unknown (expected medial or surface)");
  // Written so that NaN fails every test.
  if (!(sparsity > 0.0 && sparsity <= 100.0))
    fail("sparsity must be in (0, 100] (got ", sparsity, "); smaller values give more spheres");
  if (max_spheres < 0) fail("max_spheres must be >= 0, 0 for no limit (got ", max_spheres, ")");
  if (!(target_volume_error >= 0.0 && target_volume_error < 1.0))
    fail("target_volume_error must be in [0, 1), 0 for no target (got ", target_volume_error, ")");
}

std::string algorithm_name(PlacementOptions::Algorithm a) {
  switch (a) {
    case PlacementOptions::Algorithm::medial:
      return "medial";
    case PlacementOptions::Algorithm::surface:
      return "surface";
  }
  fail("placement algorithm ", static_cast<int>(a), " is unknown (expected medial or surface)");
}

namespace {

void check_grid(const VoxelGrid& g) {
  if (g.nx <= 0 || g.ny <= 0 || g.nz <= 0)
    fail("voxel grid shape must be positive (got ", g.nx, " x ", g.ny, " x ", g.nz, ")");
  if (!(g.voxel_size > 0.0) || !std::isfinite(g.voxel_size))
    fail("voxel size must be positive and finite (got ", g.voxel_size, " m)");
  if (!g.origin.allFinite()) fail("voxel grid origin must be finite (got ", fmt(g.origin), ")");
  const std::size_t n = static_cast<std::size_t>(g.nx) * g.ny * g.nz;
  if (g.occupied.size() != n)
    fail("voxel grid of ", g.nx, " x ", g.ny, " x ", g.nz, " needs ", n, " flags (got ", g.occupied.size(), ")");
  if (g.count() == 0) fail("voxel grid has no occupied voxel: there is nothing to fill with spheres");
}

}  // namespace

using namespace placement_internal;

SpherePacking place_spheres(const VoxelGrid& grid, const PlacementOptions& options) {
  options.validate();
  check_grid(grid);
  if (options.algorithm == PlacementOptions::Algorithm::medial) return place_medial(grid, options);
  return place_surface(grid, options);
}

}  // namespace clumpdem
