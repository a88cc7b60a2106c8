// Templates built from solids (core/src/templates/template_builder.cpp, docs/templates.md): the
// quality report against independent computations (exact shape volumes and moments, an
// independent union integration, closed-form surface deviations of a one-sphere clump), the two
// mass sources, provenance, determinism, the YADE and LIGGGHTS exports read back, and bad
// input.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "clumpdem/mesh.hpp"
#include "clumpdem/shapes.hpp"
#include "clumpdem/template_builder.hpp"
#include "clumpdem/union_mass.hpp"
#include "test_util.hpp"

using namespace clumpdem;
using namespace clumpdem_test;

namespace {

using Alg = PlacementOptions::Algorithm;

Material paper_material() { return Material::make(1e5, 0.3, 500.0, "paper body"); }

BuildOptions build_opts(Alg a, double sparsity, BuildOptions::MassSource m = BuildOptions::MassSource::solid,
                        int accuracy = 7) {
  BuildOptions o;
  o.placement.algorithm = a;
  o.placement.sparsity = sparsity;
  o.mass_source = m;
  o.mass_accuracy = accuracy;
  return o;
}

// The template's spheres back in the frame of the grid (input frame).
void input_frame_spheres(const Template& t, std::vector<Vec3>& c, std::vector<double>& r) {
  c.clear();
  for (const Vec3& b : t.sphere_centers()) c.push_back(t.input_rotation() * b + t.input_center_of_mass());
  r = t.sphere_radii();
}

std::string temp_path(const std::string& stem) {
  return "/tmp/clumpdem_test_" + stem + "_" + std::to_string(::getpid()) + ".txt";
}

// Non-comment lines of a text file, split into words.
std::vector<std::vector<std::string>> data_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> out;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ws(line);
    std::vector<std::string> words;
    std::string w;
    while (ws >> w) words.push_back(w);
    if (words.empty() || words[0][0] == '#') continue;
    out.push_back(words);
  }
  return out;
}

