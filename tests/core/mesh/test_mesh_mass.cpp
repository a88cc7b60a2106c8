// TriangleMesh::volume / mass_properties: exact for boxes and tetrahedra (against closed forms
// computed here independently), convergent for icospheres, invariant under rigid motions.
#include <Eigen/Eigenvalues>

#include "mesh_fixtures.hpp"

using namespace meshfx;
using clumpdem::MassProperties;
using clumpdem::Mat3;
using clumpdem::TriangleMesh;
using clumpdem::Vec3;

namespace {

double rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }
double rel(const Mat3& a, const Mat3& b) { return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff(); }

// Inertia of a homogeneous tetrahedron about its centroid by the explicit closed form of
// Tonon (2004), "Explicit exact formulas for the 3-D tetrahedron inertia tensor in terms of its
// vertex coordinates", J. Math. Stat. 1(1):8-11, eqs. for a, b, c, a', b', c'.
Mat3 tonon_inertia(const std::array<Vec3, 4>& p, double density) {
  const Vec3 c = (p[0] + p[1] + p[2] + p[3]) / 4.0;
  double x[4], y[4], z[4];
  for (int i = 0; i < 4; ++i) x[i] = p[i][0] - c[0], y[i] = p[i][1] - c[1], z[i] = p[i][2] - c[2];
  const double det = std::abs((p[1] - p[0]).dot((p[2] - p[0]).cross(p[3] - p[0])));  // |J| = 6 V
  auto sq = [](const double* u) {                                                    // sum over i <= j of u_i u_j
    double s = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = i; j < 4; ++j) s += u[i] * u[j];
    return s;
  };
  auto mixed = [](const double* u, const double* v) {  // 2 sum u_i v_i + sum_{i != j} u_i v_j
    double s = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) s += (i == j ? 2.0 : 1.0) * u[i] * v[j];
    return s;
  };
  const double a = density * det * (sq(y) + sq(z)) / 60.0;
  const double b = density * det * (sq(x) + sq(z)) / 60.0;
  const double cc = density * det * (sq(x) + sq(y)) / 60.0;
  const double a1 = density * det * mixed(y, z) / 120.0;
  const double b1 = density * det * mixed(x, z) / 120.0;
  const double c1 = density * det * mixed(x, y) / 120.0;
  Mat3 I;
  I << a, -c1, -b1, -c1, b, -a1, -b1, -a1, cc;
  return I;
}

// The same by a quadrature exact for quadratics (4 points at barycentric (alpha, beta, beta,
// beta), weights V/4; e.g. Keast 1986).
Mat3 quadrature_inertia(const std::array<Vec3, 4>& p, double density, Vec3& com) {
  const double alpha = 0.58541019662496845446, beta = 0.13819660112501051518;
  const double v = std::abs((p[1] - p[0]).dot((p[2] - p[0]).cross(p[3] - p[0]))) / 6.0;
  com = (p[0] + p[1] + p[2] + p[3]) / 4.0;
  Mat3 cov = Mat3::Zero();
  for (int i = 0; i < 4; ++i) {
    Vec3 q = alpha * p[i];
    for (int j = 0; j < 4; ++j)
      if (j != i) q += beta * p[j];
    const Vec3 d = q - com;
    cov += (v / 4.0) * d * d.transpose();
  }
  return density * (cov.trace() * Mat3::Identity() - cov);
}

}  // namespace

TEST(MeshMass, UnitCubeIsExact) {
  const MassProperties mp = box().mass_properties(2.0);
  EXPECT_DOUBLE_EQ(mp.mass, 2.0);
  EXPECT_LT((mp.center_of_mass - Vec3::Constant(0.5)).norm(), 1e-15);
  EXPECT_LT(rel(mp.inertia, Mat3::Identity() * (2.0 / 6.0)), 1e-14);
  EXPECT_NO_THROW(mp.validate());
  EXPECT_DOUBLE_EQ(box().volume(), 1.0);
}

