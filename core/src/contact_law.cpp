#include "clumpdem/contact_law.hpp"

#include <cmath>

namespace clumpdem {

// zeta = -sqrt(5/6) beta, beta = ln e / sqrt(ln^2 e + pi^2) (method.md section 3).
double damping_ratio_from_restitution(double e) {
  const double l = std::log(e);
  const double beta = l / std::sqrt(l * l + M_PI * M_PI);
  return -std::sqrt(5.0 / 6.0) * beta;
}

ContactOutput evaluate_contact(const ContactInput& in, Vec3& xi) {
  const Vec3& n = in.normal;
  const double d = in.overlap;

  // Normal: Hertz spring plus dashpot, F_n = 4/3 E* sqrt(R*) d^1.5 - eta_n v_n.
  const double vn = in.velocity.dot(n);
  const double s_n = hertz_normal_stiffness(in.e_star, in.r_star, d);
  double fn = hertz_normal_force(in.e_star, in.r_star, d) - damping_coefficient(in.zeta_n, in.m_star, s_n) * vn;
  if (in.clamp_normal_force && fn < 0.0) fn = 0.0;

  // Tangential history: rotate into the current tangent plane, keeping its magnitude.
  const double xi_norm = xi.norm();
  xi -= xi.dot(n) * n;
  const double xi_proj = xi.norm();
  if (xi_proj > 0.0) xi *= xi_norm / xi_proj;

  // Increment by the tangential slip of this step.
  const Vec3 vt = in.velocity - vn * n;
  xi += vt * in.dt;

  // Mindlin spring plus dashpot: F_t = -S_t xi - eta_t v_t.
  const double s_t = mindlin_tangential_stiffness(in.g_star, in.r_star, d);
  Vec3 ft = -s_t * xi - damping_coefficient(in.zeta_t, in.m_star, s_t) * vt;

  // Coulomb cap on the total tangential force; when sliding, the spring alone carries the
  // capped force so that the next step's trial force still opposes the slip.
  bool sliding = false;
  const double cap = in.friction * std::abs(fn);
  const double ft_norm = ft.norm();
  if (ft_norm > cap) {
    sliding = true;
    ft = ft_norm > 0.0 ? Vec3(ft * (cap / ft_norm)) : Vec3::Zero();
    xi = s_t > 0.0 ? Vec3(-ft / s_t) : Vec3::Zero();
  }

  return ContactOutput{fn, fn * n + ft, sliding};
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
