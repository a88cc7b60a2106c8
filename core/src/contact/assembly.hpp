// The kinematics of one contact from its two sides (contact point, R*, m*, the relative
// velocity, and the terms of the rolling, twisting and cohesion sub-models), written once over
// a lane type S as the law is: the scalar path (world/contact_pass.cpp) fills a BodyLanes per
// side from the World's arrays, the vector kernels (sphere_kernels_impl.hpp) by gathers, and
// both call the same functions, so they agree bit for bit by construction.
//
// Included inside a namespace (and includes nothing), as law.hpp, after it.

// One side of a contact, as the law sees it at the time of the contact velocities.
template <class S>
struct BodyLanes {
  typename S::Soa x;       // the body's centre of mass (a plain sphere's centre), m
  typename S::Soa v, w;    // velocity and angular velocity, m/s, rad/s
  typename S::Soa w_half;  // angular velocity from the half-step angular momentum (extended laws)
  typename S::V inv_mass;
  typename S::V inv_inertia;  // 1 / the smallest principal moment (extended laws)
  typename S::V radius;       // the member sphere's radius, m
};

template <class S>
struct ContactAssembly {
  using V = typename S::V;
  using Soa = typename S::Soa;
  using L = Lanes<S>;
  static constexpr double kPi = 3.14159265358979323846;

  // Contact points: halfway into the overlap from sphere i along n (a pair), or from the
  // sphere against n (a wall, n its normal).
  static Soa pair_point(const Soa& xi, V ri, V overlap, const Soa& n) {
    return L::add(xi, L::scale(S::sub(ri, S::mul(S::set1(0.5), overlap)), n));
  }
  static Soa wall_point(const Soa& xs, V rs, V overlap, const Soa& n) {
    return L::sub(xs, L::scale(S::sub(rs, S::mul(S::set1(0.5), overlap)), n));
  }
  static V pair_r_star(V ri, V rj) { return S::div(S::mul(ri, rj), S::add(ri, rj)); }
  // The squared radius of the circle in which two spheres overlapping by d intersect: with the
  // distance c = r_i + r_j - d, ((c^2 - (r_i - r_j)^2) ((r_i + r_j)^2 - c^2)) / (4 c^2).
  static V cap_radius_sq(V ri, V rj, V d) {
    const V c = S::sub(S::add(ri, rj), d), diff = S::sub(ri, rj), sum = S::add(ri, rj);
    const V c2 = S::mul(c, c);
    const V a2 = S::div(S::mul(S::sub(c2, S::mul(diff, diff)), S::sub(S::mul(sum, sum), c2)), S::mul(S::set1(4.0), c2));
    return S::blend(S::gt(c, S::zero()), a2, S::mul(ri, ri));
  }
  // 1 / (I + m r^2) of one side (epsd's I_r).
  static V rolling_compliance(const BodyLanes<S>& b) {
    const V one = S::set1(1.0);
    return S::div(one, S::add(S::div(one, b.inv_inertia), S::div(S::mul(b.radius, b.radius), b.inv_mass)));
  }
  // The law's input for a contact of sides i and j (Wall: i is a wall, which does not move and
  // is not read), with overlap, normal n (i to j), contact point, R* and the damping share
  // (body-pair damping; 1 otherwise). Extended: also the terms of rolling, twisting and cohesion.
  template <bool Wall, bool Extended>
  static ContactLanes<S> contact(const PairLaw& law, V overlap, const Soa& n, const Soa& point, V r_star, V share,
                                 const BodyLanes<S>& i, const BodyLanes<S>& j) {
    const V one = S::set1(1.0);
    ContactLanes<S> c;
    c.overlap = overlap;
    c.n = n;
    c.r_star = r_star;
    c.m_star = Wall ? S::div(one, j.inv_mass) : S::div(one, S::add(i.inv_mass, j.inv_mass));
    const Soa v_j = L::add(j.v, L::cross(j.w, L::sub(point, j.x)));
    c.v = Wall ? v_j : L::sub(v_j, L::add(i.v, L::cross(i.w, L::sub(point, i.x))));
    c.zeta_n = S::mul(S::set1(law.zeta_n), share);
    c.zeta_t = S::mul(S::set1(law.zeta_t), share);
    if constexpr (Extended) {
      c.w = Wall ? j.w : L::sub(j.w, i.w);
      c.w_half = Wall ? j.w_half : L::sub(j.w_half, i.w_half);
      c.inv_inertia_sum = Wall ? j.inv_inertia : S::add(j.inv_inertia, i.inv_inertia);
      c.rolling_inertia =
          S::div(one, Wall ? rolling_compliance(j) : S::add(rolling_compliance(j), rolling_compliance(i)));
      c.area = S::zero();
      if (law.cohesion == CohesionModel::sjkr)
        c.area = S::mul(S::set1(kPi), Wall ? S::mul(overlap, S::sub(S::mul(S::set1(2.0), j.radius), overlap))
                                           : cap_radius_sq(i.radius, j.radius, overlap));
    }
    return c;
  }
};
