// Template-building stages timed through the C++ API: the closed-mesh check and voxelisation of
// ~20,000-triangle meshes, sphere placement in a dim = 64 image, and the union mass properties of
// the paper's ~1600-sphere clump. These figures used to be wall-clock bounds inside the tests,
// which failed on a loaded CI machine under AddressSanitizer; speed is measured here instead, and
// the results go to docs/performance.md with this command:
//
//   build/benchmarks/clumpdem_shapes [--repeat 3]
//
// Each line: the stage, its size, the best of --repeat runs in seconds. The first line names the
// instruction set the machine offers (the core's kernels pick theirs at run time).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "clumpdem/mesh.hpp"
#include "clumpdem/shapes.hpp"
#include "clumpdem/sphere_placement.hpp"
#include "clumpdem/union_mass.hpp"
#include "clumpdem/voxel_grid.hpp"
#include "mass/paper_clump.hpp"
#include "mesh/mesh_shapes.hpp"

using namespace clumpdem;

namespace {

template <class F>
double best_of(int repeat, F&& f) {
  double best = 1e300;
  for (int i = 0; i < repeat; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

const char* instruction_set() {
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f")) return "avx512f";
  if (__builtin_cpu_supports("avx2")) return "avx2";
  return "sse2";
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 3;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--repeat") == 0 && i + 1 < argc) {
      repeat = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: clumpdem_shapes [--repeat N]\n");
      return 2;
    }
  }
  if (repeat < 1) {
    std::fprintf(stderr, "clumpdem_shapes: --repeat must be at least 1\n");
    return 2;
  }
  std::printf("clumpdem_shapes isa=%s repeat=%d\n", instruction_set(), repeat);

  // A 20,480-triangle icosphere, rotated and moved off the axes (curved: few coplanar pairs).
  const Mat3 rot = meshfx::some_rotation();
  const TriangleMesh ico = meshfx::transformed(meshfx::icosphere(5, 0.01), rot, Vec3(0.5, 0.25, -1.0));
  std::printf("check_closed icosphere triangles=%zu seconds=%.4f\n", ico.triangles.size(),
              best_of(repeat, [&] { ico.check_closed(); }));
  double volume = 0.0;
  std::printf("voxelize icosphere dim=64 seconds=%.4f\n", best_of(repeat, [&] { volume = ico.voxelize(64).volume(); }));
  std::printf("voxelize icosphere volume_ratio=%.5f\n", volume / ico.volume());

  // A 21,600-triangle subdivided cube: many coplanar neighbours, exact predicates' slow path.
  const TriangleMesh cube = meshfx::polycube([](int, int, int) { return true; }, 30);
  std::printf("check_closed subdivided_cube triangles=%zu seconds=%.4f\n", cube.triangles.size(),
              best_of(repeat, [&] { cube.check_closed(); }));

  // Sphere placement in a dim = 64 image of a sphere, both algorithms, sparsity 30.
  const VoxelGrid g = Shape::sphere(0.03).voxelize(64);
  for (auto a : {PlacementOptions::Algorithm::medial, PlacementOptions::Algorithm::surface}) {
    PlacementOptions o;
    o.algorithm = a;
    o.sparsity = 30.0;
    std::size_t n = 0;
    const double s = best_of(repeat, [&] { n = place_spheres(g, o).radii.size(); });
    std::printf("place_spheres sphere dim=64 algorithm=%s spheres=%zu seconds=%.4f\n",
                a == PlacementOptions::Algorithm::medial ? "medial" : "surface", n, s);
  }

  // The paper's kind of clump (1736 members of radius R/8 filling a sphere of R = 0.03 m).
  std::vector<Vec3> c;
  std::vector<double> rr;
  clumpdem_test::paper_clump(0.03, c, rr);
  for (int h : {3, 5, 7}) {
    long cells = 0;
    const double s = best_of(repeat, [&] { cells = union_mass_properties(c, rr, 500.0, h).cells; });
    std::printf("union_mass_properties spheres=%zu accuracy=%d cells=%ld seconds=%.4f\n", c.size(), h, cells, s);
  }
  return 0;
}
