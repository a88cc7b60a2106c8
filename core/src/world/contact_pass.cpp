// Stage: the contact pass (docs/method.md "Contact law", "Contact sub-models", "Multi-contact
// damping"): the composed law of every candidate pair, by the vector kernels where they may take
// a block and by the scalar path otherwise, and the force and torque sums per body in a fixed
// order whatever the number of threads.
#include "world/stages.hpp"

#include <algorithm>
#include <cmath>

#ifdef CLUMPDEM_OPENMP
#include <omp.h>
#endif

#include "../sphere_kernels.hpp"
#include "clumpdem/contact_law.hpp"
#include "contact/scalar.hpp"

namespace clumpdem::stages {

namespace {

// A contact of member `local` of `body` at the surface point s (the point of its undeformed
// surface on the contact normal) is buried when s lies inside another member k of the same
// body by more than a relative 1e-6: |s - c_k| < r_k (1 - 1e-6). Only members that overlap
// others in the template (precomputed lists) are checked; a plain sphere never is.
bool buried(const WorldModel& model, const WorldState& state, int body, int local, const Vec3& s) {
  const TemplateMidphase& mid = model.template_midphase[model.body_template[body]];
  const int first = model.body_first_sphere[body];
  for (int e = mid.overlap_first[local]; e < mid.overlap_first[local + 1]; ++e) {
    const int k = first + mid.overlap[e];
    if ((s - state.sphere_position[k]).norm() < model.sphere_radius[k] * (1.0 - 1e-6)) return true;
  }
  return false;
}

}  // namespace

// Hertz-Mindlin forces of every candidate pair, and their sums per body. Each range of bodies
// (build_contact_partition(); one per thread) adds its pairs' forces and torques to its
// bodies as it goes, every body's terms in ascending pair order (sphere pairs, then walls)
// from its external load: the same sums, in the same order, whatever the number of threads.
// A cross pair (second body in a later range) is evaluated first (the cross pairs shared out
// among the threads), and its result is then added by both ranges at its place in their
// order; every pair slot (history, force, touching flag) is written by one thread only.
void evaluate_contacts(const WorldModel& model, WorldState& state, WorldWorkspace& work, const StepOptions& opt) {
  const double h = opt.h;
  // The contact's kinematics from its two sides, as the kernels form them (contact/assembly.hpp).
  using Asm = detail::scalar::ContactAssembly<detail::scalar::Lane>;
  const int threads = opt.threads;

  // Whether a JKR contact in tension (overlap <= 0) that touched at the last evaluation holds.
  // A point x of sphere pair k's second body as the pair sees it: x itself, or with periodic
  // boundaries its image near the first body (docs/method.md "Periodic boundaries").
  auto seen = [&](long k, const Vec3& x) { return state.seen(model, static_cast<std::size_t>(k), x); };
  auto held_in_tension = [&](int mat_i, int mat_j, double overlap, double r_star) {
    return law_touches(model.pair_law(mat_i, mat_j), overlap, r_star, true);
  };
  // Geometry of a sphere-sphere slot: overlap and unit normal from i to j; false when not
  // touching or buried (the surface of i or of j there is inside its own clump). `before`:
  // whether it touched at the last evaluation (a JKR contact is then held in tension).
  // `k`: the slot (for its periodic image).
  auto sphere_contact = [&](long k, std::uint64_t key, Vec3& n, double& overlap, bool before) {
    const int i = key_first(key), j = key_second(key);
    const Vec3 d = seen(k, state.sphere_position[j]) - state.sphere_position[i];
    const double reach = model.sphere_radius[i] + model.sphere_radius[j];
    const double dist_sq = d.squaredNorm();
    const bool tension = model.jkr && before;
    // Clearly apart; exact test below.
    if (dist_sq > reach * reach * (1.0 + 1e-9) && !tension) return false;
    const double dist = std::sqrt(dist_sq);
    overlap = reach - dist;
    if (!(overlap > 0.0) && !(tension && held_in_tension(model.sphere_material[i], model.sphere_material[j], overlap,
                                                         model.sphere_radius[i] * model.sphere_radius[j] / reach)))
      return false;
    n = dist > 0.0 ? Vec3(d / dist) : Vec3::UnitZ();
    if (!opt.filter_buried) return true;
    const int a = model.sphere_body[i], b = model.sphere_body[j];
    return !((!model.body_plain_sphere[a] && buried(model, state, a, i - model.body_first_sphere[a],
                                                    state.sphere_position[i] + model.sphere_radius[i] * n)) ||
             (!model.body_plain_sphere[b] && buried(model, state, b, j - model.body_first_sphere[b],
                                                    state.sphere_position[j] - model.sphere_radius[j] * n)));
  };
  // Geometry of a sphere-wall slot: the overlap; false when not touching or buried.
  auto wall_contact = [&](std::uint64_t key, double& overlap, bool before) {
    const int s = key_first(key);
    const Wall& wall = model.walls[key_second(key)];
    overlap = model.sphere_radius[s] - (state.sphere_position[s] - wall.point).dot(wall.normal);
    if (!(overlap > 0.0) &&
        !(model.jkr && before &&
          held_in_tension(model.sphere_material[s], wall.material, overlap, model.sphere_radius[s])))
      return false;
    const int body = model.sphere_body[s];
    return !(opt.filter_buried && !model.body_plain_sphere[body] &&
             buried(model, state, body, s - model.body_first_sphere[body],
                    state.sphere_position[s] - model.sphere_radius[s] * wall.normal));
  };
  auto sphere_r_star = [&](std::uint64_t key) {
    return Asm::pair_r_star(model.sphere_radius[key_first(key)], model.sphere_radius[key_second(key)]);
  };
  auto group_of_pair = [&](std::uint64_t key) {
    return pair_key(model.sphere_body[key_first(key)], model.sphere_body[key_second(key)]);
  };
  auto group_of_wall = [&](std::uint64_t key) {
    return pair_key(model.sphere_body[key_first(key)], -1 - model.plane_wall_id[key_second(key)]);
  };
  auto group_of_mesh = [&](std::uint64_t key) {
    return pair_key(model.sphere_body[key_first(key)], -1 - model.mesh_wall_id[key_second(key)]);
  };

  // Mesh walls: this evaluation's contacts from the candidate triangles (mesh_hits(), serial,
  // in key order), each taking the history of the last evaluation's contact of the same sphere
  // and mesh whose normal is nearest (within 60 degrees): a contact keeps its history as it
  // passes from one triangle to the next. Only touching contacts are kept (JKR: and those held
  // in tension).
  MeshContacts& mc = state.mesh_contacts;
  if (!model.meshes.empty() || mc.size() > 0) {
    using detail::scalar::lanes;
    using detail::scalar::vec;
    // Filled in the workspace's spare lists (their capacity kept), then swapped in.
    MeshContacts& next = work.mesh_spare;
    PairList& l = next.list;
    l.key.clear(), l.xi.clear(), l.force.clear(), l.touching.clear(), l.rolling.clear();
    l.couple.clear(), l.twisting_couple.clear(), l.twisting.clear(), l.cohesion.clear();
    next.normal.clear(), next.point.clear(), next.overlap.clear();
    next.list.extended = model.extended;
    const MeshCandidates& cand = state.mesh_candidates;
    std::vector<MeshHit>& hits = work.mesh_hits;
    std::vector<Vec3>& normals = work.mesh_normals;
    std::vector<int> match;
    std::vector<std::uint8_t> taken;
    std::vector<Mat3> rotations;  // per mesh, its frame to the world's
    for (const MeshWall& m : model.meshes) rotations.push_back(quat_to_matrix(m.orientation));
    std::size_t old = 0;
    for (std::size_t k = 0; k < cand.size(); ++k) {
      const std::uint64_t key = cand.key[k];
      const int s = key_first(key), mi = key_second(key), body = model.sphere_body[s];
      while (old < mc.size() && mc.list.key[old] < key) ++old;
      std::size_t old_end = old;
      while (old_end < mc.size() && mc.list.key[old_end] == key) ++old_end;
      const MeshWall& m = model.meshes[mi];
      const Mat3& rot = rotations[mi];
      const double rs = model.sphere_radius[s];
      mesh_hits(m, rot.transpose() * (state.sphere_position[s] - m.position), rs + (model.jkr ? model.jkr_reach : 0.0),
                &cand.triangle[cand.first[k]], static_cast<int>(cand.first[k + 1] - cand.first[k]), hits);
      if (hits.empty()) continue;
      // Greedy: the pair (hit, old contact) of largest normal dot product first.
      normals.clear();
      for (const MeshHit& hit : hits) normals.push_back(rot * hit.normal);
      match.assign(hits.size(), -1);
      taken.assign(old_end - old, 0);
      for (;;) {
        double best = 0.5;
        int bi = -1, bj = -1;
        for (std::size_t i = 0; i < hits.size(); ++i)
          for (std::size_t j = old; j < old_end; ++j)
            if (match[i] < 0 && !taken[j - old] && normals[i].dot(mc.normal[j]) > best) {
              best = normals[i].dot(mc.normal[j]);
              bi = static_cast<int>(i), bj = static_cast<int>(j);
            }
        if (bi < 0) break;
        match[bi] = bj;
        taken[bj - old] = 1;
      }
      for (std::size_t i = 0; i < hits.size(); ++i) {
        const Vec3& n = normals[i];
        const double overlap = rs - hits[i].distance;
        const int j = match[i];
        const bool before = j >= 0 && mc.list.touching[j];
        if (!(overlap > 0.0) &&
            !(model.jkr && before && held_in_tension(model.sphere_material[s], m.material, overlap, rs)))
          continue;
        if (opt.filter_buried && !model.body_plain_sphere[body] &&
            buried(model, state, body, s - model.body_first_sphere[body], state.sphere_position[s] - rs * n))
          continue;
        l.key.push_back(key);
        l.xi.push_back(j >= 0 ? mc.list.xi[j] : Vec3::Zero());
        l.force.push_back(Vec3::Zero());
        l.touching.push_back(before);
        if (l.extended) {
          const bool carried = j >= 0 && mc.list.extended;
          l.rolling.push_back(carried ? mc.list.rolling[j] : Vec3::Zero());
          l.twisting.push_back(carried ? mc.list.twisting[j] : 0.0);
          l.couple.push_back(Vec3::Zero());
          l.twisting_couple.push_back(Vec3::Zero());
          l.cohesion.push_back(0.0);
        }
        next.normal.push_back(n);
        next.point.push_back(vec(Asm::wall_point(lanes(state.sphere_position[s]), rs, overlap, lanes(n))));
        next.overlap.push_back(overlap);
      }
    }
    std::swap(mc, next);
  }

  // Body-pair damping (option): every touching pair of bodies (or body and wall) is damped as
  // one contact of the summed normal stiffness, 2 zeta sqrt(m* sum S), shared in proportion to
  // each sphere contact's stiffness: zeta_i = zeta sqrt(S_i / sum S). S_i ~ sqrt(R*_i d_i)
  // (one material pair per group), summed in slot order (serial: deterministic).
  work.group_stiffness.clear();
  if (opt.body_pair_damping) {
    Vec3 n;
    double overlap;
    for (std::size_t k = 0; k < state.sphere_pairs.size(); ++k) {
      const std::uint64_t key = state.sphere_pairs.key[k];
      if (sphere_contact(static_cast<long>(k), key, n, overlap, false))
        work.group_stiffness[group_of_pair(key)] += std::sqrt(sphere_r_star(key) * overlap);
    }
    for (std::uint64_t key : state.wall_pairs.key)
      if (wall_contact(key, overlap, false))
        work.group_stiffness[group_of_wall(key)] += std::sqrt(model.sphere_radius[key_first(key)] * overlap);
    for (std::size_t k = 0; k < mc.size(); ++k)
      if (mc.overlap[k] > 0.0)
        work.group_stiffness[group_of_mesh(mc.list.key[k])] +=
            std::sqrt(model.sphere_radius[key_first(mc.list.key[k])] * mc.overlap[k]);
  }
  auto damping_share = [&](std::uint64_t group, double r_star, double overlap) {
    return opt.body_pair_damping ? std::sqrt(std::sqrt(r_star * overlap) / work.group_stiffness.find(group)->second)
                                 : 1.0;
  };

  const int ranges = threads > 1 && model.n_bodies() >= kParallelMin ? threads : 1;
  if (work.contact_ranges != ranges) build_contact_partition(model, state, work, ranges);

  // Sphere-sphere: n from i to j, contact point c_i + (r_i - d/2) n; F on b (the j side).
  PairList& sp = state.sphere_pairs;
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
  // One side of a contact for the assembly (contact/assembly.hpp): body b's centre of mass,
  // the contact velocities and 1/m, its member's radius r, and for extended laws 1/I_min and
  // omega from the stored angular momentum (L(t + h/2) while stepping).
  using detail::scalar::Body;
  using detail::scalar::lanes;
  using detail::scalar::vec;
  // `at`: its centre of mass as the contact sees it (seen()).
  auto side = [&](int b, double r, bool extended, const Vec3& at) {
    Body s{lanes(at),
           lanes(state.contact_velocity[b]),
           lanes(state.contact_angular_velocity[b]),
           {},
           model.body_inv_mass[b],
           0.0,
           r};
    if (extended) {
      s.inv_inertia = model.body_max_inv_inertia(b);
      s.w_half = lanes(model.body_isotropic[b]
                           ? Vec3(state.angular_momentum[b] * model.body_inv_inertia[b])
                           : angular_velocity_of(state.orientation[b], state.angular_momentum[b],
                                                 model.templates[model.body_template[b]]->principal_inertia()));
    }
    return s;
  };
  // The law (contact/law.hpp) on one contact by the scalar path: sides i (unread for a wall) and
  // j, overlap, normal, contact point, R* and damping share; the slot's history updated, its
  // force (and in extended lists its couples and cohesive force) set.
  // A moving wall (its kinematics `moving`, else null): its surface velocity at p and its angular
  // velocity are taken from the sphere's.
  auto scalar_law = [&](PairList& list, long k, const PairLaw& law, bool wall, const Body& i, const Body& j,
                        double overlap, const Vec3& n, const Vec3& p, double r_star, double share,
                        const WallKinematics* moving = nullptr) {
    using namespace detail::scalar;
    const Soa nl = lanes(n), pl = lanes(p);
    Contact c = law.extended ? (wall ? Asm::contact<true, true>(law, overlap, nl, pl, r_star, share, i, j)
                                     : Asm::contact<false, true>(law, overlap, nl, pl, r_star, share, i, j))
                             : (wall ? Asm::contact<true, false>(law, overlap, nl, pl, r_star, share, i, j)
                                     : Asm::contact<false, false>(law, overlap, nl, pl, r_star, share, i, j));
    if (moving) {
      c.v = lanes(Vec3(vec(c.v) - moving->velocity_at(p)));
      if (law.extended) {
        c.w = lanes(Vec3(vec(c.w) - moving->angular_velocity));
        c.w_half = lanes(Vec3(vec(c.w_half) - moving->angular_velocity));
      }
    }
    History hist{lanes(list.xi[k]), {}, 0.0};
    if (law.extended) {
      hist.rolling = lanes(list.rolling[k]);
      hist.twisting = list.twisting[k];
    }
    const Result r = Law::evaluate<Features::all>(law, h, c, true, hist);
    list.xi[k] = vec(hist.xi);
    list.force[k] = vec(r.force);
    list.touching[k] = 1;
    if (list.extended) {
      const Vec3 twisting = vec(r.twisting_torque);
      list.couple[k] = vec(r.rolling_torque) + twisting;
      list.twisting_couple[k] = twisting;
      list.cohesion[k] = r.cohesion_force;
      list.rolling[k] = vec(hist.rolling);
      list.twisting[k] = hist.twisting;
    }
  };
  // Whether list slot k carries a couple (its law has rolling or twisting resistance).
  auto has_couple = [&](const PairList& list, long k, bool wall) {
    if (!list.extended) return false;
    const int s = key_first(list.key[k]);
    const int other =
        wall ? model.walls[key_second(list.key[k])].material : model.sphere_material[key_second(list.key[k])];
    return model.pair_law(model.sphere_material[s], other).extended;
  };

  // The slot of pair k by the scalar path, and its contact point; false when it does not touch.
  auto evaluate_pair = [&](long k, Vec3& p) {
    Vec3 n;
    double overlap;
    const std::uint64_t key = sp.key[k];
    if (!sphere_contact(k, key, n, overlap, sp.touching[k] != 0)) {
      apart(sp, k);
      return false;
    }
    const int i = key_first(key), j = key_second(key);
    const double ri = model.sphere_radius[i], rj = model.sphere_radius[j];
    p = vec(Asm::pair_point(lanes(state.sphere_position[i]), ri, overlap, lanes(n)));
    const double r_star = Asm::pair_r_star(ri, rj);
    const double share = damping_share(group_of_pair(key), r_star, overlap);
    const PairLaw& law = model.pair_law(model.sphere_material[i], model.sphere_material[j]);
    const int bi = model.sphere_body[i], bj = model.sphere_body[j];
    scalar_law(sp, k, law, false, side(bi, ri, law.extended, state.position[bi]),
               side(bj, rj, law.extended, seen(k, state.position[bj])), overlap, n, p, r_star, share);
    return true;
  };
  // Blocks of pairs between plain spheres of one material pair go through the vector kernel
  // (the same arithmetic, bit for bit); with body-pair damping, whose share differs per pair,
  // and elsewhere, pair by pair.
  const bool kernels = opt.kernels && !opt.body_pair_damping;
  constexpr int kb = detail::kKernelBlock;
  // Kernel blocks in two passes per chunk of up to chunk_blocks blocks: the geometry of every
  // candidate, then the law over the touching ones only, eight at a time, their results
  // copied back and added to the bodies in pair order. A block of another material pair, or
  // one for the scalar path, first finishes the touching pairs collected before it.
  constexpr int chunk_blocks = (detail::TouchingPairs::kCapacity - kb) / kb;
  detail::PairBlock arrays{nullptr,
                           state.sphere_position.empty() ? nullptr : state.sphere_position[0].data(),
                           model.sphere_radius.data(),
                           model.spheres_are_bodies ? nullptr : model.sphere_body.data(),
                           model.body_inv_mass.data(),
                           state.contact_velocity.empty() ? nullptr : state.contact_velocity[0].data(),
                           state.contact_angular_velocity.empty() ? nullptr : state.contact_angular_velocity[0].data(),
                           sp.xi.empty() ? nullptr : sp.xi[0].data(),
                           nullptr};
  if (sp.extended && !sp.rolling.empty()) {  // the history of the rolling and twisting sub-models
    arrays.angular_momentum = state.angular_momentum[0].data();
    arrays.inv_inertia = model.body_inv_inertia.data();
    arrays.rolling = sp.rolling[0].data();
    arrays.twisting = sp.twisting.data();
  }
  PairList& wp = state.wall_pairs;
  // Cross pairs first, in equal shares per thread (any thread may: each pair writes only its
  // own slot, and no range touches a cross pair's slot afterwards), their results kept for
  // both ranges; then (after the barrier of the first loop) the ranges. One parallel region.
  const long n_cross = static_cast<long>(work.cross_pair.size());
#ifdef CLUMPDEM_OPENMP
#pragma omp parallel num_threads(ranges) if (ranges > 1)
#endif
  {
#ifdef CLUMPDEM_OPENMP
#pragma omp for schedule(static, 1)
#endif
    for (int r = 0; r < ranges; ++r)
      for (long e = n_cross * r / ranges; e < n_cross * (r + 1) / ranges; ++e) {
        work.cross_touching[e] = evaluate_pair(work.cross_pair[e], work.cross_point[e]);
      }

#ifdef CLUMPDEM_OPENMP
#pragma omp for schedule(static, 1)
#endif
    for (int r = 0; r < ranges; ++r) {
      const int b_end = work.range_body[r + 1];
      for (int b = work.range_body[r]; b < b_end && !state.forces_cleared; ++b) {
        state.force[b] = state.external_loads ? state.external_force[b] : Vec3::Zero();
        state.torque[b] = state.external_loads ? state.external_torque[b] : Vec3::Zero();
      }
      // Earlier ranges' cross pairs reaching into this one come first in its bodies' order.
      for (long c = work.cross_in_first[r]; c < work.cross_in_first[r + 1]; ++c) {
        const long e = work.cross_in[c];
        if (!work.cross_touching[e]) continue;
        const long k = work.cross_pair[e];
        const int b = model.sphere_body[key_second(sp.key[k])];
        state.force[b] += sp.force[k];
        state.torque[b] += (work.cross_point[e] - seen(k, state.position[b])).cross(sp.force[k]);
        if (has_couple(sp, k, false)) state.torque[b] += sp.couple[k];
      }
      // The first body's terms of pair k (contact point p); the second's too unless it is a
      // cross pair.
      auto add_pair = [&](long k, int a, int b, const Vec3& p) {
        const Vec3& f = sp.force[k];
        const bool couple = has_couple(sp, k, false);
        state.force[a] += -f;
        state.torque[a] += (p - state.position[a]).cross(Vec3(-f));
        if (couple) state.torque[a] -= sp.couple[k];
        if (b < b_end) {
          state.force[b] += f;
          state.torque[b] += (p - seen(k, state.position[b])).cross(f);
          if (couple) state.torque[b] += sp.couple[k];
        }
      };
      // This range's cross pairs come in ascending order: `cross` follows them.
      long cross = work.cross_first[r];
      auto cross_point = [&](long k) -> const Vec3& {
        while (work.cross_pair[cross] < k) ++cross;
        return work.cross_point[cross];
      };
      auto scalar_pair = [&](long k) {
        const int a = model.sphere_body[key_first(sp.key[k])], b = model.sphere_body[key_second(sp.key[k])];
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
        const PairLaw& law = model.pair_table[t_law];
        for (int off = 0; off < n; off += kb) detail::sphere_pair_law8(arrays, law, h, t, off);
        for (int e = 0; e < n; ++e) {
          const long k = t.pair[e];
          const int a = model.sphere_body[key_first(sp.key[k])], b = model.sphere_body[key_second(sp.key[k])];
          if (b >= b_end) {  // a cross pair: evaluated already; the kernel's result is discarded
            add_pair(k, a, b, cross_point(k));
            continue;
          }
          // The same sums as add_pair(), with the torques the kernel formed.
          const Vec3 f(t.force[0][e], t.force[1][e], t.force[2][e]);
          sp.xi[k] = Vec3(t.xi[0][e], t.xi[1][e], t.xi[2][e]);
          sp.force[k] = f;
          state.force[a] += -f;
          state.torque[a] += Vec3(t.torque_i[0][e], t.torque_i[1][e], t.torque_i[2][e]);
          if (law.extended) {
            const Vec3 couple(t.couple[0][e], t.couple[1][e], t.couple[2][e]);
            sp.rolling[k] = Vec3(t.rolling[0][e], t.rolling[1][e], t.rolling[2][e]);
            sp.twisting[k] = t.twisting[e];
            sp.couple[k] = couple;
            sp.twisting_couple[k] = Vec3(t.twisting_couple[0][e], t.twisting_couple[1][e], t.twisting_couple[2][e]);
            sp.cohesion[k] = t.cohesion[e];
            state.torque[a] -= couple;
          }
          state.force[b] += f;
          state.torque[b] += Vec3(t.torque_j[0][e], t.torque_j[1][e], t.torque_j[2][e]);
          if (law.extended) state.torque[b] += sp.couple[k];
        }
        t.n = 0;
      };
      // Pairs [p0, p1): a scalar head up to the first whole block, whole blocks, a scalar tail.
      const long p0 = work.range_pair[r], p1 = work.range_pair[r + 1];
      long k = p0;
      for (const long head = std::min(p1, (p0 + kb - 1) / kb * kb); k < head; ++k) scalar_pair(k);
      detail::PairBlock block = arrays;  // its slots set per block below
      for (; k + kb <= p1; k += kb) {
        const int law = kernels ? work.pair_block_law[k / kb] : -1;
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
        block.key = &sp.key[k];
        block.xi = sp.xi[k].data();
        block.touching = &sp.touching[k];
        if (arrays.rolling) {
          block.rolling = sp.rolling[k].data();
          block.twisting = &sp.twisting[k];
        }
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
        const Wall& wall = model.walls[key_second(key)];
        const int body = model.sphere_body[s];
        const double rs = model.sphere_radius[s];
        const Vec3 p = vec(Asm::wall_point(lanes(state.sphere_position[s]), rs, overlap, lanes(wall.normal)));
        const double share = damping_share(group_of_wall(key), rs, overlap);
        const PairLaw& law = model.pair_law(model.sphere_material[s], wall.material);
        const Body sphere = side(body, rs, law.extended, state.position[body]);
        const int id = model.plane_wall_id[key_second(key)];
        scalar_law(wp, q, law, true, sphere, sphere, overlap, wall.normal, p, rs, share,
                   model.wall_moving(id) ? &model.wall_kinematics[id] : nullptr);
        const Vec3& f = wp.force[q];
        state.force[body] += f;
        state.torque[body] += (p - state.position[body]).cross(f);
        if (has_couple(wp, q, true)) state.torque[body] += wp.couple[q];
      };
      const long w0 = work.range_wall[r], w1 = work.range_wall[r + 1];
      long q = w0;
      for (const long head = std::min(w1, (w0 + kb - 1) / kb * kb); q < head; ++q) scalar_wall(q);
      for (; q + kb <= w1; q += kb) {
        const int law = kernels ? work.wall_block_law[q / kb] : -1;
        if (law < 0) {
          for (long e = q; e < q + kb; ++e) scalar_wall(e);
          continue;
        }
        double torque[3 * kb], point[3 * kb];
        detail::WallBlock block{&wp.key[q],
                                state.sphere_position[0].data(),
                                model.sphere_radius.data(),
                                model.spheres_are_bodies ? nullptr : model.sphere_body.data(),
                                model.body_inv_mass.data(),
                                state.contact_velocity[0].data(),
                                state.contact_angular_velocity[0].data(),
                                model.wall_data.data(),
                                wp.xi[q].data(),
                                wp.force[q].data(),
                                point,
                                &wp.touching[q],
                                torque};
        const PairLaw& wall_law = model.pair_table[law];
        if (wall_law.extended) {
          block.angular_momentum = state.angular_momentum[0].data();
          block.inv_inertia = model.body_inv_inertia.data();
          block.rolling = wp.rolling[q].data();
          block.twisting = &wp.twisting[q];
          block.couple = wp.couple[q].data();
          block.twisting_couple = wp.twisting_couple[q].data();
          block.cohesion = &wp.cohesion[q];
        }
        const unsigned touching = detail::sphere_walls8(block, wall_law, h);
        for (int e = 0; e < kb; ++e) {
          if (!(touching & (1u << e))) continue;
          const int body = model.sphere_body[key_first(wp.key[q + e])];
          state.force[body] += wp.force[q + e];
          state.torque[body] += Vec3(torque[e], torque[kb + e], torque[2 * kb + e]);
          if (wall_law.extended) state.torque[body] += wp.couple[q + e];
        }
      }
      for (; q < w1; ++q) scalar_wall(q);
    }
  }  // the parallel region

  // Mesh contacts, serially after every body's pair and plane terms: the wall is the "i" side
  // as for a plane, n its contact normal.
  for (std::size_t k = 0; k < mc.size(); ++k) {
    const std::uint64_t key = mc.list.key[k];
    const int s = key_first(key), body = model.sphere_body[s];
    const double rs = model.sphere_radius[s];
    const PairLaw& law = model.pair_law(model.sphere_material[s], model.meshes[key_second(key)].material);
    const double share = mc.overlap[k] > 0.0 ? damping_share(group_of_mesh(key), rs, mc.overlap[k]) : 1.0;
    const Body sphere = side(body, rs, law.extended, state.position[body]);
    const int id = model.mesh_wall_id[key_second(key)];
    scalar_law(mc.list, static_cast<long>(k), law, true, sphere, sphere, mc.overlap[k], mc.normal[k], mc.point[k], rs,
               share, model.wall_moving(id) ? &model.wall_kinematics[id] : nullptr);
    const Vec3& f = mc.list.force[k];
    state.force[body] += f;
    state.torque[body] += (mc.point[k] - state.position[body]).cross(f);
    if (law.extended) state.torque[body] += mc.list.couple[k];
  }
  state.forces_cleared = false;
}

}  // namespace clumpdem::stages
