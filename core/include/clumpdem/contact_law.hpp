// The Hertz-Mindlin contact law with viscous damping and Coulomb friction, as plain functions
// that know no engine types (method.md section 3; Karavaev, Kopysov & Sarmakeeva 2015, eqs. for
// F_n and F_t; Tsuji, Tanaka & Ishida 1992 for the damping form; the restitution relation as in
// EDEM and LIGGGHTS, e.g. Antypov & Elliott 2011, EPL 94:50004).
#pragma once

#include <cmath>

#include "clumpdem/types.hpp"

namespace clumpdem {

// Damping ratio zeta for a coefficient of restitution e in (0, 1]:
// beta = ln(e) / sqrt(ln(e)^2 + pi^2), zeta = -sqrt(5/6) beta.
double damping_ratio_from_restitution(double e);

// Elastic Hertz normal force, N: F = 4/3 E* sqrt(R*) d^(3/2).
inline double hertz_normal_force(double e_star, double r_star, double overlap) {
  return 4.0 / 3.0 * e_star * std::sqrt(r_star) * overlap * std::sqrt(overlap);
}

// Normal stiffness S_n = 2 E* sqrt(R* d), N/m.
inline double hertz_normal_stiffness(double e_star, double r_star, double overlap) {
  return 2.0 * e_star * std::sqrt(r_star * overlap);
}

// Tangential (Mindlin) stiffness S_t = 8 G* sqrt(R* d), N/m.
inline double mindlin_tangential_stiffness(double g_star, double r_star, double overlap) {
  return 8.0 * g_star * std::sqrt(r_star * overlap);
}

// Viscous coefficient eta = 2 zeta sqrt(m* S), N s/m.
inline double damping_coefficient(double zeta, double m_star, double stiffness) {
  return 2.0 * zeta * std::sqrt(m_star * stiffness);
}

// Inputs of one contact evaluation.
struct ContactInput {
  double e_star, g_star, r_star, m_star;  // effective E*, G* (Pa), R* (m), m* (kg)
  double zeta_n, zeta_t, friction;        // damping ratios and Coulomb mu
  bool clamp_normal_force;
  double overlap;       // d_n > 0, m
  Vec3 normal;          // unit normal from i to j
  Vec3 velocity;        // velocity of j's surface relative to i's at the contact point, m/s
  double dt;            // time step, s
  // sqrt(4 G* / E*) = sqrt(S_t / S_n), when the caller has it precomputed (> 0); else formed here.
  double tangential_root_ratio = 0.0;
};

// Output of one contact evaluation.
struct ContactOutput {
  double normal_force;  // signed magnitude along the normal (positive pushes j away from i), N
  Vec3 force;           // total force on j (the opposite acts on i), N
  bool sliding;         // the Coulomb cap was active
};

// Evaluates Hertz-Mindlin with damping and friction for one contact, updating the tangential
// displacement `xi` (m) in place: rotated into the current tangent plane (magnitude kept),
// incremented by v_t dt, and, when sliding, reset so that the spring alone carries the capped
// force. The cap |F_t| <= mu |F_n| applies to the total tangential force (spring + dashpot),
// and when capped the force points along the uncapped trial force, which opposes the slip.
// Inline: it is the engine's innermost loop. sqrt(R* d) is formed once; the magnitude of xi
// is kept by one scale factor sqrt(|xi|^2 / |xi_projected|^2).
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
inline ContactOutput evaluate_contact(const ContactInput& in, Vec3& xi) {
  const Vec3& n = in.normal;
  const double d = in.overlap;

  // Normal: Hertz spring plus dashpot, F_n = 4/3 E* sqrt(R*) d^1.5 - eta_n v_n
  // = 2/3 S_n d - 2 zeta_n sqrt(m* S_n) v_n with S_n = 2 E* sqrt(R* d).
  const double vn = in.velocity.dot(n);
  const double root_rd = std::sqrt(in.r_star * d);
  const double s_n = 2.0 * in.e_star * root_rd;
  const double root_ms_n = std::sqrt(in.m_star * s_n);
  double fn = (2.0 / 3.0) * s_n * d - 2.0 * in.zeta_n * root_ms_n * vn;
  if (in.clamp_normal_force && fn < 0.0) fn = 0.0;

  // Tangential history: rotate into the current tangent plane, keeping its magnitude.
  const double xi_sq = xi.squaredNorm();
  if (xi_sq > 0.0) {
    xi -= xi.dot(n) * n;
    const double proj_sq = xi.squaredNorm();
    if (proj_sq > 0.0) xi *= std::sqrt(xi_sq / proj_sq);
  }

  // Increment by the tangential slip of this step.
  const Vec3 vt = in.velocity - vn * n;
  xi += vt * in.dt;

  // Mindlin spring plus dashpot: F_t = -S_t xi - eta_t v_t, S_t = 8 G* sqrt(R* d).
  const double s_t = 8.0 * in.g_star * root_rd;
  // sqrt(m* S_t) = sqrt(S_t / S_n) sqrt(m* S_n): one square root less when the ratio is given.
  const double root_ms_t =
      in.tangential_root_ratio > 0.0 ? in.tangential_root_ratio * root_ms_n : std::sqrt(in.m_star * s_t);
  Vec3 ft = -s_t * xi - (2.0 * in.zeta_t * root_ms_t) * vt;

  // Coulomb cap on the total tangential force; when sliding, the spring alone carries the
  // capped force so that the next step's trial force still opposes the slip.
  bool sliding = false;
  const double cap = in.friction * std::abs(fn);
  const double ft_sq = ft.squaredNorm();
  if (ft_sq > cap * cap) {
    sliding = true;
    const double ft_norm = std::sqrt(ft_sq);
    ft = ft_norm > 0.0 ? Vec3(ft * (cap / ft_norm)) : Vec3::Zero();
    xi = s_t > 0.0 ? Vec3(-ft / s_t) : Vec3::Zero();
  }
  return ContactOutput{fn, fn * n + ft, sliding};
}

// Hertz closed forms for a head-on impact at speed v (m/s), elastic (Johnson, Contact Mechanics,
// 1985, section 11.4): duration t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5), maximum overlap
// d_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5), peak force 4/3 E* sqrt(R*) d_max^(3/2).
double hertz_contact_time(double e_star, double r_star, double m_star, double v);
double hertz_max_overlap(double e_star, double r_star, double m_star, double v);

// Rayleigh time of a sphere, s: pi r sqrt(rho / G) / (0.1631 nu + 0.8766) (method.md section 4;
// Thornton & Randall 1988; Li, Xu & Thornton 2005, Powder Technol. 160:219).
double rayleigh_time(double radius, double density, double shear_modulus, double poisson_ratio);

}  // namespace clumpdem
