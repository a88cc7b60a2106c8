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

// The solid's name is the rest of the 'solid' / 'endsolid' line, whatever its words.
TEST(MeshRead, AsciiStlSolidNamesThatAreKeywords) {
  const TriangleMesh cube = box();
  const std::string body = ascii_stl(cube).substr(ascii_stl(cube).find('\n') + 1);  // facets and endsolid line
  const std::string facets = body.substr(0, body.rfind("endsolid"));
  for (const std::string name : {"solid", "solid x", "SOLID x", "endsolid", "endsolid solid", "facet", ""}) {
    SCOPED_TRACE("name '" + name + "'");
    const std::string text = "solid " + name + "\n" + facets + "endsolid " + name + "\n";
    EXPECT_EQ(canonical(read_text("named.stl", text)), canonical(cube));
    // No name on the closing line, and two solids with that name.
    EXPECT_EQ(canonical(read_text("named2.stl", "solid " + name + "\n" + facets + "endsolid\n")), canonical(cube));
    const TriangleMesh shifted = box(Vec3(2, 0, 0), Vec3(3, 1, 1));
    const std::string second = ascii_stl(shifted);
    const std::string facets2 = second.substr(second.find('\n') + 1, second.rfind("endsolid") - second.find('\n') - 1);
    const TriangleMesh two =
        read_text("named3.stl", text + "solid " + name + "\n" + facets2 + "endsolid " + name + "\n");
    EXPECT_EQ(two.triangles.size(), 24u);
  }
  // Without any name and without a final newline.
  EXPECT_EQ(canonical(read_text("noname.stl", "solid\n" + facets + "endsolid")), canonical(cube));
  // Still refused: words after the 'endsolid' line that are not a new solid.
  expect_read_error("after.stl", "solid solid\n" + facets + "endsolid solid\nfacet\n", {"unexpected 'facet'"});
}

// Messages quote the file's bytes escaped (printable ASCII only), truncated.
TEST(MeshRead, MessagesEscapeNonAsciiBytes) {
  std::string s = ascii_stl(box());
  s.replace(s.find("vertex 1 0 0"), 12, "vertex 1 \xff\xfe\xe9 0");
  expect_read_error("latin.stl", s, {"malformed number '\\xff\\xfe\\xe9'"});
  const std::string obj = "v 0 0 0\nv 1 \xc3\x28 0\n";
  expect_read_error("bad_utf8.obj", obj, {"OBJ line 2", "malformed number '\\xc3('"});
  const std::string long_token(5000, '7');
  expect_read_error("long_token.obj", "v 0 0 " + long_token + "x\n",
                    {"malformed number '7777777777777777777777777777777777777777... (5001 bytes)'"});
  std::string msg;
  try {
    TriangleMesh::parse("v 0 0 \x01\x7f\n", "obj", "mem");
  } catch (const std::invalid_argument& e) {
    msg = e.what();
  }
  EXPECT_THAT(msg, ::testing::HasSubstr("'\\x01\\x7f'"));
  for (unsigned char c : msg) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << msg;
}

TEST(MeshRead, NamesWithNulBytesOrInvalidUtf8) {
  const std::string nul = temp_path("a") + std::string(1, '\0') + "b.stl";
  expect_invalid([&] { TriangleMesh::read(nul); }, {"contains a NUL byte", "\\x00"});
  expect_invalid([&] { TriangleMesh::read(""); }, {"empty"});
  // A name that is not UTF-8 is escaped in messages; valid UTF-8 is kept.
  expect_invalid([&] { TriangleMesh::parse("", "stl", "caf\xe9.stl"); }, {"'caf\\xe9.stl'"});
  expect_invalid([&] { TriangleMesh::parse("", "stl", "caf\xc3\xa9.stl"); }, {"'caf\xc3\xa9.stl'", "empty"});
  expect_invalid([&] { TriangleMesh::parse("solid", "ply", "x"); }, {"unknown format 'ply'"});
}

TEST(MeshRead, ParseFromBytesMatchesRead) {
  const TriangleMesh cube = box();
  for (const std::string& data : {ascii_stl(cube), binary_stl(cube)})
    EXPECT_EQ(canonical(TriangleMesh::parse(data, ".STL", "memory")), canonical(cube));
  EXPECT_EQ(TriangleMesh::parse(cube_obj(), "obj", "memory").triangles, cube.triangles);
}

TEST(MeshRead, BinaryStlHugeCountsAndNonFinite) {
  std::string bin = binary_stl(box());
  // A count of 2^32 - 1 in a small file: refused by size, before anything is allocated.
  std::string huge = bin;
  for (int i = 0; i < 4; ++i) huge[80 + i] = '\xff';
  expect_read_error("huge_count.stl", huge, {"truncated binary STL", "4294967295 triangles", "214748364834 bytes"});
  // NaN and infinity in a vertex.
  for (const std::uint32_t bits : {0x7fc00000u, 0x7f800000u, 0xff800000u}) {
    std::string bad = bin;
    for (int i = 0; i < 4; ++i) bad[84 + 12 + i] = static_cast<char>((bits >> (8 * i)) & 0xff);
    expect_read_error("nonfinite.stl", bad, {"binary STL triangle 0 has a non-finite coordinate"});
  }
  // Truncated at every length below the header and inside the records: never a crash.
  for (std::size_t n = 0; n < bin.size(); n += 7) {
    try {
      TriangleMesh::parse(bin.substr(0, n), "stl", "cut");
      ADD_FAILURE() << "a truncated binary STL of " << n << " bytes was accepted";
    } catch (const std::invalid_argument&) {
    }
  }
}

TEST(MeshRead, ObjIndicesAndLongLines) {
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  expect_read_error("llmin.obj", tri + "f -9223372036854775808 1 2\n",
                    {"face index -9223372036854775808 out of range"});
  expect_read_error("llbig.obj", tri + "f 99999999999999999999 1 2\n", {"malformed face index '99999999999999999999'"});
  expect_read_error("slashes.obj", tri + "f 1/1/1/1 2 3\n", {"malformed face index '1/1/1/1'"});
  expect_read_error("badvt.obj", tri + "f 1/x 2 3\n", {"malformed face index '1/x'"});
  expect_read_error("inf.obj", "v 0 0 inf\n", {"malformed number 'inf'"});
  expect_read_error("later.obj", "f 1 2 3\n" + tri + "f 1 2 5\n",
                    {"OBJ line 5", "face index 5 out of range (3 vertices)"});
  // Faces may refer to vertices defined later (positive indices).
  EXPECT_EQ(TriangleMesh::parse("f 1 2 3\n" + tri, "obj", "m").triangles.size(), 1u);
  // A line longer than 1 MiB, in either text format.
  expect_read_error("longline.obj", tri + "# " + std::string(1 << 20, 'x') + "\nf 1 2 3\n",
                    {"OBJ line 4 is 1048578 bytes long", "at most 1048576"});
  expect_read_error("longline.stl", "solid " + std::string(1 << 20, 'x') + "\nendsolid\n",
                    {"ASCII STL line 1 is 1048582 bytes long"});
}
