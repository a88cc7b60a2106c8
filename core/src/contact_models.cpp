// The registration table of the contact sub-models (contact_models.hpp), the Interaction's
// setters and checks that read it, and the compilation of a material pair's law.
#include "clumpdem/contact_models.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "clumpdem/contact_law.hpp"
#include "clumpdem/error.hpp"

namespace clumpdem {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNone = std::numeric_limits<double>::quiet_NaN();  // no default: must be given

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + names[i];
  return out;
}
}  // namespace

const std::vector<const char*>& contact_model_kinds() {
  static const std::vector<const char*> kinds{"normal", "damping", "tangential", "rolling", "twisting", "cohesion"};
  return kinds;
}

const std::vector<ContactParameter>& contact_parameters() {
  static const std::vector<ContactParameter> table{
      {"restitution", "1", &Interaction::restitution, kNone, 0.0, 1.0, true,
       "coefficient of restitution e of a head-on impact; sets zeta_n by the normal model's relation"},
      {"damping_ratio", "1", &Interaction::damping_ratio, kNone, 0.0, kInf, false, "normal damping ratio zeta_n"},
      {"tangential_damping_ratio", "1", &Interaction::tangential_damping_ratio, kNone, 0.0, kInf, false,
       "tangential damping ratio zeta_t (default: zeta_n)"},
      {"friction", "1", &Interaction::friction, 0.0, 0.0, kInf, false, "Coulomb friction coefficient mu"},
      {"normal_stiffness", "N/m", &Interaction::normal_stiffness, 0.0, 0.0, kInf, false,
       "hooke: spring stiffness k_n (or give characteristic_velocity)"},
      {"characteristic_velocity", "m/s", &Interaction::characteristic_velocity, 0.0, 0.0, kInf, false,
       "hooke: k_n = 16/15 sqrt(R*) E* (15 m* v_c^2 / (16 sqrt(R*) E*))^(1/5) per contact"},
      {"tangential_stiffness", "N/m", &Interaction::tangential_stiffness, 0.0, 0.0, kInf, false,
       "linear: spring stiffness k_t (default with hooke and a given k_n: 2/7 k_n)"},
      {"rolling_friction", "1", &Interaction::rolling_friction, 0.0, 0.0, kInf, false,
       "rolling friction coefficient mu_r: the limit couple is mu_r R* N"},
      {"rolling_stiffness", "N m/rad", &Interaction::rolling_stiffness, 0.0, 0.0, kInf, false,
       "epsd: rolling spring stiffness k_r (default 2.25 mu_r^2 R*^2 S_n)"},
      {"rolling_damping", "1", &Interaction::rolling_damping, 0.0, 0.0, kInf, false,
       "epsd: viscous ratio eta_r of the rolling dashpot 2 eta_r sqrt(I_r k_r) (0: none)"},
      {"cohesion_energy_density", "J/m^3", &Interaction::cohesion_energy_density, 0.0, 0.0, kInf, false,
       "sjkr: k_c, the attraction per unit contact area"},
      {"surface_energy", "J/m^2", &Interaction::surface_energy, 0.0, 0.0, kInf, false,
       "jkr, dmt: surface energy gamma of each surface; work of adhesion w = 2 gamma"},
  };
  return table;
}

