#include "clumpdem/contact_law.hpp"

#include <cmath>

#include "contact/scalar.hpp"

namespace clumpdem {

// zeta = -sqrt(5/6) beta, beta = ln e / sqrt(ln^2 e + pi^2) (method.md section 3).
double damping_ratio_from_restitution(double e) {
  const double l = std::log(e);
  const double beta = l / std::sqrt(l * l + M_PI * M_PI);
  return -std::sqrt(5.0 / 6.0) * beta;
}

double linear_damping_ratio_from_restitution(double e) {
  const double l = std::log(e);
  return -l / std::sqrt(l * l + M_PI * M_PI);
}

using namespace detail::scalar;

ContactOutput evaluate_contact(const ContactInput& in, Vec3& xi) {
  PairLaw law;
  law.e_star = in.e_star;
  law.g_star = in.g_star;
  law.friction = in.friction;
  law.clamp_normal_force = in.clamp_normal_force;
  law.tangential_root_ratio = in.tangential_root_ratio;
  Contact c{};
  c.overlap = in.overlap;
  c.n = lanes(in.normal);
  c.v = lanes(in.velocity);
  c.r_star = in.r_star;
  c.m_star = in.m_star;
  c.zeta_n = in.zeta_n;
  c.zeta_t = in.zeta_t;
  History h{lanes(xi), {}, 0.0};
  const Result r = Law::evaluate<Features::basic>(law, in.dt, c, true, h);
  xi = vec(h.xi);
  return ContactOutput{r.normal_force, vec(r.force), r.sliding};
}

bool law_touches(const PairLaw& law, double overlap, double r_star, bool touching_before) {
  if (overlap > 0.0) return true;
  return law.cohesion == CohesionModel::jkr && touching_before &&
         overlap > jkr_break_overlap(0.5 * law.work_of_adhesion, law.e_star, r_star);
}

ContactResult evaluate_law(const PairLaw& law, const ContactKinematics& k, ContactHistory& history) {
  ContactResult out;
  if (!law_touches(law, k.overlap, k.r_star, k.touching_before)) {
    history = ContactHistory{};
    return out;
  }
  Contact c{};
  c.overlap = k.overlap;
  c.n = lanes(k.normal);
  c.v = lanes(k.velocity);
  c.w = lanes(k.angular_velocity);
  c.w_half = lanes(k.half_step_angular_velocity.allFinite() ? k.half_step_angular_velocity : k.angular_velocity);
  c.r_star = k.r_star;
  c.m_star = k.m_star;
  c.zeta_n = law.zeta_n;
  c.zeta_t = law.zeta_t;
  c.area = k.contact_area;
  c.inv_inertia_sum = k.inv_inertia_sum;
  c.rolling_inertia = k.rolling_inertia;
  History h{lanes(history.xi), lanes(history.rolling), history.twisting};
  const Result r = Law::evaluate<Features::all>(law, k.dt, c, true, h);
  history = ContactHistory{vec(h.xi), vec(h.rolling), h.twisting};
  out.touching = true;
  out.normal_force = r.normal_force;
  out.cohesion_force = r.cohesion_force;
  out.force = vec(r.force);
  out.rolling_torque = vec(r.rolling_torque);
  out.twisting_torque = vec(r.twisting_torque);
  out.sliding = r.sliding;
  return out;
}

double jkr_pulloff_force(double surface_energy, double r_star) { return 3.0 * M_PI * surface_energy * r_star; }

double jkr_break_overlap(double surface_energy, double e_star, double r_star) {
  const double w = 2.0 * surface_energy;
  return -0.75 * std::cbrt(M_PI * M_PI * w * w * r_star / (e_star * e_star));
}

double hertz_contact_time(double e_star, double r_star, double m_star, double v) {
  // t_c = 2 (d_max / v) int_0^1 (1 - x^(5/2))^(-1/2) dx, the integral = sqrt(pi) G(7/5) / G(9/10).
  const double integral = std::sqrt(M_PI) * std::tgamma(1.4) / std::tgamma(0.9);
  return 2.0 * integral * hertz_max_overlap(e_star, r_star, m_star, v) / v;
}

double hertz_max_overlap(double e_star, double r_star, double m_star, double v) {
  return std::pow(15.0 * m_star * v * v / (16.0 * e_star * std::sqrt(r_star)), 0.4);
}

double rayleigh_time(double radius, double density, double shear_modulus, double poisson_ratio) {
  return M_PI * radius * std::sqrt(density / shear_modulus) / (0.1631 * poisson_ratio + 0.8766);
}

}  // namespace clumpdem
