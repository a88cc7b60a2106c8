// The contact law of a material pair, composed of sub-models (docs/method.md "Contact
// sub-models"), written once over a lane type S (contact/lanes.hpp): the scalar path
// (contact/scalar.hpp, S = one double) and the vector kernels (sphere_kernels_impl.hpp, S =
// four or eight doubles) compile this same source, so that their results agree bit for bit by
// construction (VectorKernels.MatchScalarBitForBit holds them to it).
//
// The pipeline, as LAMMPS GRANULAR arranges it (normal -> damping -> tangential -> rolling ->
// twisting), with cohesion acting on the normal force:
//   normal      hertz | hooke            the elastic force F_e, stiffness S_n, contact radius a
//   cohesion    sjkr | jkr | dmt          (jkr replaces F_e, S_n and a by Johnson's)
//   damping     F_n = F_e - 2 zeta_n sqrt(m* S_n) v_n (+ the cohesive part F_c); the load N
//   tangential  mindlin | linear          history spring and dashpot, capped at mu N
//   rolling     cdt | epsd                a couple from the relative rolling velocity
//   twisting    marshall                  a couple about the normal
// One file per sub-model (contact/<kind>_<name>.hpp), a row in the registration table
// (contact_models.cpp), and its case in evaluate() below.
//
// Which sub-models an instantiation compiles (Features): `basic` the default ones and Hooke with
// a given stiffness (the vector kernels' path for such laws, and the scalar path's wrapper
// evaluate_contact()); `lanes` also rolling, twisting, sjkr and dmt (the vector kernels' path
// for those laws); `all` also JKR and Hooke from a characteristic velocity, which need a cube
// root or a power per contact (the scalar path). PairLaw::kernel says which laws the kernels
// may take.
//
// Included inside a namespace and includes nothing (the kernel files are compiled for wider
// instruction sets than the rest of the program and must share no inline function with it);
// PairLaw (clumpdem/pair_law.hpp) and the lane type come from the including file.

#include "contact/lanes.hpp"

// The kinematics of one contact per lane: pair (i, j), n from i to j.
template <class S>
struct ContactLanes {
  using V = typename S::V;
  using Soa = typename S::Soa;
  V overlap;  // d, m (a JKR contact in tension: d < 0)
  Soa n;      // unit normal, i -> j
  Soa v;      // velocity of j's surface relative to i's at the contact point, m/s
  V r_star, m_star;
  V zeta_n, zeta_t;  // the damping ratios (the law's, or shared out by body-pair damping)
  // Read only by the sub-models that need them (not by Features::basic):
  Soa w;  // omega_j - omega_i, rad/s (at the time of the contact velocities)
  // The same from the angular momenta at the half step, L(t - h/2) (what the next kick adds to):
  // cdt's direction and limit and epsd's spring increment read it (leapfrog: the couple that
  // stops the rolling stops it, and the spring keeps its energy).
  Soa w_half;
  V area;             // area of the intersection circle, m^2 (sjkr)
  V inv_inertia_sum;  // 1/I_i + 1/I_j, 1/(kg m^2) (cdt)
  V rolling_inertia;  // I_r, kg m^2 (epsd's viscous part)
};

// The history of one contact per lane.
template <class S>
struct HistoryLanes {
  typename S::Soa xi;       // tangential spring displacement, m
  typename S::Soa rolling;  // epsd spring torque on j, N m
  typename S::V twisting;   // marshall twist angle, rad
};

// The results: force on j (the opposite on i), and couples on j (the opposite on i).
template <class S>
struct ResultLanes {
  typename S::Soa force;
  typename S::V normal_force;    // signed, along n, cohesion included
  typename S::V cohesion_force;  // its cohesive part
  typename S::Soa rolling_torque, twisting_torque;
  typename S::M sliding;
};

