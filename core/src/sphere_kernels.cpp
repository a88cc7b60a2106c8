// AVX2 kernels of sphere_kernels.hpp. Vec3 arrays are read as they are stored (x y z x y z
// ...): four bodies are three 256-bit registers, on which the componentwise updates run
// directly; the quaternion leapfrog, which mixes components, runs on transposed copies.
#include "sphere_kernels.hpp"

#if defined(__GNUC__) && defined(__x86_64__)
#define CLUMPDEM_AVX2_KERNELS 1
#include <immintrin.h>
#endif

namespace clumpdem::detail {

#ifndef CLUMPDEM_AVX2_KERNELS

bool sphere_kernels_available() { return false; }
double kick_drift_spheres4(const SphereBlock&, const double*, double, bool) { return 0.0; }

#else

bool sphere_kernels_available() { return __builtin_cpu_supports("avx2"); }

namespace {

#define CLUMPDEM_AVX2 __attribute__((target("avx2"), always_inline)) inline

// Three registers of four bodies' Vec3s (x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3).
struct Flat {
  __m256d r[3];
};

CLUMPDEM_AVX2 Flat load(const double* p) {
  return Flat{{_mm256_loadu_pd(p), _mm256_loadu_pd(p + 4), _mm256_loadu_pd(p + 8)}};
}
CLUMPDEM_AVX2 void store(double* p, const Flat& a) {
  _mm256_storeu_pd(p, a.r[0]);
  _mm256_storeu_pd(p + 4, a.r[1]);
  _mm256_storeu_pd(p + 8, a.r[2]);
}
CLUMPDEM_AVX2 Flat add(const Flat& a, const Flat& b) {
  return Flat{{_mm256_add_pd(a.r[0], b.r[0]), _mm256_add_pd(a.r[1], b.r[1]), _mm256_add_pd(a.r[2], b.r[2])}};
}
CLUMPDEM_AVX2 Flat sub(const Flat& a, const Flat& b) {
  return Flat{{_mm256_sub_pd(a.r[0], b.r[0]), _mm256_sub_pd(a.r[1], b.r[1]), _mm256_sub_pd(a.r[2], b.r[2])}};
}
CLUMPDEM_AVX2 Flat mul(const Flat& a, const Flat& b) {
  return Flat{{_mm256_mul_pd(a.r[0], b.r[0]), _mm256_mul_pd(a.r[1], b.r[1]), _mm256_mul_pd(a.r[2], b.r[2])}};
}
CLUMPDEM_AVX2 Flat mul(const Flat& a, __m256d s) {
  return Flat{{_mm256_mul_pd(a.r[0], s), _mm256_mul_pd(a.r[1], s), _mm256_mul_pd(a.r[2], s)}};
}
// Per-body scalars s0..s3 spread over the components: s0 s0 s0 s1 | s1 s1 s2 s2 | s2 s3 s3 s3.
CLUMPDEM_AVX2 Flat spread(const double* s) {
  const __m256d v = _mm256_loadu_pd(s);
  return Flat{{_mm256_permute4x64_pd(v, 0x40), _mm256_permute4x64_pd(v, 0xA5), _mm256_permute4x64_pd(v, 0xFE)}};
}

// Flat <-> x, y, z of the four bodies.
struct Soa {
  __m256d x, y, z;
};
CLUMPDEM_AVX2 Soa transpose(const Flat& a) {
  const __m256d t0 = _mm256_blend_pd(a.r[0], a.r[1], 0xC);                    // x0 y0 x2 y2
  const __m256d t1 = _mm256_blend_pd(a.r[1], a.r[2], 0xC);                    // y1 z1 y3 z3
  const __m256d t2 = _mm256_blend_pd(a.r[2], a.r[0], 0xC);                    // z2 x3 z0 x1
  const __m256d t2s = _mm256_permute2f128_pd(t2, t2, 0x01);                   // z0 x1 z2 x3
  return Soa{_mm256_blend_pd(t0, t2s, 0xA), _mm256_shuffle_pd(t0, t1, 0x5), _mm256_shuffle_pd(t2s, t1, 0xA)};
}

// Four quaternions (w x y z each) <-> their components across the bodies.
struct Quat4 {
  __m256d c[4];
};
CLUMPDEM_AVX2 Quat4 transpose4(__m256d a, __m256d b, __m256d c, __m256d d) {
  const __m256d t0 = _mm256_unpacklo_pd(a, b);  // a0 b0 a2 b2
  const __m256d t1 = _mm256_unpackhi_pd(a, b);  // a1 b1 a3 b3
  const __m256d t2 = _mm256_unpacklo_pd(c, d);  // c0 d0 c2 d2
  const __m256d t3 = _mm256_unpackhi_pd(c, d);  // c1 d1 c3 d3
  return Quat4{{_mm256_permute2f128_pd(t0, t2, 0x20), _mm256_permute2f128_pd(t1, t3, 0x20),
                _mm256_permute2f128_pd(t0, t2, 0x31), _mm256_permute2f128_pd(t1, t3, 0x31)}};
}

// 1 / sqrt(x) as inverse_sqrt_near_one() in world.cpp: the series 1 - e (1/2 - 3/8 e) when
// |e| = |x - 1| < 1e-6, else the division.
CLUMPDEM_AVX2 __m256d inverse_sqrt_near_one(__m256d x) {
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d e = _mm256_sub_pd(x, one);
  const __m256d series =
      _mm256_sub_pd(one, _mm256_mul_pd(e, _mm256_sub_pd(_mm256_set1_pd(0.5), _mm256_mul_pd(_mm256_set1_pd(0.375), e))));
  const __m256d exact = _mm256_div_pd(one, _mm256_sqrt_pd(x));
  const __m256d abs_e = _mm256_andnot_pd(_mm256_set1_pd(-0.0), e);
  return _mm256_blendv_pd(exact, series, _mm256_cmp_pd(abs_e, _mm256_set1_pd(1e-6), _CMP_LT_OQ));
}

// Components of a Flat that are not +-0 (NaN counts), as a 12-bit mask (bit 3 k + c: body k,
// component c).
CLUMPDEM_AVX2 int nonzero_bits(const Flat& a) {
  const __m256d zero = _mm256_setzero_pd();
  return _mm256_movemask_pd(_mm256_cmp_pd(a.r[0], zero, _CMP_NEQ_UQ)) |
         (_mm256_movemask_pd(_mm256_cmp_pd(a.r[1], zero, _CMP_NEQ_UQ)) << 4) |
         (_mm256_movemask_pd(_mm256_cmp_pd(a.r[2], zero, _CMP_NEQ_UQ)) << 8);
}

// |q|^2 as Eigen forms it for a Vector4d, in two lanes: (w^2 + y^2) + (x^2 + z^2).
CLUMPDEM_AVX2 __m256d norm_sq(__m256d w, __m256d x, __m256d y, __m256d z) {
  return _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(w, w), _mm256_mul_pd(y, y)),
                       _mm256_add_pd(_mm256_mul_pd(x, x), _mm256_mul_pd(z, z)));
}

}  // namespace

