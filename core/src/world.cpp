#include "clumpdem/world.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#ifdef CLUMPDEM_OPENMP
#include <omp.h>
#endif

#include "clumpdem/contact_law.hpp"
#include "clumpdem/error.hpp"
#include "clumpdem/grid_broadphase.hpp"
#include "contact/scalar.hpp"
#include "sphere_kernels.hpp"

namespace clumpdem {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

std::uint64_t pair_key(int a, int b) {
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
}
int key_first(std::uint64_t k) { return static_cast<int>(k >> 32); }
int key_second(std::uint64_t k) { return static_cast<int>(k & 0xffffffffu); }

// World-frame angular velocity from world-frame angular momentum: w = R (R^T L / I~).
Vec3 angular_velocity_of(const Quat& q, const Vec3& l, const Vec3& inertia) {
  const Mat3 r = quat_to_matrix(q);
  return r * (r.transpose() * l).cwiseQuotient(inertia);
}

// 1 / sqrt(x) for x near 1, as used to normalise quaternions (x = |q|^2). With e = x - 1 below
// 1e-6 (any step with |w| h < 2e-3), 1 / sqrt(1 + e) = 1 - e/2 + 3 e^2 / 8 - 5 e^3 / 16 ...,
// so the first three terms are exact to 3e-19, below the rounding of a double: two
// multiply-adds replace a square root and a division, which dominate the per-body cost of
// turning bodies. Larger e: the exact form.
inline double inverse_sqrt_near_one(double x) {
  const double e = x - 1.0;
  if (std::abs(e) < 1e-6) return 1.0 - e * (0.5 - 0.375 * e);
  return 1.0 / std::sqrt(x);
}

inline Quat normalized(const Quat& q) { return q * inverse_sqrt_near_one(q.squaredNorm()); }

// q + 1/2 q (0, w~) h, normalised: one sub-step of the quaternion leapfrog.
inline Quat advance_quat(const Quat& q, const Quat& q_rate_at, const Vec3& w_body, double h) {
  const Quat dq = 0.5 * quat_mul(q_rate_at, Quat(0.0, w_body[0], w_body[1], w_body[2]));
  return normalized(q + dq * h);
}

// Both sub-steps of the leapfrog for an isotropic body, whose world angular velocity is
// L / I (q (0, w~) = (0, R w~) q): with A = (0, w(t) h/4) and B = (0, w(t + h/2) h/2),
//   q(t + h/2) = (1 + A) q / |(1 + A) q|,  q(t + h) = norm(q + B q(t + h/2)) = C q / (|C| |q|),
//   C = 1 + B (1 + A) / |1 + A| = (1 - s b.a, s (b + b x a)),  s = 1 / sqrt(1 + |a|^2):
// the same scheme, with C formed from the angular velocities alone, so that one quaternion
// product and one normalisation depend on q.
inline Quat leapfrog_isotropic(const Quat& q, const Vec3& w_now, const Vec3& w_half, double h) {
  const Vec3 a = w_now * (0.25 * h), b = w_half * (0.5 * h);
  const double s = inverse_sqrt_near_one(1.0 + a.squaredNorm());
  const Vec3 cv = s * (b + b.cross(a));
  const Quat c(1.0 - s * b.dot(a), cv[0], cv[1], cv[2]);
  return quat_mul(c, q) * inverse_sqrt_near_one(c.squaredNorm() * q.squaredNorm());
}

// The bit patterns of a's and b's components OR-ed together (no floating-point compares).
inline std::uint64_t or_bits(const Vec3& a, const Vec3& b) {
  std::uint64_t bits = 0;
  for (int k = 0; k < 3; ++k) {
    std::uint64_t x, y;
    std::memcpy(&x, &a[k], sizeof x);
    std::memcpy(&y, &b[k], sizeof y);
    bits |= x | y;
  }
  return bits;
}

// Whether any component of a or b is non-zero (+0 and -0 count as zero): sign bits dropped.
inline bool any_nonzero(const Vec3& a, const Vec3& b) { return (or_bits(a, b) & 0x7fffffffffffffffull) != 0; }

// Whether any bit of a or b is set: false only when every component is +0.
inline bool any_bits(const Vec3& a, const Vec3& b) { return or_bits(a, b) != 0; }

// The squared radius of the circle in which two spheres (radii r_i, r_j) overlapping by d
// intersect: with the distance c = r_i + r_j - d, ((c^2 - (r_i - r_j)^2) ((r_i + r_j)^2 - c^2)) / (4 c^2).
double sphere_cap_radius_sq(double r_i, double r_j, double d) {
  const double c = r_i + r_j - d, diff = r_i - r_j, sum = r_i + r_j;
  return c > 0.0 ? (c * c - diff * diff) * (sum * sum - c * c) / (4.0 * c * c) : r_i * r_i;
}

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Sorts keys by their first index, then each bucket by the second index; linear in the
// number of keys for short buckets. In place: a counting sort whose keys are swapped into the
// buckets of their first index (each key is moved once, to its bucket's next free slot).
// `bucket` is scratch (2 n_first + 1 ints).
void sort_keys(std::vector<std::uint64_t>& keys, int n_first, std::vector<int>& bucket) {
  bucket.assign(2 * static_cast<std::size_t>(n_first) + 1, 0);
  int* start = bucket.data();          // start[i]: first slot of bucket i, start[n_first] = size
  int* next = start + n_first + 1;     // next[i]: bucket i's first slot not yet filled
  for (std::uint64_t k : keys) ++start[key_first(k) + 1];
  for (int i = 0; i < n_first; ++i) start[i + 1] += start[i];
  std::copy(start, start + n_first, next);
  for (int i = 0; i < n_first; ++i) {
    // Buckets before i are full, so a key found here that is not of bucket i belongs to a
    // later bucket, which has a free slot for it.
    for (int s = next[i]; s < start[i + 1]; s = ++next[i]) {
      std::uint64_t k = keys[s];
      for (int b = key_first(k); b != i; b = key_first(k)) std::swap(k, keys[next[b]++]);
      keys[s] = k;
    }
    if (start[i + 1] - start[i] > 1) std::sort(keys.begin() + start[i], keys.begin() + start[i + 1]);
  }
}

// push_back with growth by half the size (not doubling) for the key lists built at rebuilds.
inline void push_key(std::vector<std::uint64_t>& keys, std::uint64_t k) {
  if (keys.size() == keys.capacity()) keys.reserve(keys.size() + keys.size() / 2 + 1024);
  keys.push_back(k);
}
}  // namespace

World::World(const Vec3& gravity) : gravity_(gravity), broadphase_(std::make_unique<GridBroadPhase>()) {
  if (!gravity.allFinite()) fail("gravity must be finite (got ", fmt(gravity), ")");
}

// Writers are closed; a failure to close cannot propagate from a destructor, so it is reported.
World::~World() {
  try {
    close_writers();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "clumpdem: closing a writer failed: %s\n", e.what());
  }
}

// ---------------------------------------------------------------------------------------------
// Scene
// ---------------------------------------------------------------------------------------------

int World::material_index(const Material& m) {
  if (m.id == 0) fail("material was not made with Material::make");
  for (std::size_t i = 0; i < materials_.size(); ++i)
    if (materials_[i].id == m.id) return static_cast<int>(i);
  materials_.push_back(m);
  return static_cast<int>(materials_.size()) - 1;
}

void World::set_interaction(const Material& a, const Material& b, const Interaction& interaction) {
  if (a.is_rigid() && b.is_rigid())
    fail("materials '", a.name, "' and '", b.name, "' are both rigid: no contact between them can occur");
  interaction.validate();
  int ia = material_index(a), ib = material_index(b);
  if (ia > ib) std::swap(ia, ib);
  interactions_[{ia, ib}] = interaction;
  scene_checked_ = false;
  forces_valid_ = false;
  // A new material changes the pair table's layout, which the kernel blocks index.
  neighbors_valid_ = false;
}

int World::add_plane(const Vec3& point, const Vec3& normal, const Material& material) {
  // A finite point and a non-zero finite normal.
  if (!point.allFinite()) fail("plane point must be finite (got ", fmt(point), ")");
  if (!normal.allFinite() || !(normal.norm() > 0.0))
    fail("plane normal must be finite and non-zero (got ", fmt(normal), ")");
  Wall w{point, normal / normal.norm(), 0};
  // Every existing body must be on the inner side.
  for (int s = 0; s < n_spheres(); ++s)
    if ((sphere_position_[s] - w.point).dot(w.normal) <= 0.0)
      fail("body ", sphere_body_[s], " (sphere centre ", fmt(sphere_position_[s]),
           ") would lie outside the plane through ", fmt(point), " with inward normal ", fmt(w.normal));
  w.material = material_index(material);
  walls_.push_back(w);
  scene_checked_ = false;
  neighbors_valid_ = false;
  forces_valid_ = false;
  return static_cast<int>(walls_.size()) - 1;
}