// The normal terms passed along the pipeline.
template <class S>
struct NormalTerms {
  using V = typename S::V;
  V fe;          // elastic normal force, N
  V s_n;         // normal stiffness (tangent), N/m
  V a;           // contact radius, m
  V root_ms_n;   // sqrt(m* S_n)
  V fn;          // normal force with damping and cohesion, N
  V coh;         // its cohesive part (<= 0), N
  V load;        // N of the friction limits (Coulomb, rolling, twisting), N
  V s_t, eta_t;  // tangential stiffness N/m and dashpot N s/m (twisting reads them)
};

#include "contact/normal_hertz.hpp"
#include "contact/normal_hooke.hpp"
#include "contact/cohesion_sjkr.hpp"
#include "contact/cohesion_jkr.hpp"
#include "contact/cohesion_dmt.hpp"
#include "contact/tangential_spring.hpp"
#include "contact/rolling_cdt.hpp"
#include "contact/rolling_epsd.hpp"
#include "contact/twisting_marshall.hpp"

enum class Features { basic, lanes, all };

template <class S>
struct ContactLaw {
  using V = typename S::V;
  using M = typename S::M;
  using Soa = typename S::Soa;
  using L = Lanes<S>;

  // One evaluation: the force and couples at this contact, the history `h` updated. `touch`:
  // the lanes that count (the sliding branch is taken only when one of them slides).
  template <Features F>
  static ResultLanes<S> evaluate(const PairLaw& law, double dt, const ContactLanes<S>& c, M touch, HistoryLanes<S>& h) {
    const V zero = S::zero();
    NormalTerms<S> t;
    // Normal: elastic force, stiffness, contact radius.
    if (law.normal == NormalModel::hertz)
      NormalHertz<S>::apply(law, c, t);
    else
      NormalHooke<S>::template apply<F == Features::all>(law, c, t);
    if constexpr (F == Features::all)
      if (law.cohesion == CohesionModel::jkr) CohesionJkr<S>::elastic(law, c, t);
    // Damping: F_n = F_e - 2 zeta_n sqrt(m* S_n) v_n, clamped at 0 on request.
    const V vn = L::dot(c.v, c.n);
    t.root_ms_n = S::sqrt(S::mul(c.m_star, t.s_n));
    t.fn = S::sub(t.fe, S::mul(S::mul(S::mul(S::set1(2.0), c.zeta_n), t.root_ms_n), vn));
    if (law.clamp_normal_force) t.fn = S::blend(S::lt(t.fn, zero), zero, t.fn);
    t.coh = zero;
    t.load = S::abs(t.fn);
    // Cohesion: its part of the normal force, and the load of the friction limits.
    if constexpr (F != Features::basic) {
      if (law.cohesion == CohesionModel::sjkr) CohesionSjkr<S>::apply(law, c, t);
      if (law.cohesion == CohesionModel::dmt) CohesionDmt<S>::apply(law, c, t);
    }
    if constexpr (F == Features::all)
      if (law.cohesion == CohesionModel::jkr) CohesionJkr<S>::apply(law, c, t);
    // Tangential: history spring and dashpot, the Coulomb cap.
    ResultLanes<S> r;
    const Soa ft = TangentialSpring<S>::apply(law, dt, c, vn, touch, t, h.xi, r.sliding);
    r.force = L::add(L::scale(t.fn, c.n), ft);
    r.normal_force = t.fn;
    r.cohesion_force = t.coh;
    r.rolling_torque = L::zeros();
    r.twisting_torque = L::zeros();
    if constexpr (F != Features::basic) {
      if (law.rolling == RollingModel::cdt) r.rolling_torque = RollingCdt<S>::apply(law, dt, c, t);
      if (law.rolling == RollingModel::epsd) r.rolling_torque = RollingEpsd<S>::apply(law, dt, c, t, h.rolling);
      if (law.twisting == TwistingModel::marshall)
        r.twisting_torque = TwistingMarshall<S>::apply(law, dt, c, t, h.twisting);
    }
    return r;
  }
};
