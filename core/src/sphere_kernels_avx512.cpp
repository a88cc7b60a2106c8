// The kernels of sphere_kernels.hpp for AVX-512 (F, VL, DQ): eight lanes of doubles, one block
// per call. Compiled with -mavx512f -mavx512vl -mavx512dq (and no FMA contraction); see
// sphere_kernels_impl.hpp.
// GCC 12's AVX-512 headers trip -Wuninitialized on their own placeholder operands.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>

#include <cstdint>
#include <cstring>

#include "sphere_kernels.hpp"

namespace clumpdem::detail::avx512 {

namespace {

struct Avx512 {
  static constexpr int W = 8;
  using V = __m512d;
  using M = __mmask8;
  using I = __m512i;
  struct Flat {
    V r[3];
  };
  struct Soa {
    V x, y, z;
  };

  static void store(double* p, V a) { _mm512_storeu_pd(p, a); }
  // The lanes of m, packed to the front, stored at dst (all W written: dst needs the room).
  static void compress_keys(void* dst, M m, I v) { _mm512_storeu_si512(dst, _mm512_maskz_compress_epi64(m, v)); }
  static I lane_index(long first) {
    return _mm512_add_epi64(_mm512_set1_epi64(first), _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7));
  }
  static V loadu(const double* p) { return _mm512_loadu_pd(p); }
  static V set1(double a) { return _mm512_set1_pd(a); }
  static V zero() { return _mm512_setzero_pd(); }
  static V add(V a, V b) { return _mm512_add_pd(a, b); }
  static V sub(V a, V b) { return _mm512_sub_pd(a, b); }
  static V mul(V a, V b) { return _mm512_mul_pd(a, b); }
  static V div(V a, V b) { return _mm512_div_pd(a, b); }
  static V sqrt(V a) { return _mm512_sqrt_pd(a); }
  static V neg(V a) { return _mm512_xor_pd(a, _mm512_set1_pd(-0.0)); }
  static V abs(V a) { return _mm512_andnot_pd(_mm512_set1_pd(-0.0), a); }
  static M gt(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ); }
  static M lt(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
  static M ngt(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_NGT_UQ); }
  static M mand(M a, M b) { return static_cast<M>(a & b); }
  static unsigned bits(M m) { return static_cast<unsigned>(m); }
  static V blend(M m, V yes, V no) { return _mm512_mask_blend_pd(m, no, yes); }

  static I load_keys(const std::uint64_t* p) { return _mm512_loadu_si512(p); }
  static I hi32(I k) { return _mm512_srli_epi64(k, 32); }
  static I lo32(I k) { return _mm512_and_si512(k, _mm512_set1_epi64(0xffffffffll)); }
  static I times3(I i) { return _mm512_add_epi64(_mm512_slli_epi64(i, 1), i); }
  static I times8(I i) { return _mm512_slli_epi64(i, 3); }
  static V gather(const double* base, I i) { return _mm512_i64gather_pd(i, base, 8); }
  static I gather_int(const int* base, I i) { return _mm512_cvtepi32_epi64(_mm512_i64gather_epi32(i, base, 4)); }

  static V permute2(V a, const long long (&idx)[8], V b) {
    return _mm512_permutex2var_pd(a, _mm512_loadu_si512(idx), b);
  }
  // (permutex2var of a with itself rather than permutexvar, whose GCC 12 header trips
  // -Wuninitialized.)
  static V permute(const long long (&idx)[8], V a) { return permute2(a, idx, a); }