int World::add_box(const Vec3& lower, const Vec3& upper, const Material& material) {
  if (!lower.allFinite() || !upper.allFinite() || !(lower.array() < upper.array()).all())
    fail("box needs finite corners with lower < upper on every axis (got ", fmt(lower), " and ", fmt(upper), ")");
  // Validate all six planes against the bodies before adding any, so a failure changes nothing.
  for (int s = 0; s < n_spheres(); ++s) {
    const Vec3& c = sphere_position_[s];
    if (!((c.array() > lower.array()).all() && (c.array() < upper.array()).all()))
      fail("body ", sphere_body_[s], " (sphere centre ", fmt(c), ") would lie outside the box ", fmt(lower),
           " - ", fmt(upper));
  }
  const int first = static_cast<int>(walls_.size());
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
  if (!orientation.allFinite() || !(orientation.norm() > 0.0)) fail("body orientation must be a finite, non-zero quaternion");
  const Quat q = orientation / orientation.norm();
  const Mat3 r = quat_to_matrix(q);
  const int body = n_bodies();

  // Member spheres in the world; all must lie inside every wall, checked before anything changes.
  std::vector<Vec3> centers;
  for (const Vec3& c : tmpl->sphere_centers()) centers.push_back(position + r * c);
  for (std::size_t k = 0; k < centers.size(); ++k)
    for (std::size_t w = 0; w < walls_.size(); ++w)
      if ((centers[k] - walls_[w].point).dot(walls_[w].normal) <= 0.0)
        fail("body ", body, " at ", fmt(position), ": sphere ", k, " (centre ", fmt(centers[k]),
             ") lies outside wall ", w, " (plane through ", fmt(walls_[w].point), " with inward normal ",
             fmt(walls_[w].normal), ")");

  // Template (shared by id) and its material.
  int ti = -1;
  for (std::size_t i = 0; i < templates_.size(); ++i)
    if (templates_[i]->id() == tmpl->id()) ti = static_cast<int>(i);
  if (ti < 0) {
    const int mi = material_index(tmpl->material());
    templates_.push_back(tmpl);
    template_material_.push_back(mi);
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
    template_midphase_.push_back(std::move(mid));
    double center_radius = 0.0;
    for (const Vec3& c : tmpl->sphere_centers()) center_radius = std::max(center_radius, c.norm());
    template_center_radius_.push_back(center_radius);
    ti = static_cast<int>(templates_.size()) - 1;
  }

  // Body state; L = R I~ R^T w.
  body_template_.push_back(ti);
  position_.push_back(position);
  orientation_.push_back(q);
  velocity_.push_back(velocity);
  angular_momentum_.push_back(r * tmpl->principal_inertia().cwiseProduct(r.transpose() * angular_velocity));
  body_angular_velocity();  // brings the derived w of the existing bodies up to date
  angular_velocity_.push_back(angular_velocity);
  force_.push_back(Vec3::Zero());
  torque_.push_back(Vec3::Zero());
  if (!external_force_.empty()) {  // the external loads are stored (set_external_load())
    external_force_.push_back(Vec3::Zero());
    external_torque_.push_back(Vec3::Zero());
  }
  body_first_sphere_.push_back(n_spheres());
  rebuild_position_.push_back(position);
  contact_velocity_.push_back(velocity);
  contact_angular_velocity_.push_back(angular_velocity);
  const Vec3& inertia = tmpl->principal_inertia();
  const double center_radius = template_center_radius_[ti];
  body_inv_mass_.push_back(1.0 / tmpl->mass());
  body_inv_inertia_.push_back(1.0 / inertia[0]);
  body_isotropic_.push_back(inertia[0] == inertia[1] && inertia[1] == inertia[2]);
  body_plain_sphere_.push_back(tmpl->n_spheres() == 1 && center_radius == 0.0);
  // The orientations at the last rebuild are kept once a body has members off its COM (the
  // only bodies whose displacement bound reads them).
  if (!rebuild_orientation_.empty())
    rebuild_orientation_.push_back(q);
  else if (center_radius > 0.0)
    rebuild_orientation_ = orientation_;
  for (std::size_t k = 0; k < centers.size(); ++k) {
    sphere_position_.push_back(centers[k]);
    sphere_radius_.push_back(tmpl->sphere_radii()[k]);
    sphere_body_.push_back(body);
    sphere_material_.push_back(template_material_[ti]);
    min_sphere_radius_ = std::min(min_sphere_radius_, tmpl->sphere_radii()[k]);
  }
  scene_checked_ = false;
  neighbors_valid_ = false;
  forces_valid_ = false;
  return body;
}

void World::set_external_load(int body, const Vec3& force, const Vec3& torque) {
  if (body < 0 || body >= n_bodies()) fail("no body ", body, " (the world has ", n_bodies(), ")");
  if (!force.allFinite() || !torque.allFinite()) fail("external force and torque must be finite");
  // The loads are stored from the first one that is not +0 in every component on (until then
  // every load is +0, as stored loads start out); the forces are evaluated again either way.
  if (external_force_.empty() && !any_bits(force, torque)) {
    forces_valid_ = false;
    return;
  }
  if (external_force_.empty()) {
    external_force_.assign(n_bodies(), Vec3::Zero());
    external_torque_.assign(n_bodies(), Vec3::Zero());
  }
  external_force_[body] = force;
  external_torque_[body] = torque;
  external_loads_ = external_loads_ || !force.isZero(0.0) || !torque.isZero(0.0);
  forces_valid_ = false;
}

void World::set_broadphase(std::unique_ptr<BroadPhase> broadphase) {
  if (!broadphase) fail("set_broadphase needs a broadphase");
  broadphase_ = std::move(broadphase);
  neighbors_valid_ = false;
}

// Every material pair that can meet (body-body, body-wall) must have an interaction.
void World::check_scene() {
  const int nm = static_cast<int>(materials_.size());
  pair_table_.assign(static_cast<std::size_t>(nm) * nm, PairLaw{});
  extended_ = jkr_ = false;
  jkr_reach_ = 0.0;
  double max_radius = 0.0;
  for (const double r : sphere_radius_) max_radius = std::max(max_radius, r);
  for (const auto& [key, it] : interactions_) {
    const PairLaw law = compile_law(materials_[key.first], materials_[key.second], it);
    pair_table_[key.first * nm + key.second] = law;
    pair_table_[key.second * nm + key.first] = law;
    extended_ = extended_ || law.extended;
    if (law.cohesion == CohesionModel::jkr) {
      // |d_c| grows with R*, which is at most the largest radius (a sphere on a wall).
      jkr_ = true;
      jkr_reach_ = std::max(jkr_reach_, -jkr_break_overlap(it.surface_energy, law.e_star, max_radius));
    }
  }
  // The lists hold the history and outputs of the extended sub-models from the next rebuild.
  if (sphere_pairs_.extended != extended_) neighbors_valid_ = false;
  std::vector<int> body_materials;
  for (int b : body_template_) body_materials.push_back(template_material_[b]);
  std::sort(body_materials.begin(), body_materials.end());
  // A material meets itself only when at least two bodies are made of it (a clump's own
  // spheres never interact).
  std::vector<int> shared_materials;
  for (std::size_t i = 1; i < body_materials.size(); ++i)
    if (body_materials[i] == body_materials[i - 1]) shared_materials.push_back(body_materials[i]);
  body_materials.erase(std::unique(body_materials.begin(), body_materials.end()), body_materials.end());
  auto require = [&](int a, int b) {
    if (!pair_table_[a * nm + b].set)
      fail("no interaction set for materials '", materials_[a].name, "' and '", materials_[b].name,
           "': call set_interaction for this pair");
  };
  for (std::size_t i = 0; i < body_materials.size(); ++i) {
    if (std::count(shared_materials.begin(), shared_materials.end(), body_materials[i]) > 0)
      require(body_materials[i], body_materials[i]);
    for (std::size_t j = i + 1; j < body_materials.size(); ++j) require(body_materials[i], body_materials[j]);
    for (const Wall& w : walls_) require(body_materials[i], w.material);
  }
  scene_checked_ = true;
}

// ---------------------------------------------------------------------------------------------
// Time step
// ---------------------------------------------------------------------------------------------

// The bound and what sets it: 0.2 x the Rayleigh time of each template's smallest sphere, and
// for a law with a given spring stiffness (hooke's k_n, epsd's k_r) 0.2 x the half period
// pi sqrt(m / k) of that spring on the lightest body it can act on (m* at most half a body's
// mass for a pair, its moment of inertia for the rolling spring).
double World::stability_bound() const { return stability_bound_and_reason(false).first; }

std::string World::stability_bound_reason() const { return stability_bound_and_reason(true).second; }

std::pair<double, std::string> World::stability_bound_and_reason(bool explain) const {
  double bound = kInf;
  std::string reason = "no bodies";
  auto consider = [&](double time, auto&& describe) {
    if (!(0.2 * time < bound)) return;
    bound = 0.2 * time;
    if (!explain) return;
    std::ostringstream os;
    os.precision(4);
    describe(os);
    reason = os.str();
  };
  for (std::size_t t = 0; t < templates_.size(); ++t) {
    const Template& tm = *templates_[t];
    const Material& m = tm.material();
    const double tr = rayleigh_time(tm.min_radius(), m.density, m.shear_modulus(), m.poisson_ratio);
    consider(tr, [&](std::ostream& os) {
      os << "0.2 x the Rayleigh time " << tr << " s of the smallest sphere (radius " << tm.min_radius()
         << " m, material '" << m.name << "')";
    });
    for (const auto& [key, it] : interactions_) {
      if (key.first != template_material_[t] && key.second != template_material_[t]) continue;
      if (it.normal_model == NormalModel::hooke && it.normal_stiffness > 0.0) {
        const double tc = M_PI * std::sqrt(0.5 * tm.mass() / it.normal_stiffness);
        consider(tc, [&](std::ostream& os) {
          os << "0.2 x the contact time " << tc << " s of the hooke spring k_n = " << it.normal_stiffness
             << " N/m on half the mass of a body of material '" << m.name << "'";
        });
      }
      if (it.rolling_model == RollingModel::epsd && it.rolling_stiffness > 0.0) {
        const double tr_spring = M_PI * std::sqrt(tm.principal_inertia().minCoeff() / it.rolling_stiffness);
        consider(tr_spring, [&](std::ostream& os) {
          os << "0.2 x the half period " << tr_spring << " s of the epsd rolling spring k_r = " << it.rolling_stiffness
             << " N m/rad on a body of material '" << m.name << "'";
        });
      }
    }
  }
  return {bound, reason};
}

double World::dt() const { return dt_ > 0.0 ? dt_ : 0.5 * stability_bound(); }

void World::set_dt(double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) fail("time step must be positive and finite (got ", dt, " s)");
  dt_ = dt;
}

double World::effective_skin() const {
  if (skin > 0.0) return skin;
  const double base = std::isfinite(min_sphere_radius_) ? 0.2 * min_sphere_radius_ : 0.0;
  return std::max(base, 2.0 * jkr_reach_);
}

// ---------------------------------------------------------------------------------------------
// Running
// ---------------------------------------------------------------------------------------------

bool World::has_vector_kernels() { return detail::sphere_kernels_isa()[0] != '\0'; }

