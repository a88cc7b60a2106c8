// Conversion of Python 3-vectors and quaternions (Vec3, Quat): any array-like of 3 (4) numbers,
// with an error that names the expected shape instead of pybind's generic "incompatible function
// arguments". A wrong length is a ValueError, something that is not numbers a TypeError. These
// full specialisations take precedence over pybind11/eigen.h's caster for these two types; every
// module that passes Vec3 or Quat must include this header (after pybind11/eigen.h).
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

#include "clumpdem/types.hpp"

namespace clumpdem::python {

// A short description of a Python object for an error message: its shape or its type.
inline std::string describe(pybind11::handle src) {
  namespace py = pybind11;
  if (py::isinstance<py::array>(src)) return "an array of shape " + std::string(py::str(src.attr("shape")));
  if (py::isinstance<py::str>(src)) return "a string";
  if (py::isinstance<py::sequence>(src)) return "a sequence of length " + std::to_string(py::len(src));
  return "an object of type " + std::string(py::str(py::type::handle_of(src).attr("__name__")));
}

template <int N>
struct FixedVectorCaster {
  using Vector = Eigen::Matrix<double, N, 1>;
  static constexpr const char* kWhat = N == 3 ? "3 numbers (x, y, z)" : "4 numbers (a quaternion w, x, y, z)";

  // Without conversion (an overload's first pass) only a float64 array of shape (N,) is taken.
  static bool load(pybind11::handle src, bool convert, Vector& value) {
    namespace py = pybind11;
    if (!src || src.is_none()) return false;
    const bool exact = py::isinstance<py::array_t<double>>(src) && py::reinterpret_borrow<py::array>(src).ndim() == 1 &&
                       py::reinterpret_borrow<py::array>(src).shape(0) == N;
    if (!convert && !exact) return false;
    if (py::isinstance<py::str>(src) || py::isinstance<py::bytes>(src))
      throw py::type_error(std::string("expected ") + kWhat + ", got " + describe(src));
    py::array_t<double, py::array::forcecast> a;
    try {
      a = py::array_t<double, py::array::forcecast>::ensure(src);
    } catch (py::error_already_set&) {
    }
    if (!a) {
      PyErr_Clear();
      const bool sequence = py::isinstance<py::sequence>(src);
      throw py::type_error(std::string("expected ") + kWhat + ", got " + describe(src) +
                           (sequence ? " whose items are not all numbers" : ""));
    }
    if (a.ndim() != 1 || a.shape(0) != N)
      throw py::value_error(std::string("expected ") + kWhat + ", got " + describe(a));
    for (int i = 0; i < N; ++i) value[i] = a.at(i);
    return true;
  }
  static pybind11::handle cast(const Vector& v, pybind11::return_value_policy, pybind11::handle) {
    pybind11::array_t<double> out(N);
    for (int i = 0; i < N; ++i) out.mutable_at(i) = v[i];
    return out.release();
  }
};

}  // namespace clumpdem::python

namespace pybind11::detail {

template <int N>
struct fixed_vector_caster {
  using Vector = Eigen::Matrix<double, N, 1>;
  PYBIND11_TYPE_CASTER(Vector, const_name("numpy.typing.ArrayLike"));
  bool load(handle src, bool convert) { return clumpdem::python::FixedVectorCaster<N>::load(src, convert, value); }
  static handle cast(const Vector& v, return_value_policy policy, handle parent) {
    return clumpdem::python::FixedVectorCaster<N>::cast(v, policy, parent);
  }
};
template <>
struct type_caster<clumpdem::Vec3> : fixed_vector_caster<3> {};
template <>
struct type_caster<clumpdem::Quat> : fixed_vector_caster<4> {};

}  // namespace pybind11::detail
