// The kernels of sphere_kernels.hpp for AVX2: four lanes of doubles, each block of eight taken
// as two halves. Compiled with -mavx2 (and no FMA contraction); see sphere_kernels_impl.hpp.
#include <immintrin.h>

#include <cstdint>
#include <cstring>

#include "sphere_kernels.hpp"

namespace clumpdem::detail::avx2 {

namespace {

struct Avx2 {
  static constexpr int W = 4;
  using V = __m256d;
  using M = __m256d;  // all-ones lanes
  using I = __m256i;
  struct Flat {
    V r[3];
  };
  struct Soa {
    V x, y, z;
  };

  static void store(double* p, V a) { _mm256_storeu_pd(p, a); }
  // The lanes of m, packed to the front, stored at dst.
  static void compress_keys(void* dst, M m, I v) {
    std::uint64_t lanes[4];
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(lanes), v);
    const unsigned b = bits(m);
    std::uint64_t* out = static_cast<std::uint64_t*>(dst);
    int n = 0;
    for (int k = 0; k < W; ++k)
      if (b & (1u << k)) out[n++] = lanes[k];
  }
  static I lane_index(long first) {
    return _mm256_add_epi64(_mm256_set1_epi64x(first), _mm256_setr_epi64x(0, 1, 2, 3));
  }
  static V loadu(const double* p) { return _mm256_loadu_pd(p); }
  static V set1(double a) { return _mm256_set1_pd(a); }
  static V zero() { return _mm256_setzero_pd(); }
  static V add(V a, V b) { return _mm256_add_pd(a, b); }
  static V sub(V a, V b) { return _mm256_sub_pd(a, b); }
  static V mul(V a, V b) { return _mm256_mul_pd(a, b); }
  static V div(V a, V b) { return _mm256_div_pd(a, b); }
  static V sqrt(V a) { return _mm256_sqrt_pd(a); }
  static V neg(V a) { return _mm256_xor_pd(a, _mm256_set1_pd(-0.0)); }
  static V abs(V a) { return _mm256_andnot_pd(_mm256_set1_pd(-0.0), a); }
  static M gt(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
  static M lt(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
  static M ngt(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_NGT_UQ); }
  static M mand(M a, M b) { return _mm256_and_pd(a, b); }
  static unsigned bits(M m) { return static_cast<unsigned>(_mm256_movemask_pd(m)); }
  static V blend(M m, V yes, V no) { return _mm256_blendv_pd(no, yes, m); }

  static I load_keys(const std::uint64_t* p) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)); }
  static I hi32(I k) { return _mm256_srli_epi64(k, 32); }
  static I lo32(I k) { return _mm256_and_si256(k, _mm256_set1_epi64x(0xffffffffll)); }
  static I times3(I i) { return _mm256_add_epi64(_mm256_slli_epi64(i, 1), i); }
  static I times8(I i) { return _mm256_slli_epi64(i, 3); }
  static V gather(const double* base, I i) { return _mm256_i64gather_pd(base, i, 8); }
  static I gather_int(const int* base, I i) { return _mm256_cvtepi32_epi64(_mm256_i64gather_epi32(base, i, 4)); }

  // Flat: x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3.
  static Flat load3(const double* p) {
    return Flat{{_mm256_loadu_pd(p), _mm256_loadu_pd(p + 4), _mm256_loadu_pd(p + 8)}};
  }
  static void store3(double* p, const Flat& a) {
    _mm256_storeu_pd(p, a.r[0]);
    _mm256_storeu_pd(p + 4, a.r[1]);
    _mm256_storeu_pd(p + 8, a.r[2]);
  }
  static Soa transpose(const Flat& a) {
    const V t0 = _mm256_blend_pd(a.r[0], a.r[1], 0xC);   // x0 y0 x2 y2
    const V t1 = _mm256_blend_pd(a.r[1], a.r[2], 0xC);   // y1 z1 y3 z3
    const V t2 = _mm256_blend_pd(a.r[2], a.r[0], 0xC);   // z2 x3 z0 x1
    const V t2s = _mm256_permute2f128_pd(t2, t2, 0x01);  // z0 x1 z2 x3
    return Soa{_mm256_blend_pd(t0, t2s, 0xA), _mm256_shuffle_pd(t0, t1, 0x5), _mm256_shuffle_pd(t2s, t1, 0xA)};
  }
  static Flat untranspose(const Soa& a) {
    const V t0 = _mm256_shuffle_pd(a.x, a.y, 0x0);        // x0 y0 x2 y2
    const V t1 = _mm256_shuffle_pd(a.y, a.z, 0xF);        // y1 z1 y3 z3
    const V t2s = _mm256_shuffle_pd(a.z, a.x, 0xA);       // z0 x1 z2 x3
    const V t2 = _mm256_permute2f128_pd(t2s, t2s, 0x01);  // z2 x3 z0 x1
    return Flat{{_mm256_blend_pd(t0, t2, 0xC), _mm256_blend_pd(t1, t0, 0xC), _mm256_blend_pd(t2, t1, 0xC)}};
  }
  // Per-body scalars s0..s3 over the components: s0 s0 s0 s1 | s1 s1 s2 s2 | s2 s3 s3 s3.
  static Flat spread(const double* s) {
    const V v = _mm256_loadu_pd(s);
    return Flat{{_mm256_permute4x64_pd(v, 0x40), _mm256_permute4x64_pd(v, 0xA5), _mm256_permute4x64_pd(v, 0xFE)}};
  }
  // A Vec3 (g) repeated for every body.
  static Flat spread3(const double* g) {
    return Flat{{_mm256_setr_pd(g[0], g[1], g[2], g[0]), _mm256_setr_pd(g[1], g[2], g[0], g[1]),
                 _mm256_setr_pd(g[2], g[0], g[1], g[2])}};
  }
  static double hmax(V a) {
    const __m128d m2 = _mm_max_pd(_mm256_castpd256_pd128(a), _mm256_extractf128_pd(a, 1));
    return _mm_cvtsd_f64(_mm_max_sd(m2, _mm_unpackhi_pd(m2, m2)));
  }
  // Bit k set when body k has a component that is not +-0 (NaN counts).
  static unsigned nonzero_bodies(const Flat& a) {
    const V z = _mm256_setzero_pd();
    const unsigned c = static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(a.r[0], z, _CMP_NEQ_UQ))) |
                       (static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(a.r[1], z, _CMP_NEQ_UQ))) << 4) |
                       (static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(a.r[2], z, _CMP_NEQ_UQ))) << 8);
    unsigned out = 0;
    for (int k = 0; k < W; ++k)
      if (c & (7u << (3 * k))) out |= 1u << k;
    return out;
  }
  static void transpose4(V a, V b, V c, V d, V out[4]) {
    const V t0 = _mm256_unpacklo_pd(a, b), t1 = _mm256_unpackhi_pd(a, b);
    const V t2 = _mm256_unpacklo_pd(c, d), t3 = _mm256_unpackhi_pd(c, d);
    out[0] = _mm256_permute2f128_pd(t0, t2, 0x20);
    out[1] = _mm256_permute2f128_pd(t1, t3, 0x20);
    out[2] = _mm256_permute2f128_pd(t0, t2, 0x31);
    out[3] = _mm256_permute2f128_pd(t1, t3, 0x31);
  }
  // Quaternions (w x y z each) of the bodies <-> w, x, y, z across them; stored for the
  // bodies in `which` only.
  static void load_quats(const double* q, V out[4]) {
    transpose4(_mm256_loadu_pd(q), _mm256_loadu_pd(q + 4), _mm256_loadu_pd(q + 8), _mm256_loadu_pd(q + 12), out);
  }
  static void store_quats(double* q, const V c[4], unsigned which) {
    V out[4];
    transpose4(c[0], c[1], c[2], c[3], out);
    for (int k = 0; k < W; ++k)
      if (which & (1u << k)) _mm256_storeu_pd(q + 4 * k, out[k]);
  }
};

