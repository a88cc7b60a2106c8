// AVX2 kernels of sphere_kernels.hpp. Vec3 arrays are read as they are stored (x y z x y z
// ...): four bodies are three 256-bit registers, on which the componentwise updates run
// directly; the quaternion leapfrog, which mixes components, runs on transposed copies.
#include "sphere_kernels.hpp"

#include <cstring>

#if defined(__GNUC__) && defined(__x86_64__)
#define CLUMPDEM_AVX2_KERNELS 1
#include <immintrin.h>
#endif

namespace clumpdem::detail {

#ifndef CLUMPDEM_AVX2_KERNELS

bool sphere_kernels_available() { return false; }
double kick_drift_spheres4(const SphereBlock&, const double*, double, bool) { return 0.0; }
int sphere_pairs4(const PairBlock&, const PairLaw&) { return 0; }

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


namespace {

CLUMPDEM_AVX2 Flat untranspose(const Soa& a) {
  const __m256d t0 = _mm256_shuffle_pd(a.x, a.y, 0x0);        // x0 y0 x2 y2
  const __m256d t1 = _mm256_shuffle_pd(a.y, a.z, 0xF);        // y1 z1 y3 z3
  const __m256d t2s = _mm256_shuffle_pd(a.z, a.x, 0xA);       // z0 x1 z2 x3
  const __m256d t2 = _mm256_permute2f128_pd(t2s, t2s, 0x01);  // z2 x3 z0 x1
  return Flat{{_mm256_blend_pd(t0, t2, 0xC), _mm256_blend_pd(t1, t0, 0xC), _mm256_blend_pd(t2, t1, 0xC)}};
}

// Components of the Vec3s at base + 3 index (index: four 64-bit lanes).
CLUMPDEM_AVX2 Soa gather3(const double* base, __m256i index) {
  const __m256i i3 = _mm256_add_epi64(_mm256_slli_epi64(index, 1), index);
  return Soa{_mm256_i64gather_pd(base, i3, 8), _mm256_i64gather_pd(base + 1, i3, 8),
             _mm256_i64gather_pd(base + 2, i3, 8)};
}

CLUMPDEM_AVX2 __m256d dot(const Soa& a, const Soa& b) {
  return _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(a.x, b.x), _mm256_mul_pd(a.y, b.y)), _mm256_mul_pd(a.z, b.z));
}
CLUMPDEM_AVX2 Soa cross(const Soa& a, const Soa& b) {
  return Soa{_mm256_sub_pd(_mm256_mul_pd(a.y, b.z), _mm256_mul_pd(a.z, b.y)),
             _mm256_sub_pd(_mm256_mul_pd(a.z, b.x), _mm256_mul_pd(a.x, b.z)),
             _mm256_sub_pd(_mm256_mul_pd(a.x, b.y), _mm256_mul_pd(a.y, b.x))};
}
CLUMPDEM_AVX2 Soa add(const Soa& a, const Soa& b) {
  return Soa{_mm256_add_pd(a.x, b.x), _mm256_add_pd(a.y, b.y), _mm256_add_pd(a.z, b.z)};
}
CLUMPDEM_AVX2 Soa sub(const Soa& a, const Soa& b) {
  return Soa{_mm256_sub_pd(a.x, b.x), _mm256_sub_pd(a.y, b.y), _mm256_sub_pd(a.z, b.z)};
}
CLUMPDEM_AVX2 Soa scale(__m256d s, const Soa& a) {
  return Soa{_mm256_mul_pd(s, a.x), _mm256_mul_pd(s, a.y), _mm256_mul_pd(s, a.z)};
}
CLUMPDEM_AVX2 Soa select(__m256d mask, const Soa& yes, const Soa& no) {
  return Soa{_mm256_blendv_pd(no.x, yes.x, mask), _mm256_blendv_pd(no.y, yes.y, mask),
             _mm256_blendv_pd(no.z, yes.z, mask)};
}

}  // namespace

