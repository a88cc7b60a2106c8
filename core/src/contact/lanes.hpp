// Three-component vectors over the lanes of a number type S: S = ScalarLane (one double,
// contact/scalar.hpp) or the AVX2/AVX-512 types of sphere_kernels_avx2.cpp and _avx512.cpp.
// S supplies V (a lane of doubles), M (a lane mask), Soa (x, y, z of V) and the operations
// set1, zero, add, sub, mul, div, sqrt, neg, abs, gt, lt, ngt, mand, bits, blend.
//
// Included inside a namespace (and includes nothing), as law.hpp: see there.

template <class S>
struct Lanes {
  using V = typename S::V;
  using M = typename S::M;
  using Soa = typename S::Soa;

  static V dot(const Soa& a, const Soa& b) {
    return S::add(S::add(S::mul(a.x, b.x), S::mul(a.y, b.y)), S::mul(a.z, b.z));
  }
  static Soa cross(const Soa& a, const Soa& b) {
    return Soa{S::sub(S::mul(a.y, b.z), S::mul(a.z, b.y)), S::sub(S::mul(a.z, b.x), S::mul(a.x, b.z)),
               S::sub(S::mul(a.x, b.y), S::mul(a.y, b.x))};
  }
  static Soa add(const Soa& a, const Soa& b) { return Soa{S::add(a.x, b.x), S::add(a.y, b.y), S::add(a.z, b.z)}; }
  static Soa sub(const Soa& a, const Soa& b) { return Soa{S::sub(a.x, b.x), S::sub(a.y, b.y), S::sub(a.z, b.z)}; }
  static Soa scale(V s, const Soa& a) { return Soa{S::mul(s, a.x), S::mul(s, a.y), S::mul(s, a.z)}; }
  static Soa divide(const Soa& a, V s) { return Soa{S::div(a.x, s), S::div(a.y, s), S::div(a.z, s)}; }
  static Soa neg(const Soa& a) { return Soa{S::neg(a.x), S::neg(a.y), S::neg(a.z)}; }
  static Soa select(M m, const Soa& yes, const Soa& no) {
    return Soa{S::blend(m, yes.x, no.x), S::blend(m, yes.y, no.y), S::blend(m, yes.z, no.z)};
  }
  static Soa zeros() { return Soa{S::zero(), S::zero(), S::zero()}; }
  static bool any(M m) { return S::bits(m) != 0; }
  // The part of a normal to the unit vector n.
  static Soa tangential(const Soa& a, const Soa& n) { return sub(a, scale(dot(a, n), n)); }
  // A history vector turned into the tangent plane of n with its magnitude kept:
  // x - (x.n) n scaled by sqrt(|x|^2 / |x - (x.n) n|^2); x unchanged where it is zero, and
  // only projected where the projection is zero.
  static void rotate_into_plane(Soa& x, const Soa& n) {
    const V zero = S::zero();
    const V x_sq = dot(x, x);
    const M nonzero = S::gt(x_sq, zero);
    if (!any(nonzero)) return;
    const Soa xp = tangential(x, n);
    const V proj_sq = dot(xp, xp);
    const Soa xr = select(S::gt(proj_sq, zero), scale(S::sqrt(S::div(x_sq, proj_sq)), xp), xp);
    x = select(nonzero, xr, x);
  }
};
