#include "clumpdem/contact_law.hpp"

#include <cmath>

namespace clumpdem {

// zeta = -sqrt(5/6) beta, beta = ln e / sqrt(ln^2 e + pi^2) (method.md section 3).
double damping_ratio_from_restitution(double e) {
  const double l = std::log(e);
  const double beta = l / std::sqrt(l * l + M_PI * M_PI);
  return -std::sqrt(5.0 / 6.0) * beta;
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
