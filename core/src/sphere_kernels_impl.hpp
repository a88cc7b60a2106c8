// The kernels of sphere_kernels.hpp, written once over a vector "ISA" type S that supplies W
// lanes of doubles and their operations (sphere_kernels_avx2.cpp: W = 4, AVX2;
// sphere_kernels_avx512.cpp: W = 8, AVX-512). Included only by those files, each compiled for
// its instruction set and inside a namespace of its own; it includes nothing, so that no
// inline function shared with the rest of the program is compiled here with wider
// instructions than the rest of the program may use.
//
// Every operation is the scalar path's (world/integrate.cpp's kick_drift(), second_half_kick(),
// leapfrog_isotropic(); world/contact_pass.cpp's sphere_contact() and slot update), in the same
// order and without fused multiply-adds; each branch there is a select here. The contact law
// and the assembly of its input are not copies: they are the scalar path's own source
// (contact/law.hpp, contact/assembly.hpp), instantiated for S.
// Vec3 arrays are read as they are stored (x y z x y z ...): W bodies are three registers
// ("Flat"), on which the componentwise updates run directly; what mixes components runs on
// transposed copies ("Soa": x, y, z of the W bodies).

#include "contact/law.hpp"
#include "contact/assembly.hpp"

template <class S>
struct Kernels : Lanes<S> {
  using V = typename S::V;
  using M = typename S::M;
  using I = typename S::I;
  using Flat = typename S::Flat;
  using Soa = typename S::Soa;
  static constexpr int W = S::W;

  static Flat fadd(const Flat& a, const Flat& b) {
    return Flat{{S::add(a.r[0], b.r[0]), S::add(a.r[1], b.r[1]), S::add(a.r[2], b.r[2])}};
  }
  static Flat fsub(const Flat& a, const Flat& b) {
    return Flat{{S::sub(a.r[0], b.r[0]), S::sub(a.r[1], b.r[1]), S::sub(a.r[2], b.r[2])}};
  }
  static Flat fmul(const Flat& a, const Flat& b) {
    return Flat{{S::mul(a.r[0], b.r[0]), S::mul(a.r[1], b.r[1]), S::mul(a.r[2], b.r[2])}};
  }
  static Flat fmul(const Flat& a, V s) { return Flat{{S::mul(a.r[0], s), S::mul(a.r[1], s), S::mul(a.r[2], s)}}; }

  // Vectors across the lanes (contact/lanes.hpp).
  using L = Lanes<S>;
  using L::add;
  using L::cross;
  using L::dot;
  using L::neg;
  using L::scale;
  using L::select;
  using L::sub;
  using Asm = ContactAssembly<S>;

  // The low bits of W bytes as a mask, and a mask as W bytes of 0 or 1 (4 at a time: the
  // products below carry nothing between bytes).
  static unsigned byte_bits(std::uint64_t bytes) {
    unsigned m = 0;
    for (int h = 0; h < W; h += 4) {
      const std::uint32_t four = static_cast<std::uint32_t>(bytes >> (8 * h)) & 0x01010101u;
      m |= ((four * 0x01020408u) >> 24 & 0xFu) << h;
    }
    return m;
  }
  static std::uint64_t bit_bytes(unsigned m) {
    std::uint64_t bytes = 0;
    for (int h = 0; h < W; h += 4)
      bytes |= static_cast<std::uint64_t>(((m >> h) & 0xFu) * 0x00204081u & 0x01010101u) << (8 * h);
    return bytes;
  }
  // x, y, z of the W lanes as three runs of W doubles.
  static void store_soa(double* p, const Soa& a) {
    S::store(p, a.x);
    S::store(p + W, a.y);
    S::store(p + 2 * W, a.z);
  }
  static Soa gather3(const double* base, I index) {
    const I i3 = S::times3(index);
    return Soa{S::gather(base, i3), S::gather(base + 1, i3), S::gather(base + 2, i3)};
  }

