// The scene: materials and interactions, walls, bodies, external loads, the broadphase; what an
// edit makes stale (World::invalidate()); the interaction table compiled (check_scene()).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "clumpdem/contact_law.hpp"
#include "clumpdem/error.hpp"
#include "clumpdem/world.hpp"
#include "../sphere_kernels.hpp"
#include "world/stages.hpp"

namespace clumpdem {

using stages::any_bits;

// Normalised; where |q|^2 would overflow or underflow, after scaling by the largest component
// first (the plain division otherwise).
Quat stages::unit_quaternion(const Quat& q, const std::string& what) {
  const double q_max = q.cwiseAbs().maxCoeff();
  if (!q.allFinite() || !(q_max > 0.0))
    fail(what, " must be a finite, non-zero quaternion (got (", q[0], ", ", q[1], ", ", q[2], ", ", q[3], "))");
  const bool moderate = q_max > 1e-150 && q_max < 1e150;
  const Quat scaled = moderate ? q : Quat(q / q_max);
  return scaled / scaled.norm();
}

// What an edit of the scene makes stale, decided here only:
//   interaction  the compiled table and its check, the neighbour lists (the kernels' blocks
//                index the table's layout; the lists hold extended history as the table asks),
//                the forces;
//   wall, body   the same (which material pairs must have interactions, the lists, the
//                kernels' wall and body tables);
//   removal      bodies removed that touched no remaining body (remove_bodies()): the table's
//                check and the lists; the forces of the remaining bodies hold;
//   broadphase   the neighbour lists;
//   load         the forces.
void World::invalidate(Edit edit) {
  if (edit == Edit::interaction || edit == Edit::wall || edit == Edit::body || edit == Edit::removal)
    scene_checked_ = false;
  if (edit != Edit::load) neighbors_valid_ = false;
  if (edit != Edit::broadphase && edit != Edit::removal) forces_valid_ = false;
  // The step and skin writers see (prepare() sets them again before every run).
  model_.dt = dt();
  model_.skin = effective_skin();
}

int World::material_index(const Material& m) {
  if (m.id == 0) fail("material was not made with Material::make");
  for (std::size_t i = 0; i < model_.materials.size(); ++i)
    if (model_.materials[i].id == m.id) return static_cast<int>(i);
  model_.materials.push_back(m);
  return static_cast<int>(model_.materials.size()) - 1;
}

void World::set_interaction(const Material& a, const Material& b, const Interaction& interaction) {
  if (a.is_rigid() && b.is_rigid())
    fail("materials '", a.name, "' and '", b.name, "' are both rigid: no contact between them can occur");
  interaction.validate();
  int ia = material_index(a), ib = material_index(b);
  if (ia > ib) std::swap(ia, ib);
  model_.interactions[{ia, ib}] = interaction;
  invalidate(Edit::interaction);
}

// A plane must be parallel to every periodic axis (it is not repeated with the cell).
void World::check_plane_periodic(const Vec3& normal) const {
  static const char* const names[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a)
    if (model_.periodic.on[a] && std::abs(normal[a]) > 1e-12)
      fail("a plane with normal ", fmt(normal), " is not parallel to the periodic axis ", names[a],
           ": planes are not repeated with the cell (use a normal with zero ", names[a], " component)");
}

void World::set_periodic(int axis, double lower, double upper) {
  if (axis < 0 || axis > 2) fail("periodic axis must be 0, 1 or 2 (x, y, z) (got ", axis, ")");
  if (!std::isfinite(lower) || !std::isfinite(upper) || !(lower < upper))
    fail("periodic cell needs finite lower < upper (got ", lower, ", ", upper, ")");
  PeriodicCell cell = model_.periodic;
  cell.on[axis] = true;
  cell.lower[axis] = lower;
  cell.upper[axis] = upper;
  std::swap(cell, model_.periodic);
  try {
    for (const Wall& w : model_.walls) check_plane_periodic(w.normal);
  } catch (...) {
    std::swap(cell, model_.periodic);
    throw;
  }
  invalidate(Edit::wall);
}

void World::clear_periodic(int axis) {
  if (axis < 0 || axis > 2) fail("periodic axis must be 0, 1 or 2 (x, y, z) (got ", axis, ")");
  model_.periodic.on[axis] = false;
  invalidate(Edit::wall);
}

int World::add_plane(const Vec3& point, const Vec3& normal, const Material& material) {
  // A finite point and a non-zero finite normal.
  if (!point.allFinite()) fail("plane point must be finite (got ", fmt(point), ")");
  if (!normal.allFinite() || !(normal.norm() > 0.0))
    fail("plane normal must be finite and non-zero (got ", fmt(normal), ")");
  Wall w{point, normal / normal.norm(), 0};
  check_plane_periodic(w.normal);
  // Every existing body must be on the inner side.
  for (int s = 0; s < n_spheres(); ++s)
    if ((state_.sphere_position[s] - w.point).dot(w.normal) <= 0.0)
      fail("body ", model_.sphere_body[s], " (sphere centre ", fmt(state_.sphere_position[s]),
           ") would lie outside the plane through ", fmt(point), " with inward normal ", fmt(w.normal));
  w.material = material_index(material);
  model_.walls.push_back(w);
  return register_wall(false, static_cast<int>(model_.walls.size()) - 1);
}

// The next wall id for the plane or mesh just appended at `index`: the id tables, an empty
// motion once some wall has one.
int World::register_wall(bool mesh, int index) {
  const int id = model_.n_walls();
  (mesh ? model_.mesh_wall_id : model_.plane_wall_id).push_back(id);
  model_.wall_is_mesh.push_back(mesh ? 1 : 0);
  model_.wall_index.push_back(index);
  if (!model_.wall_motion.empty()) {
    model_.wall_motion.emplace_back();
    model_.wall_kinematics.emplace_back();
  }
  invalidate(Edit::wall);
  return id;
}

int World::add_mesh(const TriangleMesh& mesh, const Material& material, double scale, const Vec3& position,
                    const Quat& orientation, bool one_sided, std::shared_ptr<MeshMidphase> midphase) {
  if (material.id == 0) fail("material was not made with Material::make");
  MeshWall w = stages::make_mesh_wall(mesh, scale, position, orientation, 0, one_sided, std::move(midphase));
  w.material = material_index(material);
  model_.meshes.push_back(std::move(w));
  return register_wall(true, static_cast<int>(model_.meshes.size()) - 1);
}

int World::add_box(const Vec3& lower, const Vec3& upper, const Material& material) {
  if (!lower.allFinite() || !upper.allFinite() || !(lower.array() < upper.array()).all())
    fail("box needs finite corners with lower < upper on every axis (got ", fmt(lower), " and ", fmt(upper), ")");
  // Validate all six planes against the bodies before adding any, so a failure changes nothing.
  for (int s = 0; s < n_spheres(); ++s) {
    const Vec3& c = state_.sphere_position[s];
    if (!((c.array() > lower.array()).all() && (c.array() < upper.array()).all()))
      fail("body ", model_.sphere_body[s], " (sphere centre ", fmt(c), ") would lie outside the box ", fmt(lower),
           " - ", fmt(upper));
  }
  const int first = model_.n_walls();
  for (int axis = 0; axis < 3; ++axis) {
    const Vec3 n = Vec3::Unit(axis);
    add_plane(lower, n, material);
    add_plane(upper, -n, material);
  }
  return first;
}

int World::add_body(const TemplatePtr& tmpl, const Vec3& position, const Quat& orientation, const Vec3& velocity,
                    const Vec3& angular_velocity) {
  // Input: a template, finite state, a non-zero orientation quaternion.
  if (!tmpl) fail("add_body needs a template");
  if (!position.allFinite()) fail("body position must be finite (got ", fmt(position), ")");
  if (!velocity.allFinite()) fail("body velocity must be finite (got ", fmt(velocity), ")");
  if (!angular_velocity.allFinite()) fail("body angular velocity must be finite (got ", fmt(angular_velocity), ")");
  const Quat q = stages::unit_quaternion(orientation, "body orientation");
  const Mat3 r = quat_to_matrix(q);
  const int body = n_bodies();

  // Member spheres in the world; all must lie inside every wall, checked before anything changes.
  std::vector<Vec3> centers;
  for (const Vec3& c : tmpl->sphere_centers()) centers.push_back(position + r * c);
  for (std::size_t k = 0; k < centers.size(); ++k)
    for (std::size_t w = 0; w < model_.walls.size(); ++w)
      if ((centers[k] - model_.walls[w].point).dot(model_.walls[w].normal) <= 0.0)
        fail("body ", body, " at ", fmt(position), ": sphere ", k, " (centre ", fmt(centers[k]), ") lies outside wall ",
             w, " (plane through ", fmt(model_.walls[w].point), " with inward normal ", fmt(model_.walls[w].normal),
             ")");

  // Template (shared by id) and its material.
  int ti = -1;
  for (std::size_t i = 0; i < model_.templates.size(); ++i)
    if (model_.templates[i]->id() == tmpl->id()) ti = static_cast<int>(i);
  if (ti < 0) {
    const int mi = material_index(tmpl->material());
    model_.templates.push_back(tmpl);
    model_.template_material.push_back(mi);
    // Midphase tree and the member overlap lists (a tree self-query without margin).
    TemplateMidphase mid{SphereTree(tmpl->sphere_centers(), tmpl->sphere_radii()), {}, {}};
    const int n = tmpl->n_spheres();
    std::vector<std::pair<int, int>> self;
    if (n > 1) mid.tree.query_pairs(mid.tree, Mat3::Identity(), Vec3::Zero(), 0.0, self);
    std::sort(self.begin(), self.end());
    mid.overlap_first.assign(n + 1, 0);
    for (const auto& [i, k] : self)
      if (i != k) {
        mid.overlap.push_back(k);
        ++mid.overlap_first[i + 1];
      }
    for (int i = 0; i < n; ++i) mid.overlap_first[i + 1] += mid.overlap_first[i];
    model_.template_midphase.push_back(std::move(mid));
    double center_radius = 0.0;
    for (const Vec3& c : tmpl->sphere_centers()) center_radius = std::max(center_radius, c.norm());
    model_.template_center_radius.push_back(center_radius);
    ti = static_cast<int>(model_.templates.size()) - 1;
  }

  // Body state; L = R I~ R^T w.
  model_.body_template.push_back(ti);
  state_.position.push_back(position);
  state_.orientation.push_back(q);
  state_.velocity.push_back(velocity);
  state_.angular_momentum.push_back(r * tmpl->principal_inertia().cwiseProduct(r.transpose() * angular_velocity));
  body_angular_velocity();  // brings the derived w of the existing bodies up to date
  state_.angular_velocity_cache.push_back(angular_velocity);
  state_.force.push_back(Vec3::Zero());
  state_.torque.push_back(Vec3::Zero());
  if (!state_.external_force.empty()) {  // the external loads are stored (set_external_load())
    state_.external_force.push_back(Vec3::Zero());
    state_.external_torque.push_back(Vec3::Zero());
  }
  model_.body_first_sphere.push_back(n_spheres());
  if (!model_.body_frozen.empty()) model_.body_frozen.push_back(0);
  work_.rebuild_position.push_back(position);
  state_.contact_velocity.push_back(velocity);
  state_.contact_angular_velocity.push_back(angular_velocity);
  const Vec3& inertia = tmpl->principal_inertia();
  const double center_radius = model_.template_center_radius[ti];
  model_.body_inv_mass.push_back(1.0 / tmpl->mass());
  model_.body_inv_inertia.push_back(1.0 / inertia[0]);
  model_.body_isotropic.push_back(inertia[0] == inertia[1] && inertia[1] == inertia[2]);
  model_.body_plain_sphere.push_back(tmpl->n_spheres() == 1 && center_radius == 0.0);
  // The orientations at the last rebuild are kept once a body has members off its COM (the
  // only bodies whose displacement bound reads them).
  if (!work_.rebuild_orientation.empty())
    work_.rebuild_orientation.push_back(q);
  else if (center_radius > 0.0)
    work_.rebuild_orientation = state_.orientation;
  for (std::size_t k = 0; k < centers.size(); ++k) {
    state_.sphere_position.push_back(centers[k]);
    model_.sphere_radius.push_back(tmpl->sphere_radii()[k]);
    model_.sphere_body.push_back(body);
    model_.sphere_material.push_back(model_.template_material[ti]);
    model_.min_sphere_radius = std::min(model_.min_sphere_radius, tmpl->sphere_radii()[k]);
  }
  invalidate(Edit::body);
  return body;
}

namespace {

// v cut to the entries whose keep[i] is set (order kept); a vector of another size (an array not
// held, e.g. empty) is left as it is.
template <class T>
void compact(std::vector<T>& v, const std::vector<std::uint8_t>& keep) {
  if (v.size() != keep.size()) return;
  std::size_t e = 0;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (keep[i]) v[e++] = v[i];
  v.resize(e);
}

// The slots of a pair list whose key `renumber` maps to a new key (kUnused: dropped), every
// array held compacted alike; the keys' order is kept (the renumbering is increasing).
constexpr std::uint64_t kUnused = ~std::uint64_t{0};
template <class F>
std::vector<std::uint8_t> compact_list(PairList& l, F renumber) {
  std::vector<std::uint8_t> keep(l.size());
  std::vector<std::uint64_t> keys;
  for (std::size_t k = 0; k < l.size(); ++k) {
    const std::uint64_t nk = renumber(l.key[k]);
    keep[k] = nk != kUnused;
    if (keep[k]) keys.push_back(nk);
  }
  l.key.swap(keys);
  compact(l.xi, keep);
  compact(l.force, keep);
  compact(l.touching, keep);
  compact(l.rolling, keep);
  compact(l.couple, keep);
  compact(l.twisting_couple, keep);
  compact(l.twisting, keep);
  compact(l.cohesion, keep);
  return keep;
}

}  // namespace

std::vector<int> World::remove_bodies(const std::vector<int>& ids) {
  const int n = n_bodies();
  // Checked before anything changes.
  std::vector<std::uint8_t> keep_body(n, 1);
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const int b = ids[k];
    if (b < 0 || b >= n)
      fail("remove_bodies: no body ", b, " (entry ", k, " of the ids; the world has ", n, " bodies)");
    if (!keep_body[b]) fail("remove_bodies: body ", b, " is given more than once (entry ", k, " of the ids)");
    keep_body[b] = 0;
  }
  for (const WriterEntry& w : writers_)
    if (w.begun)
      fail("remove_bodies: a writer has begun, and its scene is fixed; call close_writers() first (",
           ids.size(), " bodies were to be removed)");
  std::vector<int> new_body(n, -1);
  for (int b = 0, e = 0; b < n; ++b)
    if (keep_body[b]) new_body[b] = e++;
  if (ids.empty()) return new_body;

