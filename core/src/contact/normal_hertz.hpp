// Normal sub-model "hertz" (Hertz 1882; Johnson, Contact Mechanics, 1985, ch. 4): with the
// contact radius a = sqrt(R* d), S_n = 2 E* a and F_e = 2/3 S_n d = 4/3 E* sqrt(R*) d^1.5.
// Part of contact/law.hpp (included there, inside its namespace).

template <class S>
struct NormalHertz {
  static void apply(const PairLaw& law, const ContactLanes<S>& c, NormalTerms<S>& t) {
    t.a = S::sqrt(S::mul(c.r_star, c.overlap));
    t.s_n = S::mul(S::set1(2.0 * law.e_star), t.a);
    t.fe = S::mul(S::mul(S::set1(2.0 / 3.0), t.s_n), c.overlap);
  }
};
