// The World's wall bindings (walls.hpp): meshes from files or arrays with their midphase, wall
// motions, loads and poses. docs/python-api.md "Walls", "Moving walls".
#include "walls.hpp"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "clumpdem/error.hpp"
#include "clumpdem/mesh.hpp"
#include "handoff.hpp"
#include "vector_caster.hpp"

namespace py = pybind11;
using namespace clumpdem;
using py_arrays::to_points;

namespace {

// A wall id, or a sequence of them (a box's six).
std::vector<int> wall_ids(const py::object& wall) {
  if (py::isinstance<py::int_>(wall)) return {wall.cast<int>()};
  std::vector<int> out;
  for (const py::handle& h : wall) out.push_back(h.cast<int>());
  if (out.empty()) fail("wall: an id or a non-empty sequence of ids");
  return out;
}

// A periodic axis: 'x', 'y', 'z' or 0, 1, 2.
int periodic_axis(const py::object& axis) {
  if (py::isinstance<py::str>(axis)) {
    const std::string a = axis.cast<std::string>();
    if (a == "x" || a == "y" || a == "z") return a[0] - 'x';
    fail("periodic axis must be 'x', 'y' or 'z' (or 0, 1, 2) (got '", a, "')");
  }
  if (py::isinstance<py::int_>(axis)) return axis.cast<int>();
  fail("periodic axis must be 'x', 'y' or 'z' (or 0, 1, 2)");
}

}  // namespace

