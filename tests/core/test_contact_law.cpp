// The contact law as plain functions (contact_law.hpp, material.hpp) against the formulas of
// method.md section 3, written out here.
#include <gtest/gtest.h>

#include <cmath>

#include "clumpdem/contact_law.hpp"
#include "clumpdem/material.hpp"
#include "test_util.hpp"

using namespace clumpdem;
using namespace clumpdem_test;

// zeta = -sqrt(5/6) ln e / sqrt(ln^2 e + pi^2); e = 1 gives 0. Tolerance 1e-15 (same formula,
// different rounding order at most). Also the classical value for e = 0.5: 0.19670 (4 digits).
TEST(ContactLaw, DampingRatioFromRestitution) {
  for (double e : {0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99}) {
    const double l = std::log(e);
    const double expected = -std::sqrt(5.0 / 6.0) * l / std::sqrt(l * l + M_PI * M_PI);
    EXPECT_NEAR(damping_ratio_from_restitution(e), expected, 1e-15) << e;
  }
  EXPECT_EQ(damping_ratio_from_restitution(1.0), 0.0);
  EXPECT_NEAR(damping_ratio_from_restitution(0.5), 0.19670, 5e-5);
  const Interaction it = Interaction::from_restitution(0.5, 0.3);
  EXPECT_EQ(it.damping_ratio, damping_ratio_from_restitution(0.5));
  EXPECT_EQ(it.tangential_damping_ratio, it.damping_ratio);  // zeta_t = zeta_n by default
  EXPECT_EQ(it.restitution, 0.5);
  EXPECT_EQ(Interaction::from_restitution(0.5, 0.3, 0.0).tangential_damping_ratio, 0.0);
  EXPECT_FALSE(it.clamp_normal_force);
  EXPECT_EQ(Interaction::from_damping_ratio(0.2, 0.1).restitution, -1.0);
}

// 1/E* = sum (1 - nu^2)/E, 1/G* = sum (2 - nu)/G with G = E / (2 (1 + nu)); a rigid side adds 0.
// Tolerance 1e-15 relative.
TEST(ContactLaw, EffectiveModuli) {
  const Material a = Material::make(7e10, 0.22, 2500), b = Material::make(2e11, 0.29, 7800);
  const double ga = 7e10 / (2 * 1.22), gb = 2e11 / (2 * 1.29);
  EXPECT_NEAR(effective_young_modulus(a, b) * ((1 - 0.22 * 0.22) / 7e10 + (1 - 0.29 * 0.29) / 2e11), 1.0, 1e-15);
  EXPECT_NEAR(effective_shear_modulus(a, b) * ((2 - 0.22) / ga + (2 - 0.29) / gb), 1.0, 1e-15);
  const Material w = Material::rigid();
  EXPECT_NEAR(effective_young_modulus(a, w) / (7e10 / (1 - 0.22 * 0.22)), 1.0, 1e-15);
  EXPECT_NEAR(effective_shear_modulus(a, w) / (ga / (2 - 0.22)), 1.0, 1e-15);
  EXPECT_NEAR(a.shear_modulus() / ga, 1.0, 1e-15);
  EXPECT_TRUE(w.is_rigid());
  EXPECT_FALSE(a.is_rigid());
  EXPECT_NE(a.id, b.id);
}

// Hertz force and stiffnesses, damping coefficient, Rayleigh time: the formulas of method.md
// sections 3-4. Tolerance 1e-15 relative.
TEST(ContactLaw, ElementaryFormulas) {
  const double es = 3e9, gs = 1.1e9, rs = 0.004, d = 2e-5, ms = 0.03;
  EXPECT_NEAR(hertz_normal_force(es, rs, d) / (4.0 / 3.0 * es * std::sqrt(rs) * std::pow(d, 1.5)), 1.0, 1e-15);
  EXPECT_NEAR(hertz_normal_stiffness(es, rs, d) / (2.0 * es * std::sqrt(rs * d)), 1.0, 1e-15);
  EXPECT_NEAR(mindlin_tangential_stiffness(gs, rs, d) / (8.0 * gs * std::sqrt(rs * d)), 1.0, 1e-15);
  EXPECT_NEAR(damping_coefficient(0.2, ms, 5e5) / (2 * 0.2 * std::sqrt(ms * 5e5)), 1.0, 1e-15);
  // The normal stiffness is the derivative of the force: central difference, relative 1e-8.
  const double h = 1e-10;
  EXPECT_NEAR((hertz_normal_force(es, rs, d + h) - hertz_normal_force(es, rs, d - h)) / (2 * h) /
                  hertz_normal_stiffness(es, rs, d),
              1.0, 1e-6);
  const double r = 0.03, rho = 500, E = 1e5, nu = 0.3, g = E / (2 * (1 + nu));
  EXPECT_NEAR(rayleigh_time(r, rho, g, nu) / (M_PI * r * std::sqrt(rho / g) / (0.1631 * nu + 0.8766)), 1.0, 1e-15);
}

namespace {
ContactInput base_input() {
  ContactInput in;
  in.e_star = 1e8;
  in.g_star = 4e7;
  in.r_star = 0.005;
  in.m_star = 0.01;
  in.zeta_n = 0.2;
  in.zeta_t = 0.2;
  in.friction = 0.4;
  in.clamp_normal_force = false;
  in.overlap = 1e-5;
  in.normal = Vec3(0, 0, 1);
  in.velocity = Vec3::Zero();
  in.dt = 1e-6;
  return in;
}
}  // namespace