const std::vector<ContactSubModel>& contact_sub_models() {
  static const std::vector<ContactSubModel> table{
      {"normal",
       "hertz",
       static_cast<int>(NormalModel::hertz),
       "F_e = 4/3 E* sqrt(R*) d^1.5, S_n = 2 E* sqrt(R* d)",
       "Hertz 1882; Johnson 1985",
       0,
       {},
       {}},
      {"normal",
       "hooke",
       static_cast<int>(NormalModel::hooke),
       "linear spring F_e = k_n d",
       "LIGGGHTS hooke",
       0,
       {"normal_stiffness", "characteristic_velocity"},
       {"normal_stiffness", "characteristic_velocity"}},
      {"damping",
       "restitution",
       0,
       "F_d = -2 zeta_n sqrt(m* S_n) v_n, zeta_n from e (exact for hertz and hooke)",
       "Tsuji et al. 1992; Antypov & Elliott 2011",
       0,
       {"restitution", "tangential_damping_ratio"},
       {"restitution"}},
      {"damping",
       "ratio",
       1,
       "F_d = -2 zeta_n sqrt(m* S_n) v_n with zeta_n given",
       "",
       0,
       {"damping_ratio", "tangential_damping_ratio"},
       {}},
      {"tangential",
       "mindlin",
       static_cast<int>(TangentialModel::mindlin),
       "history spring S_t = 8 G* a and dashpot, capped at mu N",
       "Mindlin 1949; Cundall & Strack 1979",
       3,
       {"friction"},
       {}},
      {"tangential",
       "linear",
       static_cast<int>(TangentialModel::linear),
       "history spring S_t = k_t and dashpot, capped at mu N",
       "Cundall & Strack 1979",
       3,
       {"friction", "tangential_stiffness"},
       {}},
      {"rolling", "none", static_cast<int>(RollingModel::none), "no rolling resistance", "", 0, {}, {}},
      {"rolling",
       "cdt",
       static_cast<int>(RollingModel::cdt),
       "constant directional torque mu_r R* N against the relative rolling, limited to stop it within a step",
       "Ai et al. 2011 model A; LIGGGHTS cdt",
       0,
       {"rolling_friction"},
       {"rolling_friction"}},
      {"rolling",
       "epsd",
       static_cast<int>(RollingModel::epsd),
       "elastic-plastic spring-dashpot: spring k_r, plastic limit mu_r R* N, optional dashpot",
       "Ai et al. 2011 model C; LIGGGHTS epsd2, LAMMPS sds",
       3,
       {"rolling_friction", "rolling_stiffness", "rolling_damping"},
       {"rolling_friction"}},
      {"twisting", "none", static_cast<int>(TwistingModel::none), "no twisting resistance", "", 0, {}, {}},
      {"twisting",
       "marshall",
       static_cast<int>(TwistingModel::marshall),
       "twist spring S_t a^2/2 and dashpot, capped at 2/3 a mu N",
       "Marshall 2009; LAMMPS marshall",
       1,
       {},
       {}},
      {"cohesion", "none", static_cast<int>(CohesionModel::none), "no cohesion", "", 0, {}, {}},
      {"cohesion",
       "sjkr",
       static_cast<int>(CohesionModel::sjkr),
       "F_c = -k_c A while overlapping (A: contact area)",
       "LIGGGHTS cohesion sjkr",
       0,
       {"cohesion_energy_density"},
       {"cohesion_energy_density"}},
      {"cohesion",
       "jkr",
       static_cast<int>(CohesionModel::jkr),
       "Johnson-Kendall-Roberts: F from the contact radius, held in tension until d_c",
       "Johnson, Kendall & Roberts 1971",
       0,
       {"surface_energy"},
       {"surface_energy"}},
      {"cohesion",
       "dmt",
       static_cast<int>(CohesionModel::dmt),
       "Hertz plus F_c = -2 pi w R* while overlapping",
       "Derjaguin, Muller & Toporov 1975",
       0,
       {"surface_energy"},
       {"surface_energy"}},
  };
  return table;
}

const ContactSubModel& contact_sub_model(const std::string& kind, const std::string& name) {
  std::vector<std::string> names;
  bool kind_known = false;
  for (const ContactSubModel& m : contact_sub_models()) {
    if (kind != m.kind) continue;
    kind_known = true;
    if (name == m.name) return m;
    names.push_back(std::string("'") + m.name + "'");
  }
  if (!kind_known) {
    std::vector<std::string> kinds;
    for (const char* k : contact_model_kinds()) kinds.push_back(k);
    fail("unknown contact sub-model kind '", kind, "'; the kinds are ", join(kinds));
  }
  fail("unknown ", kind, " model '", name, "'; the ", kind, " models are ", join(names));
}

