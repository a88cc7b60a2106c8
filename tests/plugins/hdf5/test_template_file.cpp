// Template files: a round trip keeps everything bit for bit; bad files give clear errors.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "clumpdem/template_builder.hpp"
#include "clumpdem/template_file.hpp"

using namespace clumpdem;

namespace {
std::string temp_path(const std::string& name) { return ::testing::TempDir() + "/" + name; }

template <typename F>
std::string error_of(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(TemplateFile, RoundTripIsExact) {
  const Material rock = Material::make(1e7, 0.25, 2650.0, "rock");
  BuildOptions o;
  o.placement.sparsity = 40;
  const TemplatePtr t = build_template(solid_from_shape(Shape::ellipsoid(Vec3(3e-3, 2e-3, 1e-3)), 12), rock, o);
  const std::string path = temp_path("round.clump.h5");
  save_template(*t, path);
  const TemplatePtr u = load_template(path);
  ASSERT_EQ(u->n_spheres(), t->n_spheres());
  for (int i = 0; i < t->n_spheres(); ++i) {
    EXPECT_EQ(u->sphere_centers()[i], t->sphere_centers()[i]);
    EXPECT_EQ(u->sphere_radii()[i], t->sphere_radii()[i]);
  }
  EXPECT_EQ(u->mass(), t->mass());
  EXPECT_EQ(u->principal_inertia(), t->principal_inertia());
  EXPECT_EQ(u->input_rotation(), t->input_rotation());
  EXPECT_EQ(u->input_center_of_mass(), t->input_center_of_mass());
  EXPECT_EQ(u->provenance(), t->provenance());
  EXPECT_EQ(u->report().volume_error, t->report().volume_error);
  EXPECT_EQ(u->report().mass_source, t->report().mass_source);
  EXPECT_EQ(u->material().name, "rock");
  EXPECT_EQ(u->material().young_modulus, 1e7);
}

TEST(TemplateFile, BadFilesAreClearErrors) {
  EXPECT_NE(error_of([] { load_template(temp_path("does-not-exist.h5")); }).find("no such file"), std::string::npos);
  const std::string junk = temp_path("junk.h5");
  std::ofstream(junk) << "this is not an HDF5 file";
  const std::string msg = error_of([&] { load_template(junk); });
  EXPECT_NE(msg.find("junk.h5"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not an HDF5 file"), std::string::npos) << msg;
  // A truncated template file.
  const Material rock = Material::make(1e7, 0.25, 2650.0, "rock");
  const std::string good = temp_path("good.clump.h5");
  save_template(*Template::sphere(1e-3, rock), good);
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string cut = temp_path("cut.clump.h5");
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  EXPECT_NE(error_of([&] { load_template(cut); }).find("cut.clump.h5"), std::string::npos);
  EXPECT_NE(
      error_of([&] { save_template(*Template::sphere(1e-3, rock), "/nonexistent/dir/t.h5"); }).find("does not exist"),
      std::string::npos);
}