// The order of every operation is that of world.cpp's sphere_contact() and slot update and of
// contact_law.hpp's evaluate_contact(); each branch there is a select here.
__attribute__((target("avx2"))) int sphere_pairs4(const PairBlock& p, const PairLaw& law) {
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
  const __m256i keys = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p.key));
  const __m256i si = _mm256_srli_epi64(keys, 32);
  const __m256i sj = _mm256_and_si256(keys, _mm256_set1_epi64x(0xffffffffll));
  // Geometry: overlap and unit normal from i to j.
  const Soa xi = gather3(p.sphere_position, si), xj = gather3(p.sphere_position, sj);
  const __m256d ri = _mm256_i64gather_pd(p.sphere_radius, si, 8), rj = _mm256_i64gather_pd(p.sphere_radius, sj, 8);
  const Soa d = sub(xj, xi);
  const __m256d reach = _mm256_add_pd(ri, rj);
  const __m256d dist_sq = dot(d, d);
  const __m256d near = _mm256_cmp_pd(dist_sq, _mm256_mul_pd(_mm256_mul_pd(reach, reach), _mm256_set1_pd(1.0 + 1e-9)),
                                     _CMP_NGT_UQ);
  const __m256d dist = _mm256_sqrt_pd(dist_sq);
  const __m256d overlap = _mm256_sub_pd(reach, dist);
  const __m256d touch = _mm256_and_pd(near, _mm256_cmp_pd(overlap, zero, _CMP_GT_OQ));
  const int bits = _mm256_movemask_pd(touch);
  std::uint32_t flags = 0;
  for (int k = 0; k < 4; ++k) flags |= static_cast<std::uint32_t>((bits >> k) & 1) << (8 * k);
  std::memcpy(p.touching, &flags, 4);
  if (bits == 0) {
    for (int k = 0; k < 12; k += 4) _mm256_storeu_pd(p.xi + k, zero);
    return 0;
  }
  const Soa n = select(_mm256_cmp_pd(dist, zero, _CMP_GT_OQ),
                       Soa{_mm256_div_pd(d.x, dist), _mm256_div_pd(d.y, dist), _mm256_div_pd(d.z, dist)},
                       Soa{zero, zero, one});
  // Contact point, effective mass and radius, the relative surface velocity (j's minus i's).
  const Soa point = add(xi, scale(_mm256_sub_pd(ri, _mm256_mul_pd(_mm256_set1_pd(0.5), overlap)), n));
  __m256i ba = si, bb = sj;
  if (p.sphere_body) {
    ba = _mm256_cvtepi32_epi64(_mm256_i64gather_epi32(p.sphere_body, si, 4));
    bb = _mm256_cvtepi32_epi64(_mm256_i64gather_epi32(p.sphere_body, sj, 4));
  }
  const __m256d m_star = _mm256_div_pd(
      one, _mm256_add_pd(_mm256_i64gather_pd(p.inv_mass, ba, 8), _mm256_i64gather_pd(p.inv_mass, bb, 8)));
  const __m256d r_star = _mm256_div_pd(_mm256_mul_pd(ri, rj), _mm256_add_pd(ri, rj));
  // A plain sphere's centre is its body's position.
  const Soa va = add(gather3(p.contact_velocity, ba), cross(gather3(p.contact_angular_velocity, ba), sub(point, xi)));
  const Soa vb = add(gather3(p.contact_velocity, bb), cross(gather3(p.contact_angular_velocity, bb), sub(point, xj)));
  const Soa v = sub(vb, va);

  // evaluate_contact(): normal force.
  const __m256d vn = dot(v, n);
  const __m256d root_rd = _mm256_sqrt_pd(_mm256_mul_pd(r_star, overlap));
  const __m256d s_n = _mm256_mul_pd(_mm256_set1_pd(2.0 * law.e_star), root_rd);
  const __m256d root_ms_n = _mm256_sqrt_pd(_mm256_mul_pd(m_star, s_n));
  __m256d fn = _mm256_sub_pd(_mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(2.0 / 3.0), s_n), overlap),
                             _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(2.0 * law.zeta_n), root_ms_n), vn));
  if (law.clamp_normal_force) fn = _mm256_blendv_pd(fn, zero, _mm256_cmp_pd(fn, zero, _CMP_LT_OQ));
  // Tangential history, rotated into the tangent plane with its magnitude kept.
  Soa x = transpose(load(p.xi));
  const __m256d xi_sq = dot(x, x);
  const Soa xp = sub(x, scale(dot(x, n), n));
  const __m256d proj_sq = dot(xp, xp);
  const Soa xr = select(_mm256_cmp_pd(proj_sq, zero, _CMP_GT_OQ),
                        scale(_mm256_sqrt_pd(_mm256_div_pd(xi_sq, proj_sq)), xp), xp);
  x = select(_mm256_cmp_pd(xi_sq, zero, _CMP_GT_OQ), xr, x);
  const Soa vt = sub(v, scale(vn, n));
  x = add(x, scale(_mm256_set1_pd(law.dt), vt));
  // Mindlin spring and dashpot, the Coulomb cap.
  const __m256d s_t = _mm256_mul_pd(_mm256_set1_pd(8.0 * law.g_star), root_rd);
  const __m256d root_ms_t = law.tangential_root_ratio > 0.0
                                ? _mm256_mul_pd(_mm256_set1_pd(law.tangential_root_ratio), root_ms_n)
                                : _mm256_sqrt_pd(_mm256_mul_pd(m_star, s_t));
  const __m256d minus = _mm256_set1_pd(-0.0);
  Soa ft = sub(scale(_mm256_xor_pd(s_t, minus), x), scale(_mm256_mul_pd(_mm256_set1_pd(2.0 * law.zeta_t), root_ms_t), vt));
  const __m256d cap = _mm256_mul_pd(_mm256_set1_pd(law.friction), _mm256_andnot_pd(minus, fn));
  const __m256d ft_sq = dot(ft, ft);
  const __m256d sliding = _mm256_cmp_pd(ft_sq, _mm256_mul_pd(cap, cap), _CMP_GT_OQ);
  if (_mm256_movemask_pd(_mm256_and_pd(sliding, touch)) != 0) {
    const __m256d ft_norm = _mm256_sqrt_pd(ft_sq);
    const Soa capped =
        select(_mm256_cmp_pd(ft_norm, zero, _CMP_GT_OQ), scale(_mm256_div_pd(cap, ft_norm), ft), Soa{zero, zero, zero});
    const Soa spring = select(_mm256_cmp_pd(s_t, zero, _CMP_GT_OQ),
                              Soa{_mm256_div_pd(_mm256_xor_pd(capped.x, minus), s_t),
                                  _mm256_div_pd(_mm256_xor_pd(capped.y, minus), s_t),
                                  _mm256_div_pd(_mm256_xor_pd(capped.z, minus), s_t)},
                              Soa{zero, zero, zero});
    ft = select(sliding, capped, ft);
    x = select(sliding, spring, x);
  }
  const Soa force = add(scale(fn, n), ft);

  // The slots: touching pairs get the new values, the others zeros; and the torques about
  // the two centres, (p - c_i) x (-F) and (p - c_j) x F, for the caller's sums.
  const Soa none{zero, zero, zero};
  store(p.xi, untranspose(select(touch, x, none)));
  store(p.force, untranspose(select(touch, force, none)));
  store(p.point, untranspose(select(touch, point, none)));
  const Soa neg_force{_mm256_xor_pd(force.x, minus), _mm256_xor_pd(force.y, minus), _mm256_xor_pd(force.z, minus)};
  store(p.torque_i, untranspose(cross(sub(point, xi), neg_force)));
  store(p.torque_j, untranspose(cross(sub(point, xj), force)));
  return bits;
}

#endif

}  // namespace clumpdem::detail
