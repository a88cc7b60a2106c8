// The contact law (contact/law.hpp) for one contact at a time: the lane type ScalarLane (one
// double) and ContactLaw<ScalarLane>, for the contact pass's scalar path
// (world/contact_pass.cpp) and contact_law.cpp.
#pragma once

#include <cmath>

#include "clumpdem/pair_law.hpp"
#include "clumpdem/types.hpp"

namespace clumpdem::detail::scalar {

struct ScalarLane {
  static constexpr int W = 1;
  using V = double;
  using M = bool;
  struct Soa {
    double x, y, z;
  };
  static V set1(double a) { return a; }
  static V zero() { return 0.0; }
  static V add(V a, V b) { return a + b; }
  static V sub(V a, V b) { return a - b; }
  static V mul(V a, V b) { return a * b; }
  static V div(V a, V b) { return a / b; }
  static V sqrt(V a) { return std::sqrt(a); }
  static V cbrt(V a) { return std::cbrt(a); }
  static V pow(V a, double b) { return std::pow(a, b); }
  static V neg(V a) { return -a; }
  static V abs(V a) { return std::abs(a); }
  static M gt(V a, V b) { return a > b; }
  static M lt(V a, V b) { return a < b; }
  static M ngt(V a, V b) { return !(a > b); }
  static M mand(M a, M b) { return a && b; }
  static unsigned bits(M m) { return m ? 1u : 0u; }
  static V blend(M m, V yes, V no) { return m ? yes : no; }
};

#include "contact/law.hpp"
#include "contact/assembly.hpp"

using Lane = ScalarLane;
using Soa = ScalarLane::Soa;
using Law = ContactLaw<ScalarLane>;
using Contact = ContactLanes<ScalarLane>;
using History = HistoryLanes<ScalarLane>;
using Result = ResultLanes<ScalarLane>;
using Body = BodyLanes<ScalarLane>;

// Vec3 <-> the one-lane vector.
inline Soa lanes(const Vec3& v) { return Soa{v[0], v[1], v[2]}; }
inline Vec3 vec(const Soa& v) { return Vec3(v.x, v.y, v.z); }

}  // namespace clumpdem::detail::scalar
