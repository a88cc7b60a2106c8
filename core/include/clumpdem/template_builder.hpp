// Building clump templates from solids: voxel images, meshes, analytic shapes, sphere lists.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "clumpdem/material.hpp"
#include "clumpdem/mass_properties.hpp"
#include "clumpdem/mesh.hpp"
#include "clumpdem/quality.hpp"
#include "clumpdem/shapes.hpp"
#include "clumpdem/sphere_placement.hpp"
#include "clumpdem/template.hpp"
#include "clumpdem/voxel_grid.hpp"

namespace clumpdem {

struct BuildOptions {
  PlacementOptions placement;
  // Which mass properties the template takes: the source solid's (default; exact for meshes
  // and shapes, voxel-exact for images) or the union of its spheres' (integrated at
  // mass_accuracy). Both are in the report.
  enum class MassSource { solid, union_of_spheres };
  MassSource mass_source = MassSource::solid;
  int mass_accuracy = 7;
  // Resource limit, bytes: a generation whose estimated peak memory (estimate_build_memory,
  // and the surface comparison's index once the spheres are known) exceeds it is refused up
  // front with std::invalid_argument giving the estimate. Default 2 GiB.
  double max_memory = 2147483648.0;
  void validate() const;  // std::invalid_argument for out-of-range values
};

// Estimated peak memory (bytes) of building a template from an nx x ny x nz voxel grid with
// `occupied` voxels under `options` (placement, coverage tracking, surface samples), from the
// data structures' sizes (docs/templates.md, "Resource limits").
double estimate_build_memory(int nx, int ny, int nz, double occupied, const BuildOptions& options);
// std::invalid_argument naming `what` and the estimate when it exceeds options.max_memory.
void check_build_memory(const std::string& what, int nx, int ny, int nz, double occupied, const BuildOptions& options);

// A solid to build from: its voxel image, its exact mass properties per unit density
// (density 1), and samples of its true surface.
struct SolidSource {
  VoxelGrid grid;
  MassProperties unit_density_mass_properties;
  SurfaceSamples surface;
  std::map<std::string, std::string> provenance;  // source, parameters
};

// Each checks the memory the whole generation will need (check_build_memory) before it
// voxelises. Progress (clumpdem/progress.hpp): when the caller holds a ProgressScope, the
// solid_from_* functions and build_template report their stages and can be cancelled.
SolidSource solid_from_voxels(const VoxelGrid& grid, const BuildOptions& options = {});
SolidSource solid_from_shape(const Shape& shape, int dim, const BuildOptions& options = {});
SolidSource solid_from_mesh(const TriangleMesh& mesh, int dim, const std::string& source_name,
                            const BuildOptions& options = {});

// Places spheres, computes both mass properties, fills the report and the provenance.
TemplatePtr build_template(const SolidSource& solid, const Material& material, const BuildOptions& options);

// A template from a sphere list whose mass properties are those of the union of the spheres
// (union_mass_properties at `mass_accuracy`), with a report of the integration.
TemplatePtr template_from_sphere_union(const std::vector<Vec3>& centers, const std::vector<double>& radii,
                                       const Material& material, int mass_accuracy);

// Text exports of the member spheres (body frame), for use in other codes:
// YADE's ymport.textClumps ("x y z r clumpId" per line) and LIGGGHTS'
// fix particletemplate/multisphere (file= with "x y z r" per line). std::invalid_argument
// if the file cannot be written.
void write_yade_clumps(const Template& t, const std::string& path);
void write_liggghts_multisphere(const Template& t, const std::string& path);

}  // namespace clumpdem
