// Errors thrown by the engine. Bad input is std::invalid_argument (ValueError in Python);
// a state the engine cannot continue from is std::runtime_error (RuntimeError in Python).
#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "clumpdem/types.hpp"

namespace clumpdem {

// Builds a message from streamable parts: fail("radius ", r, " is negative").
template <typename... Parts>
[[noreturn]] void fail(const Parts&... parts) {
  std::ostringstream os;
  os.precision(6);
  (os << ... << parts);
  throw std::invalid_argument(os.str());
}

inline bool all_finite(const Vec3& v) { return v.allFinite(); }

inline std::string fmt(const Vec3& v) {
  std::ostringstream os;
  os.precision(6);
  os << "(" << v[0] << ", " << v[1] << ", " << v[2] << ")";
  return os.str();
}

}  // namespace clumpdem
