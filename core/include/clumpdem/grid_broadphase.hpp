// The core's own broadphase: a uniform grid rebuilt on every call (no external library).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "clumpdem/broadphase.hpp"

namespace clumpdem {

// Uniform-grid broadphase, exact: the pairs are BruteForceBroadPhase's (closed intervals,
// overlaps()), i < j, each once, in no particular order (the World sorts what it derives).
//
// Each call: the cell size is the 90th percentile of the boxes' largest extents (all of them
// when the largest is within twice that), so a typical box lies in at most 2 cells per axis;
// boxes are counting-sorted by the cell of their lower corner into flat arrays, and each cell
// is tested against itself and 13 of its 26 neighbours (every cell pair once). Boxes larger
// than a cell are "big": each is tested against the small boxes in the cells it covers, and
// the big ones among themselves by the same method one level up (recursively). Cells are
// bounded (about 2 per box): a scene too spread out (a body far away) clamps its outliers into
// the border cells, which stays exact. State kept between calls is scratch memory only.
class GridBroadPhase : public BroadPhase {
 public:
  // boxes: one per body, m, all coordinates finite (std::invalid_argument otherwise).
  void find_pairs(const std::vector<Aabb>& boxes, std::vector<std::pair<int, int>>& pairs) override;
  std::string name() const override { return "grid"; }
  // Threads the pair loop may use (OpenMP).
  void set_threads(int threads) override { threads_ = threads; }

  // Scratch of one level of the recursion (kept between calls, so that a call does not take
  // fresh pages: about 64 bytes per box at level 0).
  struct Level {
    std::vector<int> ids;              // box indices of this level's set (level 0: all, not stored)
    std::vector<int> small, big;       // box indices of the small and the big boxes
    std::vector<std::int32_t> start;   // counting sort: first slot of each cell, cells + 1
    std::vector<int> order;            // box index of each slot
    std::vector<double> lo[3], hi[3];  // boxes in slot order (flat, for the pair loops)
    std::vector<double> scratch;
  };

 private:
  // Pairs among the level's m boxes.
  void pairs_of(int depth, int m, const std::vector<Aabb>& boxes, std::vector<std::pair<int, int>>& pairs);
  std::vector<Level> levels_;
  int threads_ = 1;
};

}  // namespace clumpdem
