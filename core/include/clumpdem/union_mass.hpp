// Mass properties of a union of (possibly overlapping) spheres, by adaptive grid integration.
#pragma once

#include <vector>

#include "clumpdem/mass_properties.hpp"
#include "clumpdem/types.hpp"

namespace clumpdem {

struct UnionMassProperties {
  MassProperties value;  // the estimate, frame of the input centres
  double volume = 0.0;   // m^3, estimate
  // Guaranteed bounds on the error of the estimate (not just an order of magnitude): the
  // true value differs from the estimate by at most these.
  double volume_error_bound = 0.0;          // m^3
  double mass_error_bound = 0.0;            // kg
  double center_of_mass_error_bound = 0.0;  // m, on |com_true - com_estimate|
  double inertia_error_bound = 0.0;         // kg m^2, on every tensor component
  long cells = 0;                           // leaf cells evaluated (cost)
};

// Octree integration over the bounding box of the union: a cell inside one sphere counts
// whole (exact box moments), a cell that meets no sphere counts nothing, other cells are
// split until `accuracy` levels (the paper's h: 2^h cells along the box at the finest
// level), where a mixed cell contributes by sampling and its full extent enters the error
// bound. accuracy in [1, 12]; std::invalid_argument otherwise or for bad spheres.
UnionMassProperties union_mass_properties(const std::vector<Vec3>& centers, const std::vector<double>& radii,
                                          double density, int accuracy);

// The naive sum of the member spheres' mass properties, overlaps counted as many times as
// they overlap. For comparison only: never the default anywhere.
MassProperties naive_sphere_sum_mass_properties(const std::vector<Vec3>& centers, const std::vector<double>& radii,
                                                double density);

}  // namespace clumpdem
