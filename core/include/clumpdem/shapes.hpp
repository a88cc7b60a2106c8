// Analytic solids, centred at the origin with their axes along x, y, z: exact mass properties,
// an inside test, voxelisation and surface samples.
#pragma once

#include <array>

#include <string>

#include "clumpdem/mass_properties.hpp"
#include "clumpdem/types.hpp"
#include "clumpdem/voxel_grid.hpp"

namespace clumpdem {

struct Shape {
  enum class Kind { sphere, ellipsoid, box, cylinder };
  Kind kind = Kind::sphere;
  // sphere: (r, r, r); ellipsoid: semi-axes (a, b, c); box: edge lengths; cylinder:
  // (r, r, length), axis along z. m.
  Vec3 size = Vec3::Zero();

  // Validated constructors (positive finite dimensions), std::invalid_argument otherwise.
  static Shape sphere(double radius);
  static Shape ellipsoid(const Vec3& semi_axes);
  static Shape box(const Vec3& edges);
  static Shape cylinder(double radius, double length);

  bool inside(const Vec3& p) const;  // closed set
  Vec3 half_extent() const;          // half the bounding box, m
  double volume() const;             // m^3
  // Exact: e.g. ellipsoid I_x = m (b^2 + c^2) / 5, box I_x = m (b^2 + c^2) / 12,
  // cylinder I_x = m (3 r^2 + L^2) / 12, I_z = m r^2 / 2.
  MassProperties mass_properties(double density) const;
  // `dim` voxels along the largest extent of the bounding box (the paper's grid dimension),
  // cubic voxels, a voxel occupied when its centre is inside; the grid just covers the box.
  VoxelGrid voxelize(int dim) const;
  // The voxels per axis voxelize(dim) gives (dim in [1, 1024], else std::invalid_argument).
  std::array<int, 3> voxel_dims(int dim) const;
  // Points on the exact surface, about `spacing` (m) apart, with outward normals and areas.
  SurfaceSamples surface_samples(double spacing) const;
  std::string describe() const;  // e.g. "ellipsoid (0.003, 0.002, 0.001) m"
};

}  // namespace clumpdem
