// Triangle-mesh walls (World::add_mesh, docs/method.md "Mesh walls"): a triangulated floor
// against add_plane across its seams, edges and vertices; one contact where triangles meet at a
// flat or convex edge or vertex, the contacts of a concave groove exactly those of its two
// faces; one-sided meshes; wall forces and torques; bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "clumpdem/error.hpp"
#include "clumpdem/world.hpp"

using namespace clumpdem;

namespace {

const Material kGrain = Material::make(1e7, 0.3, 2500.0, "grain");
const Material kSteel = Material::make(2e11, 0.3, 7800.0, "steel");

// The square [-half, half]^2 at z = 0 cut into n x n cells, each split in two along alternating
// diagonals (so interior vertices join 4 or 8 triangles), normals +z.
TriangleMesh floor_mesh(int n, double half) {
  TriangleMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.vertices.emplace_back(-half + 2 * half * i / n, -half + 2 * half * j / n, 0.0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      if ((i + j) % 2 == 0) {
        m.triangles.push_back({a, b, d});
        m.triangles.push_back({a, d, c});
      } else {
        m.triangles.push_back({a, b, c});
        m.triangles.push_back({b, d, c});
      }
    }
  return m;
}

// A roof (convex, ridge along y at z = 0: z = -|x| tan(alpha)) or a groove (concave: z = |x|
// tan(alpha)), |x| <= w, |y| <= w, each face split in two triangles; normals up.
TriangleMesh ridge_mesh(double alpha, double w, bool concave) {
  const double zs = (concave ? 1.0 : -1.0) * w * std::tan(alpha);
  TriangleMesh m;
  m.vertices = {{-w, -w, zs}, {0, -w, 0}, {w, -w, zs}, {-w, w, zs}, {0, w, 0}, {w, w, zs}};
  m.triangles = {{0, 1, 4}, {0, 4, 3}, {1, 2, 5}, {1, 5, 4}};
  return m;
}

Interaction sticky() { return Interaction::from_restitution(0.5, 0.5); }

struct Ball {
  double radius = 0.01;
  Vec3 position, velocity, angular_velocity = Vec3::Zero();
};

// One sphere on a floor at z = 0: the plane, or a mesh (posed by `orientation` about the z
// axis with the vertices turned back, so that the floor is the same plane in the world).
std::unique_ptr<World> floor_world(const Ball& b, double dt, const TriangleMesh* mesh, const Quat& orientation) {
  auto w = std::make_unique<World>();
  w->set_interaction(kGrain, kSteel, sticky());
  if (mesh) {
    TriangleMesh local = *mesh;
    const Mat3 r_t = quat_to_matrix(orientation).transpose();
    const Vec3 shift(0.3, -0.2, 0.0);
    for (Vec3& v : local.vertices) v = r_t * (v - shift);
    w->add_mesh(local, kSteel, 1.0, shift, orientation);
  } else {
    w->add_plane(Vec3::Zero(), Vec3::UnitZ(), kSteel);
  }
  w->add_body(Template::sphere(b.radius, kGrain), b.position, quat_identity(), b.velocity, b.angular_velocity);
  w->set_dt(dt);
  return w;
}

}  // namespace

