// Cohesion sub-model "sjkr" (LIGGGHTS's simplified JKR): F_c = -k_c A while the spheres
// overlap, A the area of their intersection circle (computed by the caller: ContactLanes::area).
// The friction limits take the repulsive part, N = |F_n - F_c|.
// Part of contact/law.hpp (included there, inside its namespace).

template <class S>
struct CohesionSjkr {
  static void apply(const PairLaw& law, const ContactLanes<S>& c, NormalTerms<S>& t) {
    t.coh = S::neg(S::mul(S::set1(law.cohesion_energy_density), c.area));
    t.load = S::abs(t.fn);
    t.fn = S::add(t.fn, t.coh);
  }
};