// An octahedron |x| + |y| + |z| <= a, 8 outward counter-clockwise triangles; volume 4/3 a^3,
// inertia about every axis 2/5 m a^2 / ... (checked through the mesh's own exact properties).
TriangleMesh octahedron(double a) {
  TriangleMesh m;
  m.vertices = {Vec3(a, 0, 0), Vec3(-a, 0, 0), Vec3(0, a, 0), Vec3(0, -a, 0), Vec3(0, 0, a), Vec3(0, 0, -a)};
  for (int sx : {0, 1})
    for (int sy : {0, 1})
      for (int sz : {0, 1}) {
        std::array<int, 3> t = {sx, 2 + sy, 4 + sz};
        if ((sx + sy + sz) % 2 == 1) std::swap(t[1], t[2]);
        m.triangles.push_back(t);
      }
  return m;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// The report of a clump of the paper's sphere, against independent values.

TEST(TemplateBuilder, ReportOfASphereClump) {
  const double R = 0.03;
  const Material mat = paper_material();
  const Shape shape = Shape::sphere(R);
  const SolidSource solid = solid_from_shape(shape, 16);
  const double h = solid.grid.voxel_size;
  const TemplatePtr t = build_template(solid, mat, build_opts(Alg::medial, 30.0));
  const QualityReport& r = t->report();

  ASSERT_TRUE(r.valid);
  EXPECT_EQ(r.n_spheres, t->n_spheres());
  EXPECT_NEAR(r.source_volume / (4.0 / 3.0 * M_PI * R * R * R), 1.0, 1e-12);
  // Mass properties of the source solid (the default): exact.
  const double m = 500.0 * 4.0 / 3.0 * M_PI * R * R * R;
  EXPECT_NEAR(t->mass() / m, 1.0, 1e-12);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(t->principal_inertia()[a] / (0.4 * m * R * R), 1.0, 1e-12);
    EXPECT_NEAR(r.source_principal_inertia[a] / (0.4 * m * R * R), 1.0, 1e-12);
  }
  EXPECT_EQ(r.mass_source, "solid");
  EXPECT_EQ(r.mass_accuracy, 7);

  // The union's volume and moments, integrated independently from the template's spheres.
  std::vector<Vec3> c;
  std::vector<double> rad;
  input_frame_spheres(*t, c, rad);
  const UnionMassProperties u = union_mass_properties(c, rad, 500.0, 8);
  EXPECT_LE(std::abs(r.clump_volume - u.volume), r.clump_volume_error_bound + u.volume_error_bound + 1e-15);
  EXPECT_GT(r.clump_volume_error_bound, 0.0);
  // The volume error is the union's against the exact solid, within the integration bounds.
  const double independent_error = u.volume / r.source_volume - 1.0;
  EXPECT_NEAR(r.volume_error, (r.clump_volume - r.source_volume) / r.source_volume, 1e-15);
  EXPECT_LE(std::abs(r.volume_error - independent_error),
            (r.clump_volume_error_bound + u.volume_error_bound) / r.source_volume + 1e-12);
  EXPECT_LT(std::abs(r.volume_error), 0.05);
  // Principal moments: ascending, and the relative errors are what they say.
  EXPECT_LE(r.clump_principal_inertia[0], r.clump_principal_inertia[1]);
  EXPECT_LE(r.clump_principal_inertia[1], r.clump_principal_inertia[2]);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(r.inertia_error[a],
                (r.clump_principal_inertia[a] - r.source_principal_inertia[a]) / r.source_principal_inertia[a], 1e-15);
    EXPECT_LT(std::abs(r.inertia_error[a]), 0.08);
  }
  // Surface figures: a fraction of a voxel for this clump.
  EXPECT_GT(r.surface_deviation_rms, 0.0);
  EXPECT_LE(r.surface_deviation_rms, r.surface_deviation_max);
  EXPECT_LT(r.surface_deviation_rms, 0.5 * h);
  EXPECT_LT(r.surface_deviation_max, 1.5 * h);
  EXPECT_TRUE(r.smoothness > 0.0 && r.smoothness < M_PI);
  EXPECT_GT(r.generation_time, 0.0);
  EXPECT_LT(r.generation_time, 30.0);

  // Provenance: source, algorithm, parameters.
  const auto& p = t->provenance();
  EXPECT_EQ(p.at("source"), "shape");
  EXPECT_EQ(p.at("algorithm"), "medial");
  EXPECT_EQ(std::stod(p.at("sparsity")), 30.0);
  EXPECT_EQ(p.at("dim"), "16");
  EXPECT_EQ(std::stod(p.at("voxel_size")), h);
  EXPECT_EQ(p.at("mass_source"), "solid");
  EXPECT_EQ(p.at("mass_accuracy"), "7");
  EXPECT_EQ(p.at("max_spheres"), "0");
  EXPECT_EQ(std::stod(p.at("target_volume_error")), 0.0);
  EXPECT_NE(p.at("shape").find("sphere"), std::string::npos);

  note("sphere dim 16 medial R=30: spheres", r.n_spheres);
  note("sphere dim 16 medial R=30: volume error", r.volume_error);
  note("sphere dim 16 medial R=30: surface deviation rms / h", r.surface_deviation_rms / h);
  note("sphere dim 16 medial R=30: smoothness", r.smoothness);
}

// The union as the mass source: the template takes the integrated values; everything else in
// the report is the same as with the solid, so both are always reported.
TEST(TemplateBuilder, MassSourceSolidOrUnion) {
  const Material mat = paper_material();
  const SolidSource solid = solid_from_shape(Shape::ellipsoid(Vec3(0.03, 0.02, 0.015)), 16);
  const TemplatePtr ts = build_template(solid, mat, build_opts(Alg::medial, 50.0));
  const TemplatePtr tu =
      build_template(solid, mat, build_opts(Alg::medial, 50.0, BuildOptions::MassSource::union_of_spheres, 6));
  const QualityReport &rs = ts->report(), &ru = tu->report();
  EXPECT_EQ(rs.mass_source, "solid");
  EXPECT_EQ(ru.mass_source, "union");
  EXPECT_EQ(tu->provenance().at("mass_source"), "union");
  EXPECT_EQ(ru.mass_accuracy, 6);
  // Solid: exact ellipsoid mass; union: density times the integrated volume.
  EXPECT_NEAR(ts->mass() / (500.0 * rs.source_volume), 1.0, 1e-12);
  EXPECT_NEAR(tu->mass() / (500.0 * ru.clump_volume), 1.0, 1e-12);
  Vec3 mu = tu->principal_inertia(), ms = ts->principal_inertia();
  std::sort(mu.data(), mu.data() + 3);
  std::sort(ms.data(), ms.data() + 3);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(mu[a] / ru.clump_principal_inertia[a], 1.0, 1e-9);
    EXPECT_NEAR(ms[a] / rs.source_principal_inertia[a], 1.0, 1e-9);
  }
  // Both reports carry the source and the union.
  EXPECT_EQ(rs.source_volume, ru.source_volume);
  EXPECT_EQ(rs.n_spheres, ru.n_spheres);
  EXPECT_GT(ru.source_volume, 0.0);
  EXPECT_GT(rs.clump_volume, 0.0);
  // The naive sum of the spheres (for comparison only) counts the overlaps many times over.
  std::vector<Vec3> c;
  std::vector<double> r;
  input_frame_spheres(*ts, c, r);
  const MassProperties naive = naive_sphere_sum_mass_properties(c, r, 500.0);
  EXPECT_GT(naive.mass / ts->mass(), 2.0);
  note("ellipsoid dim 16 medial R=50: naive sum mass / solid mass", naive.mass / ts->mass());
}