void bind_walls(py::class_<World>& world) {
  world
      .def(
          "add_mesh",
          [](World& w, std::optional<std::string> path, std::optional<py::object> vertices,
             std::optional<py::object> triangles, const Material& material, double scale, Vec3 position,
             Quat orientation, bool one_sided, const std::string& midphase) {
            std::shared_ptr<MeshMidphase> mid;
            if (midphase == "bullet")
              mid = handoff::take<std::shared_ptr<MeshMidphase>>(
                  handoff::plugin("_bullet").attr("make_mesh_midphase")(), handoff::mesh_midphase);
            else if (midphase != "brute_force")
              fail("unknown mesh midphase '", midphase, "' (choose 'bullet' or 'brute_force')");
            TriangleMesh mesh;
            if (path) {
              if (vertices || triangles) fail("add_mesh takes a path or vertices= and triangles=, not both");
              mesh = TriangleMesh::read(*path);
            } else {
              if (!vertices || !triangles) fail("add_mesh needs a path, or both vertices= and triangles=");
              mesh.vertices = to_points(
                  py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(*vertices), "mesh vertices");
              const auto t = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(*triangles);
              if (!t || t.ndim() != 2 || t.shape(1) != 3) fail("mesh triangles must be an (n, 3) integer array");
              for (py::ssize_t i = 0; i < t.shape(0); ++i) {
                std::array<int, 3> tri{};
                for (int k = 0; k < 3; ++k) {
                  const std::int64_t v = t.at(i, k);
                  if (v < 0 || v >= static_cast<std::int64_t>(mesh.vertices.size()))
                    fail("mesh triangle ", i, " has vertex index ", v, " out of range [0, ", mesh.vertices.size(), ")");
                  tri[k] = static_cast<int>(v);
                }
                mesh.triangles.push_back(tri);
              }
            }
            return w.add_mesh(mesh, material, scale, position, orientation, one_sided, std::move(mid));
          },
          py::arg("path") = py::none(), py::kw_only(), py::arg("vertices") = py::none(),
          py::arg("triangles") = py::none(), py::arg("material"), py::arg("scale") = 1.0,
          py::arg("position") = Vec3::Zero(), py::arg("orientation") = quat_identity(), py::arg("one_sided") = false,
          py::arg("midphase") = "bullet",
          "A triangle-mesh wall from an STL (ASCII or binary) or OBJ file, or from vertices (n, 3) and "
          "triangles (m, 3); vertices times scale, in a frame at position with orientation (w, x, y, z). "
          "Open surfaces allowed; two-sided unless one_sided (contacts only on the side of the triangles' "
          "normals). midphase: 'bullet' (Bullet's bounding-volume tree, the default) or 'brute_force' (every "
          "triangle tested; the same contacts). Returns the wall id (docs/python-api.md \"Walls\").")
      .def_property_readonly("n_walls", &World::n_walls, "walls (planes and meshes) in the world")
      .def(
          "set_wall_motion",
          [](World& w, const py::object& wall, Vec3 velocity, Vec3 angular_velocity, Vec3 center) {
            for (int id : wall_ids(wall)) w.set_wall_motion(id, velocity, angular_velocity, center);
          },
          py::arg("wall"), py::kw_only(), py::arg("velocity") = Vec3::Zero(),
          py::arg("angular_velocity") = Vec3::Zero(), py::arg("center") = Vec3::Zero(),
          "Rigid motion of a wall (an id, or a sequence of ids such as a box's six) from its pose now: velocity "
          "(m/s) of the point center (m) and angular velocity (rad/s) about it; zeros stop it "
          "(docs/python-api.md \"Moving walls\").")
      .def(
          "set_wall_vibration",
          [](World& w, const py::object& wall, Vec3 amplitude, double frequency, double phase) {
            for (int id : wall_ids(wall)) w.set_wall_vibration(id, amplitude, frequency, phase);
          },
          py::arg("wall"), py::kw_only(), py::arg("amplitude"), py::arg("frequency"), py::arg("phase") = 0.0,
          "Sinusoidal vibration from the pose now: displacement amplitude * (sin(2 pi f tau + phase) - sin(phase)).")
      .def(
          "set_wall_path",
          [](World& w, const py::object& wall, std::vector<double> times, const py::object& displacements,
             const py::object& rotations, Vec3 center) {
            const std::vector<Vec3> d =
                to_points(py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(displacements),
                          "wall path displacements");
            std::vector<Quat> q;
            if (rotations.is_none()) {
              q.assign(times.size(), quat_identity());
            } else {
              const auto r = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(rotations);
              if (!r || r.ndim() != 2 || r.shape(1) != 4)
                fail("wall path rotations must be an (n, 4) array (w, x, y, z)");
              for (py::ssize_t i = 0; i < r.shape(0); ++i)
                q.emplace_back(r.at(i, 0), r.at(i, 1), r.at(i, 2), r.at(i, 3));
            }
            for (int id : wall_ids(wall)) w.set_wall_path(id, times, d, q, center);
          },
          py::arg("wall"), py::kw_only(), py::arg("times"), py::arg("displacements"), py::arg("rotations") = py::none(),
          py::arg("center") = Vec3::Zero(),
          "Piecewise-linear motion from the pose now: at times tau_i (s, increasing) the displacement d_i (m) and "
          "rotation q_i ((w, x, y, z), about center), linear and slerp between, held outside.")
      .def(
          "wall_kinematics",
          [](const World& w, int wall) {
            const WallKinematics k = w.wall_kinematics(wall);
            py::dict d;
            d["displacement"] = k.displacement;
            d["rotation"] = k.rotation;
            d["velocity"] = k.velocity;
            d["angular_velocity"] = k.angular_velocity;
            d["center"] = k.center;
            return d;
          },
          py::arg("wall"), "the wall's motion now: displacement and rotation from its base pose, velocity, ...")
      .def(
          "wall_pose",
          [](const World& w, int wall) {
            w.check_wall(wall);
            py::dict d;
            const auto& ids = w.mesh_wall_ids();
            const auto it = std::find(ids.begin(), ids.end(), wall);
            if (it != ids.end()) {
              const MeshWall& m = w.meshes()[it - ids.begin()];
              d["position"] = m.position;
              d["orientation"] = m.orientation;
            } else {
              const auto& pids = w.plane_wall_ids();
              const Wall& p = w.walls()[std::find(pids.begin(), pids.end(), wall) - pids.begin()];
              d["point"] = p.point;
              d["normal"] = p.normal;
            }
            return d;
          },
          py::arg("wall"), "a plane's point and normal, or a mesh's frame (position, orientation), now");

  // Periodic boundaries (docs/python-api.md "Periodic boundaries").
  world
      .def(
          "set_periodic",
          [](World& w, const py::object& axis, double lower, double upper) {
            w.set_periodic(periodic_axis(axis), lower, upper);
          },
          py::kw_only(), py::arg("axis"), py::arg("lower"), py::arg("upper"),
          "the cell lower <= x_axis < upper repeats along axis 'x', 'y' or 'z' (or 0, 1, 2), m")
      .def(
          "clear_periodic", [](World& w, const py::object& axis) { w.clear_periodic(periodic_axis(axis)); },
          py::arg("axis"), "ends the periodic boundaries along the axis")
      .def_property_readonly(
          "periodic",
          [](const World& w) {
            py::dict d;
            const PeriodicCell& c = w.periodic();
            for (int a = 0; a < 3; ++a)
              if (c.on[a]) d[py::str(std::string(1, static_cast<char>('x' + a)))] = py::make_tuple(c.lower[a], c.upper[a]);
            return d;
          },
          "{axis: (lower, upper)} of the periodic axes, m")
      .def_property_readonly(
          "body_image",
          [](const World& w) {
            const auto image = w.body_image();
            py::array_t<std::int64_t> out({static_cast<py::ssize_t>(image.size()), py::ssize_t{3}});
            auto o = out.mutable_unchecked<2>();
            for (std::size_t b = 0; b < image.size(); ++b)
              for (int a = 0; a < 3; ++a) o(b, a) = image[b][a];
            return out;
          },
          "(N, 3) int: the periodic cells each body has crossed; unwrapped position = body_position + "
          "body_image * cell lengths (copy)");
}
