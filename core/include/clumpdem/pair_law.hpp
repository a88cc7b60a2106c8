// The contact law of one material pair as the engine evaluates it: the sub-models chosen and
// their constants, compiled once per pair from the materials and the Interaction
// (compile_law() in contact_law.hpp). Plain data, no functions: the vector kernels read it too
// (they are compiled for other instruction sets and must share no inline code).
#pragma once

namespace clumpdem {

// The sub-models a material pair's contact law is composed of (docs/method.md "Contact
// sub-models"; their names, parameters and ranges: contact_models.hpp, one table).
enum class NormalModel { hertz, hooke };
enum class TangentialModel { mindlin, linear };
enum class RollingModel { none, cdt, epsd };
enum class TwistingModel { none, marshall };
enum class CohesionModel { none, sjkr, jkr, dmt };

struct PairLaw {
  NormalModel normal = NormalModel::hertz;
  TangentialModel tangential = TangentialModel::mindlin;
  RollingModel rolling = RollingModel::none;
  TwistingModel twisting = TwistingModel::none;
  CohesionModel cohesion = CohesionModel::none;
  double e_star = 0.0, g_star = 0.0;   // effective moduli, Pa
  double zeta_n = 0.0, zeta_t = 0.0;   // damping ratios (for the normal model chosen)
  double friction = 0.0;               // Coulomb mu
  double tangential_root_ratio = 0.0;  // sqrt(S_t / S_n) = sqrt(4 G* / E*) for hertz + mindlin, else 0
  bool clamp_normal_force = false;
  double normal_stiffness = 0.0;         // hooke k_n, N/m (0: from characteristic_velocity per contact)
  double characteristic_velocity = 0.0;  // hooke, m/s
  double tangential_stiffness = 0.0;     // linear k_t, N/m (0: 2/7 k_n)
  double rolling_friction = 0.0;         // mu_r
  double rolling_stiffness = 0.0;        // epsd k_r, N m/rad (0: 2.25 mu_r^2 R*^2 S_n)
  double rolling_damping = 0.0;          // epsd eta_r
  double cohesion_energy_density = 0.0;  // sjkr k_c, J/m^3
  double work_of_adhesion = 0.0;         // jkr, dmt: w = 2 gamma, J/m^2
  bool set = false;                      // an interaction was given for this pair
  // Whether the vector kernels may take it (the same source, contact/law.hpp, instantiated for
  // four or eight lanes): every law but JKR and Hooke from a characteristic velocity, which take
  // the scalar path (a cube root or a power per contact).
  bool kernel = false;
  // Whether contacts need the rolling / twisting history, the relative angular velocity.
  bool extended = false;
};

}  // namespace clumpdem