  // 1 / sqrt(x) as inverse_sqrt_near_one() in world.cpp: 1 - e (1/2 - 3/8 e) when
  // |e| = |x - 1| < 1e-6, else the division.
  static V inverse_sqrt_near_one(V x) {
    const V one = S::set1(1.0);
    const V e = S::sub(x, one);
    const V series = S::sub(one, S::mul(e, S::sub(S::set1(0.5), S::mul(S::set1(0.375), e))));
    return S::blend(S::lt(S::abs(e), S::set1(1e-6)), series, S::div(one, S::sqrt(x)));
  }
  // |q|^2 as Eigen forms it for a Vector4d, in two lanes: (w^2 + y^2) + (x^2 + z^2).
  static V norm_sq(V w, V x, V y, V z) {
    return S::add(S::add(S::mul(w, w), S::mul(y, y)), S::add(S::mul(x, x), S::mul(z, z)));
  }

  // The force on j of a law without rolling, twisting or cohesion (Features::basic), the
  // tangential history x updated; `touch`: the lanes that count.
  __attribute__((always_inline)) static Soa basic_force(const PairLaw& law, double dt, const ContactLanes<S>& c,
                                                        M touch, Soa& x) {
    HistoryLanes<S> h;
    h.xi = x;
    const Soa force = ContactLaw<S>::template evaluate<Features::basic>(law, dt, c, touch, h).force;
    x = h.xi;
    return force;
  }

  // kick_drift() (after the second half kick when `second_kick`) of the W bodies at `p`.
  static double kick_drift(const SphereBlock& p, const double gravity[3], double h, bool second_kick, bool clear) {
    const V hh = S::set1(0.5 * h), hv = S::set1(h);
    const Flat g = S::spread3(gravity);
    const Flat im = S::spread(p.inv_mass), ii = S::spread(p.inv_inertia);
    const Flat f = S::load3(p.force), t = S::load3(p.torque);
    if (clear) {
      const Flat none{{S::zero(), S::zero(), S::zero()}};
      S::store3(p.force, none);
      S::store3(p.torque, none);
    }
    const Flat t_hh = fmul(t, hh);
    // Second half kick of the previous step, then the first of this one: v, L.
    const Flat a = fadd(fmul(f, im), g);
    const Flat a_hh = fmul(a, hh);
    Flat v = S::load3(p.velocity), l_now = S::load3(p.angular_momentum);
    if (second_kick) {
      v = fadd(v, a_hh);
      l_now = fadd(l_now, t_hh);
    }
    v = fadd(v, a_hh);
    S::store3(p.velocity, v);
    const Flat l_half = fadd(l_now, t_hh);
    S::store3(p.angular_momentum, l_half);
    // Drift; the contact-law velocities at t + h.
    const Flat x = fadd(S::load3(p.position), fmul(v, hv));
    S::store3(p.position, x);
    S::store3(p.sphere_position, x);
    S::store3(p.contact_velocity, fadd(v, a_hh));
    S::store3(p.contact_angular_velocity, fmul(fadd(l_half, t_hh), ii));
    // Largest squared displacement since the rebuild.
    const Flat d = fsub(x, S::load3(p.rebuild_position));
    const Soa ds = S::transpose(fmul(d, d));
    const double moved = S::hmax(S::add(S::add(ds.x, ds.y), ds.z));

    // Bodies that turn (L(t) or L(t + h/2) non-zero) get the isotropic leapfrog; the others
    // keep their quaternion. a = w(t) h / 4, b = w(t + h/2) h / 2, s = 1 / sqrt(1 + |a|^2),
    // C = (1 - s b.a, s (b + b x a)), q <- C q / sqrt(|C|^2 |q|^2).
    const unsigned turning = S::nonzero_bodies(l_now) | S::nonzero_bodies(l_half);
    if (turning == 0) return moved;
    const Soa av = S::transpose(fmul(fmul(l_now, ii), S::set1(0.25 * h)));
    const Soa bv = S::transpose(fmul(fmul(l_half, ii), S::set1(0.5 * h)));
    const V one = S::set1(1.0);
    const V s = inverse_sqrt_near_one(S::add(one, dot(av, av)));
    const Soa bxa = cross(bv, av);
    const V c0 = S::sub(one, S::mul(s, dot(bv, av)));
    const V c1 = S::mul(s, S::add(bv.x, bxa.x)), c2 = S::mul(s, S::add(bv.y, bxa.y)),
            c3 = S::mul(s, S::add(bv.z, bxa.z));
    V q[4];
    S::load_quats(p.orientation, q);
    // quat_mul(C, q), term by term in types.hpp's order.
    const V r0 = S::sub(S::sub(S::sub(S::mul(c0, q[0]), S::mul(c1, q[1])), S::mul(c2, q[2])), S::mul(c3, q[3]));
    const V r1 = S::sub(S::add(S::add(S::mul(c0, q[1]), S::mul(c1, q[0])), S::mul(c2, q[3])), S::mul(c3, q[2]));
    const V r2 = S::add(S::add(S::sub(S::mul(c0, q[2]), S::mul(c1, q[3])), S::mul(c2, q[0])), S::mul(c3, q[1]));
    const V r3 = S::add(S::sub(S::add(S::mul(c0, q[3]), S::mul(c1, q[2])), S::mul(c2, q[1])), S::mul(c3, q[0]));
    const V k = inverse_sqrt_near_one(S::mul(norm_sq(c0, c1, c2, c3), norm_sq(q[0], q[1], q[2], q[3])));
    const V out[4] = {S::mul(r0, k), S::mul(r1, k), S::mul(r2, k), S::mul(r3, k)};
    S::store_quats(p.orientation, out, turning);
    return moved;
  }

