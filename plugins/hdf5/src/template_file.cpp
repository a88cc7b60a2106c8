// Template files (HDF5 C API): save_template / load_template. Layout: docs/file-format.md.
#include "clumpdem/template_file.hpp"

#include <hdf5.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "clumpdem/error.hpp"
#include "h5util.hpp"

namespace clumpdem {

namespace {

using h5::Handle;
// 2: fixed-length strings, provenance as two string datasets. 1 (variable-length strings,
// provenance as one attribute per key) is refused with a pointer to tools/upgrade_template.py.
constexpr int kTemplateFormatVersion = 2;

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

// Limits on what a template file may ask the reader to hold (a file is refused, not read, past
// them): a string of more than kMaxTextBytes, and any attribute or dataset whose data would be
// larger than the file itself (the writer stores everything uncompressed and contiguous).
constexpr hsize_t kMaxTextBytes = hsize_t(1) << 20;  // 1 MiB

// Reading: every failure becomes std::invalid_argument naming the file and the object. Every
// attribute and dataset is checked for its type class, element size, rank, shape and byte count
// before anything is read or allocated; strings are fixed-length (variable-length strings and
// attribute iteration are never used: libhdf5 1.10 crashes on damaged ones).
struct Reader {
  std::string path;
  hsize_t file_bytes = 0;

