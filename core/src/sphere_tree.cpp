#include "clumpdem/sphere_tree.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace clumpdem {

SphereTree::SphereTree(const std::vector<Vec3>& centers, const std::vector<double>& radii, int leaf_size)
    : centers_(centers), radii_(radii) {
  const int n = static_cast<int>(centers_.size());
  if (n == 0) return;
  order_.resize(n);
  for (int i = 0; i < n; ++i) order_[i] = i;
  nodes_.reserve(2 * static_cast<std::size_t>(n));
  nodes_.push_back(Node{Vec3::Zero(), 0.0, 0, 0});
  build(0, 0, n, std::max(1, leaf_size));
}

// Fills node `node` for order_[first, first + count): a leaf when small, else a median split of
// the centres along the longest axis of their box (ties broken by member index, so the tree is
// deterministic), the two children allocated side by side.
void SphereTree::build(int node, int first, int count, int leaf_size) {
  // Bounding sphere: centre of the members' box, radius max |c - C| + r, inflated by a relative
  // 1e-12 so that round-off never makes it smaller than a member.
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  Vec3 clo = lo, chi = hi;
  for (int k = first; k < first + count; ++k) {
    const int m = order_[k];
    lo = lo.cwiseMin(centers_[m] - Vec3::Constant(radii_[m]));
    hi = hi.cwiseMax(centers_[m] + Vec3::Constant(radii_[m]));
    clo = clo.cwiseMin(centers_[m]);
    chi = chi.cwiseMax(centers_[m]);
  }
  const Vec3 c = 0.5 * (lo + hi);
  double r = 0.0;
  for (int k = first; k < first + count; ++k) {
    const int m = order_[k];
    r = std::max(r, (centers_[m] - c).norm() + radii_[m]);
  }
  nodes_[node].center = c;
  nodes_[node].radius = r * (1.0 + 1e-12);
  if (count <= leaf_size) {
    nodes_[node].first = first;
    nodes_[node].count = count;
    return;
  }
  // Median split along the longest axis of the centres' box.
  int axis = 0;
  const Vec3 ext = chi - clo;
  if (ext[1] > ext[axis]) axis = 1;
  if (ext[2] > ext[axis]) axis = 2;
  const int half = count / 2;
  std::nth_element(order_.begin() + first, order_.begin() + first + half, order_.begin() + first + count,
                   [&](int a, int b) {
                     const double xa = centers_[a][axis], xb = centers_[b][axis];
                     return xa < xb || (xa == xb && a < b);
                   });
  const int left = static_cast<int>(nodes_.size());
  nodes_.push_back(Node{Vec3::Zero(), 0.0, 0, 0});
  nodes_.push_back(Node{Vec3::Zero(), 0.0, 0, 0});
  nodes_[node].first = left;
  nodes_[node].count = 0;
  build(left, first, half, leaf_size);
  build(left + 1, first + half, count - half, leaf_size);
}

void SphereTree::query_pairs(const SphereTree& other, const Mat3& rotation, const Vec3& translation, double margin,
                             std::vector<std::pair<int, int>>& out, std::int64_t* tests) const {
  if (nodes_.empty() || other.nodes_.empty()) return;
  std::int64_t count = 0;
  descend_pairs(0, other, 0, rotation, translation, margin, out, count);
  if (tests) *tests += count;
}

// Simultaneous descent: a node pair is opened when the bounding spheres are within the margin
// (plus a relative 1e-9 of slack for the round-off of the transform); the larger inner node is
// split first; leaf pairs test their members with the exact predicate of the brute force.
void SphereTree::descend_pairs(int na, const SphereTree& other, int nb, const Mat3& rotation, const Vec3& translation,
                               double margin, std::vector<std::pair<int, int>>& out, std::int64_t& tests) const {
  const Node& a = nodes_[na];
  const Node& b = other.nodes_[nb];
  const Vec3 cb = rotation * b.center + translation;
  const double reach = a.radius + b.radius + margin;
  const double slack = 1e-9 * (a.radius + b.radius + std::abs(margin) + translation.norm());
  if (!((a.center - cb).norm() < reach + slack)) return;
  const bool leaf_a = a.count > 0, leaf_b = b.count > 0;
  if (leaf_a && leaf_b) {
    for (int kb = b.first; kb < b.first + b.count; ++kb) {
      const int j = other.order_[kb];
      const Vec3 cj = rotation * other.centers_[j] + translation;
      for (int ka = a.first; ka < a.first + a.count; ++ka) {
        const int i = order_[ka];
        ++tests;
        if ((centers_[i] - cj).norm() < radii_[i] + other.radii_[j] + margin) out.emplace_back(i, j);
      }
    }
    return;
  }
  if (!leaf_a && (leaf_b || a.radius >= b.radius)) {
    descend_pairs(a.first, other, nb, rotation, translation, margin, out, tests);
    descend_pairs(a.first + 1, other, nb, rotation, translation, margin, out, tests);
  } else {
    descend_pairs(na, other, b.first, rotation, translation, margin, out, tests);
    descend_pairs(na, other, b.first + 1, rotation, translation, margin, out, tests);
  }
}

void SphereTree::query_plane(const Vec3& normal, double offset, double margin, std::vector<int>& out,
                             std::int64_t* tests) const {
  if (nodes_.empty()) return;
  std::int64_t count = 0;
  descend_plane(0, normal, offset, margin, out, count);
  if (tests) *tests += count;
}

void SphereTree::descend_plane(int n, const Vec3& normal, double offset, double margin, std::vector<int>& out,
                               std::int64_t& tests) const {
  const Node& node = nodes_[n];
  const double slack = 1e-9 * (node.radius + std::abs(margin) + std::abs(offset));
  if (!(normal.dot(node.center) + offset < node.radius + margin + slack)) return;
  if (node.count > 0) {
    for (int k = node.first; k < node.first + node.count; ++k) {
      const int i = order_[k];
      ++tests;
      if (normal.dot(centers_[i]) + offset < radii_[i] + margin) out.push_back(i);
    }
    return;
  }
  descend_plane(node.first, normal, offset, margin, out, tests);
  descend_plane(node.first + 1, normal, offset, margin, out, tests);
}

}  // namespace clumpdem
