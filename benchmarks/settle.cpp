// settle_spheres and settle_clumps (../shared/benchmarks/) through the C++ API alone: the same
// physics as scenarios/benchmarks/settle_spheres.py and settle_clumps.py, and the same output
// lines, for a process without Python (the figure a C++ application embedding the engine
// sees, peak memory included). The velocity perturbation comes from std::mt19937_64, so its
// realisation differs from the Python scripts' (as the peers' differ from each other).
//
//   build/benchmarks/clumpdem_settle spheres --nz 10 --steps 10000 [--nx 40] [--threads 1]
//   build/benchmarks/clumpdem_settle clumps --nz 5 --steps 10000 [--nx 20] [--threads 1]
//   ... [--rolling-model none|cdt|epsd] [--rolling-friction 0.1] [--guards 0|1]
//
// --rolling-model cdt|epsd gives the material pair (spheres and walls alike) rolling
// resistance with mu_r = --rolling-friction (default 0.1), as settle_spheres.py's option of the
// same name; the head line then ends with rolling_model=... rolling_friction=.... The default
// none leaves the law (and every printed line) as before the option existed.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "clumpdem/union_mass.hpp"
#include "clumpdem/world.hpp"

using namespace clumpdem;

namespace {

long peak_rss_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss * 1024L;
}

