// Tangential sub-models "mindlin" (Mindlin 1949; the no-slip stiffness S_t = 8 G* a, a the
// contact radius) and "linear" (S_t = k_t), both a history spring with a dashpot,
// F_t = -S_t xi - 2 zeta_t sqrt(m* S_t) v_t, capped at mu N (Cundall & Strack 1979):
// xi is turned into the current tangent plane with its magnitude kept and incremented by
// v_t dt; when the cap is active the force points along the trial force (which opposes the
// slip) and the spring alone carries it, xi = -F_t / S_t.
// Part of contact/law.hpp (included there, inside its namespace).

template <class S>
struct TangentialSpring {
  using V = typename S::V;
  using M = typename S::M;
  using Soa = typename S::Soa;
  using L = Lanes<S>;

  static Soa apply(const PairLaw& law, double dt, const ContactLanes<S>& c, V vn, M touch, NormalTerms<S>& t, Soa& xi,
                   M& sliding_out) {
    const V zero = S::zero();
    L::rotate_into_plane(xi, c.n);
    const Soa vt = L::sub(c.v, L::scale(vn, c.n));
    xi = L::add(xi, L::scale(S::set1(dt), vt));
    if (law.tangential == TangentialModel::mindlin)
      t.s_t = S::mul(S::set1(8.0 * law.g_star), t.a);
    else
      t.s_t = S::set1(law.tangential_stiffness);
    // sqrt(m* S_t) = sqrt(S_t / S_n) sqrt(m* S_n) when the ratio is a constant of the pair.
    const V root_ms_t = law.tangential_root_ratio > 0.0 ? S::mul(S::set1(law.tangential_root_ratio), t.root_ms_n)
                                                        : S::sqrt(S::mul(c.m_star, t.s_t));
    t.eta_t = S::mul(S::mul(S::set1(2.0), c.zeta_t), root_ms_t);
    Soa ft = L::sub(L::scale(S::neg(t.s_t), xi), L::scale(t.eta_t, vt));
    const V cap = S::mul(S::set1(law.friction), t.load);
    const V ft_sq = L::dot(ft, ft);
    const M sliding = S::gt(ft_sq, S::mul(cap, cap));
    sliding_out = sliding;
    if (L::any(S::mand(sliding, touch))) {
      const Soa none = L::zeros();
      const V ft_norm = S::sqrt(ft_sq);
      const Soa capped = L::select(S::gt(ft_norm, zero), L::scale(S::div(cap, ft_norm), ft), none);
      const Soa spring = L::select(S::gt(t.s_t, zero), L::divide(L::neg(capped), t.s_t), none);
      ft = L::select(sliding, capped, ft);
      xi = L::select(sliding, spring, xi);
    }
    return ft;
  }
};