const ContactParameter& contact_parameter(const std::string& name) {
  std::vector<std::string> names;
  for (const ContactParameter& p : contact_parameters()) {
    if (name == p.name) return p;
    names.push_back(p.name);
  }
  fail("unknown contact parameter '", name, "'; the parameters are ", join(names));
}

const ContactSubModel& chosen_sub_model(const Interaction& it, const std::string& kind) {
  int code = 0;
  if (kind == "normal")
    code = static_cast<int>(it.normal_model);
  else if (kind == "damping")
    code = it.restitution >= 0.0 ? 0 : 1;
  else if (kind == "tangential")
    code = static_cast<int>(it.tangential_model);
  else if (kind == "rolling")
    code = static_cast<int>(it.rolling_model);
  else if (kind == "twisting")
    code = static_cast<int>(it.twisting_model);
  else if (kind == "cohesion")
    code = static_cast<int>(it.cohesion_model);
  else
    contact_sub_model(kind, "");  // throws: unknown kind
  for (const ContactSubModel& m : contact_sub_models())
    if (kind == m.kind && m.code == code) return m;
  fail("interaction has an invalid ", kind, " model (code ", code, ")");
}

Interaction& Interaction::set_model(const std::string& kind, const std::string& name) {
  if (kind == "damping") fail("the damping model follows from the parameter given: restitution or damping_ratio");
  const ContactSubModel& m = contact_sub_model(kind, name);
  if (kind == "normal") normal_model = static_cast<NormalModel>(m.code);
  if (kind == "tangential") tangential_model = static_cast<TangentialModel>(m.code);
  if (kind == "rolling") rolling_model = static_cast<RollingModel>(m.code);
  if (kind == "twisting") twisting_model = static_cast<TwistingModel>(m.code);
  if (kind == "cohesion") cohesion_model = static_cast<CohesionModel>(m.code);
  return *this;
}

namespace {
void check_range(const ContactParameter& p, double value) {
  const bool below = p.min_open ? !(value > p.min) : !(value >= p.min);
  if (std::isnan(value) || std::isinf(value) || below || value > p.max) {
    std::ostringstream range;
    range << (p.min_open ? "(" : "[") << p.min << ", " << (std::isinf(p.max) ? "inf)" : std::to_string(p.max) + "]");
    const std::string unit = std::string(p.unit) == "1" ? "" : std::string(" ") + p.unit;
    fail(p.name, " must be finite and lie in ", range.str(), unit, " (got ", value, ")");
  }
}
}  // namespace

Interaction& Interaction::set(const std::string& parameter, double value) {
  const ContactParameter& p = contact_parameter(parameter);
  check_range(p, value);
  this->*p.field = value;
  if (parameter == "restitution") damping_ratio = damping_ratio_from_restitution(value);
  if (parameter == "damping_ratio") restitution = -1.0;
  if (parameter == "tangential_damping_ratio") tangential_damping_given = true;
  return *this;
}

