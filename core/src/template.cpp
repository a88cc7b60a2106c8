#include "clumpdem/template.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "clumpdem/error.hpp"

namespace clumpdem {

namespace {
std::uint64_t next_template_id() {
  static std::atomic<std::uint64_t> counter{0};
  return ++counter;
}

// Template materials deform: a rigid (infinite-modulus) material is for walls only.
void check_body_material(const Material& m) {
  if (m.is_rigid() || !std::isfinite(m.density))
    fail("material '", m.name,
         "' is rigid: rigid materials are for walls only, a body needs finite "
         "Young's modulus and density");
  if (m.id == 0) fail("material was not made with Material::make");
}

void check_radius(double r, std::size_t i) {
  if (!(r > 0.0) || !std::isfinite(r)) fail("sphere ", i, ": radius must be positive and finite (got ", r, " m)");
}
}  // namespace

std::shared_ptr<const Template> Template::sphere(double radius, const Material& material) {
  check_body_material(material);
  check_radius(radius, 0);
  return from_spheres({Vec3::Zero()}, {radius}, material, MassProperties::solid_sphere(radius, material.density));
}

std::shared_ptr<const Template> Template::from_spheres(const std::vector<Vec3>& centers,
                                                       const std::vector<double>& radii, const Material& material,
                                                       const MassProperties& mass_properties) {
  // Input: matching non-empty lists, finite centres, positive radii, a physical body.
  check_body_material(material);
  if (centers.empty()) fail("a template needs at least one sphere");
  if (centers.size() != radii.size()) fail("got ", centers.size(), " sphere centres but ", radii.size(), " radii");
  for (std::size_t i = 0; i < centers.size(); ++i) {
    if (!centers[i].allFinite()) fail("sphere ", i, ": centre must be finite (got ", fmt(centers[i]), ")");
    check_radius(radii[i], i);
  }
  mass_properties.validate();

  // Principal frame: origin at the centre of mass, axes along the principal axes.
  std::shared_ptr<Template> t(new Template());
  t->id_ = next_template_id();
  t->material_ = material;
  t->mass_ = mass_properties.mass;
  mass_properties.principal(t->inertia_, t->input_rotation_);
  t->input_com_ = mass_properties.center_of_mass;
  t->radii_ = radii;
  t->centers_.reserve(centers.size());
  for (const Vec3& c : centers) t->centers_.push_back(t->input_rotation_.transpose() * (c - t->input_com_));

  t->finish_bounds();
  t->provenance_ = {{"source", "spheres"}, {"mass_properties", "user"}};
  return t;
}

// Bounds used by the neighbour lists.
void Template::finish_bounds() {
  min_radius_ = *std::min_element(radii_.begin(), radii_.end());
  bounding_radius_ = 0.0;
  for (std::size_t i = 0; i < centers_.size(); ++i)
    bounding_radius_ = std::max(bounding_radius_, centers_[i].norm() + radii_[i]);
}

std::shared_ptr<const Template> Template::restore(const std::vector<Vec3>& body_centers,
                                                  const std::vector<double>& radii, const Material& material,
                                                  double mass, const Vec3& principal_inertia,
                                                  const Mat3& input_rotation, const Vec3& input_center_of_mass,
                                                  std::map<std::string, std::string> provenance,
                                                  const QualityReport& report) {
  // The stored values are checked as a user's would be.
  MassProperties mp;
  mp.mass = mass;
  mp.inertia = Mat3(principal_inertia.asDiagonal());
  if (!input_rotation.allFinite() ||
      !((input_rotation.transpose() * input_rotation - Mat3::Identity()).norm() < 1e-9) ||
      !(input_rotation.determinant() > 0.0))
    fail("stored input rotation is not a proper rotation");
  if (!input_center_of_mass.allFinite()) fail("stored input centre of mass must be finite");
  auto base = from_spheres(body_centers, radii, material, mp);
  std::shared_ptr<Template> t(new Template(*base));
  t->input_rotation_ = input_rotation;
  t->input_com_ = input_center_of_mass;
  t->provenance_ = std::move(provenance);
  t->report_ = report;
  return t;
}

std::shared_ptr<const Template> Template::with_metadata(std::map<std::string, std::string> provenance,
                                                        const QualityReport& report) const {
  std::shared_ptr<Template> t(new Template(*this));
  t->id_ = next_template_id();
  t->provenance_ = std::move(provenance);
  t->report_ = report;
  return t;
}

}  // namespace clumpdem