  [[noreturn]] void bad(const std::string& what) const {
    const std::string stack = h5::take_error_stack();
    fail("cannot read template file '", path, "': ", what, stack.empty() ? "" : " (" + stack + ")");
  }
  // The object `name` of `parent` exists as a hard link (no soft or external links to follow).
  void require_link(hid_t parent, const char* name, const std::string& what) const {
    if (H5Lexists(parent, name, H5P_DEFAULT) <= 0) bad("missing " + what);
    H5L_info_t info;
    if (H5Lget_info(parent, name, &info, H5P_DEFAULT) < 0 || info.type != H5L_TYPE_HARD)
      bad(what + " is not a plain object (a soft or external link)");
  }
  Handle open_group(hid_t parent, const char* name) const {
    const std::string what = std::string("group '") + name + "'";
    require_link(parent, name, what);
    const hid_t g = H5Gopen2(parent, name, H5P_DEFAULT);
    if (g < 0) bad("cannot open " + what);
    return Handle(g, H5Gclose);
  }
  Handle open_attr(hid_t obj, const char* name) const {
    if (H5Aexists(obj, name) <= 0) bad(std::string("missing attribute '") + name + "'");
    const hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    if (a < 0) bad(std::string("cannot open attribute '") + name + "'");
    return Handle(a, H5Aclose);
  }
  // The dimensions of a simple or scalar (empty vector) dataspace; `what` names the object.
  std::vector<hsize_t> extent(hid_t space_id, const std::string& what) const {
    Handle space(space_id, H5Sclose);
    if (!space.valid()) bad("cannot get the dataspace of " + what);
    const H5S_class_t kind = H5Sget_simple_extent_type(space.get());
    if (kind == H5S_SCALAR) return {};
    if (kind != H5S_SIMPLE) bad(what + " has no data (null dataspace)");
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 0 || rank > H5S_MAX_RANK) bad("cannot get the shape of " + what);
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    if (H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) != rank) bad("cannot get the shape of " + what);
    return dims;
  }
  static std::string shape_text(const std::vector<hsize_t>& dims) {
    if (dims.empty()) return "a scalar";
    std::string s = "shape (";
    for (std::size_t i = 0; i < dims.size(); ++i) s += (i ? ", " : "") + std::to_string(dims[i]);
    return s + (dims.size() == 1 ? ",)" : ")");
  }
  void expect_shape(const std::vector<hsize_t>& dims, const std::vector<hsize_t>& want, const std::string& what) const {
    if (dims != want) bad(what + " has " + shape_text(dims) + ", expected " + shape_text(want));
  }
  // The elements of `dims` times `element_bytes`, refused past `limit` bytes (before any allocation).
  hsize_t checked_bytes(const std::vector<hsize_t>& dims, hsize_t element_bytes, hsize_t limit,
                        const std::string& what) const {
    hsize_t bytes = element_bytes;
    for (hsize_t d : dims) {
      if (d != 0 && bytes > limit / d) bad(what + " (" + shape_text(dims) + ") is larger than the file can hold");
      bytes *= d;
    }
    if (bytes > limit) bad(what + " (" + shape_text(dims) + ") is larger than the file can hold");
    return bytes;
  }
  // A numeric type of class `cls`: float (4 or 8 bytes) or integer (1 to 8 bytes).
  void expect_number(hid_t type_id, H5T_class_t cls, const std::string& what) const {
    Handle type(type_id, H5Tclose);
    if (!type.valid()) bad("cannot get the type of " + what);
    const H5T_class_t c = H5Tget_class(type.get());
    const std::size_t size = H5Tget_size(type.get());
    if (cls == H5T_FLOAT && (c != H5T_FLOAT || (size != 4 && size != 8)))
      bad(what + " is not a floating-point number (float64)");
    if (cls == H5T_INTEGER && (c != H5T_INTEGER || size < 1 || size > 8)) bad(what + " is not an integer (int32)");
  }
  // A fixed-length string type (size checked against kMaxTextBytes): its size in bytes, and in
  // `memory` a copy to read it with (the same size, padding and character set: a plain copy).
  std::size_t expect_fixed_string(hid_t type_id, const std::string& what, Handle& memory) const {
    Handle type(type_id, H5Tclose);
    if (!type.valid()) bad("cannot get the type of " + what);
    if (H5Tget_class(type.get()) != H5T_STRING) bad(what + " is not a string");
    if (H5Tis_variable_str(type.get()) != 0)
      bad(what +
          " is a variable-length string (template format_version 1, no longer read); convert a trusted "
          "file with tools/upgrade_template.py");
    const std::size_t size = H5Tget_size(type.get());
    if (size == 0 || size > kMaxTextBytes)
      bad(what + " is a string of " + std::to_string(size) + " bytes (at most " + std::to_string(kMaxTextBytes) + ")");
    memory = Handle(H5Tcopy(type.get()), H5Tclose);
    if (!memory.valid()) bad("cannot copy the string type of " + what);
    return size;
  }
  // The text of one fixed-length string of `size` bytes: up to the padding (NUL bytes).
  std::string unpad(const char* data, std::size_t size, const std::string& what) const {
    std::size_t n = size;
    while (n > 0 && data[n - 1] == '\0') --n;
    const std::string s(data, n);
    if (s.find('\0') != std::string::npos) bad(what + " holds a NUL byte");
    return s;
  }
  // A float64 attribute of shape `dims` (empty: scalar).
  std::vector<double> doubles(hid_t obj, const char* name, const std::vector<hsize_t>& dims) const {
    const std::string what = std::string("attribute '") + name + "'";
    Handle a = open_attr(obj, name);
    expect_number(H5Aget_type(a.get()), H5T_FLOAT, what);
    expect_shape(extent(H5Aget_space(a.get()), what), dims, what);
    hsize_t count = 1;
    for (hsize_t d : dims) count *= d;  // at most 9
    std::vector<double> v(static_cast<std::size_t>(count));
    if (H5Aread(a.get(), H5T_NATIVE_DOUBLE, v.data()) < 0) bad("cannot read " + what);
    return v;
  }
  double scalar(hid_t obj, const char* name) const { return doubles(obj, name, {})[0]; }
  // A scalar integer attribute whose value fits an int.
  int integer(hid_t obj, const char* name) const {
    const std::string what = std::string("attribute '") + name + "'";
    Handle a = open_attr(obj, name);
    expect_number(H5Aget_type(a.get()), H5T_INTEGER, what);
    expect_shape(extent(H5Aget_space(a.get()), what), {}, what);
    long long v = 0;
    if (H5Aread(a.get(), H5T_NATIVE_LLONG, &v) < 0) bad("cannot read " + what);
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
      bad(what + " is " + std::to_string(v) + ", out of the int32 range");
    return static_cast<int>(v);
  }
  // A scalar fixed-length string attribute.
  std::string text(hid_t obj, const char* name) const {
    const std::string what = std::string("attribute '") + name + "'";
    Handle a = open_attr(obj, name);
    Handle mem;
    const std::size_t size = expect_fixed_string(H5Aget_type(a.get()), what, mem);
    expect_shape(extent(H5Aget_space(a.get()), what), {}, what);
    checked_bytes({}, size, file_bytes, what);
    std::vector<char> buf(size);
    if (H5Aread(a.get(), mem.get(), buf.data()) < 0) bad("cannot read " + what);
    return unpad(buf.data(), size, what);
  }
  Handle open_dataset(hid_t parent, const char* name, const std::string& what) const {
    require_link(parent, name, what);
    Handle d(H5Dopen2(parent, name, H5P_DEFAULT), H5Dclose);
    if (!d.valid()) bad("cannot open " + what);
    return d;
  }
  // A float64 dataset of shape (rows, columns) (columns 0: one-dimensional).
  std::vector<double> dataset(hid_t parent, const char* name, hsize_t& rows, hsize_t columns) const {
    const std::string what = std::string("dataset '") + name + "'";
    Handle d = open_dataset(parent, name, what);
    expect_number(H5Dget_type(d.get()), H5T_FLOAT, what);
    const std::vector<hsize_t> dims = extent(H5Dget_space(d.get()), what);
    if (dims.size() != (columns ? 2u : 1u) || (columns && dims[1] != columns))
      bad(what + " has " + shape_text(dims) + ", expected " +
          (columns ? "(n, " + std::to_string(columns) + ")" : "(n,)"));
    checked_bytes(dims, sizeof(double), file_bytes, what);
    rows = dims[0];
    std::vector<double> v(static_cast<std::size_t>(rows * (columns ? columns : 1)));
    if (!v.empty() && H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
      bad("cannot read " + what);
    return v;
  }
  // A one-dimensional dataset of fixed-length strings.
  std::vector<std::string> strings(hid_t parent, const char* name) const {
    const std::string what = std::string("dataset '") + name + "'";
    Handle d = open_dataset(parent, name, what);
    Handle mem;
    const std::size_t size = expect_fixed_string(H5Dget_type(d.get()), what, mem);
    const std::vector<hsize_t> dims = extent(H5Dget_space(d.get()), what);
    if (dims.size() != 1) bad(what + " has " + shape_text(dims) + ", expected (n,)");
    const hsize_t bytes = checked_bytes(dims, size, file_bytes, what);
    std::vector<char> buf(static_cast<std::size_t>(bytes));
    if (!buf.empty() && H5Dread(d.get(), mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
      bad("cannot read " + what);
    std::vector<std::string> out;
    for (hsize_t i = 0; i < dims[0]; ++i)
      out.push_back(unpad(buf.data() + i * size, size, what + " element " + std::to_string(i)));
    return out;
  }
};

}  // namespace

void save_template(const Template& t, const std::string& path) {
  h5::check_path(path, "save_template");
  h5::Ops ops{"save_template('" + path + "')"};
  // The 1.10 format: checksums on the superblock and on every object header (load_template
  // requires it, docs/file-format.md "Template files").
  Handle file = h5::create_file(path, "save_template", true, H5F_LIBVER_V110, H5F_LIBVER_V110);
  const hid_t root = file.get();

  // Root: format, units, mass properties and the input-frame transform.
  ops.attr_fixed_string(root, "format", "clumpdem-template");
  ops.attr_int(root, "format_version", kTemplateFormatVersion);
  ops.attr_fixed_string(root, "units", "SI (m, kg, s, N, rad)");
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
    ops.attr_fixed_string(g.get(), "name", m.name);
  }
  // Provenance: the keys (in order) and their values, as two string datasets.
  {
    Handle g = ops.group(root, "provenance");
    std::vector<std::string> keys, values;
    for (const auto& [k, v] : t.provenance()) {
      keys.push_back(k);
      values.push_back(v);
    }
    ops.string_dataset(g.get(), "key", keys);
    ops.string_dataset(g.get(), "value", values);
  }
  // Quality report.
  {
    Handle g = ops.group(root, "report");
    const QualityReport& r = t.report();
    ops.attr_int(g.get(), "valid", r.valid ? 1 : 0);
    ops.attr_int(g.get(), "n_spheres", r.n_spheres);
    ops.attr_int(g.get(), "mass_accuracy", r.mass_accuracy);
    ops.attr_fixed_string(g.get(), "mass_source", r.mass_source);
    for (const ReportField& f : kReportDoubles) ops.attr_double(g.get(), f.name, r.*f.value);
    for (const ReportVector& f : kReportVectors) ops.attr_doubles(g.get(), f.name, {3}, (r.*f.value).data());
  }
  if (file.reset() < 0) ops.fail("closing the file");
}

TemplatePtr load_template(const std::string& path) {
  h5::check_path(path, "load_template");
  Reader rd{path};
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  // A readable HDF5 file of the right format.
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(st)) fail("cannot read template file '", path, "': no such file");
  if (!std::filesystem::is_regular_file(st)) fail("cannot read template file '", path, "': not a regular file");
  rd.file_bytes = static_cast<hsize_t>(std::filesystem::file_size(path, ec));
  if (ec) fail("cannot read template file '", path, "': cannot get its size (", ec.message(), ")");
  // The superblock, read here before libhdf5 sees the file: the HDF5 signature at offset 0 and
  // superblock version 2 or 3 (the 1.10 format save_template writes), whose superblock and
  // object headers carry checksums that libhdf5 verifies before decoding them. Damaged files of
  // the older layouts (superblock 0 or 1, unchecked object headers) reached out-of-bounds reads
  // inside libhdf5 1.10.8 (H5O__msg_iterate_real from H5Aexists; regressions/template/crash-*).
  {
    std::ifstream in(path, std::ios::binary);
    unsigned char head[9] = {};
    in.read(reinterpret_cast<char*>(head), sizeof head);
    static const unsigned char kSignature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
    if (in.gcount() != sizeof head || std::memcmp(head, kSignature, 8) != 0)
      rd.bad("not an HDF5 file (no HDF5 signature at its start), or corrupt");
    if (head[8] < 2)
      rd.bad("its HDF5 superblock is version " + std::to_string(head[8]) +
             " (the format without metadata checksums); template files are written in the HDF5 1.10 format "
             "(superblock 2 or 3), whose checksums let a damaged file be refused before it is decoded; convert a "
             "template file you trust (format_version 1 or 2) with: python tools/upgrade_template.py OLD NEW");
  }
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.valid()) rd.bad("cannot open the file");
  const hid_t root = file.get();
  // The version first (an integer, safe to read), so that a version-1 file's variable-length
  // strings are never read.
  const char* const kNotTemplate = "not a clumpdem template file (its 'format' attribute is not 'clumpdem-template')";
  if (H5Aexists(root, "format") <= 0 || H5Aexists(root, "format_version") <= 0) rd.bad(kNotTemplate);
  const int version = rd.integer(root, "format_version");
  if (version == 1) {
    if (H5Lexists(root, "sphere_centers", H5P_DEFAULT) <= 0) rd.bad(kNotTemplate);
    rd.bad(
        "template format_version 1 (variable-length strings) is no longer read, because damaged such files "
        "crash libhdf5; convert a file you trust with `python tools/upgrade_template.py OLD NEW`");
  }
  if (rd.text(root, "format") != "clumpdem-template") rd.bad(kNotTemplate);
  if (version != kTemplateFormatVersion)
    rd.bad("unsupported format_version " + std::to_string(version) + " (this version reads " +
           std::to_string(kTemplateFormatVersion) + ")");

  // Spheres and mass properties.
  hsize_t n = 0, nr = 0;
  const std::vector<double> c = rd.dataset(root, "sphere_centers", n, 3);
  const std::vector<double> radii = rd.dataset(root, "sphere_radii", nr, 0);
  if (nr != n) rd.bad("sphere_centers and sphere_radii disagree in length");
  std::vector<Vec3> centers(n);
  for (hsize_t i = 0; i < n; ++i) centers[i] = Vec3(c[3 * i], c[3 * i + 1], c[3 * i + 2]);
  const double mass = rd.scalar(root, "mass");
  const std::vector<double> inertia = rd.doubles(root, "principal_inertia", {3});
  const std::vector<double> rot = rd.doubles(root, "input_rotation", {3, 3});
  const std::vector<double> com = rd.doubles(root, "input_center_of_mass", {3});
  const Mat3 rotation = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(rot.data());

  // Material.
  Handle mg = rd.open_group(root, "material");
  const Material material = Material::make(rd.scalar(mg.get(), "young_modulus"), rd.scalar(mg.get(), "poisson_ratio"),
                                           rd.scalar(mg.get(), "density"), rd.text(mg.get(), "name"));

  // Provenance.
  std::map<std::string, std::string> provenance;
  {
    Handle pg = rd.open_group(root, "provenance");
    const std::vector<std::string> keys = rd.strings(pg.get(), "key");
    const std::vector<std::string> values = rd.strings(pg.get(), "value");
    if (keys.size() != values.size())
      rd.bad("provenance has " + std::to_string(keys.size()) + " keys but " + std::to_string(values.size()) +
             " values");
    for (std::size_t i = 0; i < keys.size(); ++i)
      if (!provenance.emplace(keys[i], values[i]).second) rd.bad("provenance key '" + keys[i] + "' appears twice");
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
      const std::vector<double> v = rd.doubles(g.get(), f.name, {3});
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
