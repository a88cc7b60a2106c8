// Normal sub-model "hooke": a linear spring, F_e = k_n d, S_n = k_n, with k_n given, or (as
// LIGGGHTS's hooke) the secant stiffness of the Hertz contact of this pair at the
// characteristic velocity v_c: k_n = 16/15 sqrt(R*) E* (15 m* v_c^2 / (16 sqrt(R*) E*))^(1/5).
// The contact radius (read by twisting) is the geometric a = sqrt(R* d).
// Part of contact/law.hpp (included there, inside its namespace).

template <class S>
struct NormalHooke {
  template <bool PerContact>
  static void apply(const PairLaw& law, const ContactLanes<S>& c, NormalTerms<S>& t) {
    t.a = S::sqrt(S::mul(c.r_star, c.overlap));
    if constexpr (PerContact) {
      if (!(law.normal_stiffness > 0.0)) {
        const typename S::V root_r = S::sqrt(c.r_star);
        const typename S::V ratio =
            S::div(S::mul(S::set1(15.0 * law.characteristic_velocity * law.characteristic_velocity), c.m_star),
                   S::mul(S::set1(16.0 * law.e_star), root_r));
        t.s_n = S::mul(S::mul(S::set1(16.0 / 15.0 * law.e_star), root_r), S::pow(ratio, 0.2));
        t.fe = S::mul(t.s_n, c.overlap);
        return;
      }
    }
    t.s_n = S::set1(law.normal_stiffness);
    t.fe = S::mul(t.s_n, c.overlap);
  }
};
