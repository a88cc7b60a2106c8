// Moving walls (docs/method.md "Moving walls"): the motions a wall can be given, its pose and
// velocity at a time in closed form, the poses placed before each contact evaluation, and the
// bound on a wall's displacement since the last neighbour rebuild.
#include <algorithm>
#include <cmath>
#include <limits>

#include "clumpdem/error.hpp"
#include "clumpdem/world.hpp"
#include "world/stages.hpp"

namespace clumpdem {

namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;

Quat slerp(const Quat& a, Quat b, double u) {
  if (a.dot(b) < 0.0) b = -b;
  return quat_mul(rotation_quat(u * rotation_between(a, b)), a);
}

}  // namespace

WallKinematics wall_kinematics_at(const WallMotion& m, double t) {
  WallKinematics k;
  const double tau = t - m.start;
  switch (m.kind) {
    case WallMotion::Kind::none:
      break;
    case WallMotion::Kind::constant:
      k.displacement = tau * m.velocity;
      k.rotation = rotation_quat(tau * m.angular_velocity);
      k.velocity = m.velocity;
      k.angular_velocity = m.angular_velocity;
      break;
    case WallMotion::Kind::vibration: {
      const double arg = kTwoPi * m.frequency * tau + m.phase;
      k.displacement = (std::sin(arg) - std::sin(m.phase)) * m.amplitude;
      k.velocity = (kTwoPi * m.frequency * std::cos(arg)) * m.amplitude;
      break;
    }
    case WallMotion::Kind::path: {
      const std::vector<double>& ts = m.times;
      if (tau <= ts.front() || ts.size() == 1) {
        k.displacement = m.displacements.front();
        k.rotation = m.rotations.front();
      } else if (tau >= ts.back()) {
        k.displacement = m.displacements.back();
        k.rotation = m.rotations.back();
      } else {
        const std::size_t i = static_cast<std::size_t>(std::upper_bound(ts.begin(), ts.end(), tau) - ts.begin()) - 1;
        const double span = ts[i + 1] - ts[i], u = (tau - ts[i]) / span;
        k.displacement = m.displacements[i] + u * (m.displacements[i + 1] - m.displacements[i]);
        k.rotation = slerp(m.rotations[i], m.rotations[i + 1], u);
        k.velocity = (m.displacements[i + 1] - m.displacements[i]) / span;
        k.angular_velocity = rotation_between(m.rotations[i], m.rotations[i + 1]) / span;
      }
      break;
    }
  }
  k.center = m.center + k.displacement;
  return k;
}

// --- World: setting motions ----------------------------------------------------------------------

void World::check_wall(int wall) const {
  if (wall < 0 || wall >= n_walls()) fail("no wall ", wall, " (the world has ", n_walls(), ")");
}

// The motion m for `wall`, from its pose now (which becomes the base pose).
void World::set_motion(int wall, WallMotion m) {
  check_wall(wall);
  if (wall_pose_place_pending()) place_walls(state_.time);
  if (model_.wall_motion.empty()) {
    model_.wall_motion.resize(n_walls());
    model_.wall_kinematics.resize(n_walls());
  }
  const int i = model_.wall_index[wall];
  if (model_.wall_is_mesh[wall]) {
    m.base_point = model_.meshes[i].position;
    m.base_orientation = model_.meshes[i].orientation;
  } else {
    m.base_point = model_.walls[i].point;
    m.base_normal = model_.walls[i].normal;
  }
  m.start = state_.time;
  model_.wall_motion[wall] = std::move(m);
  model_.any_wall_moving = std::any_of(model_.wall_motion.begin(), model_.wall_motion.end(),
                                       [](const WallMotion& w) { return w.kind != WallMotion::Kind::none; });
  // A new motion changes the kernels' tables (a moving plane takes the scalar path) and the
  // reference of the displacement bound: the lists are rebuilt.
  invalidate(Edit::wall);
}

void World::set_wall_motion(int wall, const Vec3& velocity, const Vec3& angular_velocity, const Vec3& center) {
  if (!velocity.allFinite() || !angular_velocity.allFinite() || !center.allFinite())
    fail("wall motion needs finite velocity, angular velocity and centre (got ", fmt(velocity), ", ",
         fmt(angular_velocity), ", ", fmt(center), ")");
  WallMotion m;
  m.kind = velocity.isZero(0.0) && angular_velocity.isZero(0.0) ? WallMotion::Kind::none : WallMotion::Kind::constant;
  m.velocity = velocity;
  m.angular_velocity = angular_velocity;
  m.center = center;
  set_motion(wall, std::move(m));
}

void World::set_wall_vibration(int wall, const Vec3& amplitude, double frequency, double phase) {
  if (!amplitude.allFinite() || !std::isfinite(frequency) || !(frequency >= 0.0) || !std::isfinite(phase))
    fail("wall vibration needs a finite amplitude, a finite frequency >= 0 and a finite phase (got ", fmt(amplitude),
         ", ", frequency, ", ", phase, ")");
  WallMotion m;
  m.kind = amplitude.isZero(0.0) || frequency == 0.0 ? WallMotion::Kind::none : WallMotion::Kind::vibration;
  m.amplitude = amplitude;
  m.frequency = frequency;
  m.phase = phase;
  set_motion(wall, std::move(m));
}

