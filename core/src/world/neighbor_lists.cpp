// Stage: the neighbour lists (docs/method.md "Neighbour lists (skin)", "Midphase and buried
// contacts"): body boxes and the broadphase, the member-sphere and sphere-wall pairs within the
// skin, the contact history carried over by key, and the vector kernels' block tables.
#include "world/stages.hpp"

#include <algorithm>
#include <cmath>

#ifdef CLUMPDEM_OPENMP
#include <omp.h>
#endif
#include <limits>
#include <stdexcept>
#include <string>

#include "../sphere_kernels.hpp"

namespace clumpdem {

// Only touching slots carry a history over a rebuild: a slot that does not touch has xi = +0
// and touching = 0, which is what a new slot gets. The others are dropped, their storage
// returned.
void PairList::keep_touching() {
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

void PairList::replace_keys(std::vector<std::uint64_t>& keys) {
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

namespace stages {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// Sorts keys by their first index, then each bucket by the second index; linear in the
// number of keys for short buckets. In place: a counting sort whose keys are swapped into the
// buckets of their first index (each key is moved once, to its bucket's next free slot).
// `bucket` is scratch (2 n_first + 1 ints).
void sort_keys(std::vector<std::uint64_t>& keys, int n_first, std::vector<int>& bucket) {
  bucket.assign(2 * static_cast<std::size_t>(n_first) + 1, 0);
  int* start = bucket.data();       // start[i]: first slot of bucket i, start[n_first] = size
  int* next = start + n_first + 1;  // next[i]: bucket i's first slot not yet filled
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

// Blocks of consecutive sphere pairs (detail::kKernelBlock) for the vector kernel: the material-pair index
// when all their spheres are plain spheres and the pairs share one material pair, else -1.
void build_pair_blocks(const WorldModel& model, const WorldState& state, WorldWorkspace& work, int threads) {
  const int nm = static_cast<int>(model.materials.size());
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
  // A pair through a periodic image takes the scalar path (the kernels take the spheres where
  // they are).
  const bool images = !state.sphere_pair_image.empty();
  block_laws(state.sphere_pairs, work.pair_block_law, [&](long q) {
    const int i = key_first(state.sphere_pairs.key[q]), j = key_second(state.sphere_pairs.key[q]);
    const int law = model.sphere_material[i] * nm + model.sphere_material[j];
    return model.body_plain_sphere[model.sphere_body[i]] && model.body_plain_sphere[model.sphere_body[j]] &&
                   model.pair_table[law].kernel &&
                   !(images && state.sphere_pair_image[q] != PeriodicCell::kNoImage)
               ? law
               : -1;
  });
  // The same for sphere-wall pairs.
  block_laws(state.wall_pairs, work.wall_block_law, [&](long q) {
    const int i = key_first(state.wall_pairs.key[q]);
    const int w = key_second(state.wall_pairs.key[q]);
    const int law = model.sphere_material[i] * nm + model.walls[w].material;
    // A moving plane takes the scalar path (the kernels take the wall at rest).
    return model.body_plain_sphere[model.sphere_body[i]] && model.pair_table[law].kernel &&
                   !model.wall_moving(model.plane_wall_id[w])
               ? law
               : -1;
  });
}

}  // namespace

bool rebuild_due(const WorldWorkspace& work, double skin, double moved_sq) {
  // A NaN displacement makes a rebuild due (it never suppresses one).
  return skin != work.built_skin || !(moved_sq <= 0.25 * work.built_skin * work.built_skin);
}

namespace {
// Pieces of the loops of a rebuild, one per thread (each filling its own key list; the lists
// are joined and sorted, so the result does not depend on the split).
int rebuild_pieces(const WorldModel& model, const StepOptions& opt) {
  return opt.threads > 1 && model.n_bodies() >= kParallelMin ? opt.threads : 1;
}
}  // namespace

namespace {

// Periodic boundaries: every body's centre of mass brought into the cell (its member spheres
// placed again from it), the cells it moved by added to its image count.
void wrap_bodies(const WorldModel& model, WorldState& state) {
  const int n = model.n_bodies();
  state.image.resize(n, {0, 0, 0});
  bool moved = false;
  for (int b = 0; b < n; ++b) {
    std::array<int, 3> cells;
    const Vec3 x = model.periodic.wrap(state.position[b], &cells);
    if (cells[0] == 0 && cells[1] == 0 && cells[2] == 0) continue;
    state.position[b] = x;
    for (int a = 0; a < 3; ++a) state.image[b][a] += cells[a];
    moved = true;
  }
  if (moved) place_spheres(model, state);
}

// The body pairs with periodic images (docs/method.md "Periodic boundaries"): the broadphase
// also sees a ghost of each body's box shifted by each image that brings it within reach of
// the cell, and a pair with a ghost is a pair with its body. Refused unless every box is
// narrower than half the cell along each periodic axis: then two bodies meet through one image
// at most, and a body never meets its own.
void periodic_body_pairs(const WorldModel& model, const std::vector<Aabb>& boxes, BroadPhase& broadphase,
                         std::vector<std::pair<int, int>>& pairs) {
  const PeriodicCell& cell = model.periodic;
  Vec3 widest = Vec3::Zero();
  for (const Aabb& box : boxes) widest = widest.cwiseMax(box.upper - box.lower);
  static const char* const names[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a)
    if (cell.on[a] && !(2.0 * widest[a] < cell.length(a)))
      throw std::invalid_argument(
          std::string("periodic cell along ") + names[a] + " is " + std::to_string(cell.length(a)) +
          " m long, but a body's reach (its bounding box plus the skin) spans " + std::to_string(widest[a]) +
          " m: the cell must be more than twice as long (enlarge the cell, or use smaller bodies or skin)");
  const Vec3 window_lower = cell.lower - widest, window_upper = cell.upper + widest;
  std::vector<Aabb> all(boxes);
  std::vector<int> owner;
  for (int b = 0; b < static_cast<int>(boxes.size()); ++b)
    for (std::uint8_t code = 0; code < 27; ++code) {
      const int o[3] = {code / 9 - 1, code / 3 % 3 - 1, code % 3 - 1};
      if (code == PeriodicCell::kNoImage || (o[0] && !cell.on[0]) || (o[1] && !cell.on[1]) || (o[2] && !cell.on[2]))
        continue;
      const Vec3 s = cell.shift(code);
      const Aabb ghost{boxes[b].lower + s, boxes[b].upper + s};
      bool near = true;  // within reach of the cell along every periodic axis
      for (int a = 0; a < 3; ++a)
        near = near && (!cell.on[a] || (ghost.upper[a] >= window_lower[a] && ghost.lower[a] <= window_upper[a]));
      if (near) {
        all.push_back(ghost);
        owner.push_back(b);
      }
    }
  std::vector<std::pair<int, int>> raw;
  broadphase.find_pairs(all, raw);
  const int n = static_cast<int>(boxes.size());
  pairs.clear();
  for (auto [u, v] : raw) {
    const int a = u < n ? u : owner[u - n], b = v < n ? v : owner[v - n];
    if (a != b) pairs.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
}

}  // namespace

BodyPairs find_body_pairs(const WorldModel& model, WorldState& state, BroadPhase& broadphase, const StepOptions& opt) {
  if (model.periodic.any()) wrap_bodies(model, state);
  const double sk = opt.skin;
  const int threads = opt.threads;
  const int pieces = rebuild_pieces(model, opt);
  BodyPairs out;
  out.old_sphere_pairs = state.sphere_pairs.size();
  out.old_wall_pairs = state.wall_pairs.size();
  for (PairList* l : {&state.sphere_pairs, &state.wall_pairs}) {
    std::vector<Vec3>().swap(l->force);
    std::vector<Vec3>().swap(l->couple);
    std::vector<Vec3>().swap(l->twisting_couple);
    std::vector<double>().swap(l->cohesion);
    l->keep_touching();
    l->extended = model.extended;  // the new lists hold the extended history from here on
  }
  // Body boxes, enlarged by half the skin on every side.
  std::vector<Aabb> boxes(model.n_bodies());
  CLUMPDEM_PARALLEL_FOR(model.n_bodies())
  for (int b = 0; b < model.n_bodies(); ++b) {
    const int first = model.body_first_sphere[b];
    const int count = model.templates[model.body_template[b]]->n_spheres();
    Aabb box{Vec3::Constant(kInf), Vec3::Constant(-kInf)};
    for (int k = first; k < first + count; ++k) {
      const Vec3 r = Vec3::Constant(model.sphere_radius[k] + 0.5 * sk);
      box.lower = box.lower.cwiseMin(state.sphere_position[k] - r);
      box.upper = box.upper.cwiseMax(state.sphere_position[k] + r);
    }
    boxes[b] = box;
  }
  broadphase.set_threads(pieces);
  if (!model.periodic.any()) {
    broadphase.find_pairs(boxes, out.pairs);
    return out;
  }
  periodic_body_pairs(model, boxes, broadphase, out.pairs);
  return out;
}

void build_pair_lists(const WorldModel& model, WorldState& state, WorldWorkspace& work, const StepOptions& opt,
                      BodyPairs& candidates) {
  const double sk = opt.skin;
  const int threads = opt.threads;
  const int pieces = rebuild_pieces(model, opt);
  const std::size_t n_sphere_pairs = candidates.old_sphere_pairs, n_wall_pairs = candidates.old_wall_pairs;
  const std::vector<std::pair<int, int>>& body_pairs = candidates.pairs;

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
  const PeriodicCell& cell = model.periodic;
  const bool periodic = cell.any();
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
      const Vec3 d = state.sphere_position[i] - state.sphere_position[j];
      if ((periodic ? cell.nearest(d) : d).norm() < model.sphere_radius[i] + model.sphere_radius[j] + sk)
        push_key(keys, pair_key(i, j));
    };
    for (long e = n_body_pairs * piece / pieces; e < n_body_pairs * (piece + 1) / pieces; ++e) {
      auto [a, b] = body_pairs[e];
      if (a > b) std::swap(a, b);
      const int na = model.templates[model.body_template[a]]->n_spheres(),
                nb = model.templates[model.body_template[b]]->n_spheres();
      const int fa = model.body_first_sphere[a], fb = model.body_first_sphere[b];
      if (na == 1 && nb == 1) {
        test(fa, fb);
        continue;
      }
      // P: the body whose frame the query runs in (more members), Q: the other.
      const bool a_is_p = na >= nb;
      const int p = a_is_p ? a : b, q = a_is_p ? b : a;
      const Mat3 rp_t = quat_to_matrix(state.orientation[p]).transpose();
      const Mat3 rotation = rp_t * quat_to_matrix(state.orientation[q]);
      const Vec3 separation = state.position[q] - state.position[p];
      const Vec3 translation = rp_t * (periodic ? cell.nearest(separation) : separation);
      const double slack = 1e-9 * (sk + state.position[p].norm() + state.position[q].norm() +
                                   model.templates[model.body_template[p]]->bounding_radius() +
                                   model.templates[model.body_template[q]]->bounding_radius());
      candidates.clear();
      model.template_midphase[model.body_template[p]].tree.query_pairs(
          model.template_midphase[model.body_template[q]].tree, rotation, translation, sk + slack, candidates);
      for (const auto& [ip, jq] : candidates) {
        if (a_is_p)
          test(fa + ip, fb + jq);
        else
          test(fa + jq, fb + ip);
      }
    }
  }
  std::vector<std::pair<int, int>>().swap(candidates.pairs);
  std::vector<std::uint64_t> keys = join(piece_keys);
  std::vector<int> bucket;
  sort_keys(keys, model.n_spheres(), bucket);
  state.sphere_pairs.replace_keys(keys);
  // Periodic boundaries: each pair's image, fixed until the next rebuild.
  state.sphere_pair_image.clear();
  if (periodic) {
    state.sphere_pair_image.resize(state.sphere_pairs.size());
    for (std::size_t k = 0; k < state.sphere_pairs.size(); ++k) {
      const std::uint64_t key = state.sphere_pairs.key[k];
      state.sphere_pair_image[k] =
          cell.nearest_image(state.sphere_position[key_second(key)] - state.sphere_position[key_first(key)]);
    }
  }

  // Sphere-wall pairs within the skin: a plain sphere is tested directly against every wall;
  // a clump queries its tree with each wall's plane in its frame (skin enlarged as above), and
  // the candidates are decided by the world-frame test. Pieces of consecutive bodies.
  const int n_walls = static_cast<int>(model.walls.size());
  std::vector<std::vector<std::uint64_t>> piece_wall_keys(pieces);
#ifdef CLUMPDEM_OPENMP
#pragma omp parallel for schedule(static, 1) num_threads(pieces) if (pieces > 1)
#endif
  for (int piece = 0; piece < pieces; ++piece) {
    std::vector<std::uint64_t>& wall_keys = piece_wall_keys[piece];
    wall_keys.reserve((n_wall_pairs + n_wall_pairs / 8) / pieces + 1024);
    std::vector<int> members;
    auto wall_test = [&](int s, int w) {
      if ((state.sphere_position[s] - model.walls[w].point).dot(model.walls[w].normal) < model.sphere_radius[s] + sk)
        push_key(wall_keys, pair_key(s, w));
    };
    const int b_end = static_cast<int>(static_cast<long>(model.n_bodies()) * (piece + 1) / pieces);
    for (int b = static_cast<int>(static_cast<long>(model.n_bodies()) * piece / pieces); b < b_end && n_walls > 0;
         ++b) {
      const Template& t = *model.templates[model.body_template[b]];
      const int first = model.body_first_sphere[b];
      if (t.n_spheres() == 1) {
        for (int w = 0; w < n_walls; ++w) wall_test(first, w);
        continue;
      }
      const Mat3 r_t = quat_to_matrix(state.orientation[b]).transpose();
      for (int w = 0; w < n_walls; ++w) {
        const Wall& wall = model.walls[w];
        const double slack = 1e-9 * (sk + state.position[b].norm() + wall.point.norm() + t.bounding_radius());
        members.clear();
        model.template_midphase[model.body_template[b]].tree.query_plane(
            r_t * wall.normal, (state.position[b] - wall.point).dot(wall.normal), sk + slack, members);
        for (int k : members) wall_test(first + k, w);
      }
    }
  }
  std::vector<std::uint64_t> wall_keys = join(piece_wall_keys);
  sort_keys(wall_keys, model.n_spheres(), bucket);
  std::vector<int>().swap(bucket);
  state.wall_pairs.replace_keys(wall_keys);
  build_mesh_candidates(model, state, sk);
  build_pair_blocks(model, state, work, threads);
  work.contact_ranges = 0;  // the contact partition follows the new lists when next needed

  work.rebuild_position = state.position;
  if (!work.rebuild_orientation.empty()) work.rebuild_orientation = state.orientation;
  work.built_skin = sk;
  ++work.rebuilds;
}

}  // namespace stages
}  // namespace clumpdem