TEST(MeshMass, TranslatedBoxIsExact) {
  // 2 x 1 x 4 box at [1,3] x [-2,-1] x [5,9], density 3: m = 24, I = m (b^2 + c^2) / 12 ...
  const MassProperties mp = box(Vec3(1, -2, 5), Vec3(3, -1, 9)).mass_properties(3.0);
  EXPECT_LT(rel(mp.mass, 24.0), 1e-14);
  EXPECT_LT((mp.center_of_mass - Vec3(2, -1.5, 7)).norm(), 1e-14);
  EXPECT_LT(rel(mp.inertia, Vec3(34.0, 40.0, 10.0).asDiagonal().toDenseMatrix()), 1e-13);
}

TEST(MeshMass, RightTetrahedronIsExact) {
  // (0, e1, e2, e3), density 1: V = 1/6, centroid 1/4, I_xx = 1/80, I_xy = 1/480 (about it).
  const MassProperties mp =
      tetrahedron(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)).mass_properties(1.0);
  EXPECT_LT(rel(mp.mass, 1.0 / 6.0), 1e-14);
  EXPECT_LT((mp.center_of_mass - Vec3::Constant(0.25)).norm(), 1e-15);
  Mat3 expected = Mat3::Constant(1.0 / 480.0);
  expected.diagonal().setConstant(1.0 / 80.0);
  EXPECT_LT(rel(mp.inertia, expected), 1e-13);
}

TEST(MeshMass, GeneralTetrahedronMatchesTonon) {
  // The worked example of Tonon (2004): density 1, published values to 10 significant digits
  // (a = 43520.33257, b = 194711.28938, c = 191168.76173, a' = 4417.66150, b' = -46343.16662,
  // c' = 11996.20119; the paper's own rounding shows at about 2e-8).
  const std::array<Vec3, 4> p = {Vec3(8.33220, -11.86875, 0.93355), Vec3(0.75523, 5.00000, 16.37072),
                                 Vec3(52.61236, 5.00000, -5.38580), Vec3(2.00000, 5.00000, 3.00000)};
  const TriangleMesh t = tetrahedron(p[0], p[1], p[2], p[3]);
  const MassProperties mp = t.mass_properties(1.0);
  Mat3 published;
  published << 43520.33257, -11996.20119, 46343.16662, -11996.20119, 194711.28938, -4417.66150, 46343.16662,
      -4417.66150, 191168.76173;
  EXPECT_LT(rel(mp.inertia, published), 1e-7);
  // Exact against the closed form and an independent quadrature.
  EXPECT_LT(rel(mp.inertia, tonon_inertia(p, 1.0)), 1e-12);
  Vec3 com;
  const Mat3 iq = quadrature_inertia(p, 1.0, com);
  EXPECT_LT(rel(mp.inertia, iq), 1e-12);
  EXPECT_LT((mp.center_of_mass - com).norm(), 1e-12 * com.norm());
  const double v = std::abs((p[1] - p[0]).dot((p[2] - p[0]).cross(p[3] - p[0]))) / 6.0;
  EXPECT_LT(rel(mp.mass, v), 1e-13);
  EXPECT_LT(rel(t.volume(), v), 1e-13);
  // Density scales mass and inertia.
  const MassProperties mp7 = t.mass_properties(7.5);
  EXPECT_LT(rel(mp7.mass, 7.5 * v), 1e-13);
  EXPECT_LT(rel(mp7.inertia, 7.5 * iq), 1e-12);
}