void World::set_wall_path(int wall, const std::vector<double>& times, const std::vector<Vec3>& displacements,
                          const std::vector<Quat>& rotations, const Vec3& center) {
  if (times.empty()) fail("wall path needs at least one knot");
  if (displacements.size() != times.size() || rotations.size() != times.size())
    fail("wall path needs as many displacements and rotations as times (got ", times.size(), " times, ",
         displacements.size(), " displacements, ", rotations.size(), " rotations)");
  if (!center.allFinite()) fail("wall path centre must be finite (got ", fmt(center), ")");
  WallMotion m;
  m.kind = WallMotion::Kind::path;
  m.center = center;
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (!std::isfinite(times[i]) || (i > 0 && !(times[i] > times[i - 1])))
      fail("wall path times must be finite and increasing (knot ", i, ": ", times[i], ")");
    if (!displacements[i].allFinite()) fail("wall path displacement ", i, " is not finite: ", fmt(displacements[i]));
    m.rotations.push_back(stages::unit_quaternion(rotations[i], "wall path rotation " + std::to_string(i)));
  }
  m.times = times;
  m.displacements = displacements;
  set_motion(wall, std::move(m));
}

WallKinematics World::wall_kinematics(int wall) const {
  check_wall(wall);
  if (!model_.wall_moving(wall)) return WallKinematics{};
  return wall_kinematics_at(model_.wall_motion[wall], state_.time);
}

// --- World: poses ----------------------------------------------------------------------------------

bool World::wall_pose_place_pending() const { return model_.any_wall_moving && placed_walls_time_ != state_.time; }

// Every moving wall at time t: its plane or frame from the base pose, and its kinematics.
void World::place_walls(double t) {
  if (!model_.any_wall_moving) return;
  for (int id = 0; id < n_walls(); ++id) {
    if (!model_.wall_moving(id)) continue;
    const WallMotion& m = model_.wall_motion[id];
    const WallKinematics k = wall_kinematics_at(m, t);
    model_.wall_kinematics[id] = k;
    const Mat3 r = quat_to_matrix(k.rotation);
    const int i = model_.wall_index[id];
    if (model_.wall_is_mesh[id]) {
      model_.meshes[i].position = k.center + r * (m.base_point - m.center);
      model_.meshes[i].orientation = quat_mul(k.rotation, m.base_orientation);
    } else {
      Wall& w = model_.walls[i];
      w.point = k.center + r * (m.base_point - m.center);
      w.normal = r * m.base_normal;
      for (int c = 0; c < 3; ++c) {
        model_.wall_data[8 * i + c] = w.point[c];
        model_.wall_data[8 * i + 3 + c] = w.normal[c];
      }
    }
  }
  placed_walls_time_ = t;
}

// The walls' kinematics at the last rebuild, and the radius about each moving wall's centre
// within which its motion matters: a mesh's farthest vertex; for a plane, the farthest sphere
// centre plus the skin (the spheres move at most half the skin before the next rebuild).
void World::note_walls_at_rebuild() {
  if (!model_.any_wall_moving) return;
  work_.rebuild_wall_kinematics = model_.wall_kinematics;
  work_.wall_reach.assign(n_walls(), 0.0);
  for (int id = 0; id < n_walls(); ++id) {
    if (!model_.wall_moving(id)) continue;
    const Vec3& c = model_.wall_kinematics[id].center;
    double reach = 0.0;
    if (model_.wall_is_mesh[id]) {
      const MeshWall& m = model_.meshes[model_.wall_index[id]];
      const Mat3 r = quat_to_matrix(m.orientation);
      for (const Vec3& v : m.vertices) reach = std::max(reach, (m.position + r * v - c).norm());
    } else {
      for (const Vec3& x : state_.sphere_position) reach = std::max(reach, (x - c).norm());
      reach += effective_skin();
    }
    work_.wall_reach[id] = reach;
  }
}

// The largest displacement of a wall point that matters since the last rebuild: |moved centre|
// + 2 sin(angle / 2) x reach, over the moving walls.
double World::wall_moved_since_rebuild() const {
  if (!model_.any_wall_moving || work_.rebuild_wall_kinematics.size() != model_.wall_kinematics.size())
    return model_.any_wall_moving ? std::numeric_limits<double>::infinity() : 0.0;
  double worst = 0.0;
  for (int id = 0; id < n_walls(); ++id) {
    if (!model_.wall_moving(id)) continue;
    const WallKinematics &now = model_.wall_kinematics[id], &then = work_.rebuild_wall_kinematics[id];
    const Quat r = quat_mul(now.rotation, quat_conj(then.rotation));
    const double chord = 2.0 * Vec3(r[1], r[2], r[3]).norm();  // 2 sin(angle / 2)
    Vec3 moved = now.center - then.center;
    // A plane that has not turned is moved only by the part along its normal (a conveyor).
    if (!model_.wall_is_mesh[id] && chord == 0.0)
      moved = moved.dot(model_.walls[model_.wall_index[id]].normal) * model_.walls[model_.wall_index[id]].normal;
    worst = std::max(worst, moved.norm() + chord * work_.wall_reach[id]);
  }
  return worst;
}

}  // namespace clumpdem
