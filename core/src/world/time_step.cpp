// The time step and its stability bound (docs/method.md "Time step"), and the skin in use.
#include <algorithm>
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

// The stability limit of the integrator (velocity Verlet with the contact velocity extrapolated
// to t + h, docs/method.md "Time step") for x'' + 2 zeta w x' + w^2 x = 0: w h < 2 / (sqrt(1 +
// 4 zeta^2) + 2 zeta) (2 at zeta = 0, 1 / (2 zeta) for large zeta; this form has no
// cancellation, and no overflow below zeta = 1e150).
double damped_stability_limit(double zeta) {
  if (!(zeta > 0.0)) return 2.0;
  if (zeta > 1e150) return 0.5 / zeta;
  return 2.0 / (std::sqrt(1.0 + 4.0 * zeta * zeta) + 2.0 * zeta);
}

// The bound and what sets it: 0.2 x the Rayleigh time of each template's smallest sphere, and
// for a law with a given spring stiffness (hooke's k_n, epsd's k_r) 0.2 x the half period
// pi sqrt(m / k) of that spring on the lightest body it can act on (m* at most half a body's
// mass for a pair, its moment of inertia for the rolling spring).
double World::stability_bound() const { return stability_bound_and_reason(false).first; }

std::string World::stability_bound_reason() const { return stability_bound_and_reason(true).second; }

std::pair<double, std::string> World::stability_bound_and_reason(bool explain, double* undamped) const {
  double bound = kInf, bound_undamped = kInf;
  std::string reason = "no bodies";
  // A bound h_max, damped or not (only the undamped ones set the default dt, see dt()).
  auto consider_bound = [&](double h_max, bool damped, auto&& describe) {
    if (!damped) bound_undamped = std::min(bound_undamped, h_max);
    if (!(h_max < bound)) return;
    bound = h_max;
    if (!explain) return;
    std::ostringstream os;
    os.precision(4);
    describe(os);
    reason = os.str();
  };
  // An undamped oscillation of period-like time scale `time`: h_max = 0.2 time.
  auto consider = [&](double time, auto&& describe) { consider_bound(0.2 * time, false, describe); };
  for (std::size_t t = 0; t < model_.templates.size(); ++t) {
    const Template& tm = *model_.templates[t];
    const Material& m = tm.material();
    const double tr = rayleigh_time(tm.min_radius(), m.density, m.shear_modulus(), m.poisson_ratio);
    consider(tr, [&](std::ostream& os) {
      os << "0.2 x the Rayleigh time " << tr << " s of the smallest sphere (radius " << tm.min_radius()
         << " m, material '" << m.name << "')";
    });
    // The damped oscillator's limit w h < damped_stability_limit(zeta), zeta the larger of the
    // normal and tangential ratios, w = sqrt(S / m*) with m* half the body's mass and S the
    // contact stiffness: hooke's k_n, or Hertz's S_n = 2 E* sqrt(R d) against a rigid wall at
    // the overlap d = 0.1 R of the smallest sphere (beyond the 5 % at which the guards warn).
    // Below zeta of about 0.6 the Rayleigh bound above is the smaller.
    const double r_min = tm.min_radius();
    const double e_wall = m.young_modulus / (1.0 - m.poisson_ratio * m.poisson_ratio);
    const double w_hertz = std::sqrt(2.0 * e_wall * r_min * std::sqrt(0.1) / (0.5 * tm.mass()));
    for (const auto& entry : model_.interactions) {
      const auto& key = entry.first;  // not a structured binding: clang 14 cannot capture one (C++20)
      const auto& it = entry.second;
      if (key.first != model_.template_material[t] && key.second != model_.template_material[t]) continue;
      const double zeta = std::max(it.damping_ratio, it.tangential_damping_ratio);
      if (zeta > 0.0) {
        const bool hooke = it.normal_model == NormalModel::hooke && it.normal_stiffness > 0.0;
        const double w = hooke ? std::sqrt(it.normal_stiffness / (0.5 * tm.mass())) : w_hertz;
        const double limit = damped_stability_limit(zeta);
        consider_bound(limit / w, true, [&](std::ostream& os) {
          os << "the damped contact oscillator's limit w h < " << limit << " for the damping ratio " << zeta
             << ", w = " << w << " rad/s ("
             << (hooke ? "the hooke spring k_n" : "Hertz at an overlap of 0.1 x the smallest radius")
             << ") on half the mass of a body of material '" << m.name << "' (docs/method.md \"Time step\")";
        });
      }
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
  if (undamped) *undamped = bound_undamped;
  return {bound, reason};
}

// The default: half the bound without damping (as before damping entered the bound), or the
// damped bound where that is smaller (damping ratios above about 1.4).
double World::dt() const {
  if (dt_ > 0.0) return dt_;
  double undamped = kInf;
  const double bound = stability_bound_and_reason(false, &undamped).first;
  return std::min(0.5 * undamped, bound);
}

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
