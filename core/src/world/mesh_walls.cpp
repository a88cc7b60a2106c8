// Triangle-mesh walls (docs/method.md "Mesh walls"): the brute-force midphase, the wall built
// from a TriangleMesh (checks and topology), the sphere-mesh candidates at a neighbour rebuild,
// and the contact rule that turns the triangles a sphere touches into contacts, one per place.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "clumpdem/error.hpp"
#include "clumpdem/mesh.hpp"
#include "world/stages.hpp"

namespace clumpdem {

void BruteForceMeshMidphase::build(const std::vector<Vec3>& vertices,
                                   const std::vector<std::array<int, 3>>& triangles) {
  boxes_.clear();
  boxes_.reserve(triangles.size());
  for (const auto& t : triangles)
    boxes_.push_back(Aabb{vertices[t[0]].cwiseMin(vertices[t[1]]).cwiseMin(vertices[t[2]]),
                          vertices[t[0]].cwiseMax(vertices[t[1]]).cwiseMax(vertices[t[2]])});
}

void BruteForceMeshMidphase::query(const Aabb& box, std::vector<int>& out) const {
  for (std::size_t t = 0; t < boxes_.size(); ++t)
    if (overlaps(box, boxes_[t])) out.push_back(static_cast<int>(t));
}

namespace stages {

MeshWall make_mesh_wall(const TriangleMesh& mesh, double scale, const Vec3& position, const Quat& orientation,
                        int material, bool one_sided, std::shared_ptr<MeshMidphase> midphase) {
  if (!(std::isfinite(scale) && scale > 0.0)) fail("mesh scale must be a positive finite number (got ", scale, ")");
  if (!position.allFinite()) fail("mesh position must be finite (got ", fmt(position), ")");
  const Quat unit = unit_quaternion(orientation, "mesh orientation");
  if (mesh.triangles.empty()) fail("mesh has no triangles");
  const long nv = static_cast<long>(mesh.vertices.size());
  if (nv >= (1L << 30) || static_cast<long>(mesh.triangles.size()) >= (1L << 30))
    fail("mesh has too many vertices or triangles (", nv, ", ", mesh.triangles.size(), "; at most 2^30 - 1 each)");
  MeshWall w;
  w.vertices.reserve(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Vec3 v = scale * mesh.vertices[i];
    if (!v.allFinite()) fail("mesh vertex ", i, " is not finite after scaling: ", fmt(v));
    w.vertices.push_back(v);
  }
  Vec3 lo = w.vertices.empty() ? Vec3::Zero() : w.vertices[0], hi = lo;
  for (const Vec3& v : w.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const double diagonal = (hi - lo).norm();
  if (!std::isfinite(diagonal)) fail("mesh extent is not finite (", fmt(lo), " to ", fmt(hi), ")");
  w.tolerance = 1e-9 * diagonal;
  // Triangles: indices in range, a normal that is finite and not of zero length.
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tr = mesh.triangles[t];
    for (int k = 0; k < 3; ++k)
      if (tr[k] < 0 || tr[k] >= nv)
        fail("mesh triangle ", t, " has vertex index ", tr[k], " out of range [0, ", nv, ")");
    if (tr[0] == tr[1] || tr[1] == tr[2] || tr[0] == tr[2])
      fail("mesh triangle ", t, " repeats a vertex (", tr[0], ", ", tr[1], ", ", tr[2], ")");
    const Vec3 n = (w.vertices[tr[1]] - w.vertices[tr[0]]).cross(w.vertices[tr[2]] - w.vertices[tr[0]]);
    const double len = n.norm();
    if (!(len > 0.0) || !std::isfinite(len))
      fail("mesh triangle ", t, " has no area (vertices ", fmt(w.vertices[tr[0]]), ", ", fmt(w.vertices[tr[1]]), ", ",
           fmt(w.vertices[tr[2]]), ")");
    w.normals.push_back(n / len);
    w.triangles.push_back(tr);
  }
  // Edges: the undirected vertex pairs, numbered in sorted order; per edge and per vertex the
  // triangles on it (CSR, ascending).
  const int nt = static_cast<int>(w.triangles.size());
  std::vector<std::array<int, 4>> half;  // (low vertex, high vertex, triangle, corner)
  half.reserve(3 * static_cast<std::size_t>(nt));
  for (int t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = w.triangles[t][k], b = w.triangles[t][(k + 1) % 3];
      half.push_back({std::min(a, b), std::max(a, b), t, k});
    }
  std::sort(half.begin(), half.end());
  w.tri_edge.assign(nt, {-1, -1, -1});
  w.edge_tri_first.push_back(0);
  for (std::size_t i = 0; i < half.size(); ++i) {
    if (i == 0 || half[i][0] != half[i - 1][0] || half[i][1] != half[i - 1][1]) {
      if (i > 0) w.edge_tri_first.push_back(static_cast<int>(w.edge_tri.size()));
      w.edge_vertex.push_back({half[i][0], half[i][1]});
    }
    w.tri_edge[half[i][2]][half[i][3]] = static_cast<int>(w.edge_vertex.size()) - 1;
    w.edge_tri.push_back(half[i][2]);
  }
  w.edge_tri_first.push_back(static_cast<int>(w.edge_tri.size()));
  w.vertex_tri_first.assign(nv + 1, 0);
  for (const auto& tr : w.triangles)
    for (int k = 0; k < 3; ++k) ++w.vertex_tri_first[tr[k] + 1];
  for (long v = 0; v < nv; ++v) w.vertex_tri_first[v + 1] += w.vertex_tri_first[v];
  w.vertex_tri.assign(3 * static_cast<std::size_t>(nt), 0);
  {
    std::vector<int> fill(w.vertex_tri_first.begin(), w.vertex_tri_first.end() - 1);
    for (int t = 0; t < nt; ++t)
      for (int k = 0; k < 3; ++k) w.vertex_tri[fill[w.triangles[t][k]]++] = t;
  }
  w.position = position;
  w.orientation = unit;
  w.material = material;
  w.one_sided = one_sided;
  if (!midphase) midphase = std::make_shared<BruteForceMeshMidphase>();
  midphase->build(w.vertices, w.triangles);
  w.midphase = std::move(midphase);
  return w;
}

namespace {

// The point of triangle (a, b, c) closest to p and the feature it lies on: the region tests of
// the closest-point problem (the signs of the projections of p onto the edges, and of the
// barycentric areas), with points on a region's boundary given to the edge or vertex. kind:
// 0 face, 1 edge (corner k to k + 1), 2 vertex (corner k).
struct Closest {
  Vec3 q;
  int kind, corner;
};

Closest closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {a, 2, 0};
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return {b, 2, 1};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return {a + (d1 / (d1 - d3)) * ab, 1, 0};
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return {c, 2, 2};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return {a + (d2 / (d2 - d6)) * ac, 1, 2};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) return {b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b), 1, 1};
  return {p, 0, 0};  // the face: the point is formed from the plane by the caller
}

}  // namespace