TEST(MeshMass, IcosphereConvergesToTheSphere) {
  const double R = 1.5;
  const double v_ball = 4.0 / 3.0 * M_PI * R * R * R;
  double previous_error_v = 1.0, previous_error_i = 1.0;
  for (int level = 1; level <= 4; ++level) {
    const TriangleMesh s = icosphere(level, R, Vec3(0.3, -0.2, 0.1));
    const MassProperties mp = s.mass_properties(1.0);
    // Inscribed polyhedron: between the inscribed ball (distance to the nearest face plane) and
    // the circumscribed one, so are its volume and each moment int (y^2 + z^2) dV.
    double r_in = R;
    for (const auto& t : s.triangles) {
      const Vec3 &a = s.vertices[t[0]], &b = s.vertices[t[1]], &c = s.vertices[t[2]];
      const Vec3 n = (b - a).cross(c - a).normalized();
      r_in = std::min(r_in, std::abs(n.dot(a - Vec3(0.3, -0.2, 0.1))));
    }
    const double v_in = 4.0 / 3.0 * M_PI * std::pow(r_in, 3);
    EXPECT_GT(mp.mass, v_in);
    EXPECT_LT(mp.mass, v_ball);
    EXPECT_LT((mp.center_of_mass - Vec3(0.3, -0.2, 0.1)).norm(), 1e-14);
    for (int a = 0; a < 3; ++a) {
      EXPECT_GT(mp.inertia(a, a), 8.0 / 15.0 * M_PI * std::pow(r_in, 5));
      EXPECT_LT(mp.inertia(a, a), 8.0 / 15.0 * M_PI * std::pow(R, 5));
    }
    // Icosahedral symmetry: the inertia is isotropic.
    EXPECT_LT(rel(mp.inertia, Mat3::Identity() * mp.inertia.trace() / 3.0), 1e-13);
    // Second-order convergence: the errors fall by about 4 per level.
    const double error_v = 1.0 - mp.mass / v_ball;
    const double error_i = 1.0 - mp.inertia(0, 0) / (0.4 * v_ball * R * R);
    EXPECT_LT(error_v, previous_error_v / 3.5);
    EXPECT_LT(error_i, previous_error_i / 3.5);
    previous_error_v = error_v, previous_error_i = error_i;
  }
  EXPECT_LT(previous_error_v, 3e-3);  // level 4: 5120 triangles
}

TEST(MeshMass, RigidMotionsKeepThePrincipalMoments) {
  // An irregular solid: an icosphere stretched and sheared.
  TriangleMesh s = icosphere(3);
  for (auto& v : s.vertices) v = Vec3(v[0] + 0.3 * v[1] * v[1], 1.7 * v[1], 2.6 * v[2] + 0.4 * v[0]);
  ASSERT_NO_THROW(s.check_closed());
  const MassProperties base = s.mass_properties(2.5);
  const Mat3 r = some_rotation();
  const Vec3 shift(100.0, -50.0, 30.0);
  const MassProperties moved = transformed(s, r, shift).mass_properties(2.5);
  EXPECT_LT(rel(moved.mass, base.mass), 1e-13);
  EXPECT_LT((moved.center_of_mass - (r * base.center_of_mass + shift)).norm(), 1e-12);
  EXPECT_LT(rel(moved.inertia, r * base.inertia * r.transpose()), 1e-12);
  Vec3 m0, m1;
  Mat3 a0, a1;
  base.principal(m0, a0);
  moved.principal(m1, a1);
  for (int k = 0; k < 3; ++k) EXPECT_LT(rel(m1[k], m0[k]), 1e-12);
  EXPECT_NO_THROW(moved.validate());
  // Translation alone.
  const MassProperties t = transformed(s, Mat3::Identity(), shift).mass_properties(2.5);
  EXPECT_LT(rel(t.inertia, base.inertia), 1e-12);
}

TEST(MeshMass, BadInput) {
  expect_invalid([] { box().mass_properties(0.0); }, {"density"});
  expect_invalid([] { box().mass_properties(-1.0); }, {"density"});
  expect_invalid([] { box().mass_properties(std::nan("")); }, {"density"});
  expect_invalid([] { flipped(box()).mass_properties(1.0); }, {"not positive", "inside out"});
  expect_invalid([] { TriangleMesh{}.mass_properties(1.0); }, {"no triangles"});
  TriangleMesh bad = box();
  bad.triangles[0][2] = 42;
  expect_invalid([&] { bad.mass_properties(1.0); }, {"out of range"});
  expect_invalid([&] { bad.volume(); }, {"out of range"});
  EXPECT_DOUBLE_EQ(flipped(box()).volume(), -1.0);
  EXPECT_EQ(TriangleMesh{}.volume(), 0.0);
}