  // Flat: x0 y0 z0 x1 y1 z1 x2 y2 | z2 x3 y3 z3 x4 y4 z4 x5 | y5 z5 x6 y6 z6 x7 y7 z7.
  // In permute2(a, idx, b), idx 0..7 picks a's lanes and 8..15 b's.
  static Flat load3(const double* p) {
    return Flat{{_mm512_loadu_pd(p), _mm512_loadu_pd(p + 8), _mm512_loadu_pd(p + 16)}};
  }
  static void store3(double* p, const Flat& a) {
    _mm512_storeu_pd(p, a.r[0]);
    _mm512_storeu_pd(p + 8, a.r[1]);
    _mm512_storeu_pd(p + 16, a.r[2]);
  }
  static Soa transpose(const Flat& a) {
    static constexpr long long x1[8] = {0, 3, 6, 9, 12, 15, 0, 0}, x2[8] = {0, 1, 2, 3, 4, 5, 10, 13};
    static constexpr long long y1[8] = {1, 4, 7, 10, 13, 0, 0, 0}, y2[8] = {0, 1, 2, 3, 4, 8, 11, 14};
    static constexpr long long z1[8] = {2, 5, 8, 11, 14, 0, 0, 0}, z2[8] = {0, 1, 2, 3, 4, 9, 12, 15};
    return Soa{permute2(permute2(a.r[0], x1, a.r[1]), x2, a.r[2]), permute2(permute2(a.r[0], y1, a.r[1]), y2, a.r[2]),
               permute2(permute2(a.r[0], z1, a.r[1]), z2, a.r[2])};
  }
  static Flat untranspose(const Soa& a) {
    static constexpr long long a1[8] = {0, 8, 0, 1, 9, 0, 2, 10}, a2[8] = {0, 1, 8, 3, 4, 9, 6, 7};
    static constexpr long long b1[8] = {0, 3, 11, 0, 4, 12, 0, 5}, b2[8] = {10, 1, 2, 11, 4, 5, 12, 7};
    static constexpr long long c1[8] = {13, 0, 6, 14, 0, 7, 15, 0}, c2[8] = {0, 13, 2, 3, 14, 5, 6, 15};
    return Flat{{permute2(permute2(a.x, a1, a.y), a2, a.z), permute2(permute2(a.x, b1, a.y), b2, a.z),
                 permute2(permute2(a.x, c1, a.y), c2, a.z)}};
  }
  // Per-body scalars s0..s7 over the components.
  static Flat spread(const double* s) {
    static constexpr long long i0[8] = {0, 0, 0, 1, 1, 1, 2, 2}, i1[8] = {2, 3, 3, 3, 4, 4, 4, 5},
                               i2[8] = {5, 5, 6, 6, 6, 7, 7, 7};
    const V v = _mm512_loadu_pd(s);
    return Flat{{permute(i0, v), permute(i1, v), permute(i2, v)}};
  }
  // A Vec3 (g) repeated for every body.
  static Flat spread3(const double* g) {
    const V v = _mm512_setr_pd(g[0], g[1], g[2], 0, 0, 0, 0, 0);
    static constexpr long long i0[8] = {0, 1, 2, 0, 1, 2, 0, 1}, i1[8] = {2, 0, 1, 2, 0, 1, 2, 0},
                               i2[8] = {1, 2, 0, 1, 2, 0, 1, 2};
    return Flat{{permute(i0, v), permute(i1, v), permute(i2, v)}};
  }
  static double hmax(V a) { return _mm512_reduce_max_pd(a); }
  // Bit k set when body k has a component that is not +-0 (NaN counts).
  static unsigned nonzero_bodies(const Flat& a) {
    const V z = _mm512_setzero_pd();
    const unsigned c = static_cast<unsigned>(_mm512_cmp_pd_mask(a.r[0], z, _CMP_NEQ_UQ)) |
                       (static_cast<unsigned>(_mm512_cmp_pd_mask(a.r[1], z, _CMP_NEQ_UQ)) << 8) |
                       (static_cast<unsigned>(_mm512_cmp_pd_mask(a.r[2], z, _CMP_NEQ_UQ)) << 16);
    unsigned out = 0;
    for (int k = 0; k < W; ++k)
      if (c & (7u << (3 * k))) out |= 1u << k;
    return out;
  }
  // Quaternions (w x y z each; two per register) <-> w, x, y, z across the bodies; stored for
  // the bodies in `which` only.
  static void load_quats(const double* q, V out[4]) {
    static constexpr long long wx[8] = {0, 4, 8, 12, 1, 5, 9, 13}, yz[8] = {2, 6, 10, 14, 3, 7, 11, 15};
    static constexpr long long lo[8] = {0, 1, 2, 3, 8, 9, 10, 11}, hi[8] = {4, 5, 6, 7, 12, 13, 14, 15};
    const V q0 = _mm512_loadu_pd(q), q1 = _mm512_loadu_pd(q + 8), q2 = _mm512_loadu_pd(q + 16),
            q3 = _mm512_loadu_pd(q + 24);
    const V a = permute2(q0, wx, q1), b = permute2(q2, wx, q3);  // w0..w3 x0..x3, w4..w7 x4..x7
    const V c = permute2(q0, yz, q1), d = permute2(q2, yz, q3);  // y0..y3 z0..z3, y4..y7 z4..z7
    out[0] = permute2(a, lo, b);
    out[1] = permute2(a, hi, b);
    out[2] = permute2(c, lo, d);
    out[3] = permute2(c, hi, d);
  }
  static void store_quats(double* q, const V c[4], unsigned which) {
    for (int m = 0; m < 4; ++m) {
      const long long e = 2 * m, o = 2 * m + 1;
      const long long pick[8] = {e, 8 + e, 0, 0, o, 8 + o, 0, 0};
      const V wx = permute2(c[0], pick, c[1]), yz = permute2(c[2], pick, c[3]);
      static constexpr long long join[8] = {0, 1, 8, 9, 4, 5, 12, 13};
      const V out = permute2(wx, join, yz);
      const __mmask8 mask = static_cast<__mmask8>(((which >> e) & 1u ? 0x0F : 0) | ((which >> o) & 1u ? 0xF0 : 0));
      _mm512_mask_storeu_pd(q + 8 * m, mask, out);
    }
  }
};

#include "sphere_kernels_impl.hpp"

using K = Kernels<Avx512>;

}  // namespace

double kick_drift_spheres8(const SphereBlock& b, const double gravity[3], double h, bool second_kick, bool clear) {
  return K::kick_drift(b, gravity, h, second_kick, clear);
}

unsigned sphere_walls8(const WallBlock& b, const PairLaw& law, double dt) { return K::walls<0>(b, law, dt, b.torque); }

unsigned sphere_pair_geometry8(const PairBlock& b, long first, TouchingPairs& out) {
  return K::pair_geometry<0>(b, first, out);
}

void sphere_pair_law8(const PairBlock& arrays, const PairLaw& law, double dt, TouchingPairs& pairs, int offset) {
  K::pair_law(arrays, law, dt, pairs, offset);
}

}  // namespace clumpdem::detail::avx512
