// Run-time choice of the vector kernels (sphere_kernels.hpp): AVX-512 where the processor has
// it (F, VL and DQ), else AVX2, else none.
#include "sphere_kernels.hpp"

#include <cstdlib>
#include <string>

namespace clumpdem::detail {

namespace {

enum class Isa { none, avx2, avx512 };

// The environment variable CLUMPDEM_VECTOR_KERNELS = "avx2" or "none" caps the choice (for
// tests, and to compare the paths on one machine).
Isa detect() {
#if defined(CLUMPDEM_VECTOR_KERNELS) && (defined(__GNUC__) || defined(__clang__))
  const char* cap = std::getenv("CLUMPDEM_VECTOR_KERNELS");
  const std::string limit = cap ? cap : "";
  if (limit == "none") return Isa::none;
  __builtin_cpu_init();
  if (limit != "avx2" && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
      __builtin_cpu_supports("avx512dq"))
    return Isa::avx512;
  if (__builtin_cpu_supports("avx2")) return Isa::avx2;
#endif
  return Isa::none;
}

Isa isa() {
  static const Isa chosen = detect();
  return chosen;
}

}  // namespace

const char* sphere_kernels_isa() {
  switch (isa()) {
    case Isa::avx512:
      return "avx512";
    case Isa::avx2:
      return "avx2";
    default:
      return "";
  }
}

#ifdef CLUMPDEM_VECTOR_KERNELS
double kick_drift_spheres8(const SphereBlock& block, const double gravity[3], double h, bool second_kick, bool clear) {
  return isa() == Isa::avx512 ? avx512::kick_drift_spheres8(block, gravity, h, second_kick, clear)
                              : avx2::kick_drift_spheres8(block, gravity, h, second_kick, clear);
}

unsigned sphere_walls8(const WallBlock& block, const PairLaw& law, double dt) {
  return isa() == Isa::avx512 ? avx512::sphere_walls8(block, law, dt) : avx2::sphere_walls8(block, law, dt);
}

unsigned sphere_pair_geometry8(const PairBlock& block, long first, TouchingPairs& out) {
  return isa() == Isa::avx512 ? avx512::sphere_pair_geometry8(block, first, out)
                              : avx2::sphere_pair_geometry8(block, first, out);
}

void sphere_pair_law8(const PairBlock& arrays, const PairLaw& law, double dt, TouchingPairs& pairs, int offset) {
  if (isa() == Isa::avx512)
    avx512::sphere_pair_law8(arrays, law, dt, pairs, offset);
  else
    avx2::sphere_pair_law8(arrays, law, dt, pairs, offset);
}
#else
double kick_drift_spheres8(const SphereBlock&, const double*, double, bool, bool) { return 0.0; }
unsigned sphere_walls8(const WallBlock&, const PairLaw&, double) { return 0; }
unsigned sphere_pair_geometry8(const PairBlock&, long, TouchingPairs&) { return 0; }
void sphere_pair_law8(const PairBlock&, const PairLaw&, double, TouchingPairs&, int) {}
#endif

}  // namespace clumpdem::detail
