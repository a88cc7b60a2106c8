// Template files (HDF5 C API): save_template / load_template. Layout: docs/file-format.md.
#include "clumpdem/template_file.hpp"

#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "clumpdem/error.hpp"
#include "h5util.hpp"

namespace clumpdem {

namespace {

using h5::Handle;
constexpr int kTemplateFormatVersion = 1;

// The report's numbers, by name (one list for writing and reading).
struct ReportField {
  const char* name;
  double QualityReport::*value;
};
const ReportField kReportDoubles[] = {
    {"source_volume", &QualityReport::source_volume},
    {"clump_volume", &QualityReport::clump_volume},
    {"clump_volume_error_bound", &QualityReport::clump_volume_error_bound},
    {"volume_error", &QualityReport::volume_error},
    {"surface_deviation_rms", &QualityReport::surface_deviation_rms},
    {"surface_deviation_max", &QualityReport::surface_deviation_max},
    {"smoothness", &QualityReport::smoothness},
    {"generation_time", &QualityReport::generation_time},
};
struct ReportVector {
  const char* name;
  Vec3 QualityReport::*value;
};
const ReportVector kReportVectors[] = {
    {"source_principal_inertia", &QualityReport::source_principal_inertia},
    {"clump_principal_inertia", &QualityReport::clump_principal_inertia},
    {"inertia_error", &QualityReport::inertia_error},
};

// Reading: every failure becomes std::invalid_argument naming the file and the object.
struct Reader {
  std::string path;

  [[noreturn]] void bad(const std::string& what) const {
    const std::string stack = h5::take_error_stack();
    fail("cannot read template file '", path, "': ", what, stack.empty() ? "" : " (" + stack + ")");
  }
  Handle open_group(hid_t parent, const char* name) const {
    if (H5Lexists(parent, name, H5P_DEFAULT) <= 0) bad(std::string("missing group '") + name + "'");
    const hid_t g = H5Gopen2(parent, name, H5P_DEFAULT);
    if (g < 0) bad(std::string("cannot open group '") + name + "'");
    return Handle(g, H5Gclose);
  }
  Handle open_attr(hid_t obj, const char* name) const {
    if (H5Aexists(obj, name) <= 0) bad(std::string("missing attribute '") + name + "'");
    const hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    if (a < 0) bad(std::string("cannot open attribute '") + name + "'");
    return Handle(a, H5Aclose);
  }
  // A float64 attribute of exactly `count` values.
  std::vector<double> doubles(hid_t obj, const char* name, hssize_t count) const {
    Handle a = open_attr(obj, name);
    Handle space(H5Aget_space(a.get()), H5Sclose);
    if (!space.valid() || H5Sget_simple_extent_npoints(space.get()) != count)
      bad(std::string("attribute '") + name + "' has the wrong size");
    std::vector<double> v(static_cast<std::size_t>(count));
    if (H5Aread(a.get(), H5T_NATIVE_DOUBLE, v.data()) < 0) bad(std::string("cannot read attribute '") + name + "'");
    return v;
  }
  double scalar(hid_t obj, const char* name) const { return doubles(obj, name, 1)[0]; }
  int integer(hid_t obj, const char* name) const {
    Handle a = open_attr(obj, name);
    int v = 0;
    if (H5Aread(a.get(), H5T_NATIVE_INT, &v) < 0) bad(std::string("cannot read attribute '") + name + "'");
    return v;
  }
  std::string text(hid_t obj, const char* name) const {
    Handle a = open_attr(obj, name);
    Handle type(H5Aget_type(a.get()), H5Tclose);
    if (!type.valid() || H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) <= 0)
      bad(std::string("attribute '") + name + "' is not a string");
    char* s = nullptr;
    if (H5Aread(a.get(), type.get(), &s) < 0) bad(std::string("cannot read attribute '") + name + "'");
    std::string out = s ? s : "";
    H5free_memory(s);
    return out;
  }
  // A float64 dataset of shape (rows, columns) (columns 0: one-dimensional).
  std::vector<double> dataset(hid_t parent, const char* name, hsize_t& rows, hsize_t columns) const {
    if (H5Lexists(parent, name, H5P_DEFAULT) <= 0) bad(std::string("missing dataset '") + name + "'");
    Handle d(H5Dopen2(parent, name, H5P_DEFAULT), H5Dclose);
    if (!d.valid()) bad(std::string("cannot open dataset '") + name + "'");
    Handle space(H5Dget_space(d.get()), H5Sclose);
    const int rank = space.valid() ? H5Sget_simple_extent_ndims(space.get()) : -1;
    hsize_t dims[2] = {0, 0};
    if (rank != (columns ? 2 : 1) || H5Sget_simple_extent_dims(space.get(), dims, nullptr) < 0 ||
        (columns && dims[1] != columns))
      bad(std::string("dataset '") + name + "' has the wrong shape");
    rows = dims[0];
    std::vector<double> v(rows * (columns ? columns : 1));
    if (!v.empty() && H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
      bad(std::string("cannot read dataset '") + name + "'");
    return v;
  }
};

// Names of the attributes of a group, in HDF5's name order.
herr_t collect_name(hid_t, const char* name, const H5A_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}

}  // namespace

void save_template(const Template& t, const std::string& path) {
  h5::Ops ops{"save_template('" + path + "')"};
  Handle file = h5::create_file(path, "save_template");
  const hid_t root = file.get();

  // Root: format, units, mass properties and the input-frame transform.
  ops.attr_string(root, "format", "clumpdem-template");
  ops.attr_int(root, "format_version", kTemplateFormatVersion);
  ops.attr_string(root, "units", "SI (m, kg, s, N, rad)");
  ops.attr_double(root, "mass", t.mass());
  ops.attr_doubles(root, "principal_inertia", {3}, t.principal_inertia().data());
  // Row-major 3x3, as NumPy reads it.
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> rot = t.input_rotation();
  ops.attr_doubles(root, "input_rotation", {3, 3}, rot.data());
  ops.attr_doubles(root, "input_center_of_mass", {3}, t.input_center_of_mass().data());

  // Member spheres in the body (principal) frame.
  const hsize_t n = static_cast<hsize_t>(t.n_spheres());
  ops.dataset(root, "sphere_centers", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n, 3}, t.sphere_centers().data());
  ops.dataset(root, "sphere_radii", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n}, t.sphere_radii().data());

  // Material.
  {
    Handle g = ops.group(root, "material");
    const Material& m = t.material();
    ops.attr_double(g.get(), "young_modulus", m.young_modulus);
    ops.attr_double(g.get(), "poisson_ratio", m.poisson_ratio);
    ops.attr_double(g.get(), "density", m.density);
    ops.attr_string(g.get(), "name", m.name);
  }
  // Provenance: one string attribute per key.
  {
    Handle g = ops.group(root, "provenance");
    for (const auto& [k, v] : t.provenance()) ops.attr_string(g.get(), k, v);
  }
  // Quality report.
  {
    Handle g = ops.group(root, "report");
    const QualityReport& r = t.report();
    ops.attr_int(g.get(), "valid", r.valid ? 1 : 0);
    ops.attr_int(g.get(), "n_spheres", r.n_spheres);
    ops.attr_int(g.get(), "mass_accuracy", r.mass_accuracy);
    ops.attr_string(g.get(), "mass_source", r.mass_source);
    for (const ReportField& f : kReportDoubles) ops.attr_double(g.get(), f.name, r.*f.value);
    for (const ReportVector& f : kReportVectors) ops.attr_doubles(g.get(), f.name, {3}, (r.*f.value).data());
  }
  if (file.reset() < 0) ops.fail("closing the file");
}

