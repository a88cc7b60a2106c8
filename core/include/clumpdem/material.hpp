// Materials and the contact parameters of a pair of materials.
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "clumpdem/pair_law.hpp"

namespace clumpdem {

// An elastic material. Copies share an id, and the id is what interactions are keyed by.
struct Material {
  double young_modulus = 0.0;  // E, Pa; +inf for a rigid (wall-only) material
  double poisson_ratio = 0.0;  // nu, in (-1, 0.5)
  double density = 0.0;        // rho, kg/m^3 (ignored for rigid materials)
  std::string name;            // for messages; defaults to "material <id>"
  std::uint64_t id = 0;

  // Validates the values and assigns a fresh id. Throws std::invalid_argument on bad input.
  static Material make(double young_modulus, double poisson_ratio, double density, std::string name = "");
  // A rigid wall material: infinite Young's modulus, so E* and G* are the sphere's alone.
  static Material rigid(std::string name = "");

  bool is_rigid() const { return young_modulus == std::numeric_limits<double>::infinity(); }
  // Shear modulus G = E / (2 (1 + nu)), Pa.
  double shear_modulus() const { return young_modulus / (2.0 * (1.0 + poisson_ratio)); }
};

// Contact parameters of one material pair (method.md section 3 and "Contact sub-models").
// The defaults are today's law: Hertz, Mindlin with the Coulomb cap, no rolling or twisting
// resistance, no cohesion. A parameter is read only by the sub-models that name it in the
// table (contact_models.hpp); World::set_interaction() refuses one given for a sub-model not
// chosen, and a chosen sub-model without its required parameters.
struct Interaction {
  double damping_ratio = 0.0;             // zeta_n, >= 0
  double tangential_damping_ratio = 0.0;  // zeta_t, >= 0
  double friction = 0.0;                  // Coulomb mu, >= 0
  bool clamp_normal_force = false;        // F_n >= 0 if true (default: off, see docs/method.md)
  double restitution = -1.0;              // the e it was made from, or -1 if given as zeta
  // Whether zeta_t was given (else it follows zeta_n, also when zeta_n is derived again from
  // the restitution for another normal model).
  bool tangential_damping_given = false;

  NormalModel normal_model = NormalModel::hertz;
  TangentialModel tangential_model = TangentialModel::mindlin;
  RollingModel rolling_model = RollingModel::none;
  TwistingModel twisting_model = TwistingModel::none;
  CohesionModel cohesion_model = CohesionModel::none;
  double normal_stiffness = 0.0;         // hooke k_n, N/m (0: from characteristic_velocity)
  double characteristic_velocity = 0.0;  // hooke: k_n from the Hertz contact at this speed, m/s
  double tangential_stiffness = 0.0;     // linear k_t, N/m (0: 2/7 k_n, with hooke only)
  double rolling_friction = 0.0;         // mu_r (cdt, epsd), dimensionless (a length over R*)
  double rolling_stiffness = 0.0;        // epsd k_r, N m/rad (0: 2.25 mu_r^2 R*^2 S_n)
  double rolling_damping = 0.0;          // epsd viscous ratio eta_r (0: none)
  double cohesion_energy_density = 0.0;  // sjkr k_c, J/m^3 (N/m^2)
  double surface_energy = 0.0;           // jkr, dmt: gamma per surface, J/m^2 (w = 2 gamma)

  // From a coefficient of restitution e in (0, 1]: zeta_n from the relation of the normal
  // model (Hertz: the EDEM/LIGGGHTS one), zeta_t = zeta_n unless tangential_damping_ratio >= 0
  // is given.
  static Interaction from_restitution(double e, double friction, double tangential_damping_ratio = -1.0,
                                      bool clamp_normal_force = false);
  // From damping ratios directly; zeta_t = zeta_n when tangential_damping_ratio < 0.
  static Interaction from_damping_ratio(double zeta_n, double friction, double tangential_damping_ratio = -1.0,
                                        bool clamp_normal_force = false);

  // A sub-model by kind ("normal", "tangential", "rolling", "twisting", "cohesion") and name,
  // and a parameter by name (contact_models.hpp lists both); unknown names and values out of
  // range throw std::invalid_argument naming what is allowed. Chainable.
  Interaction& set_model(const std::string& kind, const std::string& name);
  Interaction& set(const std::string& parameter, double value);
  // The whole: every parameter in range, each chosen sub-model's required parameters given,
  // no parameter given for a sub-model not chosen. Throws std::invalid_argument.
  void validate() const;
};

// Effective moduli of a material pair, Pa (method.md section 3):
// 1/E* = (1 - nu_i^2)/E_i + (1 - nu_j^2)/E_j,  1/G* = (2 - nu_i)/G_i + (2 - nu_j)/G_j.
double effective_young_modulus(const Material& a, const Material& b);
double effective_shear_modulus(const Material& a, const Material& b);

}  // namespace clumpdem
