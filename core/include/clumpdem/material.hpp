// Materials and the contact parameters of a pair of materials.
#pragma once

#include <cstdint>
#include <limits>
#include <string>

namespace clumpdem {

// An elastic material. Copies share an id, and the id is what interactions are keyed by.
struct Material {
  double young_modulus = 0.0;  // E, Pa; +inf for a rigid (wall-only) material
  double poisson_ratio = 0.0;  // nu, in (-1, 0.5)
  double density = 0.0;        // rho, kg/m^3 (ignored for rigid materials)
  std::string name;            // for messages; defaults to "material <id>"
  std::uint64_t id = 0;

  // Validates the values and assigns a fresh id. Throws std::invalid_argument on bad input.
  static Material make(double young_modulus, double poisson_ratio, double density,
                       std::string name = "");
  // A rigid wall material: infinite Young's modulus, so E* and G* are the sphere's alone.
  static Material rigid(std::string name = "");

  bool is_rigid() const { return young_modulus == std::numeric_limits<double>::infinity(); }
  // Shear modulus G = E / (2 (1 + nu)), Pa.
  double shear_modulus() const { return young_modulus / (2.0 * (1.0 + poisson_ratio)); }
};

// Contact parameters of one material pair (method.md section 3).
struct Interaction {
  double damping_ratio = 0.0;             // zeta_n, >= 0
  double tangential_damping_ratio = 0.0;  // zeta_t, >= 0
  double friction = 0.0;                  // Coulomb mu, >= 0
  bool clamp_normal_force = false;        // F_n >= 0 if true (default: off, see docs/method.md)
  double restitution = -1.0;              // the e it was made from, or -1 if given as zeta

  // From a coefficient of restitution e in (0, 1]: zeta_n from the EDEM/LIGGGHTS relation,
  // zeta_t = zeta_n unless tangential_damping_ratio >= 0 is given.
  static Interaction from_restitution(double e, double friction, double tangential_damping_ratio = -1.0,
                                      bool clamp_normal_force = false);
  // From damping ratios directly; zeta_t = zeta_n when tangential_damping_ratio < 0.
  static Interaction from_damping_ratio(double zeta_n, double friction, double tangential_damping_ratio = -1.0,
                                        bool clamp_normal_force = false);
};

// Effective moduli of a material pair, Pa (method.md section 3):
// 1/E* = (1 - nu_i^2)/E_i + (1 - nu_j^2)/E_j,  1/G* = (2 - nu_i)/G_i + (2 - nu_j)/G_j.
double effective_young_modulus(const Material& a, const Material& b);
double effective_shear_modulus(const Material& a, const Material& b);

}  // namespace clumpdem
