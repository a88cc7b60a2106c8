// Mesh generators for the mesh tests and the shapes benchmark (benchmarks/shapes.cpp): boxes,
// tetrahedra, icospheres, tori, polycubes, built here from their definitions without the engine.
// No GoogleTest here, so a benchmark can include it.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <utility>
#include <vector>

#include "clumpdem/mesh.hpp"

namespace meshfx {

using clumpdem::Mat3;
using clumpdem::TriangleMesh;
using clumpdem::Vec3;

// ---- generators ---------------------------------------------------------------------------

// The 8 corners of [lower, upper], index x + 2y + 4z, and the 6 faces as outward
// counter-clockwise quads.
inline std::vector<Vec3> box_corners(const Vec3& lo, const Vec3& hi) {
  std::vector<Vec3> v;
  for (int i = 0; i < 8; ++i) v.emplace_back(i & 1 ? hi[0] : lo[0], i & 2 ? hi[1] : lo[1], i & 4 ? hi[2] : lo[2]);
  return v;
}
inline std::vector<std::array<int, 4>> box_quads() {
  return {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
}
// A box as 12 triangles, each quad fanned from its first corner.
inline TriangleMesh box(const Vec3& lo = Vec3::Zero(), const Vec3& hi = Vec3::Ones()) {
  TriangleMesh m;
  m.vertices = box_corners(lo, hi);
  for (const auto& q : box_quads()) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

inline double signed_volume(const TriangleMesh& m) {
  double v = 0;
  for (const auto& t : m.triangles) v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]])) / 6.0;
  return v;
}

inline TriangleMesh flipped(TriangleMesh m) {
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
  return m;
}
inline TriangleMesh outward(TriangleMesh m) { return signed_volume(m) < 0 ? flipped(std::move(m)) : m; }

inline TriangleMesh tetrahedron(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  TriangleMesh m;
  m.vertices = {a, b, c, d};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return outward(m);
}

// Icosahedron subdivided `levels` times, vertices projected onto the sphere.
inline TriangleMesh icosphere(int levels, double radius = 1.0, const Vec3& centre = Vec3::Zero()) {
  const double p = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> v = {{-1, p, 0},  {1, p, 0},  {-1, -p, 0}, {1, -p, 0}, {0, -1, p},  {0, 1, p},
                         {0, -1, -p}, {0, 1, -p}, {p, 0, -1},  {p, 0, 1},  {-p, 0, -1}, {-p, 0, 1}};
  for (auto& x : v) x.normalize();
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return mid[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<std::array<int, 3>> g;
    for (const auto& t : f) {
      const int a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      g.push_back({t[0], a, c});
      g.push_back({t[1], b, a});
      g.push_back({t[2], c, b});
      g.push_back({a, b, c});
    }
    f = std::move(g);
  }
  TriangleMesh m;
  for (const auto& x : v) m.vertices.push_back(centre + radius * x);
  m.triangles = f;
  return outward(m);
}

// Torus about z: major radius R, minor radius r, nu x nv quads split in two.
inline TriangleMesh torus(double R, double r, int nu, int nv) {
  TriangleMesh m;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * M_PI * i / nu, w = 2 * M_PI * j / nv;
      m.vertices.emplace_back((R + r * std::cos(w)) * std::cos(u), (R + r * std::cos(w)) * std::sin(u),
                              r * std::sin(w));
    }
  auto id = [&](int i, int j) { return (i % nu) * nv + (j % nv); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return outward(m);
}

// The boundary of a union of unit lattice cells, each boundary unit square split into four
// triangles around its centre (so vertices sit at integer and half-integer coordinates).
inline TriangleMesh polycube(const std::function<bool(int, int, int)>& occupied, int n) {
  TriangleMesh m;
  std::map<std::array<double, 3>, int> index;
  auto vid = [&](const Vec3& p) {
    const std::array<double, 3> k{p[0], p[1], p[2]};
    auto it = index.find(k);
    if (it != index.end()) return it->second;
    m.vertices.push_back(p);
    return index[k] = static_cast<int>(m.vertices.size()) - 1;
  };
  auto occ = [&](int i, int j, int k) {
    return i >= 0 && j >= 0 && k >= 0 && i < n && j < n && k < n && occupied(i, j, k);
  };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        if (!occ(i, j, k)) continue;
        const int cell[3] = {i, j, k};
        for (int a = 0; a < 3; ++a)
          for (int s = -1; s <= 1; s += 2) {
            int nb[3] = {i, j, k};
            nb[a] += s;
            if (occ(nb[0], nb[1], nb[2])) continue;
            const int b = (a + 1) % 3, c = (a + 2) % 3;
            Vec3 base(cell[0], cell[1], cell[2]);
            if (s > 0) base[a] += 1;
            Vec3 q[4];
            const double du[4] = {0, 1, 1, 0}, dv[4] = {0, 0, 1, 1};
            for (int t = 0; t < 4; ++t) {
              q[t] = base;
              q[t][b] += du[t];
              q[t][c] += dv[t];
            }
            if (s < 0) std::swap(q[1], q[3]);  // counter-clockwise seen from outside
            Vec3 centre = base;
            centre[b] += 0.5;
            centre[c] += 0.5;
            const int mc = vid(centre);
            for (int t = 0; t < 4; ++t) m.triangles.push_back({vid(q[t]), vid(q[(t + 1) % 4]), mc});
          }
      }
  return m;
}

// Merges meshes (vertex sets kept apart).
inline TriangleMesh merged(const std::vector<TriangleMesh>& parts) {
  TriangleMesh m;
  for (const auto& p : parts) {
    const int off = static_cast<int>(m.vertices.size());
    m.vertices.insert(m.vertices.end(), p.vertices.begin(), p.vertices.end());
    for (auto t : p.triangles) m.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
  }
  return m;
}

inline TriangleMesh transformed(TriangleMesh m, const Mat3& r, const Vec3& shift) {
  for (auto& v : m.vertices) v = r * v + shift;
  return m;
}

inline Mat3 some_rotation() {
  return (Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()) * Eigen::AngleAxisd(-1.9, Vec3(-2, 0.5, 1).normalized()))
      .toRotationMatrix();
}

}  // namespace meshfx
