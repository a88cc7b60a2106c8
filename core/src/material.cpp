#include "clumpdem/material.hpp"

#include <atomic>
#include <cmath>

#include "clumpdem/contact_law.hpp"
#include "clumpdem/error.hpp"

namespace clumpdem {

namespace {
std::uint64_t next_material_id() {
  static std::atomic<std::uint64_t> counter{0};
  return ++counter;
}
}  // namespace

Material Material::make(double young_modulus, double poisson_ratio, double density, std::string name) {
  // Young's modulus: positive, finite or +inf (rigid).
  if (!(young_modulus > 0.0) || std::isnan(young_modulus))
    fail("Young's modulus must be positive (got ", young_modulus, " Pa)");
  // Poisson's ratio: the open interval (-1, 0.5) of a stable isotropic solid.
  if (!(poisson_ratio > -1.0 && poisson_ratio < 0.5))
    fail("Poisson's ratio must lie in (-1, 0.5) (got ", poisson_ratio, ")");
  // Density: positive and finite, except that a rigid material may leave it infinite.
  const bool rigid = std::isinf(young_modulus);
  if (!(density > 0.0) || std::isnan(density) || (std::isinf(density) && !rigid))
    fail("density must be positive and finite (got ", density, " kg/m^3)");
  if (name.find('\0') != std::string::npos)
    fail("material name must not contain a NUL byte (got a name of ", name.size(), " bytes with one)");
  Material m;
  m.young_modulus = young_modulus;
  m.poisson_ratio = poisson_ratio;
  m.density = density;
  m.id = next_material_id();
  m.name = name.empty() ? "material " + std::to_string(m.id) : std::move(name);
  return m;
}

Material Material::rigid(std::string name) {
  return make(std::numeric_limits<double>::infinity(), 0.3, std::numeric_limits<double>::infinity(),
              name.empty() ? "rigid" : std::move(name));
}

namespace {
void check_common(double friction, double zeta_t) {
  if (!(friction >= 0.0) || std::isinf(friction))
    fail("friction coefficient must be >= 0 and finite (got ", friction, ")");
  if (std::isnan(zeta_t) || std::isinf(zeta_t)) fail("tangential damping ratio must be finite (got ", zeta_t, ")");
}
}  // namespace

Interaction Interaction::from_restitution(double e, double friction, double tangential_damping_ratio,
                                          bool clamp_normal_force) {
  if (!(e > 0.0 && e <= 1.0)) fail("coefficient of restitution must lie in (0, 1] (got ", e, ")");
  Interaction it =
      from_damping_ratio(damping_ratio_from_restitution(e), friction, tangential_damping_ratio, clamp_normal_force);
  it.restitution = e;
  return it;
}

Interaction Interaction::from_damping_ratio(double zeta_n, double friction, double tangential_damping_ratio,
                                            bool clamp_normal_force) {
  if (!(zeta_n >= 0.0) || std::isinf(zeta_n)) fail("damping ratio must be >= 0 and finite (got ", zeta_n, ")");
  check_common(friction, tangential_damping_ratio);
  Interaction it;
  it.damping_ratio = zeta_n;
  it.tangential_damping_ratio = tangential_damping_ratio >= 0.0 ? tangential_damping_ratio : zeta_n;
  it.tangential_damping_given = tangential_damping_ratio >= 0.0;
  it.friction = friction;
  it.clamp_normal_force = clamp_normal_force;
  it.restitution = -1.0;
  return it;
}

// 1/E* = (1 - nu_i^2)/E_i + (1 - nu_j^2)/E_j; a rigid side contributes zero.
double effective_young_modulus(const Material& a, const Material& b) {
  const double s = (1.0 - a.poisson_ratio * a.poisson_ratio) / a.young_modulus +
                   (1.0 - b.poisson_ratio * b.poisson_ratio) / b.young_modulus;
  return 1.0 / s;
}

// 1/G* = (2 - nu_i)/G_i + (2 - nu_j)/G_j; a rigid side contributes zero.
double effective_shear_modulus(const Material& a, const Material& b) {
  const double s = (2.0 - a.poisson_ratio) / a.shear_modulus() + (2.0 - b.poisson_ratio) / b.shear_modulus();
  return 1.0 / s;
}

}  // namespace clumpdem
