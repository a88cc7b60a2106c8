// Template files: a round trip keeps everything bit for bit; bad, crafted and old (format_version
// 1) files give clear errors naming the file and the object.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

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

// --- crafted files: a good template changed with the HDF5 C API --------------------------------
namespace {

struct Rw {  // a file opened for writing, closed at scope end
  hid_t id;
  explicit Rw(const std::string& path) : id(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)) {
    EXPECT_GE(id, 0) << path;
  }
  ~Rw() { H5Fclose(id); }
};

hid_t vlen_string() {
  const hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, H5T_VARIABLE);
  H5Tset_cset(t, H5T_CSET_UTF8);
  return t;
}
hid_t fixed_string(std::size_t size) {
  const hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, size);
  H5Tset_strpad(t, H5T_STR_NULLPAD);
  return t;
}
hid_t space_of(const std::vector<hsize_t>& dims) {
  return dims.empty() ? H5Screate(H5S_SCALAR) : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
}

// Replaces (or adds) attribute `name` of object `obj` (a path in the file).
void put_attr(const std::string& path, const char* obj, const char* name, hid_t type, const std::vector<hsize_t>& dims,
              const void* data) {
  Rw f(path);
  const hid_t o = H5Oopen(f.id, obj, H5P_DEFAULT);
  ASSERT_GE(o, 0) << obj;
  if (H5Aexists(o, name) > 0) H5Adelete(o, name);
  const hid_t s = space_of(dims);
  const hid_t a = H5Acreate2(o, name, type, s, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(a, 0) << name;
  if (data != nullptr) {
    EXPECT_GE(H5Awrite(a, type, data), 0) << name;
  }
  H5Aclose(a);
  H5Sclose(s);
  H5Oclose(o);
}
// Replaces (or adds) dataset `name` under group `parent`; data == nullptr leaves it unwritten.
void put_dataset(const std::string& path, const char* parent, const char* name, hid_t type,
                 const std::vector<hsize_t>& dims, const void* data) {
  Rw f(path);
  const hid_t g = H5Oopen(f.id, parent, H5P_DEFAULT);
  ASSERT_GE(g, 0) << parent;
  if (H5Lexists(g, name, H5P_DEFAULT) > 0) H5Ldelete(g, name, H5P_DEFAULT);
  const hid_t s = space_of(dims);
  const hid_t d = H5Dcreate2(g, name, type, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(d, 0) << name;
  if (data != nullptr) {
    EXPECT_GE(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), 0) << name;
  }
  H5Dclose(d);
  H5Sclose(s);
  H5Oclose(g);
}
void put_vlen_attr(const std::string& path, const char* obj, const char* name, const char* text) {
  const hid_t t = vlen_string();
  put_attr(path, obj, name, t, {}, &text);
  H5Tclose(t);
}

// A fresh valid template file (a clump with provenance) at `name`.
std::string good_file(const std::string& name) {
  const Material rock = Material::make(1e7, 0.25, 2650.0, "rock");
  BuildOptions o;
  o.placement.sparsity = 40;
  static const TemplatePtr t = build_template(solid_from_shape(Shape::ellipsoid(Vec3(3e-3, 2e-3, 1e-3)), 8), rock, o);
  const std::string path = temp_path(name);
  std::remove(path.c_str());
  save_template(*t, path);
  return path;
}

// The same file in the old layout (format_version 1): variable-length strings, provenance as
// one attribute per key.
void to_version1(const std::string& path) {
  const TemplatePtr t = load_template(path);
  const int one = 1;
  put_attr(path, "/", "format_version", H5T_NATIVE_INT, {}, &one);
  put_vlen_attr(path, "/", "format", "clumpdem-template");
  put_vlen_attr(path, "/", "units", "SI (m, kg, s, N, rad)");
  put_vlen_attr(path, "/material", "name", t->material().name.c_str());
  put_vlen_attr(path, "/report", "mass_source", t->report().mass_source.c_str());
  {
    Rw f(path);
    H5Ldelete(f.id, "/provenance/key", H5P_DEFAULT);
    H5Ldelete(f.id, "/provenance/value", H5P_DEFAULT);
  }
  for (const auto& [k, v] : t->provenance()) put_vlen_attr(path, "/provenance", k.c_str(), v.c_str());
}

// With CLUMPDEM_SAVE_CRAFTED=dir, the crafted files are also copied there (how
// tests/fuzz/regressions/template/ was made).
void keep(const std::string& path, const std::string& name) {
  if (const char* dir = std::getenv("CLUMPDEM_SAVE_CRAFTED"))
    std::filesystem::copy_file(path, std::string(dir) + "/" + name, std::filesystem::copy_options::overwrite_existing);
}

// load_template fails with std::invalid_argument naming the file and every part of `expected`.
void expect_refused(const std::string& path, const std::vector<std::string>& expected) {
  const std::string msg = error_of([&] { load_template(path); });
  ASSERT_FALSE(msg.empty()) << path << " loaded";
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  for (const std::string& e : expected) EXPECT_NE(msg.find(e), std::string::npos) << "'" << e << "' not in: " << msg;
}

}  // namespace