  // Pass 1 of the sphere pairs: geometry of the W pairs at `p` from lane0 on (first index `first`);
  // touching flags set, history of pairs that came apart zeroed, the touching ones appended
  // to `out`.
  template <int lane0>
  static unsigned pair_geometry(const PairBlock& p, long first, TouchingPairs& out) {
    const std::uint64_t* key = p.key + lane0;
    std::uint8_t* touching = p.touching + lane0;
    const V zero = S::zero();
    const I keys = S::load_keys(key);
    const I si = S::hi32(keys), sj = S::lo32(keys);
    const Soa xi = gather3(p.sphere_position, si), xj = gather3(p.sphere_position, sj);
    const V ri = S::gather(p.sphere_radius, si), rj = S::gather(p.sphere_radius, sj);
    const Soa d = sub(xj, xi);
    const V reach = S::add(ri, rj);
    const V dist_sq = dot(d, d);
    const M near = S::ngt(dist_sq, S::mul(S::mul(reach, reach), S::set1(1.0 + 1e-9)));
    const V dist = S::sqrt(dist_sq);
    const V overlap = S::sub(reach, dist);
    const M touch = S::mand(near, S::gt(overlap, zero));
    const unsigned bits = S::bits(touch);
    // Touching flags, eight bytes at a time: the history of pairs that came apart is zeroed.
    std::uint64_t flags = 0;
    std::memcpy(&flags, touching, W);
    const unsigned apart = byte_bits(flags) & ~bits;
    if (apart != 0)
      for (int k = lane0; k < lane0 + W; ++k)
        if (apart & (1u << (k - lane0))) {
          for (int c = 0; c < 3; ++c) p.xi[3 * k + c] = 0.0;
          if (p.rolling) {
            for (int c = 0; c < 3; ++c) p.rolling[3 * k + c] = 0.0;
            p.twisting[k] = 0.0;
          }
        }
    flags = bit_bytes(bits);
    std::memcpy(touching, &flags, W);
    if (bits == 0) return 0;
    S::compress_keys(out.key + out.n, touch, keys);
    S::compress_keys(out.pair + out.n, touch, S::lane_index(first));
    out.n += __builtin_popcount(bits);
    return bits;
  }