__attribute__((target("avx2"))) double kick_drift_spheres4(const SphereBlock& p, const double gravity[3], double h,
                                                           bool second_kick) {
  const double hh_s = 0.5 * h;
  const __m256d hh = _mm256_set1_pd(hh_s), hv = _mm256_set1_pd(h);
  const Flat g{{_mm256_setr_pd(gravity[0], gravity[1], gravity[2], gravity[0]),
                _mm256_setr_pd(gravity[1], gravity[2], gravity[0], gravity[1]),
                _mm256_setr_pd(gravity[2], gravity[0], gravity[1], gravity[2])}};
  const Flat im = spread(p.inv_mass), ii = spread(p.inv_inertia);
  const Flat f = load(p.force), t = load(p.torque);
  const Flat t_hh = mul(t, hh);

  // Second half kick of the previous step, then the first of this one: v, L.
  const Flat a = add(mul(f, im), g);
  const Flat a_hh = mul(a, hh);
  Flat v = load(p.velocity), l_now = load(p.angular_momentum);
  if (second_kick) {
    v = add(v, a_hh);
    l_now = add(l_now, t_hh);
  }
  v = add(v, a_hh);
  store(p.velocity, v);
  const Flat l_half = add(l_now, t_hh);
  store(p.angular_momentum, l_half);

  // Drift; the contact-law velocities at t + h.
  const Flat x = add(load(p.position), mul(v, hv));
  store(p.position, x);
  store(p.sphere_position, x);
  store(p.contact_velocity, add(v, a_hh));
  store(p.contact_angular_velocity, mul(add(l_half, t_hh), ii));

  // Largest squared displacement since the rebuild.
  const Flat d = sub(x, load(p.rebuild_position));
  const Soa ds = transpose(mul(d, d));
  const __m256d moved = _mm256_add_pd(_mm256_add_pd(ds.x, ds.y), ds.z);
  const __m128d m2 = _mm_max_pd(_mm256_castpd256_pd128(moved), _mm256_extractf128_pd(moved, 1));
  const double moved_max = _mm_cvtsd_f64(_mm_max_sd(m2, _mm_unpackhi_pd(m2, m2)));

  // Bodies that turn (L(t) or L(t + h/2) non-zero) get the isotropic leapfrog; the others
  // keep their quaternion.
  const int bits = nonzero_bits(l_now) | nonzero_bits(l_half);
  if (bits == 0) return moved_max;
  // a = w(t) h / 4, b = w(t + h/2) h / 2, s = 1 / sqrt(1 + |a|^2),
  // C = (1 - s b.a, s (b + b x a)), q <- C q / sqrt(|C|^2 |q|^2).
  const Soa av = transpose(mul(mul(l_now, ii), _mm256_set1_pd(0.25 * h)));
  const Soa bv = transpose(mul(mul(l_half, ii), _mm256_set1_pd(0.5 * h)));
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d a_sq = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(av.x, av.x), _mm256_mul_pd(av.y, av.y)),
                                     _mm256_mul_pd(av.z, av.z));
  const __m256d s = inverse_sqrt_near_one(_mm256_add_pd(one, a_sq));
  const __m256d cx = _mm256_sub_pd(_mm256_mul_pd(bv.y, av.z), _mm256_mul_pd(bv.z, av.y));
  const __m256d cy = _mm256_sub_pd(_mm256_mul_pd(bv.z, av.x), _mm256_mul_pd(bv.x, av.z));
  const __m256d cz = _mm256_sub_pd(_mm256_mul_pd(bv.x, av.y), _mm256_mul_pd(bv.y, av.x));
  const __m256d b_dot_a = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(bv.x, av.x), _mm256_mul_pd(bv.y, av.y)),
                                        _mm256_mul_pd(bv.z, av.z));
  const __m256d c0 = _mm256_sub_pd(one, _mm256_mul_pd(s, b_dot_a));
  const __m256d c1 = _mm256_mul_pd(s, _mm256_add_pd(bv.x, cx));
  const __m256d c2 = _mm256_mul_pd(s, _mm256_add_pd(bv.y, cy));
  const __m256d c3 = _mm256_mul_pd(s, _mm256_add_pd(bv.z, cz));

  double* qp = p.orientation;
  const __m256d q_in[4] = {_mm256_loadu_pd(qp), _mm256_loadu_pd(qp + 4), _mm256_loadu_pd(qp + 8),
                           _mm256_loadu_pd(qp + 12)};
  const Quat4 q = transpose4(q_in[0], q_in[1], q_in[2], q_in[3]);
  const __m256d q0 = q.c[0], q1 = q.c[1], q2 = q.c[2], q3 = q.c[3];
  // quat_mul(C, q), term by term in types.hpp's order.
  const __m256d r0 = _mm256_sub_pd(
      _mm256_sub_pd(_mm256_sub_pd(_mm256_mul_pd(c0, q0), _mm256_mul_pd(c1, q1)), _mm256_mul_pd(c2, q2)),
      _mm256_mul_pd(c3, q3));
  const __m256d r1 = _mm256_sub_pd(
      _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(c0, q1), _mm256_mul_pd(c1, q0)), _mm256_mul_pd(c2, q3)),
      _mm256_mul_pd(c3, q2));
  const __m256d r2 = _mm256_add_pd(
      _mm256_add_pd(_mm256_sub_pd(_mm256_mul_pd(c0, q2), _mm256_mul_pd(c1, q3)), _mm256_mul_pd(c2, q0)),
      _mm256_mul_pd(c3, q1));
  const __m256d r3 = _mm256_add_pd(
      _mm256_sub_pd(_mm256_add_pd(_mm256_mul_pd(c0, q3), _mm256_mul_pd(c1, q2)), _mm256_mul_pd(c2, q1)),
      _mm256_mul_pd(c3, q0));
  const __m256d scale = inverse_sqrt_near_one(_mm256_mul_pd(norm_sq(c0, c1, c2, c3), norm_sq(q0, q1, q2, q3)));
  const Quat4 out = transpose4(_mm256_mul_pd(r0, scale), _mm256_mul_pd(r1, scale), _mm256_mul_pd(r2, scale),
                               _mm256_mul_pd(r3, scale));
  for (int k = 0; k < 4; ++k)
    if (bits & (7 << (3 * k))) _mm256_storeu_pd(qp + 4 * k, out.c[k]);
  return moved_max;
}

#endif

}  // namespace clumpdem::detail
