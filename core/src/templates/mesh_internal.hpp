// Private to the mesh files (core/src/templates/mesh*.cpp), not installed: the exact
// predicates and triangle tests (mesh_predicates.cpp) and the measures (mesh.cpp) that the
// reading, checking and voxelising files share.
#pragma once

#include "clumpdem/mesh.hpp"

namespace clumpdem::mesh_internal {

// Exact predicates and triangle tests (mesh_predicates.cpp).
inline int sgn(double v) { return v > 0.0 ? 1 : (v < 0.0 ? -1 : 0); }
int orient2d(double ax, double ay, double bx, double by, double cx, double cy);
int orient3d(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);
bool collinear(const Vec3& a, const Vec3& b, const Vec3& c);
int drop_axis(const Vec3& a, const Vec3& b, const Vec3& c);

// A triangle of the intersection tests: its corners, and the axis its in-plane tests drop.
struct Tri {
  Vec3 p[3];
  int axis = -1;  // projection axis for in-plane tests, computed on demand
  int plane_axis() {
    if (axis < 0) axis = drop_axis(p[0], p[1], p[2]);
    return axis;
  }
};

bool triangles_intersect(Tri& a, Tri& b);
bool triangles_intersect_beyond_vertex(Tri& t1, Tri& t2);
bool triangles_fold(Tri& t1, const Vec3& b);

// Measures (mesh.cpp).
void check_indices(const TriangleMesh& m);
// Volume, first and second moments of the solid relative to a reference point (moments()).
struct Moments {
  double volume = 0.0;
  Vec3 first = Vec3::Zero();
  Mat3 second = Mat3::Zero();
};
Moments moments(const TriangleMesh& m, const Vec3& r, bool want_second);
Vec3 reference_point(const TriangleMesh& m);

}  // namespace clumpdem::mesh_internal
