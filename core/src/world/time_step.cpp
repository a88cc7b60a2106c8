// The time step and its stability bound (docs/method.md "Time step"), and the skin in use.
#include <cmath>
#include <limits>
#include <sstream>

#include "clumpdem/contact_law.hpp"
#include "clumpdem/error.hpp"
#include "clumpdem/world.hpp"

namespace clumpdem {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

// The bound and what sets it: 0.2 x the Rayleigh time of each template's smallest sphere, and
// for a law with a given spring stiffness (hooke's k_n, epsd's k_r) 0.2 x the half period
// pi sqrt(m / k) of that spring on the lightest body it can act on (m* at most half a body's
// mass for a pair, its moment of inertia for the rolling spring).
double World::stability_bound() const { return stability_bound_and_reason(false).first; }

std::string World::stability_bound_reason() const { return stability_bound_and_reason(true).second; }

std::pair<double, std::string> World::stability_bound_and_reason(bool explain) const {
  double bound = kInf;
  std::string reason = "no bodies";
  auto consider = [&](double time, auto&& describe) {
    if (!(0.2 * time < bound)) return;
    bound = 0.2 * time;
    if (!explain) return;
    std::ostringstream os;
    os.precision(4);
    describe(os);
    reason = os.str();
  };
  for (std::size_t t = 0; t < model_.templates.size(); ++t) {
    const Template& tm = *model_.templates[t];
    const Material& m = tm.material();
    const double tr = rayleigh_time(tm.min_radius(), m.density, m.shear_modulus(), m.poisson_ratio);
    consider(tr, [&](std::ostream& os) {
      os << "0.2 x the Rayleigh time " << tr << " s of the smallest sphere (radius " << tm.min_radius()
         << " m, material '" << m.name << "')";
    });
    for (const auto& entry : model_.interactions) {
      const auto& key = entry.first;  // not a structured binding: clang 14 cannot capture one (C++20)
      const auto& it = entry.second;
      if (key.first != model_.template_material[t] && key.second != model_.template_material[t]) continue;
      if (it.normal_model == NormalModel::hooke && it.normal_stiffness > 0.0) {
        const double tc = M_PI * std::sqrt(0.5 * tm.mass() / it.normal_stiffness);
        consider(tc, [&](std::ostream& os) {
          os << "0.2 x the contact time " << tc << " s of the hooke spring k_n = " << it.normal_stiffness
             << " N/m on half the mass of a body of material '" << m.name << "'";
        });
      }
      if (it.rolling_model == RollingModel::epsd && it.rolling_stiffness > 0.0) {
        const double tr_spring = M_PI * std::sqrt(tm.principal_inertia().minCoeff() / it.rolling_stiffness);
        consider(tr_spring, [&](std::ostream& os) {
          os << "0.2 x the half period " << tr_spring << " s of the epsd rolling spring k_r = " << it.rolling_stiffness
             << " N m/rad on a body of material '" << m.name << "'";
        });
      }
    }
  }
  return {bound, reason};
}

double World::dt() const { return dt_ > 0.0 ? dt_ : 0.5 * stability_bound(); }

void World::set_dt(double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) fail("time step must be positive and finite (got ", dt, " s)");
  dt_ = dt;
  model_.dt = dt;
}

double World::effective_skin() const {
  if (skin > 0.0) return skin;
  const double base = std::isfinite(model_.min_sphere_radius) ? 0.2 * model_.min_sphere_radius : 0.0;
  return std::max(base, 2.0 * model_.jkr_reach);
}

}  // namespace clumpdem
