// TriangleMesh::read: STL (ASCII, binary, binary with a "solid" header), OBJ (quads, negative
// indices, slash forms), welding, and the error messages for bad files.
#include <filesystem>

#include "mesh_fixtures.hpp"

using namespace meshfx;
using clumpdem::TriangleMesh;
using clumpdem::Vec3;

namespace {

// The unit cube as an OBJ with quads, texture/normal lines and every face-index form.
std::string cube_obj() {
  std::string s = "# unit cube\nmtllib cube.mtl\no cube\n";
  for (const auto& v : box_corners(Vec3::Zero(), Vec3::Ones()))
    s += "v " + std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + "\n";
  s += "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\ng faces\ns off\nusemtl grey\n";
  const char* forms[] = {"%d", "%d/1", "%d/2/1", "%d//1"};
  int f = 0;
  for (const auto& q : box_quads()) {
    s += "f";
    for (int k = 0; k < 4; ++k) {
      char buf[32];
      std::snprintf(buf, sizeof buf, forms[(f + k) % 4], q[k] + 1);
      s += " ";
      s += buf;
    }
    s += "\n";
    ++f;
  }
  return s;
}

TriangleMesh read_text(const std::string& name, const std::string& text) {
  const std::string path = temp_path(name);
  write_text(path, text);
  return TriangleMesh::read(path);
}

void expect_read_error(const std::string& name, const std::string& text, const std::vector<std::string>& parts) {
  const std::string path = temp_path(name);
  write_text(path, text);
  std::vector<std::string> all = parts;
  all.push_back(path);  // every message names the file
  expect_invalid([&] { TriangleMesh::read(path); }, all);
}

}  // namespace

TEST(MeshRead, CubeAsAsciiStlBinaryStlAndObjReadToTheSameMesh) {
  const TriangleMesh cube = box();
  const TriangleMesh a = read_text("cube_ascii.stl", ascii_stl(cube));
  const TriangleMesh b = read_text("cube_binary.stl", binary_stl(cube));
  const TriangleMesh c = read_text("cube.obj", cube_obj());
  for (const TriangleMesh* m : {&a, &b, &c}) {
    EXPECT_EQ(m->vertices.size(), 8u);  // STL vertices welded
    EXPECT_EQ(m->triangles.size(), 12u);
    EXPECT_EQ(canonical(*m), canonical(cube));
    EXPECT_NO_THROW(m->check_closed());
    EXPECT_DOUBLE_EQ(m->volume(), 1.0);
  }
  // The same vertex order and triangles, not only the same surface.
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(c.triangles, cube.triangles);  // quads fanned as (0,1,2), (0,2,3)
}

TEST(MeshRead, BinaryStlWhoseHeaderStartsWithSolid) {
  const TriangleMesh cube = box(Vec3(-1, 0, 2), Vec3(3, 0.5, 2.25));
  const TriangleMesh m = read_text("solid_header.stl", binary_stl(cube, "solid cube exported as binary"));
  EXPECT_EQ(m.vertices.size(), 8u);
  EXPECT_EQ(canonical(m), canonical(cube));
}

TEST(MeshRead, AsciiStlVariants) {
  const TriangleMesh cube = box();
  // CRLF line ends.
  EXPECT_EQ(canonical(read_text("crlf.stl", ascii_stl(cube, "\r\n"))), canonical(cube));
  // Upper-case keywords, a name of several words, '+' signs and exponents, two solids.
  std::string s = ascii_stl(cube);
  std::string upper;
  for (char ch : s) upper.push_back(static_cast<char>(std::toupper(static_cast<unsigned char>(ch))));
  const TriangleMesh shifted = box(Vec3(2, 0, 0), Vec3(3, 1, 1));
  std::string second = ascii_stl(shifted);
  second.replace(second.find("vertex 2 "), 9, "vertex +2e0 ");
  const TriangleMesh two = read_text("two_solids.stl", "  \n" + upper + second);
  EXPECT_EQ(two.vertices.size(), 16u);
  EXPECT_EQ(two.triangles.size(), 24u);
  EXPECT_NO_THROW(two.check_closed());
  EXPECT_DOUBLE_EQ(two.volume(), 2.0);
  // A one-line file.
  std::string one = ascii_stl(cube);
  std::replace(one.begin(), one.end(), '\n', ' ');
  EXPECT_EQ(canonical(read_text("oneline.stl", one)), canonical(cube));
}

TEST(MeshRead, StlWeldsExactlyEqualVerticesOnly) {
  TriangleMesh cube = box();
  std::string s = ascii_stl(cube);
  // -0 is the same coordinate as 0.
  s.replace(s.find("vertex 0 0 0"), 12, "vertex -0 0 -0.0");
  const TriangleMesh m = read_text("negzero.stl", s);
  EXPECT_EQ(m.vertices.size(), 8u);
  EXPECT_NO_THROW(m.check_closed());
  // A coordinate that differs (however little) is a different vertex: the cube opens up.
  std::string t = ascii_stl(cube);
  t.replace(t.find("vertex 0 0 0"), 12, "vertex 0 0 1e-300");
  const TriangleMesh n = read_text("ulp.stl", t);
  EXPECT_EQ(n.vertices.size(), 9u);
  expect_invalid([&] { n.check_closed(); }, {"not closed"});
}

