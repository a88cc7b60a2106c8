// Reading closed triangle meshes (clumpdem/mesh.hpp): STL ASCII and binary, OBJ.
#include "clumpdem/mesh.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string_view>
#include <system_error>
#include <unordered_map>
#include <utility>

#include "clumpdem/error.hpp"
#include "clumpdem/text.hpp"

namespace clumpdem {
namespace {

// ---------------------------------------------------------------------------------------------
// Reading.
// ---------------------------------------------------------------------------------------------
inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  return true;
}

// A finite decimal number filling the whole token.
bool parse_number(std::string_view t, double& v) {
  if (!t.empty() && t[0] == '+') t.remove_prefix(1);  // from_chars does not take a leading '+'
  if (t.empty()) return false;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  return r.ec == std::errc() && r.ptr == t.data() + t.size() && std::isfinite(v);
}

bool parse_integer(std::string_view t, long long& v) {
  if (!t.empty() && t[0] == '+') t.remove_prefix(1);
  if (t.empty()) return false;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

// Whitespace-separated tokens with line numbers.
struct Scanner {
  std::string_view s;
  std::size_t pos = 0;
  std::size_t line = 1;
  std::size_t token_line = 1;
  bool next(std::string_view& tok) {
    while (pos < s.size() && is_space(s[pos])) {
      if (s[pos] == '\n') ++line;
      ++pos;
    }
    if (pos >= s.size()) return false;
    const std::size_t start = pos;
    while (pos < s.size() && !is_space(s[pos])) ++pos;
    tok = s.substr(start, pos - start);
    token_line = line;
    return true;
  }
  // The next token without consuming it.
  bool peek(std::string_view& tok) const {
    Scanner copy = *this;
    return copy.next(tok);
  }
};

// Limits of the text formats: a longer line is refused (no valid mesh needs one).
constexpr std::size_t kMaxLineBytes = std::size_t{1} << 20;
// Vertex indices are int.
constexpr std::uint64_t kMaxVertices = 0x7fffffff;

// Triangle soup with vertices welded where their coordinates are exactly equal (-0 == +0).
class Welder {
 public:
  explicit Welder(TriangleMesh& m) : mesh_(m) {}
  // -1 when the mesh already has kMaxVertices vertices.
  int index(const Vec3& p) {
    Key k;
    for (int i = 0; i < 3; ++i) {
      const double c = p[i] + 0.0;  // -0.0 becomes +0.0
      std::memcpy(&k[i], &c, sizeof c);
    }
    if (mesh_.vertices.size() >= kMaxVertices && map_.find(k) == map_.end()) return -1;
    auto [it, inserted] = map_.try_emplace(k, static_cast<int>(mesh_.vertices.size()));
    if (inserted) mesh_.vertices.push_back(p);
    return it->second;
  }

 private:
  using Key = std::array<std::uint64_t, 3>;
  struct Hash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = 1469598103934665603ull;
      for (std::uint64_t x : k) {
        h ^= x + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
      }
      return static_cast<std::size_t>(h);
    }
  };
  TriangleMesh& mesh_;
  std::unordered_map<Key, int, Hash> map_;
};

// `path` is the file's name (or the name given to parse()).
[[noreturn]] void file_fail(const std::string& path, const std::string& what) {
  fail("mesh file '", printable_name(path), "': ", what);
}

// A token of the file, quoted for a message.
std::string q(std::string_view tok) { return "'" + quote_bytes(tok) + "'"; }

// Refuses a text file with a line longer than kMaxLineBytes.
void check_line_lengths(const std::string& path, const std::string& data, const char* format) {
  std::size_t start = 0, line = 1;
  while (start <= data.size()) {
    std::size_t end = data.find('\n', start);
    if (end == std::string::npos) end = data.size();
    if (end - start > kMaxLineBytes)
      file_fail(path, std::string(format) + " line " + std::to_string(line) + " is " + std::to_string(end - start) +
                          " bytes long (at most " + std::to_string(kMaxLineBytes) + " bytes per line)");
    start = end + 1;
    ++line;
  }
}