// Same input, same template: bitwise-equal spheres and report (but for the time).
TEST(TemplateBuilder, SameInputSameTemplate) {
  const Material mat = paper_material();
  const SolidSource solid = solid_from_shape(Shape::box(Vec3(0.05, 0.03, 0.02)), 16);
  for (Alg a : {Alg::medial, Alg::surface}) {
    const TemplatePtr t1 = build_template(solid, mat, build_opts(a, 40.0));
    const TemplatePtr t2 =
        build_template(solid_from_shape(Shape::box(Vec3(0.05, 0.03, 0.02)), 16), mat, build_opts(a, 40.0));
    ASSERT_EQ(t1->n_spheres(), t2->n_spheres());
    for (int i = 0; i < t1->n_spheres(); ++i) {
      ASSERT_EQ(t1->sphere_centers()[i], t2->sphere_centers()[i]);
      ASSERT_EQ(t1->sphere_radii()[i], t2->sphere_radii()[i]);
    }
    const QualityReport &r1 = t1->report(), &r2 = t2->report();
    EXPECT_EQ(r1.clump_volume, r2.clump_volume);
    EXPECT_EQ(r1.surface_deviation_rms, r2.surface_deviation_rms);
    EXPECT_EQ(r1.surface_deviation_max, r2.surface_deviation_max);
    EXPECT_EQ(r1.smoothness, r2.smoothness);
    EXPECT_EQ(r1.clump_principal_inertia, r2.clump_principal_inertia);
    EXPECT_EQ(t1->provenance(), t2->provenance());
  }
}

// The surface figures of a one-sphere clump, against their closed form: for a clump sphere
// (c, r) and the source sphere of radius R at the origin, a source point p is | |p - c| - r |
// from the clump's surface, a clump point q is | |q| - R | from the source's, and the normals
// differ by the angle between q - c and q.
TEST(TemplateBuilder, SurfaceFiguresOfOneSphere) {
  const double R = 0.03;
  const SolidSource solid = solid_from_shape(Shape::sphere(R), 16);
  const TemplatePtr t = build_template(solid, paper_material(), build_opts(Alg::surface, 85.0));
  ASSERT_EQ(t->n_spheres(), 1) << "the surface method fills a voxelised sphere with one sphere";
  std::vector<Vec3> cs;
  std::vector<double> rs;
  input_frame_spheres(*t, cs, rs);
  const Vec3 c = cs[0];
  const double r = rs[0];
  const int n = 200000;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  double s_src = 0.0, s_clp = 0.0, s_ang = 0.0, worst = 0.0;
  for (int k = 0; k < n; ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / n, rho = std::sqrt(1.0 - z * z);
    const Vec3 u(rho * std::cos(golden * k), rho * std::sin(golden * k), z);
    const double dp = std::abs((R * u - c).norm() - r);
    const Vec3 q = c + r * u;
    const double dq = std::abs(q.norm() - R);
    const double ang = std::acos(std::min(1.0, u.dot(q.normalized())));
    s_src += dp * dp;
    s_clp += dq * dq;
    s_ang += ang * ang;
    worst = std::max({worst, dp, dq});
  }
  const double a_src = 4 * M_PI * R * R, a_clp = 4 * M_PI * r * r;
  const double rms = std::sqrt((a_src * s_src / n + a_clp * s_clp / n) / (a_src + a_clp));
  const double smooth = std::sqrt(s_ang / n);
  const QualityReport& rep = t->report();
  const double h = solid.grid.voxel_size;
  // The symmetric placement puts this sphere at the centre (to round-off), where the closed
  // forms are degenerate: the deviation is the constant R - r and the normals agree exactly
  // (smoothness 7e-9). What is left is the report's sampling floor: the largest distance is
  // 0.019 h above R - r (gaps between the sampling discs) and the smoothness 1.3e-3 rad.
  EXPECT_NEAR(rep.surface_deviation_rms, rms, 0.03 * rms + 0.002 * h);
  EXPECT_NEAR(rep.surface_deviation_max, worst, 0.02 * worst + 0.025 * h);
  EXPECT_NEAR(rep.smoothness, smooth, 0.05 * smooth + 2e-3);
  note("one-sphere clump: surface rms / h (report)", rep.surface_deviation_rms / h);
  note("one-sphere clump: surface rms / h (closed form)", rms / h);
  note("one-sphere clump: smoothness (report)", rep.smoothness);
  note("one-sphere clump: smoothness (closed form)", smooth);
}

