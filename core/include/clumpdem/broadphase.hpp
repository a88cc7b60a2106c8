// The broadphase interface that plugins implement (Bullet, ODE), and the core's own
// brute-force implementation that tests compare them against.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "clumpdem/aabb.hpp"
#include "clumpdem/types.hpp"

namespace clumpdem {

// Candidate pairs of boxes that overlap (closed intervals on every axis).
class BroadPhase {
 public:
  virtual ~BroadPhase() = default;
  // Writes into `pairs` every (i, j), i < j, whose boxes overlap, in any order and without
  // duplicates. `boxes` has one box per body; its size may change between calls (bodies
  // are only ever appended), and the implementation may keep state between calls.
  virtual void find_pairs(const std::vector<Aabb>& boxes, std::vector<std::pair<int, int>>& pairs) = 0;
  virtual std::string name() const = 0;
  // How many threads find_pairs() may use (the World passes its own count before each call);
  // a back end that cannot use them ignores it.
  virtual void set_threads(int) {}
};

// O(n^2) twin: every pair tested. Obviously correct; for tests and tiny scenes.
class BruteForceBroadPhase : public BroadPhase {
 public:
  void find_pairs(const std::vector<Aabb>& boxes, std::vector<std::pair<int, int>>& pairs) override;
  std::string name() const override { return "brute_force"; }
};

inline bool overlaps(const Aabb& a, const Aabb& b) {
  return (a.lower.array() <= b.upper.array()).all() && (b.lower.array() <= a.upper.array()).all();
}

}  // namespace clumpdem