std::string World::vector_kernel_isa() { return detail::sphere_kernels_isa(); }

bool World::has_openmp() {
#ifdef CLUMPDEM_OPENMP
  return true;
#else
  return false;
#endif
}

void World::prepare(bool stepping) {
  if (n_bodies() == 0) fail("the world has no bodies");
  if (!scene_checked_) check_scene();
  if (!(skin >= 0.0) || !std::isfinite(skin)) fail("skin must be >= 0 and finite (got ", skin, " m)");
  if (skin > 0.0 && skin <= jkr_reach_)
    fail("skin ", skin, " m must exceed ", jkr_reach_,
         " m, the distance at which a JKR contact in tension breaks (or leave skin = 0 for the default)");
  if (threads < 1) fail("threads must be >= 1 (got ", threads, ")");
  if (body_pair_damping && jkr_)
    fail("body_pair_damping does not combine with cohesion model 'jkr' (its damping share needs d > 0)");
  if (threads > 1 && !has_openmp())
    fail("threads = ", threads, " needs OpenMP, and this build of clumpdem has none; use threads = 1");
  // The time step: refused beyond the stability bound unless the check is off.
  const double h = dt();
  const double bound = stability_bound();
  if (check_time_step && h > bound) {
    std::ostringstream os;
    os.precision(4);
    os << "time step " << h << " s exceeds the stability bound " << bound << " s (" << stability_bound_reason()
       << "); use a smaller dt, or set check_time_step = false to run beyond the bound on purpose";
    throw std::invalid_argument(os.str());
  }
  // Blocks of isotropic plain spheres, for the body kernel (a one-sphere template may carry an
  // anisotropic inertia of the user's: the general leapfrog, on the scalar path).
  constexpr int kb = detail::kKernelBlock;
  plain_block_.assign((n_bodies() + kb - 1) / kb, 0);
  for (int k = 0; kb * (k + 1) <= n_bodies(); ++k) {
    bool all = true;
    for (int b = kb * k; b < kb * (k + 1) && all; ++b) all = body_plain_sphere_[b] && body_isotropic_[b];
    plain_block_[k] = all;
  }
  // Forces at the current state, for the first half kick.
  if (!forces_valid_) {
    contact_velocity_ = velocity_;
    contact_angular_velocity_ = body_angular_velocity();
    if (stepping) release_angular_velocity();  // before the rebuild takes its storage
    for (int b = 0; b < n_bodies(); ++b) update_spheres(b);
    double moved = 0.0;
    for (int b = 0; b < n_bodies(); ++b) moved = std::max(moved, squared_displacement_since_rebuild(b));
    if (rebuild_due(moved)) rebuild_neighbors();
    evaluate_contacts();
    forces_valid_ = true;
  }
  write_due_frames();
}

// OpenMP loops over bodies or pairs: static partition, `threads` threads, and serial below
// kParallelMin items, where a parallel region costs more than it saves. The partition never
// changes a result (every item is computed by the same code), so this is for speed only.
constexpr long kParallelMin = 1024;
// The per-body stages are inlined into the step's loops (one pass per body, values kept in
// registers between them); they are private and used in this file only.
#if defined(__GNUC__)
#define CLUMPDEM_BODY_STAGE __attribute__((always_inline)) inline
#else
#define CLUMPDEM_BODY_STAGE inline
#endif
#ifdef CLUMPDEM_OPENMP
#define CLUMPDEM_PRAGMA(x) _Pragma(#x)
#define CLUMPDEM_PARALLEL_FOR(count) \
  CLUMPDEM_PRAGMA(omp parallel for schedule(static) num_threads(threads) if (threads > 1 && (count) >= kParallelMin))
#define CLUMPDEM_PARALLEL_FOR_MAX(count, var)                                                             \
  CLUMPDEM_PRAGMA(omp parallel for schedule(static) num_threads(threads) if (threads > 1 && (count) >= kParallelMin) \
                      reduction(max : var))
#else
#define CLUMPDEM_PARALLEL_FOR(count)
#define CLUMPDEM_PARALLEL_FOR_MAX(count, var)
#endif

// First half kick (v, L) and drift (x, quaternion leapfrog of Karavaev, Kopysov & Sarmakeeva
// 2015, section 2, after Fincham 1992, Mol. Simul. 8:165; arranged as velocity Verlet,
// docs/method.md "Integrator") of one body with the forces at t, the velocities the contact
// law sees at t + h, the member spheres, and the body's squared displacement since the last
// rebuild (an upper bound for any member centre, see squared_displacement_since_rebuild).
CLUMPDEM_BODY_STAGE double World::kick_drift(int b, double h) {
  const double hh = 0.5 * h;
  const Vec3 accel = force_[b] * body_inv_mass_[b] + gravity_;
  const Vec3 v = velocity_[b] + accel * hh;
  velocity_[b] = v;
  const Vec3 l_now = angular_momentum_[b];
  const Vec3 torque = torque_[b];
  const Vec3 l_half = l_now + torque * hh;
  const Vec3 x = position_[b] + v * h;
  position_[b] = x;
  // Velocities for the forces at t + h, extrapolated with the forces at t (second order).
  contact_velocity_[b] = v + accel * hh;
  angular_momentum_[b] = l_half;
  if (body_isotropic_[b]) {
    // w = L / I in the world frame: no rotation matrices. A body that does not turn
    // (L(t) = L(t + h/2) = 0) keeps its quaternion as it is.
    const double inv_i = body_inv_inertia_[b];
    if (any_nonzero(l_now, l_half)) {
      orientation_[b] = leapfrog_isotropic(orientation_[b], l_now * inv_i, l_half * inv_i, h);
    }
    contact_angular_velocity_[b] = (l_half + torque * hh) * inv_i;
    if (body_plain_sphere_[b]) {
      // One sphere at the COM: its centre is the body position.
      sphere_position_[body_first_sphere_[b]] = x;
      return squared_displacement_since_rebuild(b);
    }
  } else {
    // w~(t) from q(t), L(t); q(t + h/2); w~(t + h/2) from q(t + h/2), L(t + h/2); q(t + h).
    const Vec3& inertia = templates_[body_template_[b]]->principal_inertia();
    const Quat q = orientation_[b];
    const Vec3 wb = quat_to_matrix(q).transpose() * l_now;
    const Quat q_half = advance_quat(q, q, wb.cwiseQuotient(inertia), hh);
    const Vec3 wb_half = (quat_to_matrix(q_half).transpose() * l_half).cwiseQuotient(inertia);
    orientation_[b] = advance_quat(q, q_half, wb_half, h);
    contact_angular_velocity_[b] = angular_velocity_of(orientation_[b], l_half + torque * hh, inertia);
  }
  update_spheres(b);
  return squared_displacement_since_rebuild(b);
}

// The per-body pass over block `block` (detail::kKernelBlock consecutive bodies): optionally
// the second half kick of the previous step (second_half_kick()), then kick_drift(); a block
// of plain spheres goes through the vector kernel when `kernels`. Without external loads the
// forces and torques, used up, are zeroed here, where they are at hand: the contact loop that
// follows sums into them (forces_cleared_). Returns the largest squared displacement.
CLUMPDEM_BODY_STAGE double World::kick_drift_block(int block, double h, bool second_kick, bool kernels) {
  constexpr int kb = detail::kKernelBlock;
  const int b0 = kb * block;
  if (kernels && plain_block_[block]) {
    const detail::SphereBlock blk{force_[b0].data(),
                                  torque_[b0].data(),
                                  &body_inv_mass_[b0],
                                  &body_inv_inertia_[b0],
                                  rebuild_position_[b0].data(),
                                  velocity_[b0].data(),
                                  angular_momentum_[b0].data(),
                                  position_[b0].data(),
                                  sphere_position_[body_first_sphere_[b0]].data(),
                                  contact_velocity_[b0].data(),
                                  contact_angular_velocity_[b0].data(),
                                  orientation_[b0].data()};
    return detail::kick_drift_spheres8(blk, gravity_.data(), h, second_kick, !external_loads_);
  }
  double moved = 0.0;
  for (int b = b0; b < std::min(b0 + kb, n_bodies()); ++b) {
    if (second_kick) second_half_kick(b, h);
    moved = std::max(moved, kick_drift(b, h));
    if (!external_loads_) {
      force_[b].setZero();
      torque_[b].setZero();
    }
  }
  return moved;
}

// The second half kick with the forces at t + h: v(t + h), L(t + h).
CLUMPDEM_BODY_STAGE void World::second_half_kick(int b, double h) {
  velocity_[b] += (force_[b] * body_inv_mass_[b] + gravity_) * (0.5 * h);
  const Vec3 l = angular_momentum_[b] + torque_[b] * (0.5 * h);
  angular_momentum_[b] = l;
}

// w is derived from L and q again when next asked for: the values held until a step (given to
// add_body, or derived) are stale after it, and their storage is returned.
void World::release_angular_velocity() {
  angular_velocity_valid_ = false;
  std::vector<Vec3>().swap(angular_velocity_);
}

// Sized when asked for: step() releases the derived values it makes stale.
const std::vector<Vec3>& World::body_angular_velocity() const {
  if (!angular_velocity_valid_) {
    angular_velocity_.resize(angular_momentum_.size());
    for (std::size_t b = 0; b < angular_velocity_.size(); ++b)
      angular_velocity_[b] = body_isotropic_[b] ? Vec3(angular_momentum_[b] * body_inv_inertia_[b])
                                                : angular_velocity_of(orientation_[b], angular_momentum_[b],
                                                                      templates_[body_template_[b]]->principal_inertia());
    angular_velocity_valid_ = true;
  }
  return angular_velocity_;
}

// Whether a writer has a frame due at time t (to half a step).
bool World::frame_due(double t) const {
  const double half = 0.5 * dt();
  for (const WriterEntry& w : writers_)
    if (!w.begun || t >= w.start + static_cast<double>(w.frames) * w.every - half) return true;
  return false;
}

