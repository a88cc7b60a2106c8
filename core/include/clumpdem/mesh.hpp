// Closed triangle meshes: reading (STL ASCII and binary, OBJ), checks, exact mass properties,
// voxelisation and surface samples.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "clumpdem/aabb.hpp"
#include "clumpdem/mass_properties.hpp"
#include "clumpdem/types.hpp"
#include "clumpdem/voxel_grid.hpp"

namespace clumpdem {

struct TriangleMesh {
  std::vector<Vec3> vertices;                 // m (or the file's units)
  std::vector<std::array<int, 3>> triangles;  // counter-clockwise seen from outside

  // By content and extension: STL (ASCII or binary, vertices welded where exactly equal)
  // or OBJ (v / f, polygons fanned, negative indices allowed). std::invalid_argument with
  // the path and the reason for a missing, empty, truncated or malformed file.
  // A path with a NUL byte, a line of a text format longer than 1 MiB, non-finite
  // coordinates, out-of-range indices and more than 2^31 - 1 vertices are refused; messages
  // quote the file's bytes escaped (printable ASCII, other bytes as \xNN).
  static TriangleMesh read(const std::string& path);
  // The same from the file's bytes: format "stl" or "obj" (a leading '.' and any case
  // accepted); `name` stands for the path in messages.
  static TriangleMesh parse(const std::string& data, const std::string& format, const std::string& name);

  // Throws std::invalid_argument unless the mesh is a closed, consistently oriented,
  // non-self-intersecting 2-manifold with positive volume: every edge used by exactly two
  // triangles in opposite directions, no degenerate triangles, no two non-adjacent
  // triangles intersecting. The message names the first offending edge or triangle pair.
  void check_closed() const;

  // Exact mass properties of the enclosed solid by signed tetrahedra (origin, triangle),
  // e.g. Tonon 2004, J. Math. Stat. 1:8. Orientation must be outward (volume > 0).
  MassProperties mass_properties(double density) const;
  double volume() const;  // m^3, signed sum of tetrahedra
  Aabb bounds() const;

  // `dim` voxels along the largest extent of the bounding box, cubic voxels, a voxel occupied
  // when its centre is inside (robust ray parity along one axis, with a consistent rule for
  // rays that hit edges or vertices). Calls check_closed() first.
  VoxelGrid voxelize(int dim) const;
  // The voxels per axis voxelize(dim) gives, from the bounding box (dim in [1, 1024]).
  std::array<int, 3> voxel_dims(int dim) const;
  // Points on the triangles about `spacing` (m) apart, with normals and areas.
  SurfaceSamples surface_samples(double spacing) const;
};

}  // namespace clumpdem
