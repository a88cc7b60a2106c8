// Twisting sub-model "marshall" (Marshall 2009, J. Comput. Phys. 228:1541; as LAMMPS twisting
// marshall): with the twist rate W = w.n and the twist angle psi += W h (history),
//   M = -k_tw psi - g_tw W,  k_tw = S_t a^2 / 2,  g_tw = eta_t a^2 / 2,
// capped at mu_tw N with mu_tw = 2/3 a mu (the sliding limit of a uniformly loaded disc of
// radius a); when capped the spring alone carries the capped couple, psi = -M / k_tw. The
// couple on j is M n.
// Part of contact/law.hpp (included there, inside its namespace).

template <class S>
struct TwistingMarshall {
  using V = typename S::V;
  using M = typename S::M;
  using Soa = typename S::Soa;
  using L = Lanes<S>;

  static Soa apply(const PairLaw& law, double dt, const ContactLanes<S>& c, const NormalTerms<S>& t, V& psi) {
    const V zero = S::zero(), half = S::set1(0.5);
    const V rate = L::dot(c.w, c.n);
    const V a_sq = S::mul(t.a, t.a);
    const V k_tw = S::mul(S::mul(half, t.s_t), a_sq);
    const V g_tw = S::mul(S::mul(half, t.eta_t), a_sq);
    psi = S::add(psi, S::mul(rate, S::set1(dt)));
    V m = S::neg(S::add(S::mul(k_tw, psi), S::mul(g_tw, rate)));
    const V crit = S::mul(S::mul(S::set1(2.0 / 3.0 * law.friction), t.a), t.load);
    const M capped = S::gt(S::abs(m), crit);
    if (L::any(capped)) {
      const V limited = S::blend(S::lt(m, zero), S::neg(crit), crit);
      m = S::blend(capped, limited, m);
      psi = S::blend(capped, S::blend(S::gt(k_tw, zero), S::div(S::neg(m), k_tw), zero), psi);
    }
    return L::scale(m, c.n);
  }
};