// ---------------------------------------------------------------------------------------
// Other sources.

TEST(TemplateBuilder, FromVoxels) {
  // An L-shaped block of 6 x 5 x 4 voxels minus a 3 x 5 x 2 corner.
  const double h = 0.002;
  std::vector<std::uint8_t> occ(6 * 5 * 4, 0);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 4; ++k) occ[(i * 5 + j) * 4 + k] = (i >= 3 && k >= 2) ? 0 : 1;
  const VoxelGrid g = VoxelGrid::make(6, 5, 4, h, Vec3(0.01, -0.02, 0.0), occ);
  const SolidSource solid = solid_from_voxels(g);
  EXPECT_EQ(solid.provenance.at("source"), "voxels");
  EXPECT_EQ(solid.provenance.at("shape"), "6 x 5 x 4");
  EXPECT_EQ(std::stod(solid.provenance.at("voxel_size")), h);
  const TemplatePtr t = build_template(solid, paper_material(), build_opts(Alg::medial, 30.0));
  const QualityReport& r = t->report();
  EXPECT_NEAR(r.source_volume, g.volume(), 1e-18);
  EXPECT_NEAR(t->mass(), 500.0 * g.volume(), 1e-12 * t->mass());
  // The template's centre of mass is the image's.
  EXPECT_NEAR((t->input_center_of_mass() - g.mass_properties(1.0).center_of_mass).norm(), 0.0, 1e-15);
  // Coarse image (two voxels thick in places): the union misses the cube edges and corners.
  EXPECT_LT(std::abs(r.volume_error), 0.35);
  EXPECT_LT(r.surface_deviation_max, 1.5 * h);
  note("L block medial R=30: volume error", r.volume_error);
}

TEST(TemplateBuilder, FromMesh) {
  const double a = 0.02;
  const TriangleMesh mesh = octahedron(a);
  const SolidSource solid = solid_from_mesh(mesh, 20, "octahedron.stl");
  EXPECT_EQ(solid.provenance.at("source"), "mesh");
  EXPECT_EQ(solid.provenance.at("mesh"), "octahedron.stl");
  EXPECT_EQ(solid.provenance.at("dim"), "20");
  for (Alg alg : {Alg::medial, Alg::surface}) {
    const TemplatePtr t = build_template(solid, paper_material(), build_opts(alg, 50.0));
    const QualityReport& r = t->report();
    EXPECT_NEAR(r.source_volume / (4.0 / 3.0 * a * a * a), 1.0, 1e-12);
    EXPECT_LT(std::abs(r.volume_error), 0.2);
    EXPECT_LT(r.surface_deviation_rms, solid.grid.voxel_size);
    // Inside the octahedron to within a voxel: |x| + |y| + |z| - a over sqrt(3) is the
    // distance to the nearest face plane, and the ball's farthest point along a face normal
    // adds r.
    std::vector<Vec3> c;
    std::vector<double> rad;
    input_frame_spheres(*t, c, rad);
    for (std::size_t s = 0; s < c.size(); ++s) {
      double worst = -1e300;
      for (int sx : {-1, 1})
        for (int sy : {-1, 1})
          for (int sz : {-1, 1}) {
            const Vec3 nrm = Vec3(sx, sy, sz) / std::sqrt(3.0);
            worst = std::max(worst, c[s].dot(nrm) - a / std::sqrt(3.0) + rad[s]);
          }
      EXPECT_LE(worst, solid.grid.voxel_size) << algorithm_name(alg) << " sphere " << s;
    }
    note(std::string("octahedron dim 20 ") + algorithm_name(alg) + " R=50: volume error", r.volume_error);
  }
}

