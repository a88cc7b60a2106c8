// Private building blocks of the HDF5 plugin (HDF5 C API): an owning handle, the error
// stack as text, and creation of groups, attributes and datasets without timestamps.
#pragma once

#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace clumpdem::h5 {

// Owns one HDF5 identifier and closes it with the matching H5?close function.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, H5I_INVALID_HID)), closer_(other.closer_) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
      closer_ = other.closer_;
    }
    return *this;
  }
  ~Handle() { reset(); }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Closes now; returns the close status (0 when there was nothing to close).
  herr_t reset() {
    herr_t status = 0;
    if (id_ >= 0 && closer_ != nullptr) status = closer_(id_);
    id_ = H5I_INVALID_HID;
    return status;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

inline herr_t collect_error(unsigned /*n*/, const H5E_error2_t* err, void* data) {
  auto* text = static_cast<std::string*>(data);
  if (err != nullptr && err->desc != nullptr && err->desc[0] != '\0') {
    if (!text->empty()) *text += "; ";
    *text += err->desc;
  }
  return 0;
}

// The descriptions on the current HDF5 error stack, outermost first; clears the stack.
inline std::string take_error_stack() {
  std::string text;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_error, &text);
  H5Eclear2(H5E_DEFAULT);
  std::replace(text.begin(), text.end(), '\n', ' ');  // some descriptions embed a ctime() stamp
  return text;
}

// The operating system's message in an HDF5 file-driver error ("... error message = 'X' ..."),
// or the whole stack when there is none.
inline std::string os_reason(const std::string& stack) {
  const std::string key = "error message = '";
  const std::size_t from = stack.find(key);
  if (from != std::string::npos) {
    const std::size_t begin = from + key.size();
    const std::size_t to = stack.find('\'', begin);
    if (to != std::string::npos && to > begin) return stack.substr(begin, to - begin);
  }
  return "HDF5 error: " + stack;
}

// Why `path` cannot be created, from the file system; empty when no reason is apparent.
inline std::string create_failure_reason(const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty()) return "the path is empty";
  std::error_code ec;
  const fs::path file(path);
  fs::path dir = file.parent_path();
  if (dir.empty()) dir = ".";
  const fs::file_status dir_status = fs::status(dir, ec);
  if (!fs::exists(dir_status)) return "directory '" + dir.string() + "' does not exist";
  if (!fs::is_directory(dir_status)) return "'" + dir.string() + "' is not a directory";
  const fs::file_status file_status = fs::status(file, ec);
  if (fs::is_directory(file_status)) return "the path is a directory";
  if (fs::exists(file_status)) {
    if (::access(path.c_str(), W_OK) != 0) return "no permission to overwrite the existing file";
  } else if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    return "no permission to create a file in directory '" + dir.string() + "'";
  }
  return "";
}

// Creation helpers; failures throw std::runtime_error prefixed with `context`.
struct Ops {
  std::string context;  // e.g. "Hdf5Writer('run.h5')"

  [[noreturn]] void fail(const std::string& what) const {
    const std::string stack = take_error_stack();
    throw std::runtime_error(context + ": " + what + " failed" + (stack.empty() ? std::string() : ": " + stack));
  }
  hid_t check_id(hid_t id, const std::string& what) const {
    if (id < 0) fail(what);
    return id;
  }
  void check(herr_t status, const std::string& what) const {
    if (status < 0) fail(what);
  }