// One pass over the bodies per step: the second half kick of a step and the first half kick
// and drift of the next are done together, except where the state at the step's end must
// exist for all bodies at once (a frame is due, or the last step of the call). The
// arithmetic per body is the same either way.
void World::step(long n) {
  if (n < 0) fail("step count must be >= 0 (got ", n, ")");
  prepare(n > 0);
  if (n == 0) return;
  release_angular_velocity();
  const double h = dt();
  const int nb = n_bodies();
  const int n_blocks = (nb + detail::kKernelBlock - 1) / detail::kKernelBlock;
  const bool kernels = vector_kernels && has_vector_kernels();
  auto t0 = Clock::now();
  double moved = 0.0;  // the largest squared displacement since the last rebuild
  CLUMPDEM_PARALLEL_FOR_MAX(nb, moved)
  for (int k = 0; k < n_blocks; ++k) moved = std::max(moved, kick_drift_block(k, h, false, kernels));
  forces_cleared_ = !external_loads_;
  stage_times_.bodies += seconds_since(t0);
  for (long s = 0; s < n; ++s) {
    // Neighbour lists when some member may have moved half the skin, then forces at t + h.
    if (rebuild_due(moved)) rebuild_neighbors();
    t0 = Clock::now();
    evaluate_contacts();
    auto t1 = Clock::now();
    stage_times_.contacts += std::chrono::duration<double>(t1 - t0).count();
    const bool more = s + 1 < n;
    if (more && !frame_due(time_ + h)) {
      moved = 0.0;
      CLUMPDEM_PARALLEL_FOR_MAX(nb, moved)
      for (int k = 0; k < n_blocks; ++k) moved = std::max(moved, kick_drift_block(k, h, true, kernels));
      forces_cleared_ = !external_loads_;
      finish_step(h);
      stage_times_.bodies += seconds_since(t1);
      continue;
    }
    CLUMPDEM_PARALLEL_FOR(nb)
    for (int b = 0; b < nb; ++b) second_half_kick(b, h);
    finish_step(h);
    stage_times_.bodies += seconds_since(t1);
    if (!writers_.empty()) {
      t0 = Clock::now();
      write_due_frames();
      stage_times_.output += seconds_since(t0);
    }
    if (more) {
      t0 = Clock::now();
      moved = 0.0;
      CLUMPDEM_PARALLEL_FOR_MAX(nb, moved)
      for (int k = 0; k < n_blocks; ++k) moved = std::max(moved, kick_drift_block(k, h, false, kernels));
      forces_cleared_ = !external_loads_;
      stage_times_.bodies += seconds_since(t0);
    }
  }
}

void World::run(double duration) {
  if (!(duration >= 0.0) || !std::isfinite(duration)) fail("duration must be >= 0 and finite (got ", duration, " s)");
  if (n_bodies() == 0) fail("the world has no bodies");
  step(std::llround(duration / dt()));
}

void World::add_writer(std::shared_ptr<Writer> writer, double every) {
  if (!writer) fail("add_writer needs a writer");
  if (!(every > 0.0) || !std::isfinite(every)) fail("recording interval must be positive and finite (got ", every, " s)");
  writers_.push_back(WriterEntry{std::move(writer), every, time_, 0, false});
}

void World::close_writers() {
  for (WriterEntry& w : writers_)
    if (w.begun) w.writer->end(*this);
  writers_.clear();
}

