// The paper's kind of clump, shared by the union-mass test and benchmarks/shapes.cpp: members of
// radius R/8 with centres on a 16^3 grid over [-R, R]^3, kept where |c| <= R - 0.55 r (1736 of
// them for R = 0.03 m).
#pragma once

#include <vector>

#include "clumpdem/types.hpp"

namespace clumpdem_test {

inline void paper_clump(double big, std::vector<clumpdem::Vec3>& centers, std::vector<double>& radii) {
  const double r = big / 8.0, step = 2.0 * big / 16.0;
  for (int i = 0; i < 16; ++i)
    for (int j = 0; j < 16; ++j)
      for (int k = 0; k < 16; ++k) {
        const clumpdem::Vec3 p = step * clumpdem::Vec3(i + 0.5 - 8, j + 0.5 - 8, k + 0.5 - 8);
        if (p.norm() <= big - 0.55 * r) {
          centers.push_back(p);
          radii.push_back(r);
        }
      }
}

}  // namespace clumpdem_test