// A sphere sliding, then rolling across the seams (edges and vertices) of a triangulated floor
// follows the plane's trajectory: bit for bit with the mesh in the world frame, within 1e-9 m
// over 1 s with the mesh in a turned and shifted frame, at two time steps.
TEST(MeshWalls, TriangulatedFloorFollowsThePlane) {
  const TriangleMesh floor = floor_mesh(8, 1.0);  // cells of 0.25 m
  // Along a diagonal through the grid's vertices, and obliquely across edges.
  const std::vector<Ball> balls = {{0.01, Vec3(-0.5, -0.5, 0.00997), Vec3(0.4, 0.4, 0.0), Vec3(0, 0, 3.0)},
                                   {0.01, Vec3(-0.6, -0.2, 0.00997), Vec3(0.5, 0.37, 0.0)}};
  const Quat turned(std::cos(0.35), 0.0, 0.0, std::sin(0.35));
  for (const double dt : {2e-5, 1e-5}) {
    for (const Ball& b : balls) {
      auto plane = floor_world(b, dt, nullptr, quat_identity());
      auto same = floor_world(b, dt, &floor, quat_identity());
      auto posed = floor_world(b, dt, &floor, turned);
      double worst_same = 0.0, worst_posed = 0.0;
      const long steps = std::lround(1.0 / dt), chunk = steps / 50;
      for (long s = 0; s < steps; s += chunk) {
        plane->step(chunk);
        same->step(chunk);
        posed->step(chunk);
        worst_same = std::max(worst_same, (same->body_position()[0] - plane->body_position()[0]).norm());
        worst_posed = std::max(worst_posed, (posed->body_position()[0] - plane->body_position()[0]).norm());
        ASSERT_EQ(same->count_contacts().sphere_wall, plane->count_contacts().sphere_wall);
        ASSERT_EQ(posed->count_contacts().sphere_wall, plane->count_contacts().sphere_wall);
      }
      // It rests on the floor at the end, having gone across several cells.
      EXPECT_EQ(plane->count_contacts().sphere_wall, 1);
      EXPECT_GT((plane->body_position()[0] - b.position).norm(), 0.3);
      EXPECT_EQ(worst_same, 0.0) << "dt " << dt;
      EXPECT_LT(worst_posed, 1e-9) << "dt " << dt;
      EXPECT_EQ(same->body_velocity()[0], plane->body_velocity()[0]);
      EXPECT_EQ(same->body_angular_velocity()[0], plane->body_angular_velocity()[0]);
    }
  }
}

// A sphere at rest on a shared edge, or on a vertex shared by 8 triangles, has one contact and
// the floor carries exactly its weight.
TEST(MeshWalls, RestingOnASharedEdgeOrVertexFeelsItsWeight) {
  const TriangleMesh floor = floor_mesh(4, 1.0);  // vertices every 0.5 m; (0, 0) joins 8 triangles
  for (const Vec3& at : {Vec3(0.25, 0.0, 0.0), Vec3(0.0, 0.0, 0.0), Vec3(0.5, 0.5, 0.0), Vec3(0.25, 0.25, 0.0)}) {
    World w;
    w.set_interaction(kGrain, kSteel, sticky());
    const int id = w.add_mesh(floor, kSteel);
    const TemplatePtr t = Template::sphere(0.01, kGrain);
    w.add_body(t, at + Vec3(0, 0, 0.00997));
    w.set_dt(1e-5);
    for (int k = 0; k < 40; ++k) {
      w.step(1000);
      if (k >= 10) ASSERT_EQ(w.count_contacts().sphere_wall, 1) << fmt(at);
    }
    const double weight = t->mass() * 9.81;
    EXPECT_NEAR(w.wall_force(id).z(), -weight, 1e-9 * weight) << fmt(at);
    EXPECT_NEAR(w.body_position()[0].x(), at.x(), 1e-15);
    EXPECT_NEAR(w.body_position()[0].y(), at.y(), 1e-15);
  }
}

// Over a convex ridge (edge and both faces), a sphere whose centre keeps the distance r - d from
// the roof has exactly one contact of overlap d everywhere, its normal turning continuously:
// no second contact at the edge, no gap where the contact passes from a face to the edge.
TEST(MeshWalls, ConvexEdgeGivesOneContinuousContact) {
  const double r = 0.01, d = 1e-4, alpha = 0.3;
  const TriangleMesh roof = ridge_mesh(alpha, 0.05, false);
  const Vec3 na(-std::sin(alpha), 0, std::cos(alpha)), nb(std::sin(alpha), 0, std::cos(alpha));
  Vec3 previous_normal = Vec3::Zero();
  for (int i = 0; i <= 400; ++i) {
    const double u = -1.0 + i / 200.0;  // -1 .. 1: face A, the edge's region, face B
    Vec3 c, n;
    if (u < -0.5 || u > 0.5) {  // over a face: a point on it plus (r - d) along its normal
      // From 1e-4 m off the edge (where the other face's edge is within reach and must give no
      // second contact) to 0.0099 m.
      const double x = (u < 0 ? -1.0 : 1.0) * (1e-4 + 0.0098 * (std::fabs(u) - 0.5) / 0.5);
      n = u < 0 ? na : nb;
      c = Vec3(x, 0.001, -std::fabs(x) * std::tan(alpha)) + (r - d) * n;
    } else {  // over the edge: the normal sweeps from A's to B's
      const double phi = alpha * u / 0.5;
      n = Vec3(std::sin(phi), 0, std::cos(phi));
      c = Vec3(0, 0.001, 0) + (r - d) * n;
    }
    World w(Vec3::Zero());
    w.set_interaction(kGrain, kSteel, sticky());
    w.add_mesh(roof, kSteel);
    w.add_body(Template::sphere(r, kGrain), c);
    w.allow_initial_overlap = true;
    w.step(0);
    const auto contacts = w.contacts();
    ASSERT_EQ(contacts.size(), 1u) << "u = " << u;
    EXPECT_NEAR(contacts[0].overlap, d, 1e-12) << "u = " << u;
    EXPECT_LT((contacts[0].normal - n).norm(), 1e-9) << "u = " << u;
    if (i > 0) EXPECT_LT((contacts[0].normal - previous_normal).norm(), 2.0 * alpha / 200.0 * 1.01) << "u = " << u;
    previous_normal = contacts[0].normal;
  }
}