TEST(MeshRead, ObjNegativeIndicesPolygonsAndStrayVertices) {
  // A hexagonal prism: two hexagons (fanned into 4 triangles each) and six quads, written with
  // negative (relative) indices after each group of vertices; a stray vertex far away.
  std::string s = "v 100 100 100\n";
  const int n = 6;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    s += "v " + std::to_string(std::cos(a)) + " " + std::to_string(std::sin(a)) + " 0\n";
  }
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    s += "v " + std::to_string(std::cos(a)) + " " + std::to_string(std::sin(a)) + " 2\n";
  }
  // bottom i: index -12 + i, top i: -6 + i.
  s += "f";
  for (int i = n - 1; i >= 0; --i) s += " " + std::to_string(-12 + i);
  s += "\nf";
  for (int i = 0; i < n; ++i) s += " " + std::to_string(-6 + i) + "//1";
  s += "\n";
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    s += "f " + std::to_string(-12 + i) + " " + std::to_string(-12 + j) + " " + std::to_string(-6 + j) + " " +
         std::to_string(-6 + i) + "\n";
  }
  const TriangleMesh m = read_text("prism.obj", s);
  EXPECT_EQ(m.vertices.size(), 13u);  // OBJ vertices are kept as listed
  EXPECT_EQ(m.triangles.size(), 4u + 4u + 12u);
  EXPECT_NO_THROW(m.check_closed());
  // Area of the hexagon 3 sqrt(3)/2 r^2 (of the printed, 6-digit coordinates) times height 2.
  EXPECT_NEAR(m.volume(), 3.0 * std::sqrt(3.0), 1e-5);
  const auto b = m.bounds();  // the stray vertex is not part of the solid
  EXPECT_NEAR(b.upper[2], 2.0, 1e-15);
  EXPECT_NEAR(b.lower[0], -1.0, 1e-15);
}

TEST(MeshRead, MissingEmptyAndUnreadableFiles) {
  const std::string missing = temp_path("does_not_exist.stl");
  expect_invalid([&] { TriangleMesh::read(missing); }, {missing, "no such file"});
  expect_read_error("empty.stl", "", {"empty"});
  expect_read_error("empty.obj", "", {"empty"});
  const std::string dir = temp_path("dir.stl");
  std::filesystem::create_directories(dir);
  expect_invalid([&] { TriangleMesh::read(dir); }, {dir, "not a regular file"});
  expect_read_error("cube.ply", "ply\n", {"unknown extension", ".ply"});
  expect_read_error("noext", "solid x\nendsolid x\n", {"unknown extension"});
}

TEST(MeshRead, BinaryStlTruncatedOrWrongSize) {
  const std::string bin = binary_stl(box());
  expect_read_error("trunc.stl", bin.substr(0, bin.size() - 7), {"truncated binary STL", "12 triangles", "684 bytes"});
  expect_read_error("short.stl", bin.substr(0, 50), {"truncated binary STL", "84-byte header"});
  expect_read_error("long.stl", bin + "xx", {"size mismatch"});
  // A binary file whose header says "solid" and that lost its tail.
  const std::string solid = binary_stl(box(), "solid but binary");
  expect_read_error("trunc_solid.stl", solid.substr(0, solid.size() - 30), {"binary", "truncated"});
  // Zero triangles.
  expect_read_error("zero.stl", binary_stl(TriangleMesh{}), {"no triangles"});
}

TEST(MeshRead, AsciiStlMalformed) {
  std::string s = ascii_stl(box());
  std::string bad = s;
  bad.replace(bad.find("vertex 1 0 0"), 12, "vertex 1 abc 0");
  expect_read_error("badnum.stl", bad, {"malformed number 'abc'", "line"});
  bad = s;
  bad.replace(bad.find("vertex 1 0 0"), 12, "vertex 1 0 nan");
  expect_read_error("nan.stl", bad, {"malformed number 'nan'"});
  bad = s;
  bad.replace(bad.find("vertex 1 0 0"), 12, "vertex 1 1e999 0");
  expect_read_error("huge.stl", bad, {"malformed number '1e999'"});
  expect_read_error("noend.stl", s.substr(0, s.rfind("endsolid")), {"missing 'endsolid'"});
  std::size_t cut = 0;
  for (int i = 0; i < 5; ++i) cut = s.find("outer loop", cut + 1);
  expect_read_error("cut.stl", s.substr(0, cut + 11), {"ends unexpectedly inside a facet"});
  bad = s;
  bad.replace(bad.find("outer loop"), 10, "outer lop");
  expect_read_error("keyword.stl", bad, {"expected 'loop'", "found 'lop'", "line 3"});
  expect_read_error(
      "twovert.stl",
      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid\n",
      {"2 vertices"});
  expect_read_error("nofacet.stl", "solid nothing here\nendsolid nothing\n", {"no triangles"});
  expect_read_error("junk.stl", "solid t\nendsolid t\ngarbage\n", {"unexpected 'garbage'"});
}

TEST(MeshRead, ObjMalformed) {
  expect_read_error("badv.obj", "v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n", {"OBJ line 2", "malformed number 'x'"});
  expect_read_error("shortv.obj", "v 0 0\n", {"three coordinates"});
  expect_read_error("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", {"OBJ line 4", "face index 4 out of range"});
  expect_read_error("negrange.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\n", {"face index -3 out of range"});
  expect_read_error("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", {"index 0"});
  expect_read_error("badf.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 q/3\n", {"malformed face index 'q/3'"});
  expect_read_error("twof.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n", {"2 vertices"});
  expect_read_error("novf.obj", "# only vertices\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\n", {"no triangles"});
}
