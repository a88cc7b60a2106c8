// A broadphase backed by the Open Dynamics Engine's collision spaces: its multi-resolution
// hash space (dHashSpace) or its sweep and prune space (dSweepAndPruneSpace). ODE's types stay
// in the source file (pimpl), so including this header needs no ODE headers or flags.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "clumpdem/broadphase.hpp"

namespace clumpdem {

// ODE proposes candidate pairs; each is then tested with overlaps(), so the pairs reported
// are exactly BruteForceBroadPhase's (closed intervals), i < j, no duplicates, sorted by
// (i, j). One ODE geom per box index is kept between calls. ODE is initialised once per
// process (dInitODE2, by the first OdeBroadPhase) and left initialised (see the source).
class OdeBroadPhase : public BroadPhase {
 public:
  // Which ODE space proposes the candidates.
  enum class Kind {
    hash,            // dHashSpace: cells of 2^k m at several levels k, fitted to the boxes
    sweep_and_prune  // dSweepAndPruneSpace: radix-sorted along the boxes' widest axis
  };

  explicit OdeBroadPhase(Kind kind = Kind::hash);
  ~OdeBroadPhase() override;
  OdeBroadPhase(const OdeBroadPhase&) = delete;
  OdeBroadPhase& operator=(const OdeBroadPhase&) = delete;

  // boxes: one per body, m, all coordinates finite (std::invalid_argument otherwise); the
  // list may grow between calls. A shorter list than last time starts over from scratch.
  // The hash space takes at most kMaxHashBoxes boxes: ODE keeps an n x n bit table per call.
  void find_pairs(const std::vector<Aabb>& boxes, std::vector<std::pair<int, int>>& pairs) override;
  // "ode_hash" or "ode_sap".
  std::string name() const override;

  static constexpr int kMaxHashBoxes = 100000;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace clumpdem
