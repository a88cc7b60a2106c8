// Array conversions shared by the _core module's source files.
#pragma once

#include <pybind11/numpy.h>

#include <vector>

#include "clumpdem/error.hpp"
#include "clumpdem/types.hpp"

namespace clumpdem::py_arrays {

// (n x 3) array-like to centres; clear error on a wrong shape.
inline std::vector<Vec3> to_points(const pybind11::array_t<double, pybind11::array::c_style | pybind11::array::forcecast>& a,
                            const char* what = "sphere centres") {
  if (!a || a.ndim() != 2 || a.shape(1) != 3)
    fail(what, " must be an (n, 3) array (got ", a ? a.ndim() : 0, " dimensions)");
  std::vector<Vec3> out(a.shape(0));
  for (pybind11::ssize_t i = 0; i < a.shape(0); ++i) out[i] = Vec3(a.at(i, 0), a.at(i, 1), a.at(i, 2));
  return out;
}

}  // namespace clumpdem::py_arrays