  // --- building blocks -----------------------------------------------------------------------
  // Object creation properties without modification times, so that the same run gives the same
  // bytes.
  Handle untimed(hid_t property_class) const {
    Handle plist(check_id(H5Pcreate(property_class), "creating creation properties"), H5Pclose);
    check(H5Pset_obj_track_times(plist.get(), 0), "setting creation properties");
    return plist;
  }
  Handle group(hid_t parent, const std::string& name) const {
    Handle gcpl = untimed(H5P_GROUP_CREATE);
    return Handle(check_id(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT),
                           "creating group '" + name + "'"),
                  H5Gclose);
  }
  Handle simple_space(const std::vector<hsize_t>& dims, const hsize_t* maxdims = nullptr) const {
    if (dims.empty()) return Handle(check_id(H5Screate(H5S_SCALAR), "creating a dataspace"), H5Sclose);
    return Handle(
        check_id(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxdims), "creating a dataspace"),
        H5Sclose);
  }
  // An attribute of shape `dims` (empty: scalar) from `data`.
  void attribute(hid_t object, const std::string& name, hid_t file_type, hid_t mem_type,
                 const std::vector<hsize_t>& dims, const void* data) const {
    Handle space = simple_space(dims);
    Handle attr(check_id(H5Acreate2(object, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                         "creating attribute '" + name + "'"),
                H5Aclose);
    check(H5Awrite(attr.get(), mem_type, data), "writing attribute '" + name + "'");
  }
  void attr_double(hid_t object, const std::string& name, double value) const {
    attribute(object, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, &value);
  }
  void attr_doubles(hid_t object, const std::string& name, const std::vector<hsize_t>& dims,
                    const double* values) const {
    attribute(object, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, dims, values);
  }
  void attr_int(hid_t object, const std::string& name, int value) const {
    attribute(object, name, H5T_STD_I32LE, H5T_NATIVE_INT, {}, &value);
  }
  // A scalar variable-length UTF-8 string (h5py reads it as str). Trajectory files only:
  // template files use fixed-length strings (see fixed_string).
  void attr_string(hid_t object, const std::string& name, const std::string& value) const {
    Handle type(check_id(H5Tcopy(H5T_C_S1), "creating a string type"), H5Tclose);
    check(H5Tset_size(type.get(), H5T_VARIABLE), "creating a string type");
    check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "creating a string type");
    const char* text = value.c_str();
    attribute(object, name, type.get(), type.get(), {}, &text);
  }
  // A fixed-length UTF-8 string type of `size` bytes (at least 1), padded with NUL bytes.
  Handle fixed_string(std::size_t size) const {
    Handle type(check_id(H5Tcopy(H5T_C_S1), "creating a string type"), H5Tclose);
    check(H5Tset_size(type.get(), std::max<std::size_t>(size, 1)), "creating a string type");
    check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), "creating a string type");
    check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "creating a string type");
    return type;
  }
  // A scalar fixed-length string attribute of exactly the text's bytes (h5py reads bytes).
  void attr_fixed_string(hid_t object, const std::string& name, const std::string& value) const {
    Handle type = fixed_string(value.size());
    const std::string padded = value.empty() ? std::string(1, '\0') : value;
    attribute(object, name, type.get(), type.get(), {}, padded.data());
  }
  // A one-dimensional dataset of fixed-length strings, each padded to the longest.
  void string_dataset(hid_t parent, const std::string& name, const std::vector<std::string>& values) const {
    std::size_t width = 1;
    for (const std::string& v : values) width = std::max(width, v.size());
    std::string packed(width * values.size(), '\0');
    for (std::size_t i = 0; i < values.size(); ++i) packed.replace(i * width, values[i].size(), values[i]);
    Handle type = fixed_string(width);
    dataset(parent, name, type.get(), type.get(), {static_cast<hsize_t>(values.size())}, packed.data());
  }
  // A fixed-size, contiguous dataset; a zero-size one is created and left unwritten.
  void dataset(hid_t parent, const std::string& name, hid_t file_type, hid_t mem_type, const std::vector<hsize_t>& dims,
               const void* data) const {
    Handle space = simple_space(dims);
    Handle dcpl = untimed(H5P_DATASET_CREATE);
    Handle dset(check_id(H5Dcreate2(parent, name.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                         "creating dataset '" + name + "'"),
                H5Dclose);
    hsize_t size = 1;
    for (hsize_t d : dims) size *= d;
    if (size > 0)
      check(H5Dwrite(dset.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "writing dataset '" + name + "'");
  }
};

// std::invalid_argument when `path` holds a NUL byte (the C library would cut the name there).
inline void check_path(const std::string& path, const std::string& who) {
  const std::size_t nul = path.find('\0');
  if (nul != std::string::npos)
    throw std::invalid_argument(who + ": the path '" + path.substr(0, nul) + "\\0...' holds a NUL byte at position " +
                                std::to_string(nul) + "; file names cannot contain NUL");
}

// Creates `path` for writing, without timestamps, in the file format of library versions
// `low`..`high` (default: the 1.8 format; H5F_LIBVER_V110 for both: the 1.10 format that SWMR
// writing needs); an existing file is truncated only when `overwrite` is set.
// std::invalid_argument with the reason when it cannot be created.
inline Handle create_file(const std::string& path, const std::string& who, bool overwrite = true,
                          H5F_libver_t low = H5F_LIBVER_EARLIEST, H5F_libver_t high = H5F_LIBVER_V18) {
  check_path(path, who);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (!overwrite) {
    std::error_code ec;
    const std::filesystem::file_status st = std::filesystem::symlink_status(path, ec);
    if (std::filesystem::exists(st) && !std::filesystem::is_directory(st))
      throw std::invalid_argument(who + ": file '" + path +
                                  "' already exists; pass overwrite=True to replace it (its contents are lost)");
  }
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
  if (!fapl.valid() || H5Pset_libver_bounds(fapl.get(), low, high) < 0 || !fcpl.valid() ||
      H5Pset_obj_track_times(fcpl.get(), 0) < 0)
    throw std::runtime_error(who + ": creating file properties failed: " + take_error_stack());
  // Without overwrite, H5F_ACC_EXCL also refuses a file that appeared since the check above.
  const hid_t file = H5Fcreate(path.c_str(), overwrite ? H5F_ACC_TRUNC : H5F_ACC_EXCL, fcpl.get(), fapl.get());
  if (file < 0) {
    const std::string stack = take_error_stack();
    std::string reason = create_failure_reason(path);
    std::error_code ec;
    if (reason.empty() && !overwrite && std::filesystem::exists(std::filesystem::symlink_status(path, ec)))
      reason = "the file already exists; pass overwrite=True to replace it";
    throw std::invalid_argument(who + ": cannot create file '" + path +
                                "': " + (reason.empty() ? os_reason(stack) : reason));
  }
  return Handle(file, H5Fclose);
}

}  // namespace clumpdem::h5