  // Per sphere: kept, and its new index.
  const int ns = n_spheres();
  std::vector<std::uint8_t> keep_sphere(ns);
  std::vector<int> new_sphere(ns, -1);
  for (int s = 0, e = 0; s < ns; ++s) {
    keep_sphere[s] = keep_body[model_.sphere_body[s]];
    if (keep_sphere[s]) new_sphere[s] = e++;
  }
  // Whether a removed body touched a remaining one at the last evaluation (their forces then
  // include it, and are evaluated again).
  bool touched = false;
  const PairList& sp = state_.sphere_pairs;
  for (std::size_t k = 0; k < sp.size() && !touched; ++k)
    touched = sp.touching[k] && keep_sphere[stages::key_first(sp.key[k])] != keep_sphere[stages::key_second(sp.key[k])];

  // The contact history, renumbered: sphere pairs by both spheres, wall and mesh pairs by the first.
  using stages::key_first;
  using stages::key_second;
  using stages::pair_key;
  auto sphere_pair = [&](std::uint64_t key) {
    const int i = key_first(key), j = key_second(key);
    return keep_sphere[i] && keep_sphere[j] ? pair_key(new_sphere[i], new_sphere[j]) : kUnused;
  };
  auto sphere_wall = [&](std::uint64_t key) {
    const int s = key_first(key);
    return keep_sphere[s] ? pair_key(new_sphere[s], key_second(key)) : kUnused;
  };
  // Periodic boundaries: the sphere pairs' images (per slot) go with them.
  compact(state_.sphere_pair_image, compact_list(state_.sphere_pairs, sphere_pair));
  compact_list(state_.wall_pairs, sphere_wall);
  {
    MeshContacts& mc = state_.mesh_contacts;
    std::vector<std::uint8_t> keep(mc.size());
    for (std::size_t k = 0; k < mc.size(); ++k) keep[k] = keep_sphere[key_first(mc.list.key[k])];
    compact_list(mc.list, sphere_wall);
    compact(mc.normal, keep);
    compact(mc.point, keep);
    compact(mc.overlap, keep);
    MeshCandidates& cand = state_.mesh_candidates;
    MeshCandidates kept;
    for (std::size_t k = 0; k < cand.size(); ++k) {
      const std::uint64_t nk = sphere_wall(cand.key[k]);
      if (nk == kUnused) continue;
      kept.key.push_back(nk);
      kept.triangle.insert(kept.triangle.end(), cand.triangle.begin() + cand.first[k],
                           cand.triangle.begin() + cand.first[k + 1]);
      kept.first.push_back(static_cast<long>(kept.triangle.size()));
    }
    cand = std::move(kept);
  }
  // The overlap warnings given (sphere pairs; wall pairs with the top bit; mesh pairs with the
  // top two bits), renumbered and sorted again.
  {
    std::vector<std::uint64_t> warned;
    for (const std::uint64_t key : overlap_warned_) {
      const std::uint64_t tag = key & 0xc000000000000000ull;
      if (tag == 0) {
        const std::uint64_t nk = sphere_pair(key);
        if (nk != kUnused) warned.push_back(nk);
      } else {
        const int s = static_cast<int>((key >> 32) & 0x3fffffffu);
        if (s < ns && keep_sphere[s]) warned.push_back(pair_key(new_sphere[s], key_second(key)) | tag);
      }
    }
    std::sort(warned.begin(), warned.end());
    overlap_warned_.swap(warned);
  }
  // Bodies found outside the domain box: the removed ones forgotten, the others renumbered.
  {
    std::vector<int> lost;
    for (const int b : lost_)
      if (keep_body[b]) lost.push_back(new_body[b]);
    lost_.swap(lost);
  }

