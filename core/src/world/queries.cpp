// Queries of the state: energies, the active contacts, the state hash.
#include "clumpdem/error.hpp"
#include "clumpdem/world.hpp"
#include "world/stages.hpp"

namespace clumpdem {

using stages::key_first;
using stages::key_second;

std::uint64_t World::state_hash() const {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a, 64 bits
  auto add = [&](const void* p, std::size_t bytes) {
    const unsigned char* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < bytes; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  auto add_all = [&](const auto& v) {
    if (!v.empty()) add(v.data(), v.size() * sizeof(v[0]));
  };
  add(&state_.time, sizeof state_.time);
  add(&state_.steps, sizeof state_.steps);
  add_all(state_.position);
  add_all(state_.orientation);
  add_all(state_.velocity);
  add_all(state_.angular_momentum);
  add_all(state_.image);
  for (const PairList* l : {&state_.sphere_pairs, &state_.wall_pairs, &state_.mesh_contacts.list}) {
    add_all(l->key);
    add_all(l->touching);
    add_all(l->xi);
    add_all(l->rolling);
    add_all(l->twisting);
  }
  return h;
}

void cell_positions(const WorldModel& model, const WorldState& state, std::vector<Vec3>& position,
                    std::vector<std::array<int, 3>>* image) {
  const std::size_t n = state.position.size();
  position = state.position;
  if (image) image->assign(n, {0, 0, 0});
  if (!model.periodic.any()) return;
  for (std::size_t b = 0; b < n; ++b) {
    std::array<int, 3> cells;
    position[b] = model.periodic.wrap(state.position[b], &cells);
    if (image)
      for (int a = 0; a < 3; ++a) (*image)[b][a] = (b < state.image.size() ? state.image[b][a] : 0) + cells[a];
  }
}

const std::vector<Vec3>& World::body_position() const {
  if (!model_.periodic.any()) return state_.position;
  cell_positions(model_, state_, cell_position_);
  return cell_position_;
}

std::vector<std::array<int, 3>> World::body_image() const {
  std::vector<Vec3> position;
  std::vector<std::array<int, 3>> image;
  cell_positions(model_, state_, position, &image);
  return image;
}

double World::kinetic_energy() const {
  double e = 0.0;
  for (int b = 0; b < n_bodies(); ++b)
    e += 0.5 * model_.templates[model_.body_template[b]]->mass() * state_.velocity[b].squaredNorm() +
         0.5 * body_angular_velocity()[b].dot(state_.angular_momentum[b]);
  return e;
}

double World::potential_energy() const {
  double e = 0.0;
  for (int b = 0; b < n_bodies(); ++b)
    e -= model_.templates[model_.body_template[b]]->mass() * model_.gravity.dot(state_.position[b]);
  return e;
}

// Normal and overlap are recomputed from the member positions, which have not moved since
// the forces were evaluated (the second half kick changes velocities only).
std::vector<ContactRecord> World::contacts() const {
  // Counted first: the records are reserved at once, not grown by doubling (a record is 104
  // bytes, and doubling would hold up to three times the final array at its last growth).
  std::size_t n_touching = 0;
  for (std::uint8_t t : state_.sphere_pairs.touching) n_touching += t != 0;
  for (std::uint8_t t : state_.wall_pairs.touching) n_touching += t != 0;
  n_touching += state_.mesh_contacts.size();
  std::vector<ContactRecord> out;
  out.reserve(n_touching);
  for (std::size_t k = 0; k < state_.sphere_pairs.size(); ++k) {
    if (!state_.sphere_pairs.touching[k]) continue;
    const int i = key_first(state_.sphere_pairs.key[k]), j = key_second(state_.sphere_pairs.key[k]);
    const int a = model_.sphere_body[i], b = model_.sphere_body[j];
    const Vec3 d = state_.seen(model_, k, state_.sphere_position[j]) - state_.sphere_position[i];
    const double dist = d.norm();
    const Vec3 n = dist > 0.0 ? Vec3(d / dist) : Vec3::UnitZ();
    const double overlap = model_.sphere_radius[i] + model_.sphere_radius[j] - dist;
    const Vec3 point = state_.sphere_position[i] + (model_.sphere_radius[i] - 0.5 * overlap) * n;
    out.push_back(ContactRecord{a, b, i - model_.body_first_sphere[a], j - model_.body_first_sphere[b], -1, point, -n,
                                overlap, -state_.sphere_pairs.force[k]});
    if (state_.sphere_pairs.extended) {  // the couples on a are the opposite of those on b
      const Vec3& twisting = state_.sphere_pairs.twisting_couple[k];
      out.back().rolling_torque = twisting - state_.sphere_pairs.couple[k];
      out.back().twisting_torque = -twisting;
      out.back().cohesion_force = state_.sphere_pairs.cohesion[k];
    }
  }
  for (std::size_t k = 0; k < state_.wall_pairs.size(); ++k) {
    if (!state_.wall_pairs.touching[k]) continue;
    const int s = key_first(state_.wall_pairs.key[k]), w = key_second(state_.wall_pairs.key[k]),
              a = model_.sphere_body[s];
    const Wall& wall = model_.walls[w];
    const double overlap = model_.sphere_radius[s] - (state_.sphere_position[s] - wall.point).dot(wall.normal);
    const Vec3 point = state_.sphere_position[s] - (model_.sphere_radius[s] - 0.5 * overlap) * wall.normal;
    out.push_back(ContactRecord{a, -1, s - model_.body_first_sphere[a], -1, model_.plane_wall_id[w], point, wall.normal,
                                overlap, state_.wall_pairs.force[k]});
    if (state_.wall_pairs.extended) {
      out.back().rolling_torque = state_.wall_pairs.couple[k] - state_.wall_pairs.twisting_couple[k];
      out.back().twisting_torque = state_.wall_pairs.twisting_couple[k];
      out.back().cohesion_force = state_.wall_pairs.cohesion[k];
    }
  }
  // Mesh contacts: as evaluated (every one kept touches).
  const MeshContacts& mc = state_.mesh_contacts;
  for (std::size_t k = 0; k < mc.size(); ++k) {
    const int s = key_first(mc.list.key[k]), m = key_second(mc.list.key[k]), a = model_.sphere_body[s];
    out.push_back(ContactRecord{a, -1, s - model_.body_first_sphere[a], -1, model_.mesh_wall_id[m], mc.point[k],
                                mc.normal[k], mc.overlap[k], mc.list.force[k]});
    if (mc.list.extended) {
      out.back().rolling_torque = mc.list.couple[k] - mc.list.twisting_couple[k];
      out.back().twisting_torque = mc.list.twisting_couple[k];
      out.back().cohesion_force = mc.list.cohesion[k];
    }
  }
  return out;
}

// Sums over the walls' contacts in list order (deterministic): the planes' touching pairs, then
// the mesh contacts.
void wall_loads(const WorldModel& model, const WorldState& state, std::vector<Vec3>& force, std::vector<Vec3>& torque) {
  force.assign(model.n_walls(), Vec3::Zero());
  torque.assign(model.n_walls(), Vec3::Zero());
  const PairList& wp = state.wall_pairs;
  for (std::size_t k = 0; k < wp.size(); ++k) {
    if (!wp.touching[k]) continue;
    const int s = key_first(wp.key[k]), w = key_second(wp.key[k]), id = model.plane_wall_id[w];
    const Wall& wall = model.walls[w];
    const double r = model.sphere_radius[s];
    const double overlap = r - (state.sphere_position[s] - wall.point).dot(wall.normal);
    const Vec3 point = state.sphere_position[s] - (r - 0.5 * overlap) * wall.normal;
    force[id] -= wp.force[k];
    torque[id] -= point.cross(wp.force[k]);
    if (wp.extended) torque[id] -= wp.couple[k];
  }
  const MeshContacts& mc = state.mesh_contacts;
  for (std::size_t k = 0; k < mc.size(); ++k) {
    const int id = model.mesh_wall_id[key_second(mc.list.key[k])];
    force[id] -= mc.list.force[k];
    torque[id] -= mc.point[k].cross(mc.list.force[k]);
    if (mc.list.extended) torque[id] -= mc.list.couple[k];
  }
}

Vec3 World::wall_force(int wall) const {
  check_wall(wall);
  std::vector<Vec3> f, t;
  wall_loads(model_, state_, f, t);
  return f[wall];
}

Vec3 World::wall_torque(int wall, const Vec3& about) const {
  check_wall(wall);
  if (!about.allFinite()) fail("wall_torque needs a finite point (got ", fmt(about), ")");
  std::vector<Vec3> f, t;
  wall_loads(model_, state_, f, t);
  return t[wall] - about.cross(f[wall]);
}

// The same contacts as contacts(), counted: touching pairs, sphere pairs of one body left out.
ContactCounts World::count_contacts() const {
  ContactCounts c;
  for (std::size_t k = 0; k < state_.sphere_pairs.size(); ++k)
    if (state_.sphere_pairs.touching[k] && model_.sphere_body[key_first(state_.sphere_pairs.key[k])] !=
                                               model_.sphere_body[key_second(state_.sphere_pairs.key[k])])
      ++c.sphere_sphere;
  for (std::size_t k = 0; k < state_.wall_pairs.size(); ++k)
    if (state_.wall_pairs.touching[k]) ++c.sphere_wall;
  c.sphere_wall += static_cast<long>(state_.mesh_contacts.size());
  return c;
}

}  // namespace clumpdem
