// Cohesion sub-model "dmt" (Derjaguin, Muller & Toporov 1975): the Hertz contact plus a
// constant attraction F_c = -2 pi w R* (w = 2 gamma) while the spheres overlap; pull-off force
// 2 pi w R*. The friction limits take N = |F_n + 2 F_pulloff| (Thornton 1991; as LAMMPS).
// Part of contact/law.hpp (included there, inside its namespace).

template <class S>
struct CohesionDmt {
  static void apply(const PairLaw& law, const ContactLanes<S>& c, NormalTerms<S>& t) {
    const typename S::V pulloff = S::mul(S::set1(2.0 * 3.14159265358979323846 * law.work_of_adhesion), c.r_star);
    t.coh = S::neg(pulloff);
    t.fn = S::add(t.fn, t.coh);
    t.load = S::abs(S::add(t.fn, S::add(pulloff, pulloff)));
  }
};
