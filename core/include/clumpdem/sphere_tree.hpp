// Midphase: a static bounding-sphere hierarchy over a template's member spheres, in the body
// frame, built once per template. It answers which member pairs of two clumps can touch, and
// which members of a clump can touch a plane, without testing every member (docs/method.md
// "Midphase and buried contacts").
#pragma once

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "clumpdem/types.hpp"

namespace clumpdem {

class SphereTree {
 public:
  // A hierarchy over spheres (centres (n x 3), m; radii (n), m), built deterministically:
  // median split (by index order on ties) along the longest axis of the centres' box, leaves
  // of at most `leaf_size` spheres. An empty input gives an empty tree.
  SphereTree() = default;
  SphereTree(const std::vector<Vec3>& centers, const std::vector<double>& radii, int leaf_size = 4);

  int n_spheres() const { return static_cast<int>(centers_.size()); }
  int n_nodes() const { return static_cast<int>(nodes_.size()); }

  // Member pairs (i of this tree, j of `other`) with |c_i - (rotation c_j + translation)| <
  // r_i + r_j + margin, where (rotation, translation) maps the other tree's frame into this
  // one's. Appended to `out` in a deterministic order (simultaneous descent of both trees).
  // `tests`, when given, is increased by the number of sphere-pair distance tests made.
  void query_pairs(const SphereTree& other, const Mat3& rotation, const Vec3& translation, double margin,
                   std::vector<std::pair<int, int>>& out, std::int64_t* tests = nullptr) const;

  // Members i with signed distance normal . c_i + offset < r_i + margin (normal a unit vector
  // in this tree's frame). Appended to `out` in a deterministic order. `tests`, when given, is
  // increased by the number of sphere-plane tests made.
  void query_plane(const Vec3& normal, double offset, double margin, std::vector<int>& out,
                   std::int64_t* tests = nullptr) const;

 private:
  struct Node {
    Vec3 center;    // bounding sphere of every member below, m
    double radius;  // m
    int first;      // leaf: range [first, first + count) of order_; inner: child index
    int count;      // leaf: > 0; inner: 0, children at first and first + 1
  };
  void build(int node, int first, int count, int leaf_size);
  void descend_pairs(int na, const SphereTree& other, int nb, const Mat3& rotation, const Vec3& translation,
                     double margin, std::vector<std::pair<int, int>>& out, std::int64_t& tests) const;
  void descend_plane(int n, const Vec3& normal, double offset, double margin, std::vector<int>& out,
                     std::int64_t& tests) const;

  std::vector<Vec3> centers_;
  std::vector<double> radii_;
  std::vector<int> order_;   // member indices, grouped by leaf
  std::vector<Node> nodes_;  // nodes_[0] is the root
};

// Brute-force twins of the two queries (plain loops, same predicates, ascending (i, j)), for tests.
inline void brute_force_pairs(const std::vector<Vec3>& centers_a, const std::vector<double>& radii_a,
                              const std::vector<Vec3>& centers_b, const std::vector<double>& radii_b,
                              const Mat3& rotation, const Vec3& translation, double margin,
                              std::vector<std::pair<int, int>>& out) {
  for (std::size_t j = 0; j < centers_b.size(); ++j) {
    const Vec3 cb = rotation * centers_b[j] + translation;
    for (std::size_t i = 0; i < centers_a.size(); ++i)
      if ((centers_a[i] - cb).norm() < radii_a[i] + radii_b[j] + margin)
        out.emplace_back(static_cast<int>(i), static_cast<int>(j));
  }
  std::sort(out.begin(), out.end());
}

inline void brute_force_plane(const std::vector<Vec3>& centers, const std::vector<double>& radii, const Vec3& normal,
                              double offset, double margin, std::vector<int>& out) {
  for (std::size_t i = 0; i < centers.size(); ++i)
    if (normal.dot(centers[i]) + offset < radii[i] + margin) out.push_back(static_cast<int>(i));
}

}  // namespace clumpdem