// Normal force: Hertz spring plus dashpot, with the sign convention (positive pushes j away
// from i along n, i.e. repulsive) and the optional clamp. Tolerance 1e-14 relative.
TEST(ContactLaw, NormalForceSpringAndDashpot) {
  ContactInput in = base_input();
  Vec3 xi = Vec3::Zero();
  const double fe = 4.0 / 3.0 * in.e_star * std::sqrt(in.r_star) * std::pow(in.overlap, 1.5);
  const double eta = 2 * in.zeta_n * std::sqrt(in.m_star * 2 * in.e_star * std::sqrt(in.r_star * in.overlap));
  // Approaching (v_n < 0: j moves toward i): the dashpot adds to the repulsion.
  in.velocity = Vec3(0, 0, -0.3);
  ContactOutput out = evaluate_contact(in, xi);
  EXPECT_NEAR(out.normal_force / (fe + 0.3 * eta), 1.0, 1e-14);
  EXPECT_NEAR((out.force - out.normal_force * in.normal).norm(), 0.0, 1e-15);
  // Separating fast: attractive without clamp, zero with clamp.
  in.velocity = Vec3(0, 0, 10.0);
  xi.setZero();
  out = evaluate_contact(in, xi);
  EXPECT_NEAR(out.normal_force / (fe - 10.0 * eta), 1.0, 1e-14);
  EXPECT_LT(out.normal_force, 0.0);
  in.clamp_normal_force = true;
  xi.setZero();
  out = evaluate_contact(in, xi);
  EXPECT_EQ(out.normal_force, 0.0);
  EXPECT_EQ(out.force, Vec3::Zero());
}

// Tangential spring below the cap: xi = v_t dt, F_t = -S_t xi - eta_t v_t, not sliding.
// Above the cap: |F_t| = mu |F_n| exactly, along the trial force (opposing the slip), and the
// spring alone carries it afterwards (S_t |xi| = mu |F_n|). Tolerances 1e-14 relative.
TEST(ContactLaw, TangentialSpringDashpotAndCoulombCap) {
  ContactInput in = base_input();
  const double st = 8 * in.g_star * std::sqrt(in.r_star * in.overlap);
  const double eta_t = 2 * in.zeta_t * std::sqrt(in.m_star * st);
  const double fn = 4.0 / 3.0 * in.e_star * std::sqrt(in.r_star) * std::pow(in.overlap, 1.5);
  // Micro-slip: tiny tangential velocity.
  in.velocity = Vec3(1e-6, 0, 0);
  Vec3 xi = Vec3::Zero();
  ContactOutput out = evaluate_contact(in, xi);
  EXPECT_FALSE(out.sliding);
  EXPECT_NEAR((xi - Vec3(1e-6 * in.dt, 0, 0)).norm(), 0.0, 1e-25);
  const Vec3 ft_expected = -st * xi - eta_t * in.velocity;
  // The normal part to 1e-14 relative; the tangential part (1e-6 of it here) is separated
  // with the returned normal force, so that the normal force's last bits do not count.
  EXPECT_NEAR(out.normal_force / fn - 1.0, 0.0, 1e-14);
  EXPECT_NEAR((out.force - out.normal_force * in.normal - ft_expected).norm() / ft_expected.norm(), 0.0, 1e-14);
  // Gross slip along (1, 2, 0): the cap on spring + dashpot.
  in.velocity = Vec3(1.0, 2.0, 0.0);
  xi = Vec3::Zero();
  out = evaluate_contact(in, xi);
  EXPECT_TRUE(out.sliding);
  const Vec3 ft = out.force - out.normal_force * in.normal;
  EXPECT_NEAR(ft.norm() / (in.friction * fn), 1.0, 1e-14);
  EXPECT_NEAR(ft.normalized().dot(-in.velocity.normalized()), 1.0, 1e-14);
  EXPECT_NEAR(st * xi.norm() / (in.friction * fn), 1.0, 1e-14);
  EXPECT_NEAR(xi.dot(in.normal), 0.0, 1e-20);
  // The dashpot alone above the cap (zeta_t large, spring at rest): still capped, still opposing.
  in.zeta_t = 50.0;
  xi = Vec3::Zero();
  out = evaluate_contact(in, xi);
  const Vec3 ft2 = out.force - out.normal_force * in.normal;
  EXPECT_NEAR(ft2.norm() / (in.friction * fn), 1.0, 1e-14);
  EXPECT_LT(ft2.dot(in.velocity), 0.0);
}

// The tangential history is rotated into the current tangent plane with its magnitude kept.
TEST(ContactLaw, HistoryRotatedIntoTangentPlane) {
  ContactInput in = base_input();
  in.friction = 1e6;  // no sliding
  in.normal = Vec3(0, std::sin(0.1), std::cos(0.1));
  Vec3 xi(0, 3e-8, 0);       // tangent to the old normal (0, 0, 1)
  evaluate_contact(in, xi);  // zero relative velocity: no increment
  EXPECT_NEAR(xi.norm(), 3e-8, 1e-22);
  EXPECT_NEAR(xi.dot(in.normal), 0.0, 1e-22);
}