TemplatePtr load_template(const std::string& path) {
  Reader rd{path};
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  // A readable HDF5 file of the right format.
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) fail("cannot read template file '", path, "': no such file");
    rd.bad("not an HDF5 file, or corrupt");
  }
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.valid()) rd.bad("cannot open the file");
  const hid_t root = file.get();
  if (H5Aexists(root, "format") <= 0 || rd.text(root, "format") != "clumpdem-template")
    rd.bad("not a clumpdem template file (its 'format' attribute is not 'clumpdem-template')");
  const int version = rd.integer(root, "format_version");
  if (version != kTemplateFormatVersion) rd.bad("unsupported format_version " + std::to_string(version));

  // Spheres and mass properties.
  hsize_t n = 0, nr = 0;
  const std::vector<double> c = rd.dataset(root, "sphere_centers", n, 3);
  const std::vector<double> radii = rd.dataset(root, "sphere_radii", nr, 0);
  if (nr != n) rd.bad("sphere_centers and sphere_radii disagree in length");
  std::vector<Vec3> centers(n);
  for (hsize_t i = 0; i < n; ++i) centers[i] = Vec3(c[3 * i], c[3 * i + 1], c[3 * i + 2]);
  const double mass = rd.scalar(root, "mass");
  const std::vector<double> inertia = rd.doubles(root, "principal_inertia", 3);
  const std::vector<double> rot = rd.doubles(root, "input_rotation", 9);
  const std::vector<double> com = rd.doubles(root, "input_center_of_mass", 3);
  const Mat3 rotation = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(rot.data());

  // Material.
  Handle mg = rd.open_group(root, "material");
  const Material material = Material::make(rd.scalar(mg.get(), "young_modulus"), rd.scalar(mg.get(), "poisson_ratio"),
                                           rd.scalar(mg.get(), "density"), rd.text(mg.get(), "name"));

  // Provenance.
  std::map<std::string, std::string> provenance;
  {
    Handle pg = rd.open_group(root, "provenance");
    std::vector<std::string> names;
    hsize_t idx = 0;
    if (H5Aiterate2(pg.get(), H5_INDEX_NAME, H5_ITER_INC, &idx, collect_name, &names) < 0)
      rd.bad("cannot list the provenance");
    for (const std::string& k : names) provenance[k] = rd.text(pg.get(), k.c_str());
  }

  // Report.
  QualityReport report;
  {
    Handle g = rd.open_group(root, "report");
    report.valid = rd.integer(g.get(), "valid") != 0;
    report.n_spheres = rd.integer(g.get(), "n_spheres");
    report.mass_accuracy = rd.integer(g.get(), "mass_accuracy");
    report.mass_source = rd.text(g.get(), "mass_source");
    for (const ReportField& f : kReportDoubles) report.*f.value = rd.scalar(g.get(), f.name);
    for (const ReportVector& f : kReportVectors) {
      const std::vector<double> v = rd.doubles(g.get(), f.name, 3);
      report.*f.value = Vec3(v[0], v[1], v[2]);
    }
  }

  // The core validates the values as it would a user's.
  try {
    return Template::restore(centers, radii, material, mass, Vec3(inertia[0], inertia[1], inertia[2]), rotation,
                             Vec3(com[0], com[1], com[2]), std::move(provenance), report);
  } catch (const std::invalid_argument& e) {
    fail("cannot read template file '", path, "': ", e.what());
  }
}

}  // namespace clumpdem