// In a concave groove, the contacts are exactly those of the two faces taken as the closed
// half-planes they are (distance to each face, edge included): two where the sphere reaches both,
// each starting at zero overlap. The part of a face's contact where the sphere's centre is beyond
// the edge (over the other face) is an edge contact the rule must keep.
TEST(MeshWalls, ConcaveGrooveGivesTheContactsOfItsTwoFaces) {
  const double r = 0.01, alpha = 0.15, height = 0.0096;
  const TriangleMesh groove = ridge_mesh(alpha, 0.05, true);
  // The distance from c to the face x <= 0 (z = -x tan alpha) or x >= 0 (z = x tan alpha).
  auto face_distance = [&](const Vec3& c, double side) {
    const Vec3 along(side * std::cos(alpha), 0, std::sin(alpha));  // from the edge up the face
    const double t = std::max(0.0, c.dot(along));
    return (c - t * along).norm();
  };
  int both = 0, edge_kept = 0;
  for (int i = 0; i <= 400; ++i) {
    const double x = -0.004 + 0.008 * i / 400.0;
    const Vec3 c(x, 0.001, height);
    std::vector<double> expected;
    for (const double side : {-1.0, 1.0}) {
      const Vec3 p(c.x(), 0.0, c.z());
      const double dist = face_distance(p, side);
      if (dist < r) expected.push_back(r - dist);
      // The centre beyond the edge of this face: its nearest point is the edge.
      if (dist < r && p.dot(Vec3(side * std::cos(alpha), 0, std::sin(alpha))) < 0) ++edge_kept;
    }
    World w(Vec3::Zero());
    w.set_interaction(kGrain, kSteel, sticky());
    w.add_mesh(groove, kSteel);
    w.add_body(Template::sphere(r, kGrain), c);
    w.allow_initial_overlap = true;
    w.step(0);
    std::vector<double> got;
    for (const auto& ct : w.contacts()) got.push_back(ct.overlap);
    std::sort(expected.begin(), expected.end());
    std::sort(got.begin(), got.end());
    ASSERT_EQ(got.size(), expected.size()) << "x = " << x;
    for (std::size_t k = 0; k < got.size(); ++k) EXPECT_NEAR(got[k], expected[k], 1e-12) << "x = " << x;
    both += got.size() == 2;
  }
  EXPECT_GT(both, 100);
  EXPECT_GT(edge_kept, 20);  // the path passes through the region where one contact is an edge's
}

// A one-sided mesh pushes only on the side of its normals; a two-sided one on both.
TEST(MeshWalls, OneSidedAndTwoSided) {
  const TriangleMesh floor = floor_mesh(2, 0.5);
  for (const bool one_sided : {false, true}) {
    World w(Vec3::Zero());
    w.set_interaction(kGrain, kSteel, sticky());
    w.set_interaction(kGrain, kGrain, sticky());
    w.add_mesh(floor, kSteel, 1.0, Vec3::Zero(), quat_identity(), one_sided);
    w.add_body(Template::sphere(0.01, kGrain), Vec3(0.1, 0.1, -0.0099));  // below the floor
    w.add_body(Template::sphere(0.01, kGrain), Vec3(-0.1, 0.1, 0.0099));  // above
    w.allow_initial_overlap = true;
    w.step(0);
    EXPECT_GT(w.body_force()[1].z(), 0.0);
    if (one_sided)
      EXPECT_EQ(w.body_force()[0].z(), 0.0);
    else
      EXPECT_LT(w.body_force()[0].z(), 0.0);
  }
}