TEST(TemplateFile, WritesFixedLengthStringsAndProvenanceDatasets) {
  const std::string path = good_file("layout.clump.h5");
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  for (const auto& [obj, name] : {std::pair<const char*, const char*>{"/", "format"},
                                  {"/", "units"},
                                  {"/material", "name"},
                                  {"/report", "mass_source"}}) {
    const hid_t a = H5Aopen_by_name(f, obj, name, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(a, 0) << name;
    const hid_t t = H5Aget_type(a);
    EXPECT_EQ(H5Tget_class(t), H5T_STRING) << name;
    EXPECT_EQ(H5Tis_variable_str(t), 0) << name;
    H5Tclose(t);
    H5Aclose(a);
  }
  int version = 0;
  const hid_t a = H5Aopen_by_name(f, "/", "format_version", H5P_DEFAULT, H5P_DEFAULT);
  H5Aread(a, H5T_NATIVE_INT, &version);
  H5Aclose(a);
  EXPECT_EQ(version, 2);
  H5O_info_t info;
  ASSERT_GE(H5Oget_info_by_name(f, "/provenance", &info, H5P_DEFAULT), 0);
  EXPECT_EQ(info.num_attrs, 0u);  // provenance lives in datasets, read by name
  EXPECT_GT(H5Lexists(f, "/provenance/key", H5P_DEFAULT), 0);
  EXPECT_GT(H5Lexists(f, "/provenance/value", H5P_DEFAULT), 0);
  H5Fclose(f);
  EXPECT_FALSE(load_template(path)->provenance().empty());
}

TEST(TemplateFile, EmptyStringsRoundTrip) {
  const Material rock = Material::make(1e7, 0.25, 2650.0, "rock");
  const TemplatePtr t = Template::sphere(1e-3, rock);
  ASSERT_TRUE(t->report().mass_source.empty());  // stored as one NUL byte
  const std::string path = temp_path("empty-string.clump.h5");
  save_template(*t, path);
  const TemplatePtr u = load_template(path);
  EXPECT_EQ(u->report().mass_source, "");
  EXPECT_EQ(u->provenance(), t->provenance());
}

// The cases of issue 12: each crashed or overflowed the stack of the old reader.
TEST(TemplateFile, WrongAttributeShapesAreRefused) {
  std::vector<std::int64_t> ones(100, 1);
  for (const bool v1 : {false, true}) {
    const std::string tag = v1 ? "-v1" : "";
    for (const hsize_t n : {hsize_t(100), hsize_t(8)}) {
      const std::string name = "valid-int64x" + std::to_string(n) + tag + ".h5";
      const std::string path = good_file(name);
      if (v1) to_version1(path);
      put_attr(path, "/report", "valid", H5T_STD_I64LE, {n}, ones.data());
      keep(path, name);
      if (v1) {
        expect_refused(path, {"format_version 1", "upgrade_template.py"});
      } else {
        expect_refused(path, {"attribute 'valid'", "shape (" + std::to_string(n) + ",)", "expected a scalar"});
      }
    }
    {
      const std::string name = "format_version-int32x64" + tag + ".h5";
      const std::string path = good_file(name);
      if (v1) to_version1(path);
      std::vector<int> v(64, v1 ? 1 : 2);  // 1: the old reader went on past the version check
      put_attr(path, "/", "format_version", H5T_STD_I32LE, {64}, v.data());
      keep(path, name);
      expect_refused(path, {"attribute 'format_version'", "shape (64,)"});
    }
    {
      const std::string name = "material-name-two-vlen" + tag + ".h5";
      const std::string path = good_file(name);
      if (v1) to_version1(path);
      const char* two[2] = {"rock", "sand"};
      const hid_t t = vlen_string();
      put_attr(path, "/material", "name", t, {2}, two);
      H5Tclose(t);
      keep(path, name);
      expect_refused(path, {v1 ? "format_version 1" : "attribute 'name'", v1 ? "upgrade_template.py" : "variable"});
    }
  }
  {
    const std::string path = good_file("name-fixed-x2.h5");
    const hid_t t = fixed_string(4);
    put_attr(path, "/material", "name", t, {2}, "rocksand");
    H5Tclose(t);
    expect_refused(path, {"attribute 'name'", "shape (2,)", "expected a scalar"});
  }
  {
    const std::string path = good_file("inertia-x4.h5");
    const double v[4] = {1, 2, 3, 4};
    put_attr(path, "/", "principal_inertia", H5T_IEEE_F64LE, {4}, v);
    expect_refused(path, {"attribute 'principal_inertia'", "shape (4,)", "expected shape (3,)"});
  }
  {
    const std::string path = good_file("rotation-x9.h5");
    std::vector<double> v(9, 0.0);
    put_attr(path, "/", "input_rotation", H5T_IEEE_F64LE, {9}, v.data());
    expect_refused(path, {"attribute 'input_rotation'", "expected shape (3, 3)"});
  }
  {
    const std::string path = good_file("mass-x1.h5");
    const double v = 1.0;
    put_attr(path, "/", "mass", H5T_IEEE_F64LE, {1}, &v);
    expect_refused(path, {"attribute 'mass'", "shape (1,)"});
  }
  {
    const std::string path = good_file("mass-null.h5");
    Rw f(path);
    H5Adelete(f.id, "mass");
    const hid_t s = H5Screate(H5S_NULL);
    H5Aclose(H5Acreate2(f.id, "mass", H5T_IEEE_F64LE, s, H5P_DEFAULT, H5P_DEFAULT));
    H5Sclose(s);
  }
  expect_refused(temp_path("mass-null.h5"), {"attribute 'mass'", "null dataspace"});
}

TEST(TemplateFile, WrongTypesAreRefused) {
  {
    const std::string path = good_file("mass-string.h5");
    const hid_t t = fixed_string(3);
    put_attr(path, "/", "mass", t, {}, "1.0");
    H5Tclose(t);
    expect_refused(path, {"attribute 'mass'", "not a floating-point number"});
  }
  {
    const std::string path = good_file("version-float.h5");
    const double two = 2.0;
    put_attr(path, "/", "format_version", H5T_IEEE_F64LE, {}, &two);
    expect_refused(path, {"attribute 'format_version'", "not an integer"});
  }
  {
    const std::string path = good_file("format-int.h5");
    const int x = 7;
    put_attr(path, "/", "format", H5T_NATIVE_INT, {}, &x);
    expect_refused(path, {"attribute 'format'", "not a string"});
  }
  {
    const std::string path = good_file("format-vlen-v2.h5");
    put_vlen_attr(path, "/", "format", "clumpdem-template");
    expect_refused(path, {"attribute 'format'", "variable-length", "upgrade_template.py"});
  }
  {
    const std::string path = good_file("version-3.h5");
    const int three = 3;
    put_attr(path, "/", "format_version", H5T_NATIVE_INT, {}, &three);
    expect_refused(path, {"unsupported format_version 3"});
  }
  {
    const std::string path = good_file("n_spheres-huge.h5");
    const std::int64_t big = std::int64_t(1) << 40;
    put_attr(path, "/report", "n_spheres", H5T_STD_I64LE, {}, &big);
    expect_refused(path, {"attribute 'n_spheres'", "out of the int32 range"});
  }
  {
    const std::string path = good_file("radii-int.h5");
    const TemplatePtr t = load_template(path);
    std::vector<int> r(t->n_spheres(), 1);
    put_dataset(path, "/", "sphere_radii", H5T_STD_I32LE, {r.size()}, r.data());
    expect_refused(path, {"dataset 'sphere_radii'", "not a floating-point number"});
  }
  {
    const std::string path = good_file("centers-rank3.h5");
    std::vector<double> c(2 * 3 * 1, 0.0);
    put_dataset(path, "/", "sphere_centers", H5T_IEEE_F64LE, {2, 3, 1}, c.data());
    expect_refused(path, {"dataset 'sphere_centers'", "shape (2, 3, 1)", "expected (n, 3)"});
  }
  {
    const std::string path = good_file("name-nul.h5");
    const hid_t t = fixed_string(9);
    put_attr(path, "/material", "name", t, {}, "rock\0sand");
    H5Tclose(t);
    expect_refused(path, {"attribute 'name'", "NUL byte"});
  }
  {
    const std::string path = good_file("centers-soft-link.h5");
    Rw f(path);
    H5Ldelete(f.id, "sphere_centers", H5P_DEFAULT);
    H5Lcreate_soft("/sphere_radii", f.id, "sphere_centers", H5P_DEFAULT, H5P_DEFAULT);
  }
  expect_refused(temp_path("centers-soft-link.h5"), {"dataset 'sphere_centers'", "soft or external link"});
}

TEST(TemplateFile, OversizedObjectsAreRefusedBeforeAllocation) {
  {
    const std::string name = "centers-huge-dims.h5";
    const std::string path = good_file(name);
    put_dataset(path, "/", "sphere_centers", H5T_IEEE_F64LE, {hsize_t(1) << 40, 3}, nullptr);
    keep(path, name);
    expect_refused(path, {"dataset 'sphere_centers'", "larger than the file can hold"});
  }
  {
    const std::string path = good_file("radii-huge-dims.h5");
    put_dataset(path, "/", "sphere_radii", H5T_IEEE_F64LE, {hsize_t(1) << 50}, nullptr);
    expect_refused(path, {"dataset 'sphere_radii'", "larger than the file can hold"});
  }
  {
    const std::string name = "provenance-value-1GiB-string.h5";
    const std::string path = good_file(name);
    const hid_t t = fixed_string(std::size_t(1) << 30);
    const TemplatePtr tp = load_template(path);
    put_dataset(path, "/provenance", "value", t, {tp->provenance().size()}, nullptr);
    H5Tclose(t);
    keep(path, name);
    expect_refused(path, {"dataset 'value'", "string of 1073741824 bytes"});
  }
  {
    const std::string path = good_file("provenance-many-values.h5");
    const hid_t t = fixed_string(1000);
    put_dataset(path, "/provenance", "value", t, {hsize_t(1) << 30}, nullptr);
    H5Tclose(t);
    expect_refused(path, {"dataset 'value'", "larger than the file can hold"});
  }
  {
    const std::string path = good_file("provenance-mismatch.h5");
    const hid_t t = fixed_string(1);
    put_dataset(path, "/provenance", "value", t, {1}, "x");
    H5Tclose(t);
    expect_refused(path, {"provenance has", "values"});
  }
  {
    const std::string path = good_file("provenance-duplicate.h5");
    const hid_t t = fixed_string(1);
    put_dataset(path, "/provenance", "key", t, {2}, "aa");
    put_dataset(path, "/provenance", "value", t, {2}, "xy");
    H5Tclose(t);
    expect_refused(path, {"provenance key 'a' appears twice"});
  }
}

TEST(TemplateFile, VersionOneFilesAreRefusedWithTheConverter) {
  const std::string path = good_file("old.clump.h5");
  to_version1(path);
  keep(path, "valid-version1.h5");
  expect_refused(path, {"format_version 1", "no longer read", "tools/upgrade_template.py"});
}

TEST(TemplateFile, NulInPathIsRefused) {
  const std::string path = temp_path("a") + std::string(1, '\0') + "b.h5";
  EXPECT_NE(error_of([&] { load_template(path); }).find("NUL byte"), std::string::npos);
  const Material rock = Material::make(1e7, 0.25, 2650.0, "rock");
  EXPECT_NE(error_of([&] { save_template(*Template::sphere(1e-3, rock), path); }).find("NUL byte"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(temp_path("a")));
}

// Every crafted file kept in the repository is refused cleanly (no crash, no hang).
TEST(TemplateFile, RegressionFilesAreRefused) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(CLUMPDEM_TEMPLATE_REGRESSIONS)) {
    if (e.path().extension() != ".h5") continue;
    ++n;
    EXPECT_FALSE(error_of([&] { load_template(e.path().string()); }).empty()) << e.path();
  }
  EXPECT_GT(n, 0) << "no files in " << CLUMPDEM_TEMPLATE_REGRESSIONS;
}
