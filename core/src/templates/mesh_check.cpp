// Checks that a triangle mesh is a closed, consistently oriented, non-self-intersecting
// surface (TriangleMesh::check_closed, clumpdem/mesh.hpp), with the exact predicates of
// mesh_predicates.cpp.
#include "clumpdem/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "clumpdem/error.hpp"
#include "mesh_internal.hpp"

namespace clumpdem {
namespace {

// ---------------------------------------------------------------------------------------------
// Closure checks.
// ---------------------------------------------------------------------------------------------
std::string tri_text(const TriangleMesh& m, int t) {
  const auto& tr = m.triangles[static_cast<std::size_t>(t)];
  return fmt(m.vertices[tr[0]]) + " " + fmt(m.vertices[tr[1]]) + " " + fmt(m.vertices[tr[2]]);
}

struct DirectedEdge {
  int a, b;  // from a to b
  int tri;
  bool operator<(const DirectedEdge& o) const { return a != o.a ? a < o.a : (b != o.b ? b < o.b : tri < o.tri); }
};

// Union-find over vertices.
struct DisjointSets {
  std::vector<int> parent;
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// Signed solid angle of triangle (a, b, c) seen from the origin, positive when the origin lies
// on the side opposite to the normal (b - a) x (c - a); for a closed outward surface the sum over
// its triangles is 4 pi times the winding number (1 inside, 0 outside):
// tan(omega / 2) = a . (b x c) / (|a||b||c| + (a.b)|c| + (a.c)|b| + (b.c)|a|)
// (Van Oosterom & Strackee, IEEE Trans. Biomed. Eng. 30 (1983) 125).
double solid_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double num = a.dot(b.cross(c));
  const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
  return 2.0 * std::atan2(num, den);
}

}  // namespace

using namespace mesh_internal;

// Checks, in this order: triangles present, indices in range, finite vertices; no triangle of
// exactly zero area (collinear vertices, exact test); every undirected edge used by exactly two
// triangles, in opposite directions; every vertex a single fan of triangles (manifold vertex);
// positive total signed volume; no two triangles intersecting except in their shared vertices /
// edge (exact test, see below); and shells (connected components) nested consistently: an
// outward shell must not lie inside another solid, an inside-out shell (a cavity) must lie inside
// exactly one. Triangle pairs are tested as follows, on the candidates of a sweep along the
// longest axis of the bounding box over the triangles' boxes:
//  * no shared vertex: closed triangle-triangle intersection (touching counts);
//  * one shared vertex v: any common point other than v (an edge of one crossing the other, or
//    coplanar sectors at v overlapping, even along a ray);
//  * a shared edge: coplanar and folded onto each other;
//  * three shared vertices: coincident triangles.
void TriangleMesh::check_closed() const {
  if (triangles.empty()) fail("mesh is not closed: it has no triangles");
  check_indices(*this);
  for (std::size_t i = 0; i < vertices.size(); ++i)
    if (!vertices[i].allFinite()) fail("mesh vertex ", i, " is not finite: ", fmt(vertices[i]));
  const int nt = static_cast<int>(triangles.size());
  const int nv = static_cast<int>(vertices.size());

  // Degenerate triangles.
  for (int t = 0; t < nt; ++t) {
    const auto& tr = triangles[t];
    if (tr[0] == tr[1] || tr[1] == tr[2] || tr[0] == tr[2] ||
        collinear(vertices[tr[0]], vertices[tr[1]], vertices[tr[2]]))
      fail("mesh has a degenerate triangle (zero area): triangle ", t, " ", tri_text(*this, t));
  }

  // Edges: sorted by undirected key; each group must be one a->b and one b->a.
  std::vector<DirectedEdge> undirected;
  undirected.reserve(3 * static_cast<std::size_t>(nt));
  for (int t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = triangles[t][k], b = triangles[t][(k + 1) % 3];
      undirected.push_back({std::min(a, b), std::max(a, b), t});
    }
  std::sort(undirected.begin(), undirected.end());
  auto edge_text = [&](int a, int b) { return fmt(vertices[a]) + "-" + fmt(vertices[b]); };
  for (std::size_t i = 0; i < undirected.size();) {
    std::size_t j = i;
    while (j < undirected.size() && undirected[j].a == undirected[i].a && undirected[j].b == undirected[i].b) ++j;
    const int a = undirected[i].a, b = undirected[i].b;
    const std::size_t uses = j - i;
    if (uses == 1)
      fail("mesh is not closed: edge ", edge_text(a, b), " belongs to 1 triangle (triangle ", undirected[i].tri,
           "); the surface has a hole there");
    if (uses > 2)
      fail("mesh is not closed: edge ", edge_text(a, b), " belongs to ", uses, " triangles (non-manifold edge)");
    // Two uses: directions must be opposite.
    auto forward = [&](std::size_t e) {
      const auto& tr = triangles[undirected[e].tri];
      for (int k = 0; k < 3; ++k)
        if (tr[k] == a && tr[(k + 1) % 3] == b) return true;
      return false;
    };
    if (forward(i) == forward(i + 1)) {
      if (undirected[i].tri == undirected[i + 1].tri)
        fail("mesh is not closed: edge ", edge_text(a, b), " is used twice by triangle ", undirected[i].tri);
      fail("mesh is inconsistently oriented: edge ", edge_text(a, b), " is used in the same direction by triangles ",
           undirected[i].tri, " and ", undirected[i + 1].tri, " (a flipped triangle)");
    }
    i = j;
  }

  // Manifold vertices: the triangles around each vertex form one fan. Walk around each vertex
  // from triangle to triangle across the edges at that vertex.
  std::vector<DirectedEdge> directed;
  directed.reserve(3 * static_cast<std::size_t>(nt));
  for (int t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) directed.push_back({triangles[t][k], triangles[t][(k + 1) % 3], t});
  std::sort(directed.begin(), directed.end());
  auto triangle_with_edge = [&](int a, int b) {
    const auto it = std::lower_bound(directed.begin(), directed.end(), DirectedEdge{a, b, -1});
    return it->tri;  // exists: the edge check passed
  };
  {
    std::vector<int> corners_at(nv, 0);
    for (const auto& tr : triangles)
      for (int k = 0; k < 3; ++k) ++corners_at[tr[k]];
    std::vector<char> seen(3 * static_cast<std::size_t>(nt), 0);
    std::vector<char> vertex_done(nv, 0);
    for (int t0 = 0; t0 < nt; ++t0)
      for (int k0 = 0; k0 < 3; ++k0) {
        const int v = triangles[t0][k0];
        if (vertex_done[v]) continue;
        vertex_done[v] = 1;
        int count = 0, t = t0, k = k0;
        do {
          seen[3 * static_cast<std::size_t>(t) + k] = 1;
          ++count;
          const int c = triangles[t][(k + 2) % 3];  // triangle t = (v, b, c) has edge c -> v
          t = triangle_with_edge(v, c);             // the neighbour across it has v -> c
          k = triangles[t][0] == v ? 0 : (triangles[t][1] == v ? 1 : 2);
        } while (t != t0 && count <= corners_at[v]);
        if (count != corners_at[v])
          fail("mesh is not a manifold: vertex ", fmt(vertices[v]), " joins ", corners_at[v],
               " triangles that form more than one fan (surfaces touching at a point)");
      }
  }

  // Orientation: positive volume.
  const Vec3 r = reference_point(*this);
  const double vol = moments(*this, r, false).volume;
  if (!(vol > 0.0)) {
    if (vol < 0.0) fail("mesh is inside out: its signed volume ", vol, " m^3 is negative (normals point inwards)");
    fail("mesh encloses no volume (signed volume 0)");
  }

  // Self-intersection: sweep along the longest axis over the triangles' boxes.
  {
    std::vector<Vec3> lo(nt), hi(nt);
    for (int t = 0; t < nt; ++t) {
      const auto& tr = triangles[t];
      lo[t] = vertices[tr[0]].cwiseMin(vertices[tr[1]]).cwiseMin(vertices[tr[2]]);
      hi[t] = vertices[tr[0]].cwiseMax(vertices[tr[1]]).cwiseMax(vertices[tr[2]]);
    }
    const Aabb box = bounds();
    int axis = 0;
    (box.upper - box.lower).maxCoeff(&axis);
    const int ax1 = (axis + 1) % 3, ax2 = (axis + 2) % 3;
    std::vector<int> order(nt);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](int i, int j) { return lo[i][axis] != lo[j][axis] ? lo[i][axis] < lo[j][axis] : i < j; });
    auto make_tri = [&](int t, int first) {
      Tri g;
      for (int k = 0; k < 3; ++k) g.p[k] = vertices[triangles[t][(first + k) % 3]];
      return g;
    };
    for (int ii = 0; ii < nt; ++ii) {
      const int i = order[ii];
      const double reach = hi[i][axis];
      for (int jj = ii + 1; jj < nt && lo[order[jj]][axis] <= reach; ++jj) {
        const int j = order[jj];
        if (lo[j][ax1] > hi[i][ax1] || lo[i][ax1] > hi[j][ax1] || lo[j][ax2] > hi[i][ax2] || lo[i][ax2] > hi[j][ax2])
          continue;
        const auto &ti = triangles[i], &tj = triangles[j];
        int shared = 0, si = -1, sj = -1;  // position of a shared vertex in ti / tj
        int unshared_i = -1, unshared_j = -1;
        for (int a = 0; a < 3; ++a) {
          bool found = false;
          for (int b = 0; b < 3; ++b)
            if (ti[a] == tj[b]) {
              ++shared, si = a, sj = b, found = true;
            }
          if (!found) unshared_i = a;
        }
        for (int b = 0; b < 3; ++b)
          if (tj[b] != ti[0] && tj[b] != ti[1] && tj[b] != ti[2]) unshared_j = b;
        bool hit = false;
        if (shared == 0) {
          Tri a = make_tri(i, 0), b = make_tri(j, 0);
          hit = triangles_intersect(a, b);
        } else if (shared == 1) {
          Tri a = make_tri(i, si), b = make_tri(j, sj);
          hit = triangles_intersect_beyond_vertex(a, b);
        } else if (shared == 2) {
          // ti rotated so that its unshared vertex is last: (u, w, a); b is tj's unshared vertex.
          Tri a = make_tri(i, (unshared_i + 1) % 3);
          hit = triangles_fold(a, vertices[tj[unshared_j]]);
        } else {
          hit = true;  // coincident
        }
        if (hit)
          fail("mesh self-intersects: triangles ", std::min(i, j), " and ", std::max(i, j), " intersect (",
               tri_text(*this, std::min(i, j)), " and ", tri_text(*this, std::max(i, j)), ")");
      }
    }
  }

  // Shells: outward ones must lie outside every other solid, inside-out ones (cavities) inside
  // exactly one. Winding number of the other shells at a point of each shell by solid angles.
  DisjointSets sets(static_cast<std::size_t>(nv));
  for (const auto& tr : triangles) sets.unite(tr[0], tr[1]), sets.unite(tr[1], tr[2]);
  std::vector<int> comp_of_root(nv, -1);
  std::vector<int> tri_comp(nt);
  int ncomp = 0;
  for (int t = 0; t < nt; ++t) {
    const int root = sets.find(triangles[t][0]);
    if (comp_of_root[root] < 0) comp_of_root[root] = ncomp++;
    tri_comp[t] = comp_of_root[root];
  }
  if (ncomp > 1) {
    std::vector<double> cvol(ncomp, 0.0);
    std::vector<Vec3> clo(ncomp, Vec3::Constant(std::numeric_limits<double>::infinity()));
    std::vector<Vec3> chi(ncomp, Vec3::Constant(-std::numeric_limits<double>::infinity()));
    std::vector<int> first_tri(ncomp, -1);
    for (int t = 0; t < nt; ++t) {
      const int c = tri_comp[t];
      const auto& tr = triangles[t];
      const Vec3 a = vertices[tr[0]] - r, b = vertices[tr[1]] - r, cc = vertices[tr[2]] - r;
      cvol[c] += a.dot(b.cross(cc)) / 6.0;
      for (int k = 0; k < 3; ++k) {
        clo[c] = clo[c].cwiseMin(vertices[tr[k]]);
        chi[c] = chi[c].cwiseMax(vertices[tr[k]]);
      }
      if (first_tri[c] < 0) first_tri[c] = t;
    }
    std::vector<std::vector<int>> comp_tris(ncomp);
    for (int t = 0; t < nt; ++t) comp_tris[tri_comp[t]].push_back(t);
    for (int c = 0; c < ncomp; ++c) {
      const auto& tr = triangles[first_tri[c]];
      const Vec3 p = (vertices[tr[0]] + vertices[tr[1]] + vertices[tr[2]]) / 3.0;
      double winding = 0.0;
      for (int d = 0; d < ncomp; ++d) {
        if (d == c || (p.array() < clo[d].array()).any() || (p.array() > chi[d].array()).any()) continue;
        double omega = 0.0;
        for (int t : comp_tris[d]) {
          const auto& q = triangles[t];
          omega += solid_angle(vertices[q[0]] - p, vertices[q[1]] - p, vertices[q[2]] - p);
        }
        winding += omega / (4.0 * M_PI);
      }
      const long w = std::lround(winding);
      const std::string where = fmt(vertices[tr[0]]);
      if (cvol[c] > 0.0 && w != 0)
        fail("mesh has overlapping shells: the shell through vertex ", where,
             " lies inside another shell with the same orientation (nested solids)");
      if (cvol[c] < 0.0 && w != 1) {
        if (w == 0)
          fail("mesh is inside out: the shell through vertex ", where,
               " has inward normals (negative volume) but is not a cavity inside another shell");
        fail("mesh has overlapping shells: the cavity through vertex ", where,
             " lies inside more than one solid shell");
      }
    }
  }
}

}  // namespace clumpdem
