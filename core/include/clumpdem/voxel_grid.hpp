// A voxel image of a solid: cubic voxels on a regular grid, occupied or empty.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "clumpdem/mass_properties.hpp"
#include "clumpdem/types.hpp"

namespace clumpdem {

// Points on a surface with their outward unit normals and the area each stands for (m^2).
struct SurfaceSamples {
  std::vector<Vec3> points;   // m
  std::vector<Vec3> normals;  // unit, outward
  std::vector<double> areas;  // m^2, summing to the surface area
};

struct VoxelGrid {
  int nx = 0, ny = 0, nz = 0;
  double voxel_size = 0.0;     // edge of a cubic voxel, m
  Vec3 origin = Vec3::Zero();  // lower corner of voxel (0, 0, 0), m
  // nx * ny * nz flags, voxel (i, j, k) at (i * ny + j) * nz + k: the C order of a NumPy
  // array of shape (nx, ny, nz), axis 0 along x.
  std::vector<std::uint8_t> occupied;

  // Validates (positive shape, positive finite voxel size, finite origin, matching size,
  // at least one occupied voxel) and returns the grid; std::invalid_argument otherwise.
  static VoxelGrid make(int nx, int ny, int nz, double voxel_size, const Vec3& origin,
                        std::vector<std::uint8_t> occupied);

  std::size_t index(int i, int j, int k) const { return (static_cast<std::size_t>(i) * ny + j) * nz + k; }
  // Occupied? False for indices outside the grid.
  bool at(int i, int j, int k) const {
    return i >= 0 && j >= 0 && k >= 0 && i < nx && j < ny && k < nz && occupied[index(i, j, k)] != 0;
  }
  // Centre of voxel (i, j, k), m.
  Vec3 center(int i, int j, int k) const { return origin + voxel_size * Vec3(i + 0.5, j + 0.5, k + 0.5); }
  std::size_t count() const;  // occupied voxels
  double volume() const;      // count * voxel_size^3, m^3

  // Voxel-exact mass properties of the union of the occupied cubes at `density` (kg/m^3):
  // each cube contributes m a^2 / 6 about its centre plus the parallel-axis term.
  MassProperties mass_properties(double density) const;

  // Euclidean distance transform: for each voxel (same indexing), the distance (m) from its
  // centre to the nearest centre of an empty voxel, the outside of the grid counting as empty;
  // 0 for empty voxels. Exact (separable squared-distance transform).
  std::vector<double> distance_transform() const;

  // The boundary of the occupied set: one sample at the centre of every face between an
  // occupied and an empty voxel, with its outward normal and area voxel_size^2.
  SurfaceSamples boundary_samples() const;
};

}  // namespace clumpdem
