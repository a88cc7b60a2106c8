// Stage: the partition of the contact pass over threads (docs/performance.md "Threads"): ranges
// of consecutive bodies of about equal work, and the cross pairs between ranges.
#include "world/stages.hpp"

#include <algorithm>
#include <cmath>

#ifdef CLUMPDEM_OPENMP
#include <omp.h>
#endif

namespace clumpdem::stages {

// The partition the contact loop runs by (work.contact_ranges ranges; one per thread, or one
// below kParallelMin bodies): range r takes the bodies [work.range_body[r], work.range_body[r + 1]),
// the sphere pairs [work.range_pair[r], ..) and wall pairs [work.range_wall[r], ..) whose (first)
// body is among them (contiguous, as the lists are sorted by sphere and so by body). A
// sphere pair whose second body lies in a later range is a cross pair (work.cross_pair, in
// ascending order, so grouped by the range of its first body from work.cross_first[r]); the
// cross pairs reaching into range r are work.cross_in[work.cross_in_first[r] ..), indices into
// work.cross_pair, ascending. (Sixteen ranges per thread dealt out round robin were slower
// here: 2026-12-13.)
void build_contact_partition(const WorldModel& model, const WorldState& state, WorldWorkspace& work, int ranges) {
  const int nb = model.n_bodies();
  // Ranges of about equal work: a candidate pair (sphere or wall) counts 1, and kTouchWeight
  // more when it touched at the last evaluation (the contact law). Only speed depends on this.
  constexpr double kTouchWeight = 2.0;
  const PairList& sp = state.sphere_pairs;
  const PairList& wp = state.wall_pairs;
  double total = 0.0;
  for (std::uint8_t t : sp.touching) total += 1.0 + kTouchWeight * t;
  for (std::uint8_t t : wp.touching) total += 1.0 + kTouchWeight * t;
  work.range_body.assign(ranges + 1, nb);
  work.range_body[0] = 0;
  double done = 0.0;
  int r = 1;
  for (std::size_t k = 0, q = 0; r < ranges;) {
    // `done`: the work of the bodies before `next`, the first body with pairs left.
    const int b = k < sp.size() ? model.sphere_body[key_first(sp.key[k])] : nb;
    const int c = q < wp.size() ? model.sphere_body[key_first(wp.key[q])] : nb;
    const int next = std::min(b, c);
    if (next == nb) break;
    for (; r < ranges && done >= total * r / ranges; ++r) work.range_body[r] = next;
    for (; k < sp.size() && model.sphere_body[key_first(sp.key[k])] == next; ++k)
      done += 1.0 + kTouchWeight * sp.touching[k];
    for (; q < wp.size() && model.sphere_body[key_first(wp.key[q])] == next; ++q)
      done += 1.0 + kTouchWeight * wp.touching[q];
  }
  for (; r < ranges; ++r)
    work.range_body[r] = std::max(work.range_body[r - 1], static_cast<int>(static_cast<long>(nb) * r / ranges));
  auto first_at = [&](const PairList& list, int body) {
    const auto it = std::partition_point(list.key.begin(), list.key.end(),
                                         [&](std::uint64_t k) { return model.sphere_body[key_first(k)] < body; });
    return static_cast<long>(it - list.key.begin());
  };
  work.range_pair.resize(ranges + 1);
  work.range_wall.resize(ranges + 1);
  for (int r = 0; r <= ranges; ++r) {
    work.range_pair[r] = first_at(state.sphere_pairs, work.range_body[r]);
    work.range_wall[r] = first_at(state.wall_pairs, work.range_body[r]);
  }
  auto range_of = [&](int body) {
    return static_cast<int>(std::upper_bound(work.range_body.begin(), work.range_body.end(), body) -
                            work.range_body.begin()) -
           1;
  };
  // Pairs are visited in ascending order, so every list comes out sorted.
  std::vector<std::vector<long>> in(ranges);
  work.cross_pair.clear();
  work.cross_first.assign(ranges + 1, 0);
  for (int r = 0; r < ranges; ++r) {
    for (long k = work.range_pair[r]; k < work.range_pair[r + 1]; ++k) {
      const int b = model.sphere_body[key_second(state.sphere_pairs.key[k])];
      if (b < work.range_body[r + 1]) continue;
      in[range_of(b)].push_back(static_cast<long>(work.cross_pair.size()));
      work.cross_pair.push_back(k);
    }
    work.cross_first[r + 1] = static_cast<long>(work.cross_pair.size());
  }
  work.cross_in_first.assign(ranges + 1, 0);
  work.cross_in.clear();
  for (int r = 0; r < ranges; ++r) {
    work.cross_in.insert(work.cross_in.end(), in[r].begin(), in[r].end());
    work.cross_in_first[r + 1] = static_cast<long>(work.cross_in.size());
  }
  work.cross_touching.assign(work.cross_pair.size(), 0);
  work.cross_point.resize(work.cross_pair.size());
  work.contact_ranges = ranges;
}

}  // namespace clumpdem::stages
