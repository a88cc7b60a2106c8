// Rolling sub-model "epsd", elastic-plastic spring-dashpot (Ai, Chen, Rotter & Ooi 2011,
// Powder Technol. 206:269, model C; LIGGGHTS epsd2, LAMMPS rolling sds): a spring couple on j
// with history, turned into the current tangent plane with its magnitude kept (as the
// tangential spring), incremented by -k_r w_r h and limited to M_m = mu_r R* N (the plastic
// limit); below the limit a viscous part -2 eta_r sqrt(I_r k_r) w_r is added. The increment
// takes w_r from the half-step angular momenta (the leapfrog's: the spring then keeps its
// energy; with the predicted end-of-step spin it would lose (Omega h)^2 / 4 of its amplitude
// per step); the viscous part the predicted spin, as the other dashpots.
// k_r = rolling_stiffness, or 2.25 mu_r^2 R*^2 S_n (Ai et al., with the normal stiffness S_n).
// Part of contact/law.hpp (included there, inside its namespace).

template <class S>
struct RollingEpsd {
  using V = typename S::V;
  using M = typename S::M;
  using Soa = typename S::Soa;
  using L = Lanes<S>;

  static Soa apply(const PairLaw& law, double dt, const ContactLanes<S>& c, const NormalTerms<S>& t, Soa& spring) {
    const V zero = S::zero();
    const Soa wr = L::tangential(c.w, c.n), wr_half = L::tangential(c.w_half, c.n);
    const V mu_r = S::set1(law.rolling_friction);
    const V mu_rr = S::mul(mu_r, c.r_star);
    const V k_r = law.rolling_stiffness > 0.0 ? S::set1(law.rolling_stiffness)
                                              : S::mul(S::mul(S::set1(2.25), S::mul(mu_rr, mu_rr)), t.s_n);
    L::rotate_into_plane(spring, c.n);
    spring = L::sub(spring, L::scale(S::mul(k_r, S::set1(dt)), wr_half));
    const V limit = S::mul(mu_rr, t.load);
    const V m_sq = L::dot(spring, spring);
    const M plastic = S::gt(m_sq, S::mul(limit, limit));
    if (L::any(plastic)) {
      const V m = S::sqrt(m_sq);
      spring = L::select(plastic, L::select(S::gt(m, zero), L::scale(S::div(limit, m), spring), L::zeros()), spring);
    }
    if (!(law.rolling_damping > 0.0)) return spring;
    const V c_r = S::mul(S::set1(2.0 * law.rolling_damping), S::sqrt(S::mul(c.rolling_inertia, k_r)));
    return L::select(plastic, spring, L::sub(spring, L::scale(c_r, wr)));
  }
};
