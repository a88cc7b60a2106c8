// Contact sets of a World as maps, for comparing the engine with an O(n^2) brute force
// (test_neighbors, test_midphase).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <map>
#include <tuple>
#include <vector>

#include "clumpdem/world.hpp"

namespace clumpdem_test {

using namespace clumpdem;

// (body a, member a, body b or -1, member b or -1, wall or -1).
using Key = std::tuple<int, int, int, int, int>;

// Every overlap of member spheres of different bodies and of members with walls, minus the
// buried ones: the undeformed surface point of a member on the contact normal lies inside
// another member k of the same body, |s - c_k| < r_k (1 - 1e-6) (docs/method.md).
inline std::map<Key, double> brute_force_contacts(const World& w, bool exclude_buried) {
  std::vector<Vec3> pos;
  std::vector<double> rad;
  std::vector<int> body, member;
  for (int b = 0; b < w.n_bodies(); ++b) {
    const Template& t = *w.templates()[w.body_template()[b]];
    const Quat& q = w.body_orientation()[b];
    const Mat3 r = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
    for (int k = 0; k < t.n_spheres(); ++k) {
      pos.push_back(w.body_position()[b] + r * t.sphere_centers()[k]);
      rad.push_back(t.sphere_radii()[k]);
      body.push_back(b);
      member.push_back(k);
    }
  }
  const int n = static_cast<int>(pos.size());
  auto inside_other = [&](int i, const Vec3& s) {
    if (!exclude_buried) return false;
    for (int k = 0; k < n; ++k)
      if (k != i && body[k] == body[i] && (s - pos[k]).norm() < rad[k] * (1.0 - 1e-6)) return true;
    return false;
  };
  std::map<Key, double> out;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (body[i] == body[j]) continue;
      const Vec3 d = pos[j] - pos[i];
      const double overlap = rad[i] + rad[j] - d.norm();
      if (!(overlap > 0)) continue;
      const Vec3 nrm = d / d.norm();
      if (inside_other(i, pos[i] + rad[i] * nrm) || inside_other(j, pos[j] - rad[j] * nrm)) continue;
      out[Key(body[i], member[i], body[j], member[j], -1)] = overlap;
    }
    for (int k = 0; k < static_cast<int>(w.walls().size()); ++k) {
      const Wall& wall = w.walls()[k];
      const double overlap = rad[i] - (pos[i] - wall.point).dot(wall.normal);
      if (!(overlap > 0)) continue;
      if (inside_other(i, pos[i] - rad[i] * wall.normal)) continue;
      out[Key(body[i], member[i], -1, -1, k)] = overlap;
    }
  }
  return out;
}

inline std::map<Key, double> engine_contacts(const World& w) {
  std::map<Key, double> out;
  for (const ContactRecord& c : w.contacts()) {
    const Key k = c.wall >= 0 ? Key(c.body_a, c.sphere_a, -1, -1, c.wall)
                              : (c.body_a < c.body_b ? Key(c.body_a, c.sphere_a, c.body_b, c.sphere_b, -1)
                                                     : Key(c.body_b, c.sphere_b, c.body_a, c.sphere_a, -1));
    EXPECT_EQ(out.count(k), 0u) << "duplicate contact";
    out[k] = c.overlap;
  }
  return out;
}

}  // namespace clumpdem_test
