// File writers, comparisons and helpers for the mesh tests; the mesh generators are in
// mesh_shapes.hpp (free of GoogleTest, shared with benchmarks/shapes.cpp).
#pragma once

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "clumpdem/mesh.hpp"

#include "mesh_shapes.hpp"

namespace meshfx {

using clumpdem::Mat3;
using clumpdem::TriangleMesh;
using clumpdem::Vec3;

// ---- files --------------------------------------------------------------------------------

// A fresh path in the test temp dir, unique per test and process.
inline std::string temp_path(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string tag = info ? std::string(info->test_suite_name()) + "_" + info->name() : "x";
  for (char& c : tag)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return ::testing::TempDir() + "clumpdem_mesh_" + tag + "_" + std::to_string(::getpid()) + "_" + name;
}

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

inline std::string ascii_stl(const TriangleMesh& m, const std::string& eol = "\n") {
  std::string s = "solid test mesh" + eol;
  char buf[256];
  for (const auto& t : m.triangles) {
    const Vec3 n = (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]).normalized();
    std::snprintf(buf, sizeof buf, "  facet normal %.17g %.17g %.17g%s    outer loop%s", n[0], n[1], n[2], eol.c_str(),
                  eol.c_str());
    s += buf;
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = m.vertices[t[k]];
      std::snprintf(buf, sizeof buf, "      vertex %.17g %.17g %.17g%s", p[0], p[1], p[2], eol.c_str());
      s += buf;
    }
    s += "    endloop" + eol + "  endfacet" + eol;
  }
  s += "endsolid test mesh" + eol;
  return s;
}

inline void put32(std::string& s, std::uint32_t u) {
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((u >> (8 * i)) & 0xff));
}
inline void putf(std::string& s, float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  put32(s, u);
}
// Binary STL (little-endian); `header` padded to 80 bytes.
inline std::string binary_stl(const TriangleMesh& m, const std::string& header = "binary STL written by the tests") {
  std::string s = header.substr(0, 80);
  s.resize(80, ' ');
  put32(s, static_cast<std::uint32_t>(m.triangles.size()));
  for (const auto& t : m.triangles) {
    for (int i = 0; i < 3; ++i) putf(s, 0.0f);
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 3; ++i) putf(s, static_cast<float>(m.vertices[t[k]][i]));
    s.push_back(0);
    s.push_back(0);
  }
  return s;
}

// ---- comparisons --------------------------------------------------------------------------

// Triangles as coordinate triples, each rotated to start at its smallest vertex (orientation
// kept), sorted: equal for meshes describing the same oriented surface.
inline std::vector<std::array<std::array<double, 3>, 3>> canonical(const TriangleMesh& m) {
  std::vector<std::array<std::array<double, 3>, 3>> out;
  for (const auto& t : m.triangles) {
    std::array<std::array<double, 3>, 3> c;
    for (int k = 0; k < 3; ++k) c[k] = {m.vertices[t[k]][0], m.vertices[t[k]][1], m.vertices[t[k]][2]};
    const int first = static_cast<int>(std::min_element(c.begin(), c.end()) - c.begin());
    std::rotate(c.begin(), c.begin() + first, c.end());
    out.push_back(c);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Runs f, expecting std::invalid_argument whose message contains every one of `parts`.
template <typename F>
void expect_invalid(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "expected std::invalid_argument containing '" << (parts.empty() ? "" : parts[0]) << "'";
  } catch (const std::invalid_argument& e) {
    for (const auto& p : parts) EXPECT_THAT(e.what(), ::testing::HasSubstr(p));
  }
}

}  // namespace meshfx