#include "sphere_kernels_impl.hpp"

using K = Kernels<Avx2>;

}  // namespace

double kick_drift_spheres8(const SphereBlock& b, const double gravity[3], double h, bool second_kick, bool clear) {
  SphereBlock hi{b.force + 12,
                 b.torque + 12,
                 b.inv_mass + 4,
                 b.inv_inertia + 4,
                 b.rebuild_position + 12,
                 b.velocity + 12,
                 b.angular_momentum + 12,
                 b.position + 12,
                 b.sphere_position + 12,
                 b.contact_velocity + 12,
                 b.contact_angular_velocity + 12,
                 b.orientation + 16};
  const double m0 = K::kick_drift(b, gravity, h, second_kick, clear);
  const double m1 = K::kick_drift(hi, gravity, h, second_kick, clear);
  return m0 > m1 ? m0 : m1;
}

unsigned sphere_walls8(const WallBlock& b, const PairLaw& law, double dt) {
  double t[2][12];
  const unsigned bits = K::walls<0>(b, law, dt, t[0]) | (K::walls<4>(b, law, dt, t[1]) << 4);
  for (int h = 0; h < 2; ++h)
    for (int c = 0; c < 3; ++c)
      for (int q = 0; q < 4; ++q) b.torque[8 * c + 4 * h + q] = t[h][4 * c + q];
  return bits;
}

unsigned sphere_pair_geometry8(const PairBlock& b, long first, TouchingPairs& out) {
  return K::pair_geometry<0>(b, first, out) | (K::pair_geometry<4>(b, first + 4, out) << 4);
}

void sphere_pair_law8(const PairBlock& arrays, const PairLaw& law, double dt, TouchingPairs& pairs, int offset) {
  K::pair_law(arrays, law, dt, pairs, offset);
  K::pair_law(arrays, law, dt, pairs, offset + 4);
}

}  // namespace clumpdem::detail::avx2