[[noreturn]] void too_many_vertices(const std::string& path) {
  file_fail(path, "more than " + std::to_string(kMaxVertices) + " distinct vertices");
}

std::uint32_t le32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
float lefloat(const unsigned char* p) {
  const std::uint32_t u = le32(p);
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

TriangleMesh read_binary_stl(const std::string& path, const std::string& data) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  const std::uint64_t count = le32(bytes + 80);  // read_stl checked 84 + 50 count == size
  if (count > kMaxVertices / 3 + 1)
    file_fail(path, "binary STL with " + std::to_string(count) + " triangles: more than this reader takes (" +
                        std::to_string(kMaxVertices / 3 + 1) + ")");
  TriangleMesh m;
  Welder weld(m);
  m.triangles.reserve(count);
  for (std::uint64_t t = 0; t < count; ++t) {
    const unsigned char* rec = bytes + 84 + 50 * t;
    std::array<int, 3> tri;
    for (int k = 0; k < 3; ++k) {
      Vec3 p;
      for (int i = 0; i < 3; ++i) p[i] = lefloat(rec + 12 + 12 * k + 4 * i);
      if (!p.allFinite()) file_fail(path, "binary STL triangle " + std::to_string(t) + " has a non-finite coordinate");
      tri[k] = weld.index(p);
      if (tri[k] < 0) too_many_vertices(path);
    }
    m.triangles.push_back(tri);
  }
  return m;
}

TriangleMesh read_ascii_stl(const std::string& path, const std::string& data) {
  check_line_lengths(path, data, "ASCII STL");
  Scanner sc{data};
  std::string_view tok;
  auto where = [&]() { return "ASCII STL line " + std::to_string(sc.token_line) + ": "; };
  auto expect = [&](const char* word, const char* context) {
    if (!sc.next(tok))
      file_fail(path, "ASCII STL ends unexpectedly (expected '" + std::string(word) + "' " + context + ")");
    if (!iequals(tok, word)) file_fail(path, where() + "expected '" + word + "' " + context + ", found " + q(tok));
  };
  auto number = [&](const char* context) {
    if (!sc.next(tok)) file_fail(path, std::string("ASCII STL ends unexpectedly in ") + context);
    double v;
    if (!parse_number(tok, v)) file_fail(path, where() + "malformed number " + q(tok) + " in " + context);
    return v;
  };

  TriangleMesh m;
  Welder weld(m);
  expect("solid", "at the start");
  // The rest of a 'solid' or 'endsolid' line is the solid's name, whatever its words
  // ("solid", "endsolid" included): only 'facet normal' on the 'solid' line starts a facet
  // (one-line files).
  bool in_solid = true;
  std::size_t name_line = sc.token_line;
  while (true) {
    if (!sc.next(tok)) {
      if (in_solid) file_fail(path, "ASCII STL ends unexpectedly (missing 'endsolid')");
      break;
    }
    if (!in_solid) {
      if (sc.token_line == name_line) continue;  // a word of the name after 'endsolid'
      if (!iequals(tok, "solid")) file_fail(path, where() + "unexpected " + q(tok) + " after 'endsolid'");
      in_solid = true;  // the next solid of a multi-solid file
      name_line = sc.token_line;
      continue;
    }
    if (sc.token_line == name_line) {
      std::string_view after;
      if (!(iequals(tok, "facet") && sc.peek(after) && iequals(after, "normal"))) continue;  // a word of the name
    } else if (iequals(tok, "endsolid")) {
      in_solid = false;
      name_line = sc.token_line;
      continue;
    } else if (!iequals(tok, "facet")) {
      file_fail(path, where() + "expected 'facet' or 'endsolid', found " + q(tok));
    }
    name_line = 0;  // line numbers start at 1
    expect("normal", "after 'facet'");
    for (int i = 0; i < 3; ++i) number("the facet normal");
    expect("outer", "after the facet normal");
    expect("loop", "after 'outer'");
    int v0 = -1, prev = -1, count = 0;
    while (true) {
      if (!sc.next(tok)) file_fail(path, "ASCII STL ends unexpectedly inside a facet");
      if (iequals(tok, "endloop")) break;
      if (!iequals(tok, "vertex")) file_fail(path, where() + "expected 'vertex' or 'endloop', found " + q(tok));
      Vec3 p;
      for (int i = 0; i < 3; ++i) p[i] = number("a vertex");
      const int v = weld.index(p);
      if (v < 0) too_many_vertices(path);
      // Polygons fanned from their first vertex.
      if (count == 0) v0 = v;
      if (count >= 2) m.triangles.push_back({v0, prev, v});
      prev = v;
      ++count;
    }
    if (count < 3) file_fail(path, where() + "facet has " + std::to_string(count) + " vertices (needs 3)");
    expect("endfacet", "after 'endloop'");
  }
  return m;
}

