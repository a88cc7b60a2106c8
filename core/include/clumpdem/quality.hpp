// How well a clump stands for its source solid.
#pragma once

#include <string>

#include "clumpdem/types.hpp"

namespace clumpdem {

struct QualityReport {
  bool valid =
      false;  // a generated template (from a solid, or the union of a sphere list: then the source fields are 0)
  int n_spheres = 0;
  double source_volume = 0.0;             // m^3, of the solid (exact for meshes and shapes, voxel-exact for images)
  double clump_volume = 0.0;              // m^3, of the union of the spheres (union_mass_properties)
  double clump_volume_error_bound = 0.0;  // m^3, of that integration
  double volume_error = 0.0;              // (clump - source) / source
  Vec3 source_principal_inertia = Vec3::Zero();  // kg m^2, ascending
  Vec3 clump_principal_inertia = Vec3::Zero();   // kg m^2, ascending
  Vec3 inertia_error = Vec3::Zero();             // (clump - source) / source, per moment
  double surface_deviation_rms = 0.0;            // m, between the clump surface and the source surface
  double surface_deviation_max = 0.0;            // m
  double smoothness = 0.0;                       // dimensionless, defined in docs/templates.md (smaller is smoother)
  double generation_time = 0.0;                  // s, wall time of building the template
  std::string mass_source;                       // "solid", "union" or "user": what the template's mass properties are
  int mass_accuracy = 0;                         // the union integration's accuracy level
};

}  // namespace clumpdem