void mesh_hits(const MeshWall& m, const Vec3& c, double reach, const int* tris, int n_tris, std::vector<MeshHit>& out) {
  out.clear();
  thread_local std::vector<MeshHit> hits;  // scratch, its capacity kept
  hits.clear();
  for (int e = 0; e < n_tris; ++e) {
    const int t = tris[e];
    const auto& tr = m.triangles[t];
    const Vec3 &a = m.vertices[tr[0]], &nt = m.normals[t];
    const double height = (c - a).dot(nt);  // signed distance from the triangle's plane
    if (m.one_sided && !(height > 0.0)) continue;
    if (std::fabs(height) >= reach) continue;
    const Closest cl = closest_on_triangle(c, a, m.vertices[tr[1]], m.vertices[tr[2]]);
    const Vec3 side = height >= 0.0 ? nt : Vec3(-nt);
    if (cl.kind == 0) {
      // The plane's own formula (as add_plane's): distance |height|, the normal the face's.
      hits.push_back(MeshHit{c - std::fabs(height) * side, side, std::fabs(height), 0, t, t});
      continue;
    }
    const Vec3 d = c - cl.q;
    const double dist = d.norm();
    if (dist >= reach) continue;
    const int id = cl.kind == 1 ? m.tri_edge[t][cl.corner] : tr[cl.corner];
    hits.push_back(MeshHit{cl.q, dist > 0.0 ? Vec3(d / dist) : side, dist, cl.kind, id, t});
  }
  if (hits.empty()) return;
  // One hit per feature (the triangles are in ascending order: the first triangle's).
  auto by_feature = [](const MeshHit& x, const MeshHit& y) {
    return x.kind != y.kind ? x.kind < y.kind : x.feature < y.feature;
  };
  std::stable_sort(hits.begin(), hits.end(), by_feature);
  hits.erase(std::unique(hits.begin(), hits.end(),
                         [](const MeshHit& x, const MeshHit& y) { return x.kind == y.kind && x.feature == y.feature; }),
             hits.end());
  // Nearest first (ties: faces, edges, vertices, then by id). A hit is dropped when the surface
  // around its feature (the face's triangle; every triangle on the edge or at the vertex) lies on
  // or behind the tangent plane of a nearer hit already kept: the flat or convex case, where its
  // overlap is part of that hit's (and two faces of one plane meeting a sphere on their seam, each
  // taking it for its own by round-off, give one contact). Around a concave feature some triangle
  // rises in front of that plane, and the hit is a contact of its own (it becomes the
  // neighbouring face's contact, continuously, as the sphere moves on).
  std::stable_sort(hits.begin(), hits.end(), [&](const MeshHit& x, const MeshHit& y) {
    return x.distance != y.distance ? x.distance < y.distance : by_feature(x, y);
  });
  auto behind = [&](const MeshHit& k, int t) {
    for (int v : m.triangles[t])
      if ((m.vertices[v] - k.point).dot(k.normal) > m.tolerance) return false;
    return true;
  };
  for (const MeshHit& f : hits) {
    const int* first = f.kind == 0   ? &f.feature
                       : f.kind == 1 ? m.edge_tri.data() + m.edge_tri_first[f.feature]
                                     : m.vertex_tri.data() + m.vertex_tri_first[f.feature];
    const int* last = f.kind == 0   ? &f.feature + 1
                      : f.kind == 1 ? m.edge_tri.data() + m.edge_tri_first[f.feature + 1]
                                    : m.vertex_tri.data() + m.vertex_tri_first[f.feature + 1];
    bool dominated = false;
    for (std::size_t k = 0; k < out.size() && !dominated; ++k)
      dominated = std::all_of(first, last, [&](int t) { return behind(out[k], t); });
    if (!dominated) out.push_back(f);
  }
}