TEST(TemplateBuilder, FromSphereUnion) {
  // Two spheres of radius a with centres d apart: the union's volume is
  // 2 (4/3 pi a^3) - pi (4 a + d) (2 a - d)^2 / 12.
  const double a = 0.01, d = 0.012;
  const Material mat = paper_material();
  const TemplatePtr t = template_from_sphere_union({Vec3(0, 0, 0), Vec3(d, 0, 0)}, {a, a}, mat, 8);
  const double v = 2.0 * 4.0 / 3.0 * M_PI * a * a * a - M_PI * (4 * a + d) * (2 * a - d) * (2 * a - d) / 12.0;
  const QualityReport& r = t->report();
  EXPECT_TRUE(r.valid);
  EXPECT_EQ(r.mass_source, "union");
  EXPECT_EQ(r.mass_accuracy, 8);
  EXPECT_EQ(r.n_spheres, 2);
  EXPECT_LE(std::abs(r.clump_volume - v), r.clump_volume_error_bound);
  EXPECT_NEAR(t->mass(), 500.0 * r.clump_volume, 1e-12 * t->mass());
  // No source solid: the source fields are zero.
  EXPECT_EQ(r.source_volume, 0.0);
  EXPECT_EQ(r.volume_error, 0.0);
  EXPECT_EQ(r.source_principal_inertia, Vec3::Zero());
  EXPECT_EQ(r.surface_deviation_rms, 0.0);
  EXPECT_EQ(t->provenance().at("source"), "spheres");
  EXPECT_EQ(t->provenance().at("mass_source"), "union");
  // Centre of mass half way, the long axis along x.
  EXPECT_NEAR((t->input_center_of_mass() - Vec3(0.5 * d, 0, 0)).norm(), 0.0, 1e-3 * a);
}

// ---------------------------------------------------------------------------------------
// Exports, read back.

TEST(TemplateBuilder, ExportsReadBack) {
  const TemplatePtr t = build_template(solid_from_shape(Shape::ellipsoid(Vec3(0.03, 0.02, 0.015)), 12),
                                       paper_material(), build_opts(Alg::medial, 50.0));
  const auto& c = t->sphere_centers();
  const auto& r = t->sphere_radii();
  auto same = [](double x, double y) { return std::abs(x - y) <= 1e-12 * std::max(std::abs(y), 1e-30); };

  const std::string yade = temp_path("yade");
  write_yade_clumps(*t, yade);
  {
    // YADE's ymport.textClumps reads the first word of every line: no blank lines; comments
    // start with '#'.
    std::ifstream in(yade);
    std::string line, first;
    std::getline(in, first);
    EXPECT_EQ(first, "#format x_y_z_r_clumpId");
    in.seekg(0);
    while (std::getline(in, line)) EXPECT_FALSE(line.find_first_not_of(" \t\r") == std::string::npos) << "blank line";
  }
  const auto yl = data_lines(yade);
  ASSERT_EQ(static_cast<int>(yl.size()), t->n_spheres());
  for (std::size_t i = 0; i < yl.size(); ++i) {
    ASSERT_EQ(yl[i].size(), 5u);
    for (int a = 0; a < 3; ++a) EXPECT_TRUE(same(std::stod(yl[i][a]), c[i][a])) << yl[i][a];
    EXPECT_TRUE(same(std::stod(yl[i][3]), r[i]));
    EXPECT_EQ(yl[i][4], "0");
  }
  std::remove(yade.c_str());

  const std::string lig = temp_path("liggghts");
  write_liggghts_multisphere(*t, lig);
  const auto ll = data_lines(lig);
  ASSERT_EQ(static_cast<int>(ll.size()), t->n_spheres());
  for (std::size_t i = 0; i < ll.size(); ++i) {
    ASSERT_EQ(ll[i].size(), 4u);
    for (int a = 0; a < 3; ++a) EXPECT_TRUE(same(std::stod(ll[i][a]), c[i][a]));
    EXPECT_TRUE(same(std::stod(ll[i][3]), r[i]));
  }
  std::remove(lig.c_str());

  EXPECT_TRUE(throws_with([&] { write_yade_clumps(*t, "/nonexistent-dir/x.txt"); }, {"/nonexistent-dir/x.txt"}));
  EXPECT_TRUE(
      throws_with([&] { write_liggghts_multisphere(*t, "/nonexistent-dir/y.txt"); }, {"/nonexistent-dir/y.txt"}));
}

