// The Hertz-Mindlin contact law with viscous damping and Coulomb friction, as plain functions
// that know no engine types (method.md section 3; Karavaev, Kopysov & Sarmakeeva 2015, eqs. for
// F_n and F_t; Tsuji, Tanaka & Ishida 1992 for the damping form; the restitution relation as in
// EDEM and LIGGGHTS, e.g. Antypov & Elliott 2011, EPL 94:50004).
#pragma once

#include <cmath>
#include <limits>

#include "clumpdem/material.hpp"
#include "clumpdem/pair_law.hpp"
#include "clumpdem/types.hpp"

namespace clumpdem {

// Damping ratio zeta for a coefficient of restitution e in (0, 1]:
// beta = ln(e) / sqrt(ln(e)^2 + pi^2), zeta = -sqrt(5/6) beta.
double damping_ratio_from_restitution(double e);
// The same for a linear spring (hooke), exact: zeta = -ln(e) / sqrt(ln(e)^2 + pi^2), from
// e = exp(-zeta pi / sqrt(1 - zeta^2)).
double linear_damping_ratio_from_restitution(double e);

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
  double overlap;  // d_n > 0, m
  Vec3 normal;     // unit normal from i to j
  Vec3 velocity;   // velocity of j's surface relative to i's at the contact point, m/s
  double dt;       // time step, s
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
// The default law of evaluate_law() (hertz, mindlin, nothing else), bit for bit.
ContactOutput evaluate_contact(const ContactInput& in, Vec3& xi);

// --- The composed law (docs/method.md "Contact sub-models") --------------------------------

// The law of a material pair (pair_law.hpp) from its materials and interaction; the
// interaction is validated first (Interaction::validate()).
PairLaw compile_law(const Material& a, const Material& b, const Interaction& interaction);

// One contact of the pair (i, j), n from i to j.
struct ContactKinematics {
  double overlap = 0.0;                  // d, m (< 0 only for a JKR contact held in tension)
  Vec3 normal = Vec3::UnitZ();           // n, unit, from i to j
  Vec3 velocity = Vec3::Zero();          // j's surface relative to i's at the contact point, m/s
  Vec3 angular_velocity = Vec3::Zero();  // omega_j - omega_i, rad/s
  // The same from the half-step angular momenta (cdt, epsd; docs/method.md); NaN: as above.
  Vec3 half_step_angular_velocity = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  double r_star = 0.0, m_star = 0.0;  // R* (m), m* (kg)
  double contact_area = 0.0;          // area of the intersection circle, m^2 (sjkr)
  double inv_inertia_sum = 0.0;       // 1/I_i + 1/I_j, 1/(kg m^2) (cdt's limit)
  double rolling_inertia = 0.0;       // I_r, kg m^2 (epsd's viscous part)
  bool touching_before = false;       // the pair touched at the last evaluation (JKR)
  double dt = 0.0;                    // s
};
// Its history: tangential spring (m), epsd spring couple on j (N m), marshall twist (rad).
struct ContactHistory {
  Vec3 xi = Vec3::Zero();
  Vec3 rolling = Vec3::Zero();
  double twisting = 0.0;
};
struct ContactResult {
  bool touching = false;        // false: no force, and the history is reset
  double normal_force = 0.0;    // signed, along n (positive pushes j away), cohesion included, N
  double cohesion_force = 0.0;  // the cohesive part of it (<= 0), N
  Vec3 force = Vec3::Zero();    // total force on j (the opposite on i), N
  Vec3 rolling_torque = Vec3::Zero(), twisting_torque = Vec3::Zero();  // couples on j, N m
  bool sliding = false;                                                // the Coulomb cap was active
};
// Whether the pair is in contact: d > 0, or for jkr d > jkr_break_overlap() when it touched
// at the last evaluation.
bool law_touches(const PairLaw& law, double overlap, double r_star, bool touching_before);
// The composed law for one contact, the history updated, as the World evaluates it.
ContactResult evaluate_law(const PairLaw& law, const ContactKinematics& k, ContactHistory& history);

// JKR closed forms (gamma the surface energy, w = 2 gamma): pull-off force 3 pi gamma R* (load
// controlled); the overlap at which a contact in tension breaks, d_c = -3/4 (pi^2 w^2 R* /
// E*^2)^(1/3) (displacement controlled, where dd/da = 0).
double jkr_pulloff_force(double surface_energy, double r_star);
double jkr_break_overlap(double surface_energy, double e_star, double r_star);

// Hertz closed forms for a head-on impact at speed v (m/s), elastic (Johnson, Contact Mechanics,
// 1985, section 11.4): duration t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5), maximum overlap
// d_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5), peak force 4/3 E* sqrt(R*) d_max^(3/2).
double hertz_contact_time(double e_star, double r_star, double m_star, double v);
double hertz_max_overlap(double e_star, double r_star, double m_star, double v);

// Rayleigh time of a sphere, s: pi r sqrt(rho / G) / (0.1631 nu + 0.8766) (method.md section 4;
// Thornton & Randall 1988; Li, Xu & Thornton 2005, Powder Technol. 160:219).
double rayleigh_time(double radius, double density, double shear_modulus, double poisson_ratio);

}  // namespace clumpdem
