// Rolling sub-model "cdt", constant directional torque (Zhou et al. 1999; Ai, Chen, Rotter & Ooi
// 2011, Powder Technol. 206:269, model A; LIGGGHTS rolling_friction cdt): a couple on j
//   M_r = -mu_r R* N w_r / |w_r|,  w_r = w - (w.n) n  (the rolling part of omega_j - omega_i),
// regularised at small |w_r|: its magnitude is at most |w_r| / (h (1/I_i + 1/I_j)), the couple
// that stops the relative rolling within one step, so that a body at rest feels none and one
// about to stop does not turn back and chatter (docs/method.md "Contact sub-models"). w_r is
// taken from the half-step angular momenta, which the next kick adds this couple to: with the
// predicted end-of-step spin (which holds the last couple already) the limited couple would
// alternate in sign from step to step.
// Part of contact/law.hpp (included there, inside its namespace).

template <class S>
struct RollingCdt {
  using V = typename S::V;
  using Soa = typename S::Soa;
  using L = Lanes<S>;

  static Soa apply(const PairLaw& law, double dt, const ContactLanes<S>& c, const NormalTerms<S>& t) {
    const V zero = S::zero();
    const Soa wr = L::tangential(c.w_half, c.n);
    const V speed = S::sqrt(L::dot(wr, wr));
    const V full = S::mul(S::mul(S::set1(law.rolling_friction), c.r_star), t.load);
    const V stop = S::div(speed, S::mul(S::set1(dt), c.inv_inertia_sum));
    const V magnitude = S::blend(S::lt(stop, full), stop, full);
    return L::select(S::gt(speed, zero), L::scale(S::neg(S::div(magnitude, speed)), wr), L::zeros());
  }
};