// A frame whenever the time reaches start + k * every (to half a step).
void World::write_due_frames() {
  if (writers_.empty()) return;
  const double half = 0.5 * dt();
  for (WriterEntry& w : writers_) {
    if (!w.begun) {
      w.writer->begin(*this);
      w.begun = true;
    }
    const double next = w.start + static_cast<double>(w.frames) * w.every;
    if (time_ >= next - half) {
      w.writer->write_frame(*this);
      // Skip frames that fell within this step (an interval shorter than dt).
      while (w.start + static_cast<double>(w.frames) * w.every < time_ + half) ++w.frames;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Step stages
// ---------------------------------------------------------------------------------------------

// Member sphere centres of one body from its pose.
CLUMPDEM_BODY_STAGE void World::update_spheres(int b) {
  const int first = body_first_sphere_[b];
  if (body_plain_sphere_[b]) {
    sphere_position_[first] = position_[b];
    return;
  }
  const Template& t = *templates_[body_template_[b]];
  const Mat3 r = quat_to_matrix(orientation_[b]);
  for (int k = 0; k < t.n_spheres(); ++k) sphere_position_[first + k] = position_[b] + r * t.sphere_centers()[k];
}

// The square of an upper bound of how far any member centre of the body has moved since the
// last rebuild: |x - x0| + 2 r_c |vec(q q0^-1)|, r_c the largest member-centre distance from
// the COM (the chord of a rotation by theta is 2 sin(theta / 2) r_c, and |vec(dq)| =
// sin(theta / 2)); |x - x0|^2 when r_c = 0.
CLUMPDEM_BODY_STAGE double World::squared_displacement_since_rebuild(int b) const {
  const double center_radius = body_plain_sphere_[b] ? 0.0 : template_center_radius_[body_template_[b]];
  if (center_radius == 0.0) return (position_[b] - rebuild_position_[b]).squaredNorm();
  const Quat dq = quat_mul(orientation_[b], quat_conj(rebuild_orientation_[b]));
  const double bound =
      (position_[b] - rebuild_position_[b]).norm() + 2.0 * center_radius * dq.tail<3>().norm();
  return bound * bound;
}

// A rebuild is due when the lists are stale or some member centre may have moved half the skin
// (moved_sq: the largest squared displacement bound since the last rebuild).
bool World::rebuild_due(double moved_sq) const {
  return !neighbors_valid_ || effective_skin() != built_skin_ || moved_sq > 0.25 * built_skin_ * built_skin_;
}

// Time and step counters at the end of a step; w(t + h) is derived again when asked for.
void World::finish_step(double h) {
  time_ += h;
  ++steps_;
  ++stage_times_.steps;
  angular_velocity_valid_ = false;
}

// Only touching slots carry a history over a rebuild: a slot that does not touch has xi = +0
// and touching = 0, which is what a new slot gets. The others are dropped, their storage
// returned.
void World::PairList::keep_touching() {
  std::size_t m = 0;
  for (std::uint8_t t : touching) m += t != 0;
  const bool held = !rolling.empty();  // sized as the list when held
  std::vector<std::uint64_t> kept_key(m);
  std::vector<Vec3> kept_xi(m), kept_rolling(held ? m : 0);
  std::vector<double> kept_twisting(held ? m : 0);
  for (std::size_t k = 0, e = 0; k < key.size(); ++k)
    if (touching[k]) {
      kept_key[e] = key[k];
      kept_xi[e] = xi[k];
      if (held) {
        kept_rolling[e] = rolling[k];
        kept_twisting[e] = twisting[k];
      }
      ++e;
    }
  key.swap(kept_key);
  xi.swap(kept_xi);
  rolling.swap(kept_rolling);
  twisting.swap(kept_twisting);
  std::vector<std::uint8_t>(m, 1).swap(touching);
}

void World::PairList::replace_keys(std::vector<std::uint64_t>& keys) {
  const std::size_t n = keys.size();
  // The old list holds the extended history when its arrays do (keep_touching() kept them).
  const bool carry = !rolling.empty();
  std::vector<Vec3> new_xi(n), new_rolling(extended ? n : 0);  // every slot written below
  std::vector<double> new_twisting(extended ? n : 0);
  std::vector<std::uint8_t> new_touching(n);
  // Carry the history (and whether the pair touched, so that a pair that has come apart
  // still gets its history reset) of pairs present in both the old and the new list.
  std::size_t o = 0;
  for (std::size_t k = 0; k < n; ++k) {
    while (o < key.size() && key[o] < keys[k]) ++o;
    const bool found = o < key.size() && key[o] == keys[k];
    if (found) {
      new_xi[k] = xi[o];
      new_touching[k] = touching[o];
    } else {
      new_xi[k].setZero();
      new_touching[k] = 0;
    }
    if (extended) {
      new_rolling[k] = found && carry ? rolling[o] : Vec3::Zero();
      new_twisting[k] = found && carry ? twisting[o] : 0.0;
    }
  }
  key.swap(keys);
  xi.swap(new_xi);
  rolling.swap(new_rolling);
  twisting.swap(new_twisting);
  touching.swap(new_touching);
  // The old keys and history are returned before the forces are taken.
  std::vector<std::uint64_t>().swap(keys);
  std::vector<Vec3>().swap(new_xi);
  std::vector<Vec3>().swap(new_rolling);
  std::vector<double>().swap(new_twisting);
  std::vector<std::uint8_t>().swap(new_touching);
  force.assign(n, Vec3::Zero());
  couple.assign(extended ? n : 0, Vec3::Zero());
  twisting_couple.assign(extended ? n : 0, Vec3::Zero());
  cohesion.assign(extended ? n : 0, 0.0);
}

// Broadphase on skin-enlarged body boxes, then sphere pairs and sphere-wall pairs within the
// skin; tangential history carried over by key.
//
// Memory (docs/performance.md "Engine memory"): a rebuild works in the room of what it does not
// need. The lists' forces are scratch at a rebuild (the evaluation that follows every rebuild
// writes them at every touching slot, the only slots they are read at, before any read), so
// their storage is returned first, and the old lists are cut down to their touching slots;
// then the body boxes, the broadphase's pairs and scratch, the new keys and the new history
// are each taken when needed and returned once used, and the forces are taken again last.
// Nothing of it is kept between rebuilds.
void World::rebuild_neighbors() {
  try {
    build_neighbor_lists();
  } catch (...) {
    // Lists left consistent (zero forces) and rebuilt before they are next used.
    for (PairList* l : {&sphere_pairs_, &wall_pairs_}) {
      l->force.assign(l->size(), Vec3::Zero());
      const std::size_t n = l->rolling.empty() ? 0 : l->size();
      l->couple.assign(n, Vec3::Zero());
      l->twisting_couple.assign(n, Vec3::Zero());
      l->cohesion.assign(n, 0.0);
    }
    neighbors_valid_ = false;
    throw;
  }
}

void World::build_neighbor_lists() {
  auto t0 = Clock::now();
  const double sk = effective_skin();
  // Pieces of the loops below, one per thread (each filling its own key list; the lists are
  // joined and sorted, so the result does not depend on the split).
  const int pieces = threads > 1 && n_bodies() >= kParallelMin ? threads : 1;
  const std::size_t n_sphere_pairs = sphere_pairs_.size(), n_wall_pairs = wall_pairs_.size();
  for (PairList* l : {&sphere_pairs_, &wall_pairs_}) {
    std::vector<Vec3>().swap(l->force);
    std::vector<Vec3>().swap(l->couple);
    std::vector<Vec3>().swap(l->twisting_couple);
    std::vector<double>().swap(l->cohesion);
    l->keep_touching();
    l->extended = extended_;  // the new lists hold the extended history from here on
  }
  // Body boxes, enlarged by half the skin on every side.
  std::vector<Aabb> boxes(n_bodies());
  CLUMPDEM_PARALLEL_FOR(n_bodies())
  for (int b = 0; b < n_bodies(); ++b) {
    const int first = body_first_sphere_[b];
    const int count = templates_[body_template_[b]]->n_spheres();
    Aabb box{Vec3::Constant(kInf), Vec3::Constant(-kInf)};
    for (int k = first; k < first + count; ++k) {
      const Vec3 r = Vec3::Constant(sphere_radius_[k] + 0.5 * sk);
      box.lower = box.lower.cwiseMin(sphere_position_[k] - r);
      box.upper = box.upper.cwiseMax(sphere_position_[k] + r);
    }
    boxes[b] = box;
  }
  std::vector<std::pair<int, int>> body_pairs;
  broadphase_->set_threads(pieces);
  broadphase_->find_pairs(boxes, body_pairs);
  std::vector<Aabb>().swap(boxes);
  auto t1 = Clock::now();
  stage_times_.broadphase += std::chrono::duration<double>(t1 - t0).count();

  // The pieces' key lists joined into the first (each other piece returned once copied).
  auto join = [](std::vector<std::vector<std::uint64_t>>& parts) {
    std::vector<std::uint64_t> all;
    all.swap(parts[0]);
    for (std::size_t p = 1; p < parts.size(); ++p) {
      for (std::uint64_t k : parts[p]) push_key(all, k);
      std::vector<std::uint64_t>().swap(parts[p]);
    }
    return all;
  };

  // Member sphere pairs of the candidate body pairs whose gap is below the skin. Two plain
  // spheres are tested directly; otherwise the midphase: the tree of the body with more
  // members is queried with the other's tree posed in its frame, with the skin enlarged by a
  // relative 1e-9 (round-off of the frame change), and every candidate is then decided by the
  // same world-frame test as a double loop would use, so the lists are exactly the brute force's.
  std::vector<std::vector<std::uint64_t>> piece_keys(pieces);
  const long n_body_pairs = static_cast<long>(body_pairs.size());
#ifdef CLUMPDEM_OPENMP
#pragma omp parallel for schedule(static, 1) num_threads(pieces) if (pieces > 1)
#endif
  for (int piece = 0; piece < pieces; ++piece) {
    std::vector<std::uint64_t>& keys = piece_keys[piece];
    keys.reserve((n_sphere_pairs + n_sphere_pairs / 8) / pieces + 1024);
    std::vector<std::pair<int, int>> candidates;
    auto test = [&](int i, int j) {
      if ((sphere_position_[i] - sphere_position_[j]).norm() < sphere_radius_[i] + sphere_radius_[j] + sk)
        push_key(keys, pair_key(i, j));
    };
    for (long e = n_body_pairs * piece / pieces; e < n_body_pairs * (piece + 1) / pieces; ++e) {
      auto [a, b] = body_pairs[e];
      if (a > b) std::swap(a, b);
      const int na = templates_[body_template_[a]]->n_spheres(), nb = templates_[body_template_[b]]->n_spheres();
      const int fa = body_first_sphere_[a], fb = body_first_sphere_[b];
      if (na == 1 && nb == 1) {
        test(fa, fb);
        continue;
      }
      // P: the body whose frame the query runs in (more members), Q: the other.
      const bool a_is_p = na >= nb;
      const int p = a_is_p ? a : b, q = a_is_p ? b : a;
      const Mat3 rp_t = quat_to_matrix(orientation_[p]).transpose();
      const Mat3 rotation = rp_t * quat_to_matrix(orientation_[q]);
      const Vec3 translation = rp_t * (position_[q] - position_[p]);
      const double slack = 1e-9 * (sk + position_[p].norm() + position_[q].norm() +
                                   templates_[body_template_[p]]->bounding_radius() +
                                   templates_[body_template_[q]]->bounding_radius());
      candidates.clear();
      template_midphase_[body_template_[p]].tree.query_pairs(template_midphase_[body_template_[q]].tree, rotation,
                                                             translation, sk + slack, candidates);
      for (const auto& [ip, jq] : candidates) {
        if (a_is_p)
          test(fa + ip, fb + jq);
        else
          test(fa + jq, fb + ip);
      }
    }
  }
  std::vector<std::pair<int, int>>().swap(body_pairs);
  std::vector<std::uint64_t> keys = join(piece_keys);
  std::vector<int> bucket;
  sort_keys(keys, n_spheres(), bucket);
  sphere_pairs_.replace_keys(keys);

  // Sphere-wall pairs within the skin: a plain sphere is tested directly against every wall;
  // a clump queries its tree with each wall's plane in its frame (skin enlarged as above), and
  // the candidates are decided by the world-frame test. Pieces of consecutive bodies.
  const int n_walls = static_cast<int>(walls_.size());
  std::vector<std::vector<std::uint64_t>> piece_wall_keys(pieces);
#ifdef CLUMPDEM_OPENMP
#pragma omp parallel for schedule(static, 1) num_threads(pieces) if (pieces > 1)
#endif
  for (int piece = 0; piece < pieces; ++piece) {
    std::vector<std::uint64_t>& wall_keys = piece_wall_keys[piece];
    wall_keys.reserve((n_wall_pairs + n_wall_pairs / 8) / pieces + 1024);
    std::vector<int> members;
    auto wall_test = [&](int s, int w) {
      if ((sphere_position_[s] - walls_[w].point).dot(walls_[w].normal) < sphere_radius_[s] + sk)
        push_key(wall_keys, pair_key(s, w));
    };
    const int b_end = static_cast<int>(static_cast<long>(n_bodies()) * (piece + 1) / pieces);
    for (int b = static_cast<int>(static_cast<long>(n_bodies()) * piece / pieces); b < b_end && n_walls > 0; ++b) {
      const Template& t = *templates_[body_template_[b]];
      const int first = body_first_sphere_[b];
      if (t.n_spheres() == 1) {
        for (int w = 0; w < n_walls; ++w) wall_test(first, w);
        continue;
      }
      const Mat3 r_t = quat_to_matrix(orientation_[b]).transpose();
      for (int w = 0; w < n_walls; ++w) {
        const Wall& wall = walls_[w];
        const double slack = 1e-9 * (sk + position_[b].norm() + wall.point.norm() + t.bounding_radius());
        members.clear();
        template_midphase_[body_template_[b]].tree.query_plane(r_t * wall.normal,
                                                               (position_[b] - wall.point).dot(wall.normal),
                                                               sk + slack, members);
        for (int k : members) wall_test(first + k, w);
      }
    }
  }
  std::vector<std::uint64_t> wall_keys = join(piece_wall_keys);
  sort_keys(wall_keys, n_spheres(), bucket);
  std::vector<int>().swap(bucket);
  wall_pairs_.replace_keys(wall_keys);
  build_pair_blocks();
  contact_ranges_ = 0;  // the contact partition follows the new lists when next needed

  rebuild_position_ = position_;
  if (!rebuild_orientation_.empty()) rebuild_orientation_ = orientation_;
  built_skin_ = sk;
  neighbors_valid_ = true;
  ++rebuilds_;
  stage_times_.neighbor_lists += seconds_since(t1);
}

// Blocks of consecutive sphere pairs (detail::kKernelBlock) for the vector kernel: the material-pair index
// when all their spheres are plain spheres and the pairs share one material pair, else -1.
void World::build_pair_blocks() {
  const int nm = static_cast<int>(materials_.size());
  constexpr long kb = detail::kKernelBlock;
  // Per whole block of `list`: the law when law_of(q) (-1: not for the kernel) is one for all.
  auto block_laws = [&](const PairList& list, std::vector<int>& out, auto law_of) {
    const long n = static_cast<long>(list.size());
    out.assign((n + kb - 1) / kb, -1);
    CLUMPDEM_PARALLEL_FOR(n)
    for (long blk = 0; blk < n / kb; ++blk) {
      const int law = law_of(kb * blk);
      bool ok = law >= 0;
      for (long q = kb * blk + 1; q < kb * (blk + 1) && ok; ++q) ok = law_of(q) == law;
      if (ok) out[blk] = law;
    }
  };
  block_laws(sphere_pairs_, pair_block_law_, [&](long q) {
    const int i = key_first(sphere_pairs_.key[q]), j = key_second(sphere_pairs_.key[q]);
    const int law = sphere_material_[i] * nm + sphere_material_[j];
    return body_plain_sphere_[sphere_body_[i]] && body_plain_sphere_[sphere_body_[j]] && pair_table_[law].kernel ? law
                                                                                                                 : -1;
  });
  // The same for sphere-wall pairs; the walls packed for the kernel.
  block_laws(wall_pairs_, wall_block_law_, [&](long q) {
    const int i = key_first(wall_pairs_.key[q]);
    const int law = sphere_material_[i] * nm + walls_[key_second(wall_pairs_.key[q])].material;
    return body_plain_sphere_[sphere_body_[i]] && pair_table_[law].kernel ? law : -1;
  });
  wall_data_.assign(8 * walls_.size(), 0.0);
  for (std::size_t w = 0; w < walls_.size(); ++w)
    for (int c = 0; c < 3; ++c) {
      wall_data_[8 * w + c] = walls_[w].point[c];
      wall_data_[8 * w + 3 + c] = walls_[w].normal[c];
    }
  // Whether sphere s is body s throughout (every body a plain sphere).
  spheres_are_bodies_ = n_spheres() == n_bodies();
}

// The partition the contact loop runs by (contact_ranges_ ranges; one per thread, or one
// below kParallelMin bodies): range r takes the bodies [range_body_[r], range_body_[r + 1]),
// the sphere pairs [range_pair_[r], ..) and wall pairs [range_wall_[r], ..) whose (first)
// body is among them (contiguous, as the lists are sorted by sphere and so by body). A
// sphere pair whose second body lies in a later range is a cross pair (cross_pair_, in
// ascending order, so grouped by the range of its first body from cross_first_[r]); the
// cross pairs reaching into range r are cross_in_[cross_in_first_[r] ..), indices into
// cross_pair_, ascending. (Sixteen ranges per thread dealt out round robin were slower
// here: 2026-12-13.)
void World::build_contact_partition(int ranges) {
  const int nb = n_bodies();
  // Ranges of about equal work: a candidate pair (sphere or wall) counts 1, and kTouchWeight
  // more when it touched at the last evaluation (the contact law). Only speed depends on this.
  constexpr double kTouchWeight = 2.0;
  const PairList& sp = sphere_pairs_;
  const PairList& wp = wall_pairs_;
  double total = 0.0;
  for (std::uint8_t t : sp.touching) total += 1.0 + kTouchWeight * t;
  for (std::uint8_t t : wp.touching) total += 1.0 + kTouchWeight * t;
  range_body_.assign(ranges + 1, nb);
  range_body_[0] = 0;
  double done = 0.0;
  int r = 1;
  for (std::size_t k = 0, q = 0; r < ranges;) {
    // `done`: the work of the bodies before `next`, the first body with pairs left.
    const int b = k < sp.size() ? sphere_body_[key_first(sp.key[k])] : nb;
    const int c = q < wp.size() ? sphere_body_[key_first(wp.key[q])] : nb;
    const int next = std::min(b, c);
    if (next == nb) break;
    for (; r < ranges && done >= total * r / ranges; ++r) range_body_[r] = next;
    for (; k < sp.size() && sphere_body_[key_first(sp.key[k])] == next; ++k) done += 1.0 + kTouchWeight * sp.touching[k];
    for (; q < wp.size() && sphere_body_[key_first(wp.key[q])] == next; ++q) done += 1.0 + kTouchWeight * wp.touching[q];
  }
  for (; r < ranges; ++r) range_body_[r] = std::max(range_body_[r - 1], static_cast<int>(static_cast<long>(nb) * r / ranges));
  auto first_at = [&](const PairList& list, int body) {
    const auto it = std::partition_point(list.key.begin(), list.key.end(),
                                         [&](std::uint64_t k) { return sphere_body_[key_first(k)] < body; });
    return static_cast<long>(it - list.key.begin());
  };
  range_pair_.resize(ranges + 1);
  range_wall_.resize(ranges + 1);
  for (int r = 0; r <= ranges; ++r) {
    range_pair_[r] = first_at(sphere_pairs_, range_body_[r]);
    range_wall_[r] = first_at(wall_pairs_, range_body_[r]);
  }
  auto range_of = [&](int body) {
    return static_cast<int>(std::upper_bound(range_body_.begin(), range_body_.end(), body) - range_body_.begin()) - 1;
  };
  // Pairs are visited in ascending order, so every list comes out sorted.
  std::vector<std::vector<long>> in(ranges);
  cross_pair_.clear();
  cross_first_.assign(ranges + 1, 0);
  for (int r = 0; r < ranges; ++r) {
    for (long k = range_pair_[r]; k < range_pair_[r + 1]; ++k) {
      const int b = sphere_body_[key_second(sphere_pairs_.key[k])];
      if (b < range_body_[r + 1]) continue;
      in[range_of(b)].push_back(static_cast<long>(cross_pair_.size()));
      cross_pair_.push_back(k);
    }
    cross_first_[r + 1] = static_cast<long>(cross_pair_.size());
  }
  cross_in_first_.assign(ranges + 1, 0);
  cross_in_.clear();
  for (int r = 0; r < ranges; ++r) {
    cross_in_.insert(cross_in_.end(), in[r].begin(), in[r].end());
    cross_in_first_[r + 1] = static_cast<long>(cross_in_.size());
  }
  cross_touching_.assign(cross_pair_.size(), 0);
  cross_point_.resize(cross_pair_.size());
  contact_ranges_ = ranges;
}

// A contact of member `local` of `body` at the surface point s (the point of its undeformed
// surface on the contact normal) is buried when s lies inside another member k of the same
// body by more than a relative 1e-6: |s - c_k| < r_k (1 - 1e-6). Only members that overlap
// others in the template (precomputed lists) are checked; a plain sphere never is.
bool World::buried(int body, int local, const Vec3& s) const {
  const TemplateMidphase& mid = template_midphase_[body_template_[body]];
  const int first = body_first_sphere_[body];
  for (int e = mid.overlap_first[local]; e < mid.overlap_first[local + 1]; ++e) {
    const int k = first + mid.overlap[e];
    if ((s - sphere_position_[k]).norm() < sphere_radius_[k] * (1.0 - 1e-6)) return true;
  }
  return false;
}

const PairLaw& World::pair_law(int mat_a, int mat_b) const { return pair_table_[mat_a * materials_.size() + mat_b]; }

double World::body_max_inv_inertia(int body) const {
  if (body_isotropic_[body]) return body_inv_inertia_[body];
  return 1.0 / templates_[body_template_[body]]->principal_inertia().minCoeff();
}

// Hertz-Mindlin forces of every candidate pair, and their sums per body. Each range of bodies
// (build_contact_partition(); one per thread) adds its pairs' forces and torques to its
// bodies as it goes, every body's terms in ascending pair order (sphere pairs, then walls)
// from its external load: the same sums, in the same order, whatever the number of threads.
// A cross pair (second body in a later range) is evaluated first (the cross pairs shared out
// among the threads), and its result is then added by both ranges at its place in their
// order; every pair slot (history, force, touching flag) is written by one thread only.
void World::evaluate_contacts() {
  const double h = dt();
  auto surface_velocity = [&](int body, const Vec3& p) {
    return Vec3(contact_velocity_[body] + contact_angular_velocity_[body].cross(p - position_[body]));
  };
  auto body_mass = [&](int body) { return 1.0 / body_inv_mass_[body]; };

  // Whether a JKR contact in tension (overlap <= 0) that touched at the last evaluation holds.
  auto held_in_tension = [&](int mat_i, int mat_j, double overlap, double r_star) {
    return law_touches(pair_law(mat_i, mat_j), overlap, r_star, true);
  };
  // Geometry of a sphere-sphere slot: overlap and unit normal from i to j; false when not
  // touching or buried (the surface of i or of j there is inside its own clump). `before`:
  // whether it touched at the last evaluation (a JKR contact is then held in tension).
  auto sphere_contact = [&](std::uint64_t key, Vec3& n, double& overlap, bool before) {
    const int i = key_first(key), j = key_second(key);
    const Vec3 d = sphere_position_[j] - sphere_position_[i];
    const double reach = sphere_radius_[i] + sphere_radius_[j];
    const double dist_sq = d.squaredNorm();
    const bool tension = jkr_ && before;
    // Clearly apart; exact test below.
    if (dist_sq > reach * reach * (1.0 + 1e-9) && !tension) return false;
    const double dist = std::sqrt(dist_sq);
    overlap = reach - dist;
    if (!(overlap > 0.0) && !(tension && held_in_tension(sphere_material_[i], sphere_material_[j], overlap,
                                                         sphere_radius_[i] * sphere_radius_[j] / reach)))
      return false;
    n = dist > 0.0 ? Vec3(d / dist) : Vec3::UnitZ();
    if (!filter_buried_contacts) return true;
    const int a = sphere_body_[i], b = sphere_body_[j];
    return !((!body_plain_sphere_[a] &&
              buried(a, i - body_first_sphere_[a], sphere_position_[i] + sphere_radius_[i] * n)) ||
             (!body_plain_sphere_[b] &&
              buried(b, j - body_first_sphere_[b], sphere_position_[j] - sphere_radius_[j] * n)));
  };
  // Geometry of a sphere-wall slot: the overlap; false when not touching or buried.
  auto wall_contact = [&](std::uint64_t key, double& overlap, bool before) {
    const int s = key_first(key);
    const Wall& wall = walls_[key_second(key)];
    overlap = sphere_radius_[s] - (sphere_position_[s] - wall.point).dot(wall.normal);
    if (!(overlap > 0.0) &&
        !(jkr_ && before && held_in_tension(sphere_material_[s], wall.material, overlap, sphere_radius_[s])))
      return false;
    const int body = sphere_body_[s];
    return !(filter_buried_contacts && !body_plain_sphere_[body] &&
             buried(body, s - body_first_sphere_[body], sphere_position_[s] - sphere_radius_[s] * wall.normal));
  };
  auto sphere_r_star = [&](std::uint64_t key) {
    const double ri = sphere_radius_[key_first(key)], rj = sphere_radius_[key_second(key)];
    return ri * rj / (ri + rj);
  };
  auto group_of_pair = [&](std::uint64_t key) {
    return pair_key(sphere_body_[key_first(key)], sphere_body_[key_second(key)]);
  };
  auto group_of_wall = [&](std::uint64_t key) { return pair_key(sphere_body_[key_first(key)], -1 - key_second(key)); };

  // Body-pair damping (option): every touching pair of bodies (or body and wall) is damped as
  // one contact of the summed normal stiffness, 2 zeta sqrt(m* sum S), shared in proportion to
  // each sphere contact's stiffness: zeta_i = zeta sqrt(S_i / sum S). S_i ~ sqrt(R*_i d_i)
  // (one material pair per group), summed in slot order (serial: deterministic).
  group_stiffness_.clear();
  if (body_pair_damping) {
    Vec3 n;
    double overlap;
    for (std::uint64_t key : sphere_pairs_.key)
      if (sphere_contact(key, n, overlap, false))
        group_stiffness_[group_of_pair(key)] += std::sqrt(sphere_r_star(key) * overlap);
    for (std::uint64_t key : wall_pairs_.key)
      if (wall_contact(key, overlap, false))
        group_stiffness_[group_of_wall(key)] += std::sqrt(sphere_radius_[key_first(key)] * overlap);
  }
  auto damping_share = [&](std::uint64_t group, double r_star, double overlap) {
    return body_pair_damping ? std::sqrt(std::sqrt(r_star * overlap) / group_stiffness_.find(group)->second) : 1.0;
  };

  const int ranges = threads > 1 && n_bodies() >= kParallelMin ? threads : 1;
  if (contact_ranges_ != ranges) build_contact_partition(ranges);

  // Sphere-sphere: n from i to j, contact point c_i + (r_i - d/2) n; F on b (the j side).
  PairList& sp = sphere_pairs_;
  // The slot of a pair that does not touch: touching flag and history reset.
  auto apart = [](PairList& list, long k) {
    if (!list.touching[k]) return;
    list.touching[k] = 0;
    list.xi[k].setZero();
    if (list.extended) {
      list.rolling[k].setZero();
      list.twisting[k] = 0.0;
    }
  };
  // The law (contact/law.hpp) on one contact by the scalar path: body a the i side (null
  // for a wall), body b the j side, sphere radii r_i (0 for a wall) and r_j; the slot's
  // history updated, its force (and in extended lists its couples and cohesive force) set.
  auto scalar_law = [&](PairList& list, long k, const PairLaw& law, int a, int b, double r_i, double r_j,
                        double overlap, const Vec3& n, const Vec3& p, double r_star, double m_star, double share) {
    using namespace detail::scalar;
    auto lanes = [](const Vec3& v) { return Soa{v[0], v[1], v[2]}; };
    const Vec3 v = a >= 0 ? Vec3(surface_velocity(b, p) - surface_velocity(a, p)) : surface_velocity(b, p);
    Contact c{};
    c.overlap = overlap;
    c.n = lanes(n);
    c.v = lanes(v);
    c.r_star = r_star;
    c.m_star = m_star;
    c.zeta_n = law.zeta_n * share;
    c.zeta_t = law.zeta_t * share;
    History hist{lanes(list.xi[k]), {}, 0.0};
    if (law.extended) {
      const Vec3 w_i = a >= 0 ? contact_angular_velocity_[a] : Vec3::Zero();
      c.w = lanes(contact_angular_velocity_[b] - w_i);
      c.inv_inertia_sum = body_max_inv_inertia(b) + (a >= 0 ? body_max_inv_inertia(a) : 0.0);
      // I_r = 1 / sum 1/(I + m r^2) over the bodies (a wall adds nothing).
      auto rolling_compliance = [&](int body, double r) {
        return 1.0 / (1.0 / body_max_inv_inertia(body) + r * r / body_inv_mass_[body]);
      };
      c.rolling_inertia = 1.0 / (rolling_compliance(b, r_j) + (a >= 0 ? rolling_compliance(a, r_i) : 0.0));
      if (law.cohesion == CohesionModel::sjkr)
        c.area = M_PI * (a >= 0 ? sphere_cap_radius_sq(r_i, r_j, overlap) : overlap * (2.0 * r_j - overlap));
      hist.rolling = lanes(list.rolling[k]);
      hist.twisting = list.twisting[k];
    }
    const Result r = Law::evaluate<true>(law, h, c, true, hist);
    list.xi[k] = Vec3(hist.xi.x, hist.xi.y, hist.xi.z);
    list.force[k] = Vec3(r.force.x, r.force.y, r.force.z);
    list.touching[k] = 1;
    if (list.extended) {
      const Vec3 twisting(r.twisting_torque.x, r.twisting_torque.y, r.twisting_torque.z);
      list.couple[k] = Vec3(r.rolling_torque.x, r.rolling_torque.y, r.rolling_torque.z) + twisting;
      list.twisting_couple[k] = twisting;
      list.cohesion[k] = r.cohesion_force;
      list.rolling[k] = Vec3(hist.rolling.x, hist.rolling.y, hist.rolling.z);
      list.twisting[k] = hist.twisting;
    }
  };
  // Whether list slot k carries a couple (its law has rolling or twisting resistance).
  auto has_couple = [&](const PairList& list, long k, bool wall) {
    if (!list.extended) return false;
    const int s = key_first(list.key[k]);
    const int other = wall ? walls_[key_second(list.key[k])].material : sphere_material_[key_second(list.key[k])];
    return pair_law(sphere_material_[s], other).extended;
  };

  // The slot of pair k by the scalar path, and its contact point; false when it does not touch.
  auto evaluate_pair = [&](long k, Vec3& p) {
    Vec3 n;
    double overlap;
    const std::uint64_t key = sp.key[k];
    if (!sphere_contact(key, n, overlap, sp.touching[k] != 0)) {
      apart(sp, k);
      return false;
    }
    const int i = key_first(key), j = key_second(key);
    const int a = sphere_body_[i], b = sphere_body_[j];
    p = sphere_position_[i] + (sphere_radius_[i] - 0.5 * overlap) * n;
    const double m_star = 1.0 / (body_inv_mass_[a] + body_inv_mass_[b]);  // ma mb / (ma + mb)
    const double r_star = sphere_r_star(key);
    const double share = damping_share(group_of_pair(key), r_star, overlap);
    scalar_law(sp, k, pair_law(sphere_material_[i], sphere_material_[j]), a, b, sphere_radius_[i], sphere_radius_[j],
               overlap, n, p, r_star, m_star, share);
    return true;
  };
  // Blocks of pairs between plain spheres of one material pair go through the vector kernel
  // (the same arithmetic, bit for bit); with body-pair damping, whose share differs per pair,
  // and elsewhere, pair by pair.
  const bool kernels = vector_kernels && !body_pair_damping && has_vector_kernels();
  constexpr int kb = detail::kKernelBlock;
  // Kernel blocks in two passes per chunk of up to chunk_blocks blocks: the geometry of every
  // candidate, then the law over the touching ones only, eight at a time, their results
  // copied back and added to the bodies in pair order. A block of another material pair, or
  // one for the scalar path, first finishes the touching pairs collected before it.
  constexpr int chunk_blocks = (detail::TouchingPairs::kCapacity - kb) / kb;
  const detail::PairBlock arrays{nullptr,
                                 sphere_position_.empty() ? nullptr : sphere_position_[0].data(),
                                 sphere_radius_.data(),
                                 spheres_are_bodies_ ? nullptr : sphere_body_.data(),
                                 body_inv_mass_.data(),
                                 contact_velocity_.empty() ? nullptr : contact_velocity_[0].data(),
                                 contact_angular_velocity_.empty() ? nullptr : contact_angular_velocity_[0].data(),
                                 sp.xi.empty() ? nullptr : sp.xi[0].data(),
                                 nullptr};
  PairList& wp = wall_pairs_;
  // Cross pairs first, in equal shares per thread (any thread may: each pair writes only its
  // own slot, and no range touches a cross pair's slot afterwards), their results kept for
  // both ranges; then (after the barrier of the first loop) the ranges. One parallel region.
  const long n_cross = static_cast<long>(cross_pair_.size());
#ifdef CLUMPDEM_OPENMP
#pragma omp parallel num_threads(ranges) if (ranges > 1)
#endif
  {
#ifdef CLUMPDEM_OPENMP
#pragma omp for schedule(static, 1)
#endif
  for (int r = 0; r < ranges; ++r)
    for (long e = n_cross * r / ranges; e < n_cross * (r + 1) / ranges; ++e) {
      cross_touching_[e] = evaluate_pair(cross_pair_[e], cross_point_[e]);
    }

#ifdef CLUMPDEM_OPENMP
#pragma omp for schedule(static, 1)
#endif
  for (int r = 0; r < ranges; ++r) {
    const int b_end = range_body_[r + 1];
    for (int b = range_body_[r]; b < b_end && !forces_cleared_; ++b) {
      force_[b] = external_loads_ ? external_force_[b] : Vec3::Zero();
      torque_[b] = external_loads_ ? external_torque_[b] : Vec3::Zero();
    }
    // Earlier ranges' cross pairs reaching into this one come first in its bodies' order.
    for (long c = cross_in_first_[r]; c < cross_in_first_[r + 1]; ++c) {
      const long e = cross_in_[c];
      if (!cross_touching_[e]) continue;
      const long k = cross_pair_[e];
      const int b = sphere_body_[key_second(sp.key[k])];
      force_[b] += sp.force[k];
      torque_[b] += (cross_point_[e] - position_[b]).cross(sp.force[k]);
      if (has_couple(sp, k, false)) torque_[b] += sp.couple[k];
    }
    // The first body's terms of pair k (contact point p); the second's too unless it is a
    // cross pair.
    auto add_pair = [&](long k, int a, int b, const Vec3& p) {
      const Vec3& f = sp.force[k];
      const bool couple = has_couple(sp, k, false);
      force_[a] += -f;
      torque_[a] += (p - position_[a]).cross(Vec3(-f));
      if (couple) torque_[a] -= sp.couple[k];
      if (b < b_end) {
        force_[b] += f;
        torque_[b] += (p - position_[b]).cross(f);
        if (couple) torque_[b] += sp.couple[k];
      }
    };
    // This range's cross pairs come in ascending order: `cross` follows them.
    long cross = cross_first_[r];
    auto cross_point = [&](long k) -> const Vec3& {
      while (cross_pair_[cross] < k) ++cross;
      return cross_point_[cross];
    };
    auto scalar_pair = [&](long k) {
      const int a = sphere_body_[key_first(sp.key[k])], b = sphere_body_[key_second(sp.key[k])];
      Vec3 p;
      if (b >= b_end) {
        if (sp.touching[k]) add_pair(k, a, b, cross_point(k));
      } else if (evaluate_pair(k, p)) {
        add_pair(k, a, b, p);
      }
    };
    detail::TouchingPairs t;
    int t_law = -1, t_blocks = 0;
    auto finish = [&] {
      const int n = t.n;
      t_blocks = 0;
      if (n == 0) return;
      const int padded = (n + kb - 1) / kb * kb;
      for (int e = n; e < padded; ++e) {
        t.key[e] = t.key[n - 1];
        t.pair[e] = t.pair[n - 1];
      }
      const PairLaw& law = pair_table_[t_law];
      for (int off = 0; off < n; off += kb) detail::sphere_pair_law8(arrays, law, h, t, off);
      for (int e = 0; e < n; ++e) {
        const long k = t.pair[e];
        const int a = sphere_body_[key_first(sp.key[k])], b = sphere_body_[key_second(sp.key[k])];
        if (b >= b_end) {  // a cross pair: evaluated already; the kernel's result is discarded
          add_pair(k, a, b, cross_point(k));
          continue;
        }
        // The same sums as add_pair(), with the torques the kernel formed.
        const Vec3 f(t.force[0][e], t.force[1][e], t.force[2][e]);
        sp.xi[k] = Vec3(t.xi[0][e], t.xi[1][e], t.xi[2][e]);
        sp.force[k] = f;
        force_[a] += -f;
        torque_[a] += Vec3(t.torque_i[0][e], t.torque_i[1][e], t.torque_i[2][e]);
        force_[b] += f;
        torque_[b] += Vec3(t.torque_j[0][e], t.torque_j[1][e], t.torque_j[2][e]);
      }
      t.n = 0;
    };
    // Pairs [p0, p1): a scalar head up to the first whole block, whole blocks, a scalar tail.
    const long p0 = range_pair_[r], p1 = range_pair_[r + 1];
    long k = p0;
    for (const long head = std::min(p1, (p0 + kb - 1) / kb * kb); k < head; ++k) scalar_pair(k);
    for (; k + kb <= p1; k += kb) {
      const int law = kernels ? pair_block_law_[k / kb] : -1;
      if (law < 0) {
        finish();
        for (long q = k; q < k + kb; ++q) scalar_pair(q);
        continue;
      }
      if (law != t_law || t_blocks == chunk_blocks) {
        finish();
        t_law = law;
      }
      // A cross pair in the block is evaluated again here (its touching flag rewritten with
      // the same value, the history of a pair that came apart already zero) and then skipped.
      detail::PairBlock block = arrays;
      block.key = &sp.key[k];
      block.xi = sp.xi[k].data();
      block.touching = &sp.touching[k];
      detail::sphere_pair_geometry8(block, k, t);
      ++t_blocks;
    }
    finish();
    for (; k < p1; ++k) scalar_pair(k);

    // Sphere-wall: the wall is the "i" side, n = wall normal, R* = r, m* = body mass. Blocks
    // of plain spheres of one material pair through the vector kernel, as above.
    auto scalar_wall = [&](long q) {
      double overlap;
      const std::uint64_t key = wp.key[q];
      if (!wall_contact(key, overlap, wp.touching[q] != 0)) {
        apart(wp, q);
        return;
      }
      const int s = key_first(key);
      const Wall& wall = walls_[key_second(key)];
      const int body = sphere_body_[s];
      const Vec3 p = sphere_position_[s] - (sphere_radius_[s] - 0.5 * overlap) * wall.normal;
      const double share = damping_share(group_of_wall(key), sphere_radius_[s], overlap);
      scalar_law(wp, q, pair_law(sphere_material_[s], wall.material), -1, body, 0.0, sphere_radius_[s], overlap,
                 wall.normal, p, sphere_radius_[s], body_mass(body), share);
      const Vec3& f = wp.force[q];
      force_[body] += f;
      torque_[body] += (p - position_[body]).cross(f);
      if (has_couple(wp, q, true)) torque_[body] += wp.couple[q];
    };
    const long w0 = range_wall_[r], w1 = range_wall_[r + 1];
    long q = w0;
    for (const long head = std::min(w1, (w0 + kb - 1) / kb * kb); q < head; ++q) scalar_wall(q);
    for (; q + kb <= w1; q += kb) {
      const int law = kernels ? wall_block_law_[q / kb] : -1;
      if (law < 0) {
        for (long e = q; e < q + kb; ++e) scalar_wall(e);
        continue;
      }
      double torque[3 * kb], point[3 * kb];
      const detail::WallBlock block{&wp.key[q],
                                    sphere_position_[0].data(),
                                    sphere_radius_.data(),
                                    spheres_are_bodies_ ? nullptr : sphere_body_.data(),
                                    body_inv_mass_.data(),
                                    contact_velocity_[0].data(),
                                    contact_angular_velocity_[0].data(),
                                    wall_data_.data(),
                                    wp.xi[q].data(),
                                    wp.force[q].data(),
                                    point,
                                    &wp.touching[q],
                                    torque};
      const unsigned touching = detail::sphere_walls8(block, pair_table_[law], h);
      for (int e = 0; e < kb; ++e) {
        if (!(touching & (1u << e))) continue;
        const int body = sphere_body_[key_first(wp.key[q + e])];
        force_[body] += wp.force[q + e];
        torque_[body] += Vec3(torque[e], torque[kb + e], torque[2 * kb + e]);
      }
    }
    for (; q < w1; ++q) scalar_wall(q);
  }
  }  // the parallel region
  forces_cleared_ = false;
}

// ---------------------------------------------------------------------------------------------
// Queries
// ---------------------------------------------------------------------------------------------

std::uint64_t World::state_hash() const {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a, 64 bits
  auto add = [&](const void* p, std::size_t bytes) {
    const unsigned char* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < bytes; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  auto add_all = [&](const auto& v) {
    if (!v.empty()) add(v.data(), v.size() * sizeof(v[0]));
  };
  add(&time_, sizeof time_);
  add(&steps_, sizeof steps_);
  add_all(position_);
  add_all(orientation_);
  add_all(velocity_);
  add_all(angular_momentum_);
  for (const PairList* l : {&sphere_pairs_, &wall_pairs_}) {
    add_all(l->key);
    add_all(l->touching);
    add_all(l->xi);
    add_all(l->rolling);
    add_all(l->twisting);
  }
  return h;
}

double World::kinetic_energy() const {
  double e = 0.0;
  for (int b = 0; b < n_bodies(); ++b)
    e += 0.5 * templates_[body_template_[b]]->mass() * velocity_[b].squaredNorm() +
         0.5 * body_angular_velocity()[b].dot(angular_momentum_[b]);
  return e;
}

double World::potential_energy() const {
  double e = 0.0;
  for (int b = 0; b < n_bodies(); ++b) e -= templates_[body_template_[b]]->mass() * gravity_.dot(position_[b]);
  return e;
}

// Normal and overlap are recomputed from the member positions, which have not moved since
// the forces were evaluated (the second half kick changes velocities only).
std::vector<ContactRecord> World::contacts() const {
  // Counted first: the records are reserved at once, not grown by doubling (a record is 104
  // bytes, and doubling would hold up to three times the final array at its last growth).
  std::size_t n_touching = 0;
  for (std::uint8_t t : sphere_pairs_.touching) n_touching += t != 0;
  for (std::uint8_t t : wall_pairs_.touching) n_touching += t != 0;
  std::vector<ContactRecord> out;
  out.reserve(n_touching);
  for (std::size_t k = 0; k < sphere_pairs_.size(); ++k) {
    if (!sphere_pairs_.touching[k]) continue;
    const int i = key_first(sphere_pairs_.key[k]), j = key_second(sphere_pairs_.key[k]);
    const int a = sphere_body_[i], b = sphere_body_[j];
    const Vec3 d = sphere_position_[j] - sphere_position_[i];
    const double dist = d.norm();
    const Vec3 n = dist > 0.0 ? Vec3(d / dist) : Vec3::UnitZ();
    const double overlap = sphere_radius_[i] + sphere_radius_[j] - dist;
    const Vec3 point = sphere_position_[i] + (sphere_radius_[i] - 0.5 * overlap) * n;
    out.push_back(ContactRecord{a, b, i - body_first_sphere_[a], j - body_first_sphere_[b], -1, point, -n, overlap,
                                -sphere_pairs_.force[k]});
    if (sphere_pairs_.extended) {  // the couples on a are the opposite of those on b
      const Vec3& twisting = sphere_pairs_.twisting_couple[k];
      out.back().rolling_torque = twisting - sphere_pairs_.couple[k];
      out.back().twisting_torque = -twisting;
      out.back().cohesion_force = sphere_pairs_.cohesion[k];
    }
  }
  for (std::size_t k = 0; k < wall_pairs_.size(); ++k) {
    if (!wall_pairs_.touching[k]) continue;
    const int s = key_first(wall_pairs_.key[k]), w = key_second(wall_pairs_.key[k]), a = sphere_body_[s];
    const Wall& wall = walls_[w];
    const double overlap = sphere_radius_[s] - (sphere_position_[s] - wall.point).dot(wall.normal);
    const Vec3 point = sphere_position_[s] - (sphere_radius_[s] - 0.5 * overlap) * wall.normal;
    out.push_back(ContactRecord{a, -1, s - body_first_sphere_[a], -1, w, point, wall.normal, overlap,
                                wall_pairs_.force[k]});
    if (wall_pairs_.extended) {
      out.back().rolling_torque = wall_pairs_.couple[k] - wall_pairs_.twisting_couple[k];
      out.back().twisting_torque = wall_pairs_.twisting_couple[k];
      out.back().cohesion_force = wall_pairs_.cohesion[k];
    }
  }
  return out;
}

// The same contacts as contacts(), counted: touching pairs, sphere pairs of one body left out.
ContactCounts World::count_contacts() const {
  ContactCounts c;
  for (std::size_t k = 0; k < sphere_pairs_.size(); ++k)
    if (sphere_pairs_.touching[k] &&
        sphere_body_[key_first(sphere_pairs_.key[k])] != sphere_body_[key_second(sphere_pairs_.key[k])])
      ++c.sphere_sphere;
  for (std::size_t k = 0; k < wall_pairs_.size(); ++k)
    if (wall_pairs_.touching[k]) ++c.sphere_wall;
  return c;
}

}  // namespace clumpdem