// The wall's force and torque are the opposite of what its contacts put on the spheres; wall
// ids count planes and meshes together.
TEST(MeshWalls, WallForceAndTorqueBalanceTheSpheres) {
  World w;
  w.set_interaction(kGrain, kSteel, sticky());
  w.set_interaction(kGrain, kGrain, sticky());
  const int plane = w.add_plane(Vec3(-1, 0, 0), Vec3::UnitX(), kSteel);
  const int mesh = w.add_mesh(floor_mesh(4, 1.0), kSteel);
  const int box = w.add_box(Vec3(-2, -2, -2), Vec3(2, 2, 2), kSteel);
  EXPECT_EQ(plane, 0);
  EXPECT_EQ(mesh, 1);
  EXPECT_EQ(box, 2);
  EXPECT_EQ(w.n_walls(), 8);
  const TemplatePtr t = Template::sphere(0.01, kGrain);
  w.add_body(t, Vec3(0.1, 0.2, 0.00997), quat_identity(), Vec3(0.3, 0, 0));
  w.add_body(t, Vec3(-0.3, 0.1, 0.00997), quat_identity(), Vec3(0, 0.2, 0), Vec3(1, 0, 0));
  w.set_dt(1e-5);
  w.step(300);
  Vec3 f = Vec3::Zero(), tq = Vec3::Zero();
  const Vec3 about(0.5, -0.25, 0.1);
  for (const auto& c : w.contacts()) {
    EXPECT_EQ(c.wall, mesh);
    f += c.force;
    tq += (c.point - about).cross(c.force);
  }
  EXPECT_EQ(w.count_contacts().sphere_wall, 2);
  EXPECT_LT((w.wall_force(mesh) + f).norm(), 1e-15);
  EXPECT_LT((w.wall_torque(mesh, about) + tq).norm(), 1e-15);
  EXPECT_EQ(w.wall_force(plane), Vec3::Zero());
  EXPECT_THROW(w.wall_force(8), std::invalid_argument);
  EXPECT_THROW(w.wall_torque(-1, Vec3::Zero()), std::invalid_argument);
}

TEST(MeshWalls, BadInputIsRefusedAndChangesNothing) {
  World w;
  w.set_interaction(kGrain, kSteel, sticky());
  auto refused = [&](const TriangleMesh& m, double scale, const std::string& part) {
    try {
      w.add_mesh(m, kSteel, scale);
      ADD_FAILURE() << "accepted: " << part;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
    EXPECT_EQ(w.n_walls(), 0);
  };
  TriangleMesh m = floor_mesh(1, 1.0);
  refused(TriangleMesh{}, 1.0, "no triangles");
  refused(m, 0.0, "scale");
  refused(m, std::nan(""), "scale");
  TriangleMesh bad = m;
  bad.triangles[0][1] = 7;
  refused(bad, 1.0, "out of range");
  bad = m;
  bad.vertices[0].x() = INFINITY;
  refused(bad, 1.0, "not finite");
  bad = m;
  bad.vertices[3] = bad.vertices[0];  // triangle (0, 1, 3) and (0, 3, 2) collapse
  refused(bad, 1.0, "no area");
  bad = m;
  bad.triangles[0] = {0, 0, 1};
  refused(bad, 1.0, "repeats a vertex");
  EXPECT_THROW(w.add_mesh(m, kSteel, 1.0, Vec3::Zero(), Quat(0, 0, 0, 0)), std::invalid_argument);
  EXPECT_THROW(w.add_mesh(m, kSteel, 1.0, Vec3(NAN, 0, 0)), std::invalid_argument);
  EXPECT_EQ(w.n_walls(), 0);
}

// The same run twice: the same trajectory, bit for bit (several contacts per sphere and mesh).
TEST(MeshWalls, Deterministic) {
  auto run = [] {
    World w;
    w.set_interaction(kGrain, kSteel, sticky());
    w.set_interaction(kGrain, kGrain, sticky());
    w.add_mesh(ridge_mesh(0.4, 0.2, true), kSteel);
    const TemplatePtr t = Template::sphere(0.01, kGrain);
    for (int k = 0; k < 12; ++k) w.add_body(t, Vec3(-0.13 + 0.021 * k, 0.003 * (k % 3), 0.08 + 0.004 * (k % 2)));
    w.set_dt(1e-5);
    w.step(20000);
    return w.state_hash();
  };
  EXPECT_EQ(run(), run());
}
