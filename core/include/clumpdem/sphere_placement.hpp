// Filling a voxel image with spheres: the paper's clumps (method.md section 5).
#pragma once

#include <string>
#include <vector>

#include "clumpdem/types.hpp"
#include "clumpdem/voxel_grid.hpp"

namespace clumpdem {

struct PlacementOptions {
  enum class Algorithm {
    medial,   // inscribed spheres along the medial structure of the distance transform
    surface,  // surface-based filling after Ferellec & McDowell, Granular Matter 12:459 (2010)
  };
  Algorithm algorithm = Algorithm::medial;
  // How far apart sphere centres are, in (0, 100]; smaller gives more spheres and a
  // smoother surface (the paper's R). Defined precisely in docs/templates.md.
  double sparsity = 30.0;
  // Optional stopping rules (0: off): at most this many spheres; stop once the union's
  // volume error against the image is at most this fraction.
  int max_spheres = 0;
  double target_volume_error = 0.0;

  void validate() const;  // std::invalid_argument for out-of-range values
};

struct SpherePacking {
  std::vector<Vec3> centers;  // m, frame of the grid (VoxelGrid::origin etc.)
  std::vector<double> radii;  // m
};

// Deterministic: the same grid and options give the same spheres in the same order. Every
// sphere lies inside the solid to within one voxel. Medial: when the occupied voxels are
// invariant under mirrors or axis exchanges about the centre of their bounding box, so is the
// sphere set (candidates are taken in orbits of that symmetry group; docs/templates.md).
SpherePacking place_spheres(const VoxelGrid& grid, const PlacementOptions& options);

std::string algorithm_name(PlacementOptions::Algorithm a);  // "medial" / "surface"

}  // namespace clumpdem