void build_mesh_candidates(const WorldModel& model, WorldState& state, double skin) {
  MeshCandidates& mc = state.mesh_candidates;
  mc.key.clear();
  mc.first.assign(1, 0);
  mc.triangle.clear();
  if (model.meshes.empty()) return;
  // Per sphere (ascending), per mesh (ascending): the triangles whose boxes meet the sphere's box
  // grown by the skin, in the mesh frame.
  std::vector<Mat3> r_t;
  for (const MeshWall& m : model.meshes) r_t.push_back(quat_to_matrix(m.orientation).transpose());
  std::vector<int> found;
  for (int s = 0; s < model.n_spheres(); ++s) {
    if (model.frozen(model.sphere_body[s])) continue;
    const double half = model.sphere_radius[s] + skin;  // the skin covers the JKR reach
    for (std::size_t mi = 0; mi < model.meshes.size(); ++mi) {
      const MeshWall& m = model.meshes[mi];
      const Vec3 c = r_t[mi] * (state.sphere_position[s] - m.position);
      const double slack = 1e-9 * (half + c.norm());
      const Vec3 e = Vec3::Constant(half + slack);
      found.clear();
      m.midphase->query(Aabb{c - e, c + e}, found);
      if (found.empty()) continue;
      std::sort(found.begin(), found.end());
      found.erase(std::unique(found.begin(), found.end()), found.end());
      if (found.front() < 0 || found.back() >= static_cast<int>(m.triangles.size()))
        fail("mesh midphase '", m.midphase->name(), "' returned triangle ",
             found.front() < 0 ? found.front() : found.back(), " of a mesh with ", m.triangles.size());
      mc.key.push_back(pair_key(s, static_cast<int>(mi)));
      mc.triangle.insert(mc.triangle.end(), found.begin(), found.end());
      mc.first.push_back(static_cast<long>(mc.triangle.size()));
    }
  }
}

}  // namespace stages
}  // namespace clumpdem
