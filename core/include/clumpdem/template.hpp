// A clump template: member spheres in the body frame (origin at the centre of mass, axes along
// the principal axes of inertia), mass properties, material. Built once, instanced by many bodies.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "clumpdem/mass_properties.hpp"
#include "clumpdem/material.hpp"
#include "clumpdem/quality.hpp"
#include "clumpdem/types.hpp"

namespace clumpdem {

class Template {
 public:
  // A single sphere of radius r (m): mass rho 4/3 pi r^3, inertia 2/5 m r^2.
  static std::shared_ptr<const Template> sphere(double radius, const Material& material);

  // Member spheres given in any frame ("input frame") with user-given mass properties in that
  // frame (inertia about the centre of mass). The template moves itself to the principal frame
  // and records the transform (input_rotation, input_center_of_mass).
  static std::shared_ptr<const Template> from_spheres(const std::vector<Vec3>& centers,
                                                      const std::vector<double>& radii, const Material& material,
                                                      const MassProperties& mass_properties);

  // Recreates a stored template exactly: members already in the principal frame, the
  // recorded input transform, provenance and report (used by template files).
  static std::shared_ptr<const Template> restore(const std::vector<Vec3>& body_centers,
                                                 const std::vector<double>& radii, const Material& material,
                                                 double mass, const Vec3& principal_inertia, const Mat3& input_rotation,
                                                 const Vec3& input_center_of_mass,
                                                 std::map<std::string, std::string> provenance,
                                                 const QualityReport& report);

  // The same template with provenance (source, algorithm, parameters) and a quality report.
  std::shared_ptr<const Template> with_metadata(std::map<std::string, std::string> provenance,
                                                const QualityReport& report) const;

  std::uint64_t id() const { return id_; }
  const std::map<std::string, std::string>& provenance() const { return provenance_; }
  const QualityReport& report() const { return report_; }
  const Material& material() const { return material_; }
  int n_spheres() const { return static_cast<int>(radii_.size()); }
  // (n_spheres x 3), m, body (principal) frame.
  const std::vector<Vec3>& sphere_centers() const { return centers_; }
  // (n_spheres), m.
  const std::vector<double>& sphere_radii() const { return radii_; }
  double mass() const { return mass_; }                       // kg
  const Vec3& principal_inertia() const { return inertia_; }  // (I1, I2, I3), kg m^2
  // Body frame to input frame: p_input = input_rotation * p_body + input_center_of_mass.
  const Mat3& input_rotation() const { return input_rotation_; }
  const Vec3& input_center_of_mass() const { return input_com_; }
  // Largest distance of a member sphere surface from the centre of mass, m.
  double bounding_radius() const { return bounding_radius_; }
  // Smallest member radius, m.
  double min_radius() const { return min_radius_; }

 private:
  Template() = default;
  std::uint64_t id_ = 0;
  Material material_;
  std::vector<Vec3> centers_;
  std::vector<double> radii_;
  double mass_ = 0.0;
  Vec3 inertia_ = Vec3::Zero();
  Mat3 input_rotation_ = Mat3::Identity();
  Vec3 input_com_ = Vec3::Zero();
  double bounding_radius_ = 0.0;
  double min_radius_ = 0.0;
  std::map<std::string, std::string> provenance_;
  QualityReport report_;
  void finish_bounds();
};

using TemplatePtr = std::shared_ptr<const Template>;

}  // namespace clumpdem
