// Helpers shared by the core tests. The closed forms here are written from the textbook
// formulas (Johnson, Contact Mechanics, 1985, section 11.4; method.md section 3) and do not
// call the engine's own versions, so a test comparing the two can fail.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

namespace clumpdem_test {

// The Hertz integral int_0^1 (1 - x^(5/2))^(-1/2) dx = sqrt(pi) Gamma(7/5) / Gamma(9/10) = 1.4716...
inline double hertz_integral() { return std::sqrt(M_PI) * std::tgamma(1.4) / std::tgamma(0.9); }

// E* of two materials: 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2 (E2 = inf for a rigid wall).
inline double e_star(double e1, double nu1, double e2, double nu2) {
  double s = (1.0 - nu1 * nu1) / e1;
  if (std::isfinite(e2)) s += (1.0 - nu2 * nu2) / e2;
  return 1.0 / s;
}

// Maximum overlap of an elastic head-on Hertz impact at relative speed v:
// 1/2 m* v^2 = int_0^dmax 4/3 E* sqrt(R*) d^1.5 dd = 8/15 E* sqrt(R*) dmax^2.5.
inline double closed_max_overlap(double es, double rs, double ms, double v) {
  return std::pow(15.0 * ms * v * v / (16.0 * es * std::sqrt(rs)), 0.4);
}
// Duration of that impact: t_c = 2 (dmax / v) * hertz_integral().
inline double closed_contact_time(double es, double rs, double ms, double v) {
  return 2.0 * hertz_integral() * closed_max_overlap(es, rs, ms, v) / v;
}
// Peak force 4/3 E* sqrt(R*) dmax^1.5.
inline double closed_peak_force(double es, double rs, double ms, double v) {
  const double d = closed_max_overlap(es, rs, ms, v);
  return 4.0 / 3.0 * es * std::sqrt(rs) * std::pow(d, 1.5);
}

// Runs `f` and checks that it throws E whose message contains every one of `parts`.
template <typename E = std::invalid_argument>
::testing::AssertionResult throws_with(const std::function<void()>& f, std::initializer_list<std::string> parts) {
  try {
    f();
  } catch (const E& e) {
    const std::string msg = e.what();
    for (const std::string& p : parts)
      if (msg.find(p) == std::string::npos)
        return ::testing::AssertionFailure() << "message \"" << msg << "\" lacks \"" << p << "\"";
    return ::testing::AssertionSuccess() << msg;
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw another exception type: " << e.what();
  }
  return ::testing::AssertionFailure() << "did not throw";
}

// Measured values go to stdout (and the test XML via RecordProperty) so the report can quote them.
inline void note(const std::string& key, double value) {
  std::printf("  [measured] %s = %.9g\n", key.c_str(), value);
  ::testing::Test::RecordProperty(key, std::to_string(value));
}

}  // namespace clumpdem_test