  // Pass 2: contact point, effective mass and radius, relative surface velocity (j's minus
  // i's; a plain sphere's centre is its body's position) and the law, for entries
  // [off, off + W) of `t`, all touching; results into t's output columns.
  static void pair_law(const PairBlock& p, const PairLaw& law, double dt, TouchingPairs& t, int off) {
    const V zero = S::zero(), one = S::set1(1.0);
    const I keys = S::load_keys(t.key + off);
    const I si = S::hi32(keys), sj = S::lo32(keys);
    const I pair = S::load_keys(reinterpret_cast<const std::uint64_t*>(t.pair + off));
    // The geometry again (the same operations as in pass 1, so the same values).
    const Soa xi = gather3(p.sphere_position, si), xj = gather3(p.sphere_position, sj);
    const V ri = S::gather(p.sphere_radius, si), rj = S::gather(p.sphere_radius, sj);
    const Soa d = sub(xj, xi);
    const V dist = S::sqrt(dot(d, d));
    const V overlap = S::sub(S::add(ri, rj), dist);
    const Soa n =
        select(S::gt(dist, zero), Soa{S::div(d.x, dist), S::div(d.y, dist), S::div(d.z, dist)}, Soa{zero, zero, one});
    const Soa point = Asm::pair_point(xi, ri, overlap, n);
    const I ba = p.sphere_body ? S::gather_int(p.sphere_body, si) : si;
    const I bb = p.sphere_body ? S::gather_int(p.sphere_body, sj) : sj;
    // The two sides (a plain sphere's centre is its body's position), and the law's input from
    // contact/assembly.hpp, as the scalar path forms it.
    BodyLanes<S> bi{xi, gather3(p.contact_velocity, ba), gather3(p.contact_angular_velocity, ba),
                    {}, S::gather(p.inv_mass, ba),       zero,
                    ri};
    BodyLanes<S> bj{xj, gather3(p.contact_velocity, bb), gather3(p.contact_angular_velocity, bb),
                    {}, S::gather(p.inv_mass, bb),       zero,
                    rj};
    const V r_star = Asm::pair_r_star(ri, rj);
    const Soa arm_i = sub(point, xi), arm_j = sub(point, xj);
    Soa x = gather3(p.xi, pair);
    const M all = S::gt(one, zero);
    auto put = [&](double(&col)[3][TouchingPairs::kCapacity], const Soa& a) {
      S::store(col[0] + off, a.x);
      S::store(col[1] + off, a.y);
      S::store(col[2] + off, a.z);
    };
    Soa force;
    if (!law.extended) {
      force = basic_force(law, dt, Asm::template contact<false, false>(law, overlap, n, point, r_star, one, bi, bj),
                          all, x);
    } else {
      bi.inv_inertia = S::gather(p.inv_inertia, ba);
      bj.inv_inertia = S::gather(p.inv_inertia, bb);
      bi.w_half = scale(bi.inv_inertia, gather3(p.angular_momentum, ba));
      bj.w_half = scale(bj.inv_inertia, gather3(p.angular_momentum, bb));
      const ContactLanes<S> c = Asm::template contact<false, true>(law, overlap, n, point, r_star, one, bi, bj);
      HistoryLanes<S> h{x, gather3(p.rolling, pair), S::gather(p.twisting, pair)};
      const ResultLanes<S> r = ContactLaw<S>::template evaluate<Features::lanes>(law, dt, c, all, h);
      x = h.xi;
      force = r.force;
      put(t.rolling, h.rolling);
      S::store(t.twisting + off, h.twisting);
      put(t.couple, add(r.rolling_torque, r.twisting_torque));
      put(t.twisting_couple, r.twisting_torque);
      S::store(t.cohesion + off, r.cohesion_force);
    }
    put(t.force, force);
    put(t.point, point);
    put(t.xi, x);
    put(t.torque_i, cross(arm_i, neg(force)));
    put(t.torque_j, cross(arm_j, force));
  }