// ---------------------------------------------------------------------------------------
// Bad input.

TEST(TemplateBuilder, BadInputIsRefused) {
  const SolidSource solid = solid_from_shape(Shape::sphere(0.01), 8);
  const Material mat = paper_material();
  for (double bad : {0.0, -5.0, 101.0, std::nan("")}) {
    BuildOptions o;
    o.placement.sparsity = bad;
    EXPECT_TRUE(throws_with([&] { build_template(solid, mat, o); }, {"sparsity"}));
  }
  {
    BuildOptions o;
    o.placement.max_spheres = -3;
    EXPECT_TRUE(throws_with([&] { build_template(solid, mat, o); }, {"max_spheres"}));
  }
  for (double bad : {-1.0, 1.0}) {
    BuildOptions o;
    o.placement.target_volume_error = bad;
    EXPECT_TRUE(throws_with([&] { build_template(solid, mat, o); }, {"target_volume_error"}));
  }
  for (int bad : {0, 13}) {
    BuildOptions o;
    o.mass_accuracy = bad;
    EXPECT_TRUE(throws_with([&] { build_template(solid, mat, o); }, {"accuracy", "[1, 12]"}));
    EXPECT_TRUE(throws_with([&] { template_from_sphere_union({Vec3::Zero()}, {0.01}, mat, bad); }, {"accuracy"}));
  }
  {
    BuildOptions o;
    o.mass_source = static_cast<BuildOptions::MassSource>(5);
    EXPECT_TRUE(throws_with([&] { build_template(solid, mat, o); }, {"mass source"}));
  }
  EXPECT_TRUE(throws_with([&] { build_template(solid, Material::rigid("wall"), BuildOptions{}); }, {"rigid"}));
  EXPECT_TRUE(throws_with([&] { solid_from_shape(Shape::sphere(0.01), 0); }, {"dim"}));
  EXPECT_TRUE(throws_with([&] { solid_from_mesh(octahedron(0.01), -1, "x"); }, {"dim"}));
  EXPECT_TRUE(throws_with([&] { template_from_sphere_union({}, {}, mat, 7); }, {"at least one sphere"}));
  EXPECT_TRUE(throws_with([&] { template_from_sphere_union({Vec3::Zero()}, {0.01, 0.02}, mat, 7); }, {"radii"}));
  EXPECT_TRUE(throws_with([&] { template_from_sphere_union({Vec3::Zero()}, {-0.01}, mat, 7); }, {"radius"}));
  {
    VoxelGrid empty = solid.grid;
    std::fill(empty.occupied.begin(), empty.occupied.end(), 0);
    EXPECT_THROW(solid_from_voxels(empty), std::invalid_argument);
  }
}

// ---------------------------------------------------------------------------------------
// The table of docs/templates.md: the paper's sphere (radius 0.03 m, the paper's material) on
// dim = 16 and 32 grids, both algorithms, sparsity 20 / 30 / 50 / 85. Prints markdown rows:
//   build-place/tests/core/test_placement --gtest_filter=TemplateBuilder.PaperSphereTable
TEST(TemplateBuilder, PaperSphereTable) {
  const Material mat = paper_material();
  std::printf(
      "| dim | algorithm | R | spheres | volume error | I1 error | surface dev. RMS (voxels) | max (voxels) "
      "| smoothness (rad) | time (s) |\n|---|---|---|---|---|---|---|---|---|---|\n");
  for (int dim : {16, 32}) {
    const SolidSource solid = solid_from_shape(Shape::sphere(0.03), dim);
    const double h = solid.grid.voxel_size;
    for (Alg a : {Alg::medial, Alg::surface}) {
      int previous = std::numeric_limits<int>::max();
      for (double sp : {20.0, 30.0, 50.0, 85.0}) {
        const TemplatePtr t = build_template(solid, mat, build_opts(a, sp));
        const QualityReport& r = t->report();
        std::printf("| %d | %s | %g | %d | %+.4f | %+.4f | %.3f | %.3f | %.3f | %.2f |\n", dim,
                    algorithm_name(a).c_str(), sp, r.n_spheres, r.volume_error, r.inertia_error[0],
                    r.surface_deviation_rms / h, r.surface_deviation_max / h, r.smoothness, r.generation_time);
        if (a == Alg::medial) {
          EXPECT_LT(r.n_spheres, previous);
        }
        previous = r.n_spheres;
        EXPECT_LT(std::abs(r.volume_error), 0.07);
      }
    }
  }
}