TriangleMesh read_stl(const std::string& path, const std::string& data) {
  const std::uint64_t size = data.size();
  std::size_t first = 0;
  while (first < data.size() && is_space(data[first])) ++first;
  const bool solid_header = data.size() - first >= 5 && iequals(std::string_view(data).substr(first, 5), "solid");
  if (size >= 84) {
    const std::uint64_t count = le32(reinterpret_cast<const unsigned char*>(data.data()) + 80);
    const std::uint64_t expected = 84 + 50 * count;
    // The size test comes first: binary files whose 80-byte header begins with "solid" exist.
    if (size == expected) return read_binary_stl(path, data);
    if (!solid_header) {
      if (size < expected)
        file_fail(path, "truncated binary STL: the header announces " + std::to_string(count) + " triangles (" +
                            std::to_string(expected) + " bytes) but the file has " + std::to_string(size) + " bytes");
      file_fail(path, "binary STL size mismatch: the header announces " + std::to_string(count) + " triangles (" +
                          std::to_string(expected) + " bytes) but the file has " + std::to_string(size) + " bytes");
    }
  } else if (!solid_header) {
    file_fail(path, "truncated binary STL: " + std::to_string(size) +
                        " bytes, shorter than the 84-byte header (and not an ASCII STL)");
  }
  // ASCII. A file with a "solid" header but binary content is most likely a truncated binary STL.
  const bool binary_bytes = std::any_of(data.begin(), data.end(), [](char c) {
    const unsigned char u = static_cast<unsigned char>(c);
    return u == 0 || (u < 32 && !is_space(c));
  });
  if (binary_bytes) {
    std::string why = "the header starts with 'solid' but the content is binary; ";
    if (size >= 84) {
      const std::uint64_t count = le32(reinterpret_cast<const unsigned char*>(data.data()) + 80);
      why += "as a binary STL it is truncated or the wrong size (the header announces " + std::to_string(count) +
             " triangles, " + std::to_string(84 + 50 * count) + " bytes, the file has " + std::to_string(size) +
             " bytes)";
    } else {
      why += "as a binary STL it is truncated (shorter than the 84-byte header)";
    }
    file_fail(path, why);
  }
  return read_ascii_stl(path, data);
}