  // The sphere-wall slot update of the W pairs at `p` from lane0 on (the scalar path's
  // wall_contact() and slot update: n the wall normal, R* the sphere radius, m* the body mass);
  // their torques into `torque` (x, y, z runs of W); returns the touching mask.
  template <int lane0>
  static unsigned walls(const WallBlock& p, const PairLaw& law, double dt, double* torque) {
    const V zero = S::zero(), one = S::set1(1.0);
    const I keys = S::load_keys(p.key + lane0);
    const I si = S::hi32(keys), wi8 = S::times8(S::lo32(keys));
    const Soa xs = gather3(p.sphere_position, si);
    const V rs = S::gather(p.sphere_radius, si);
    const Soa wp{S::gather(p.wall, wi8), S::gather(p.wall + 1, wi8), S::gather(p.wall + 2, wi8)};
    const Soa n{S::gather(p.wall + 3, wi8), S::gather(p.wall + 4, wi8), S::gather(p.wall + 5, wi8)};
    const V overlap = S::sub(rs, dot(sub(xs, wp), n));
    const M touch = S::gt(overlap, zero);
    const unsigned bits = S::bits(touch);
    for (int k = 0; k < W; ++k) p.touching[lane0 + k] = static_cast<std::uint8_t>((bits >> k) & 1u);
    const Soa none{zero, zero, zero};
    if (bits == 0) {
      S::store3(p.xi + 3 * lane0, S::untranspose(none));
      if (law.extended) {
        S::store3(p.rolling + 3 * lane0, S::untranspose(none));
        S::store(p.twisting + lane0, zero);
      }
      return 0;
    }
    const Soa point = Asm::wall_point(xs, rs, overlap, n);
    const I body = p.sphere_body ? S::gather_int(p.sphere_body, si) : si;
    BodyLanes<S> bs{xs, gather3(p.contact_velocity, body), gather3(p.contact_angular_velocity, body),
                    {}, S::gather(p.inv_mass, body),       zero,
                    rs};
    const Soa arm = sub(point, xs);
    Soa x = S::transpose(S::load3(p.xi + 3 * lane0));
    Soa force;
    if (!law.extended) {
      force =
          basic_force(law, dt, Asm::template contact<true, false>(law, overlap, n, point, rs, one, bs, bs), touch, x);
    } else {
      // As pair_law(); the wall is the i side and does not move.
      bs.inv_inertia = S::gather(p.inv_inertia, body);
      bs.w_half = scale(bs.inv_inertia, gather3(p.angular_momentum, body));
      const ContactLanes<S> c = Asm::template contact<true, true>(law, overlap, n, point, rs, one, bs, bs);
      HistoryLanes<S> h{x, S::transpose(S::load3(p.rolling + 3 * lane0)), S::loadu(p.twisting + lane0)};
      const ResultLanes<S> r = ContactLaw<S>::template evaluate<Features::lanes>(law, dt, c, touch, h);
      x = h.xi;
      force = r.force;
      S::store3(p.rolling + 3 * lane0, S::untranspose(select(touch, h.rolling, none)));
      S::store(p.twisting + lane0, S::blend(touch, h.twisting, zero));
      S::store3(p.couple + 3 * lane0, S::untranspose(add(r.rolling_torque, r.twisting_torque)));
      S::store3(p.twisting_couple + 3 * lane0, S::untranspose(r.twisting_torque));
      S::store(p.cohesion + lane0, r.cohesion_force);
    }
    S::store3(p.xi + 3 * lane0, S::untranspose(select(touch, x, none)));
    S::store3(p.force + 3 * lane0, S::untranspose(force));
    S::store3(p.point + 3 * lane0, S::untranspose(point));
    store_soa(torque, cross(arm, force));
    return bits;
  }
};