  // Per body.
  compact(model_.body_template, keep_body);
  compact(model_.body_inv_mass, keep_body);
  compact(model_.body_inv_inertia, keep_body);
  compact(model_.body_isotropic, keep_body);
  compact(model_.body_plain_sphere, keep_body);
  compact(model_.body_frozen, keep_body);
  compact(model_.body_first_sphere, keep_body);
  for (int& f : model_.body_first_sphere) f = new_sphere[f];
  compact(state_.position, keep_body);
  compact(state_.velocity, keep_body);
  compact(state_.angular_momentum, keep_body);
  compact(state_.orientation, keep_body);
  compact(state_.force, keep_body);
  compact(state_.torque, keep_body);
  compact(state_.external_force, keep_body);
  compact(state_.external_torque, keep_body);
  state_.external_loads = false;
  for (std::size_t b = 0; b < state_.external_force.size(); ++b)
    state_.external_loads =
        state_.external_loads || !state_.external_force[b].isZero(0.0) || !state_.external_torque[b].isZero(0.0);
  // Periodic boundaries: the cells each body was moved by (held for the bodies there were at the
  // last wrap, a prefix of them).
  {
    std::vector<std::array<int, 3>> image;
    for (std::size_t b = 0; b < state_.image.size(); ++b)
      if (keep_body[b]) image.push_back(state_.image[b]);
    state_.image.swap(image);
  }
  compact(state_.contact_velocity, keep_body);
  compact(state_.contact_angular_velocity, keep_body);
  if (state_.angular_velocity_valid && state_.angular_velocity_cache.size() == static_cast<std::size_t>(n))
    compact(state_.angular_velocity_cache, keep_body);
  else
    state_.release_angular_velocity();
  compact(work_.rebuild_position, keep_body);
  compact(work_.rebuild_orientation, keep_body);
  // Per sphere.
  compact(model_.sphere_radius, keep_sphere);
  compact(model_.sphere_material, keep_sphere);
  compact(model_.sphere_body, keep_sphere);
  for (int& b : model_.sphere_body) b = new_body[b];
  compact(state_.sphere_position, keep_sphere);
  model_.min_sphere_radius = std::numeric_limits<double>::infinity();
  for (const double r : model_.sphere_radius) model_.min_sphere_radius = std::min(model_.min_sphere_radius, r);
  // The block tables and the contact partition follow the lists at their rebuild (check_scene()
  // redoes the body blocks and spheres_are_bodies).
  work_.contact_ranges = 0;
  // The first-step guards saw the remaining bodies when they had seen all (else they run again).
  checked_bodies_ = checked_bodies_ == n ? n_bodies() : -1;
  invalidate(touched ? Edit::body : Edit::removal);
  return new_body;
}