TriangleMesh read_obj(const std::string& path, const std::string& data) {
  check_line_lengths(path, data, "OBJ");
  TriangleMesh m;
  // Faces are checked at the end (an index may refer to a vertex defined later): their
  // 0-based indices in one array, each face as (first, count, line).
  std::vector<long long> idx;
  struct PendingFace {
    std::size_t first, count, line;
  };
  std::vector<PendingFace> faces;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos < data.size()) {
    std::size_t end = data.find('\n', pos);
    if (end == std::string::npos) end = data.size();
    std::string_view line(data.data() + pos, end - pos);
    pos = end + 1;
    ++line_no;
    const std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    Scanner sc{line};
    std::string_view key;
    if (!sc.next(key)) continue;
    auto where = [&]() { return "OBJ line " + std::to_string(line_no) + ": "; };
    if (key == "v") {
      Vec3 p;
      for (int i = 0; i < 3; ++i) {
        std::string_view tok;
        if (!sc.next(tok)) file_fail(path, where() + "vertex needs three coordinates");
        if (!parse_number(tok, p[i])) file_fail(path, where() + "malformed number " + q(tok) + " in a vertex");
      }
      if (m.vertices.size() >= kMaxVertices) too_many_vertices(path);
      m.vertices.push_back(p);  // further values (w, colours) are ignored
    } else if (key == "f") {
      PendingFace f{idx.size(), 0, line_no};
      std::string_view tok;
      while (sc.next(tok)) {
        // "a", "a/b", "a//c", "a/b/c": the vertex index, then optional texture and normal indices.
        std::string_view part[3];
        int parts = 0;
        for (std::string_view rest = tok;;) {
          const std::size_t slash = rest.find('/');
          if (parts == 3) file_fail(path, where() + "malformed face index " + q(tok));
          part[parts++] = rest.substr(0, slash);
          if (slash == std::string_view::npos) break;
          rest = rest.substr(slash + 1);
        }
        long long i, unused;
        bool ok = parse_integer(part[0], i);
        for (int k = 1; k < parts; ++k) ok = ok && (part[k].empty() || parse_integer(part[k], unused));
        if (!ok) file_fail(path, where() + "malformed face index " + q(tok));
        if (i == 0) file_fail(path, where() + "face index 0 is invalid (OBJ indices start at 1)");
        const long long nv = static_cast<long long>(m.vertices.size());
        if (i < 0) {
          if (i < -nv)  // (not -i > nv: -i overflows for the smallest long long)
            file_fail(path, where() + "face index " + std::to_string(i) + " out of range (only " + std::to_string(nv) +
                                " vertices defined so far)");
          idx.push_back(nv + i);
        } else {
          idx.push_back(i - 1);
        }
        ++f.count;
      }
      if (f.count < 3)
        file_fail(path, where() + "face has " + std::to_string(f.count) + " vertices (needs at least 3)");
      faces.push_back(f);
    }
    // vt, vn, vp, g, o, s, usemtl, mtllib, l, p and anything else: ignored.
  }
  const long long nv = static_cast<long long>(m.vertices.size());
  for (const auto& f : faces) {
    const long long* v = idx.data() + f.first;
    for (std::size_t k = 0; k < f.count; ++k)
      if (v[k] >= nv)
        file_fail(path, "OBJ line " + std::to_string(f.line) + ": face index " + std::to_string(v[k] + 1) +
                            " out of range (" + std::to_string(nv) + " vertices)");
    for (std::size_t k = 1; k + 1 < f.count; ++k)  // polygons fanned from their first vertex
      m.triangles.push_back({static_cast<int>(v[0]), static_cast<int>(v[k]), static_cast<int>(v[k + 1])});
  }
  return m;
}

}  // namespace

TriangleMesh TriangleMesh::parse(const std::string& data, const std::string& format, const std::string& name) {
  std::string f = format;
  for (char& c : f) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (!f.empty() && f[0] == '.') f.erase(0, 1);
  if (f != "stl" && f != "obj") file_fail(name, "unknown format " + q(format) + " (expected .stl or .obj)");
  if (data.empty()) file_fail(name, "the file is empty");
  TriangleMesh m = f == "obj" ? read_obj(name, data) : read_stl(name, data);
  if (m.triangles.empty()) file_fail(name, "no triangles");
  return m;
}

TriangleMesh TriangleMesh::read(const std::string& path) {
  namespace fs = std::filesystem;
  check_no_nul(path, "mesh file name");
  if (path.empty()) fail("mesh file name is empty");
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) file_fail(path, "no such file");
  if (ec) file_fail(path, "cannot be accessed (" + ec.message() + ")");
  if (!fs::is_regular_file(st)) file_fail(path, "not a regular file");
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".stl" && ext != ".obj") file_fail(path, "unknown extension " + q(ext) + " (expected .stl or .obj)");

  std::ifstream in(path, std::ios::binary);
  if (!in) file_fail(path, "cannot be opened for reading");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) file_fail(path, "read error");
  return parse(data, ext, path);
}

}  // namespace clumpdem