int usage_error() {
  std::fprintf(stderr,
               "usage: clumpdem_settle spheres|clumps --nz N --steps N [--nx N] [--threads N] [--skin m] [--vector 0|1]"
               " [--guards 0|1] [--rolling-model none|cdt|epsd] [--rolling-friction mu_r]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage_error();
  const std::string kind = argv[1];
  if (kind != "spheres" && kind != "clumps") return usage_error();
  const bool clumps = kind == "clumps";
  int nx = clumps ? 20 : 40, nz = clumps ? 5 : 10, threads = 1, vector = 1, guards = 1;
  long steps = 10000;
  double skin = 2e-4;  // as the peers' neighbor 0.0002
  std::string rolling_model = "none";
  double rolling_friction = -1.0;  // < 0: not given (0.1 with a rolling model)
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    const long value = std::strtol(argv[i + 1], nullptr, 10);
    if (key == "--nx")
      nx = static_cast<int>(value);
    else if (key == "--nz")
      nz = static_cast<int>(value);
    else if (key == "--steps")
      steps = value;
    else if (key == "--threads")
      threads = static_cast<int>(value);
    else if (key == "--vector")
      vector = static_cast<int>(value);
    else if (key == "--guards")
      guards = static_cast<int>(value);
    else if (key == "--skin")
      skin = std::strtod(argv[i + 1], nullptr);
    else if (key == "--rolling-model")
      rolling_model = argv[i + 1];
    else if (key == "--rolling-friction") {
      rolling_friction = std::strtod(argv[i + 1], nullptr);
      if (!(rolling_friction >= 0.0)) return usage_error();
    } else
      return usage_error();
  }
  if (nx < 1 || nz < 1 || steps < 0 || threads < 1 || !(skin > 0.0) || (argc % 2) != 0) return usage_error();
  if (rolling_model != "none" && rolling_model != "cdt" && rolling_model != "epsd") return usage_error();
  const bool rolling = rolling_model != "none";
  if (!rolling && rolling_friction >= 0.0) return usage_error();  // --rolling-friction needs a model
  if (rolling && rolling_friction < 0.0) rolling_friction = 0.1;

  try {
    const long rss0 = peak_rss_bytes();
    // Glass: rho = 2500 kg/m^3, E = 1e7 Pa, nu = 0.3; e = 0.5, mu = 0.5; walls the same.
    const Material glass = Material::make(1e7, 0.3, 2500.0, "glass");
    const double radius = 1e-3, spacing = clumps ? 3.6e-3 : 2.2e-3, length = nx * spacing;
    World world(Vec3(0, 0, -9.81));
    Interaction interaction = Interaction::from_restitution(0.5, 0.5);
    if (rolling) interaction.set_model("rolling", rolling_model).set("rolling_friction", rolling_friction);
    world.set_interaction(glass, glass, interaction);
    world.add_plane(Vec3::Zero(), Vec3(0, 0, 1), glass);
    world.add_plane(Vec3::Zero(), Vec3(1, 0, 0), glass);
    world.add_plane(Vec3(length, 0, 0), Vec3(-1, 0, 0), glass);
    world.add_plane(Vec3::Zero(), Vec3(0, 1, 0), glass);
    world.add_plane(Vec3(0, length, 0), Vec3(0, -1, 0), glass);
    TemplatePtr body;
    if (clumps) {
      // 2 x 2 x 2 spheres at (+-0.6 mm)^3; mass and inertia summed over the members, overlaps
      // counted twice, as YADE and LAMMPS do (m = 8.38e-5 kg).
      std::vector<Vec3> centers;
      for (int c = 0; c < 8; ++c)
        centers.emplace_back(c & 1 ? 0.6e-3 : -0.6e-3, c & 2 ? 0.6e-3 : -0.6e-3, c & 4 ? 0.6e-3 : -0.6e-3);
      const std::vector<double> radii(8, radius);
      body = Template::from_spheres(centers, radii, glass,
                                    naive_sphere_sum_mass_properties(centers, radii, glass.density));
    } else {
      body = Template::sphere(radius, glass);
    }
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> perturbation(-0.01, 0.01);
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < nx; ++j)
        for (int i = 0; i < nx; ++i) {
          const Vec3 v(perturbation(rng), perturbation(rng), perturbation(rng));
          world.add_body(body, Vec3((i + 0.5) * spacing, (j + 0.5) * spacing, (k + 0.5) * spacing), quat_identity(), v);
        }
    world.set_dt(5e-6);
    world.skin = skin;
    world.threads = threads;
    world.vector_kernels = vector != 0;
    if (guards == 0) {  // the run-time guards off (their cost: docs/method.md "Run-time guards")
      world.check_finite = world.warn_overlap = world.check_scales = false;
      world.allow_initial_overlap = true;
    }

    world.step(1);  // first neighbour build and forces, outside the timed loop
    world.reset_stage_times();
    const auto start = std::chrono::steady_clock::now();
    world.step(steps);
    const double loop = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    const int n = world.n_spheres();
    // Counted without building contacts()'s records (the peak RSS is read after this), as the
    // Python script does.
    const long between = world.count_contacts().sphere_sphere;
    const long rss = peak_rss_bytes();
    std::printf("settle_%s N=%d steps=%ld broadphase=%s", kind.c_str(), n, steps, world.broadphase().name().c_str());
    if (clumps) std::printf(" clumps=%d", world.n_bodies());
    std::printf(" threads=%d driver=cpp", threads);
    if (rolling) std::printf(" rolling_model=%s rolling_friction=%g", rolling_model.c_str(), rolling_friction);
    std::printf("\n");
    std::printf("loop_s=%.3f sphere_steps_per_s=%.4g", loop, n * static_cast<double>(steps) / loop);
    if (clumps) std::printf(" clump_steps_per_s=%.4g", world.n_bodies() * static_cast<double>(steps) / loop);
    std::printf("\npeak_rss_bytes=%ld per_sphere=%.0f world_per_sphere=%.0f\n", rss, static_cast<double>(rss) / n,
                static_cast<double>(rss - rss0) / n);
    std::printf(
        "contacts_per_sphere=%.3f neighbor_rebuilds=%ld ke=%.4g J candidates_per_sphere=%.3f "
        "wall_candidates_per_sphere=%.3f\n",
        2.0 * between / n, world.neighbor_rebuilds(), world.kinetic_energy(),
        static_cast<double>(world.sphere_pair_candidates()) / n, static_cast<double>(world.wall_pair_candidates()) / n);
    const World::StageTimes& st = world.stage_times();
    std::printf(
        "stage_bodies_s=%.3f stage_broadphase_s=%.3f stage_neighbor_lists_s=%.3f stage_contacts_s=%.3f "
        "stage_output_s=%.3f stage_guards_s=%.4f\n",
        st.bodies, st.broadphase, st.neighbor_lists, st.contacts, st.output, st.guards);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "clumpdem_settle: %s\n", e.what());
    return 1;
  }
  return 0;
}