void World::set_external_load(int body, const Vec3& force, const Vec3& torque) {
  if (body < 0 || body >= n_bodies()) fail("no body ", body, " (the world has ", n_bodies(), ")");
  if (!force.allFinite() || !torque.allFinite()) fail("external force and torque must be finite");
  // The loads are stored from the first one that is not +0 in every component on (until then
  // every load is +0, as stored loads start out); the forces are evaluated again either way.
  if (state_.external_force.empty() && !any_bits(force, torque)) {
    invalidate(Edit::load);
    return;
  }
  if (state_.external_force.empty()) {
    state_.external_force.assign(n_bodies(), Vec3::Zero());
    state_.external_torque.assign(n_bodies(), Vec3::Zero());
  }
  state_.external_force[body] = force;
  state_.external_torque[body] = torque;
  state_.external_loads = state_.external_loads || !force.isZero(0.0) || !torque.isZero(0.0);
  invalidate(Edit::load);
}

void World::set_broadphase(std::unique_ptr<BroadPhase> broadphase) {
  if (!broadphase) fail("set_broadphase needs a broadphase");
  broadphase_ = std::move(broadphase);
  invalidate(Edit::broadphase);
}

// Every material pair that can meet (body-body, body-wall) must have an interaction.
void World::check_scene() {
  const int nm = static_cast<int>(model_.materials.size());
  model_.pair_table.assign(static_cast<std::size_t>(nm) * nm, PairLaw{});
  model_.extended = model_.jkr = false;
  model_.jkr_reach = 0.0;
  double max_radius = 0.0;
  for (const double r : model_.sphere_radius) max_radius = std::max(max_radius, r);
  for (const auto& [key, it] : model_.interactions) {
    const PairLaw law = compile_law(model_.materials[key.first], model_.materials[key.second], it);
    model_.pair_table[key.first * nm + key.second] = law;
    model_.pair_table[key.second * nm + key.first] = law;
    model_.extended = model_.extended || law.extended;
    if (law.cohesion == CohesionModel::jkr) {
      // |d_c| grows with R*, which is at most the largest radius (a sphere on a wall).
      model_.jkr = true;
      model_.jkr_reach = std::max(model_.jkr_reach, -jkr_break_overlap(it.surface_energy, law.e_star, max_radius));
    }
  }
  // The lists hold the history and outputs of the extended sub-models from the next rebuild.
  if (state_.sphere_pairs.extended != model_.extended) neighbors_valid_ = false;
  // The walls packed for the vector kernels; whether sphere s is body s throughout (every body
  // a plain sphere); blocks of isotropic plain spheres for the body kernel (a one-sphere
  // template may carry an anisotropic inertia of the user's: the general leapfrog, on the
  // scalar path).
  model_.wall_data.assign(8 * model_.walls.size(), 0.0);
  for (std::size_t w = 0; w < model_.walls.size(); ++w)
    for (int c = 0; c < 3; ++c) {
      model_.wall_data[8 * w + c] = model_.walls[w].point[c];
      model_.wall_data[8 * w + 3 + c] = model_.walls[w].normal[c];
    }
  model_.spheres_are_bodies = n_spheres() == n_bodies();
  constexpr int kb = detail::kKernelBlock;
  model_.plain_block.assign((n_bodies() + kb - 1) / kb, 0);
  for (int k = 0; kb * (k + 1) <= n_bodies(); ++k) {
    bool all = true;
    for (int b = kb * k; b < kb * (k + 1) && all; ++b)
      all = model_.body_plain_sphere[b] && model_.body_isotropic[b] && !model_.frozen(b);
    model_.plain_block[k] = all;
  }
  std::vector<int> body_materials;
  for (int b : model_.body_template) body_materials.push_back(model_.template_material[b]);
  std::sort(body_materials.begin(), body_materials.end());
  // A material meets itself only when at least two bodies are made of it (a clump's own
  // spheres never interact).
  std::vector<int> shared_materials;
  for (std::size_t i = 1; i < body_materials.size(); ++i)
    if (body_materials[i] == body_materials[i - 1]) shared_materials.push_back(body_materials[i]);
  body_materials.erase(std::unique(body_materials.begin(), body_materials.end()), body_materials.end());
  auto require = [&](int a, int b) {
    if (!model_.pair_table[a * nm + b].set)
      fail("no interaction set for materials '", model_.materials[a].name, "' and '", model_.materials[b].name,
           "': call set_interaction for this pair");
  };
  for (std::size_t i = 0; i < body_materials.size(); ++i) {
    if (std::count(shared_materials.begin(), shared_materials.end(), body_materials[i]) > 0)
      require(body_materials[i], body_materials[i]);
    for (std::size_t j = i + 1; j < body_materials.size(); ++j) require(body_materials[i], body_materials[j]);
    for (const Wall& w : model_.walls) require(body_materials[i], w.material);
    for (const MeshWall& w : model_.meshes) require(body_materials[i], w.material);
  }
  scene_checked_ = true;
}

double WorldModel::body_max_inv_inertia(int body) const {
  if (body_isotropic[body]) return body_inv_inertia[body];
  return 1.0 / templates[body_template[body]]->principal_inertia().minCoeff();
}

}  // namespace clumpdem
