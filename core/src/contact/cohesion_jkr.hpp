// Cohesion sub-model "jkr" (Johnson, Kendall & Roberts 1971; Johnson, Contact Mechanics, 1985,
// section 5.5), with w = 2 gamma: the contact radius a from the overlap,
//   d = a^2 / R* - sqrt(2 pi w a / E*),
// and F = 4 E* a^3 / (3 R*) - sqrt(8 pi w E* a^3), whose first term is the elastic part
// (S_n = 2 E* a for the damping) and whose second is the cohesive part. A contact forms at
// d > 0 and is held in tension until d < d_c = -3/4 (pi^2 w^2 R* / E*^2)^(1/3) (the caller
// decides whether the pair touches: jkr_break_overlap()). Pull-off force (load controlled)
// 3/2 pi w R*; the friction limits take N = |F_n + 2 F_pulloff| (Thornton 1991; as LAMMPS).
// Part of contact/law.hpp (included there, inside its namespace).

template <class S>
struct CohesionJkr {
  using V = typename S::V;
  static constexpr double kPi = 3.14159265358979323846;

  // The contact radius: with t = sqrt(a), t^4 - c R* t - d R* = 0, c = sqrt(2 pi w / E*).
  // Newton's method from t0 = max((2 c R*)^(1/3), (2 max(d, 0) R*)^(1/4)), where the quartic is
  // positive and convex (t0 is above its largest root, t_c = (c R* / 4)^(1/3) below it), so
  // the iterates fall monotonically to the largest root, the stable branch.
  static V contact_radius(const PairLaw& law, V d, V r) {
    const V zero = S::zero();
    const V cr = S::mul(S::sqrt(S::set1(2.0 * kPi * law.work_of_adhesion / law.e_star)), r);
    const V dr = S::mul(d, r);
    const V dr_pos = S::blend(S::gt(dr, zero), dr, zero);
    const V t_adh = S::cbrt(S::add(cr, cr));
    const V t_load = S::sqrt(S::sqrt(S::add(dr_pos, dr_pos)));
    V t = S::blend(S::gt(t_load, t_adh), t_load, t_adh);
    for (int it = 0; it < 200; ++it) {
      const V t2 = S::mul(t, t);
      const V f = S::sub(S::sub(S::mul(t2, t2), S::mul(cr, t)), dr);
      const V fp = S::sub(S::mul(S::set1(4.0), S::mul(t2, t)), cr);
      const V step = S::div(f, fp);
      t = S::sub(t, step);
      if (S::bits(S::gt(S::abs(step), S::mul(S::set1(1e-14), t))) == 0) break;
    }
    return S::mul(t, t);
  }

  // The elastic terms with Johnson's contact radius.
  static void elastic(const PairLaw& law, const ContactLanes<S>& c, NormalTerms<S>& t) {
    t.a = contact_radius(law, c.overlap, c.r_star);
    t.s_n = S::mul(S::set1(2.0 * law.e_star), t.a);
    const V a3 = S::mul(S::mul(t.a, t.a), t.a);
    t.fe = S::div(S::mul(S::set1(4.0 / 3.0 * law.e_star), a3), c.r_star);
  }

  static void apply(const PairLaw& law, const ContactLanes<S>& c, NormalTerms<S>& t) {
    const V a3 = S::mul(S::mul(t.a, t.a), t.a);
    t.coh = S::neg(S::sqrt(S::mul(S::set1(8.0 * kPi * law.work_of_adhesion * law.e_star), a3)));
    t.fn = S::add(t.fn, t.coh);
    const V pulloff = S::mul(S::set1(1.5 * kPi * law.work_of_adhesion), c.r_star);
    t.load = S::abs(S::add(t.fn, S::add(pulloff, pulloff)));
  }
};