void Interaction::validate() const {
  // Ranges (restitution only when given: -1 marks a law given by damping ratios).
  for (const ContactParameter& p : contact_parameters()) {
    const double v = this->*p.field;
    if (p.field == &Interaction::restitution && v == -1.0) continue;
    check_range(p, v);
  }
  // What the chosen sub-models read, and what they require.
  std::vector<std::string> read;
  for (const char* kind : contact_model_kinds()) {
    const ContactSubModel& m = chosen_sub_model(*this, kind);
    for (const char* name : m.parameters) read.push_back(name);
    if (m.required.empty()) continue;
    bool given = false;
    std::vector<std::string> names;
    for (const char* name : m.required) {
      given = given || this->*contact_parameter(name).field > 0.0;
      names.push_back(name);
    }
    if (!given) fail(kind, " model '", m.name, "' needs ", names.size() > 1 ? "one of " : "", join(names), " > 0");
  }
  // A parameter given for a sub-model not chosen is a mistake (the law would ignore it).
  for (const ContactParameter& p : contact_parameters()) {
    if (p.field == &Interaction::restitution || p.field == &Interaction::damping_ratio ||
        p.field == &Interaction::tangential_damping_ratio || p.field == &Interaction::friction)
      continue;
    bool is_read = false;
    for (const std::string& r : read) is_read = is_read || r == p.name;
    if (!is_read && this->*p.field != p.default_value) {
      std::vector<std::string> users;
      for (const ContactSubModel& m : contact_sub_models())
        for (const char* name : m.parameters)
          if (std::string(name) == p.name) users.push_back(std::string(m.kind) + "_model='" + m.name + "'");
      fail(p.name, " = ", this->*p.field, " is read only by ", join(users), ", which this interaction does not choose");
    }
  }
  // Combinations.
  if (normal_model == NormalModel::hooke && normal_stiffness > 0.0 && characteristic_velocity > 0.0)
    fail("normal model 'hooke' takes one of normal_stiffness and characteristic_velocity, not both");
  if (tangential_model == TangentialModel::linear && !(tangential_stiffness > 0.0) &&
      !(normal_model == NormalModel::hooke && normal_stiffness > 0.0))
    fail(
        "tangential model 'linear' needs tangential_stiffness > 0 (its default, 2/7 k_n, needs normal model "
        "'hooke' with normal_stiffness)");
  if (cohesion_model == CohesionModel::jkr && normal_model != NormalModel::hertz)
    fail("cohesion model 'jkr' replaces the Hertz force and needs normal model 'hertz'");
}

PairLaw compile_law(const Material& a, const Material& b, const Interaction& it) {
  it.validate();
  PairLaw law;
  law.normal = it.normal_model;
  law.tangential = it.tangential_model;
  law.rolling = it.rolling_model;
  law.twisting = it.twisting_model;
  law.cohesion = it.cohesion_model;
  law.e_star = effective_young_modulus(a, b);
  law.g_star = effective_shear_modulus(a, b);
  law.friction = it.friction;
  law.clamp_normal_force = it.clamp_normal_force;
  law.zeta_n = it.damping_ratio;
  law.zeta_t = it.tangential_damping_ratio;
  if (it.normal_model == NormalModel::hooke && it.restitution > 0.0) {
    law.zeta_n = linear_damping_ratio_from_restitution(it.restitution);
    if (!it.tangential_damping_given) law.zeta_t = law.zeta_n;
  }
  const bool hertz_mindlin = it.normal_model == NormalModel::hertz && it.tangential_model == TangentialModel::mindlin;
  law.tangential_root_ratio = hertz_mindlin && law.e_star > 0.0 ? std::sqrt(4.0 * law.g_star / law.e_star) : 0.0;
  law.normal_stiffness = it.normal_stiffness;
  law.characteristic_velocity = it.characteristic_velocity;
  law.tangential_stiffness = it.tangential_stiffness > 0.0 ? it.tangential_stiffness : 2.0 / 7.0 * it.normal_stiffness;
  law.rolling_friction = it.rolling_friction;
  law.rolling_stiffness = it.rolling_stiffness;
  law.rolling_damping = it.rolling_damping;
  law.cohesion_energy_density = it.cohesion_energy_density;
  law.work_of_adhesion = 2.0 * it.surface_energy;
  law.extended = it.rolling_model != RollingModel::none || it.twisting_model != TwistingModel::none ||
                 it.cohesion_model != CohesionModel::none;
  law.kernel =
      it.cohesion_model != CohesionModel::jkr && (it.normal_model == NormalModel::hertz || it.normal_stiffness > 0.0);
  law.set = true;
  return law;
}

}  // namespace clumpdem
