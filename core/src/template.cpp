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
    fail("material '", m.name, "' is rigid: rigid materials are for walls only, a body needs finite "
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
  return from_spheres({Vec3::Zero()}, {radius}, material,
                      MassProperties::solid_sphere(radius, material.density));
}

std::shared_ptr<const Template> Template::from_spheres(const std::vector<Vec3>& centers,
                                                       const std::vector<double>& radii,
                                                       const Material& material,
                                                       const MassProperties& mass_properties) {
  // Input: matching non-empty lists, finite centres, positive radii, a physical body.
  check_body_material(material);
  if (centers.empty()) fail("a template needs at least one sphere");
  if (centers.size() != radii.size())
    fail("got ", centers.size(), " sphere centres but ", radii.size(), " radii");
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

  // Bounds used by the neighbour lists.
  t->min_radius_ = *std::min_element(radii.begin(), radii.end());
  for (std::size_t i = 0; i < centers.size(); ++i)
    t->bounding_radius_ = std::max(t->bounding_radius_, t->centers_[i].norm() + radii[i]);
  return t;
}

}  // namespace clumpdem
