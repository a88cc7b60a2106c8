// A broadphase backed by Bullet (double-precision build): its dynamic AABB tree
// (btDbvtBroadphase) or its 32-bit sweep and prune (bt32BitAxisSweep3). Bullet's types stay
// in the source file (pimpl), so including this header needs no Bullet headers or flags.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "clumpdem/broadphase.hpp"

namespace clumpdem {

// Bullet proposes candidate pairs; each is then tested with overlaps(), so the pairs
// reported are exactly BruteForceBroadPhase's (closed intervals), i < j, no duplicates,
// sorted by (i, j). One Bullet proxy per box index is kept between calls.
class BulletBroadPhase : public BroadPhase {
 public:
  // Which Bullet broadphase proposes the candidates.
  enum class Kind {
    dbvt,            // btDbvtBroadphase: dynamic AABB tree, no world bounds
    sweep_and_prune  // bt32BitAxisSweep3: world bounds fitted to the boxes, refitted as needed
  };

  explicit BulletBroadPhase(Kind kind = Kind::dbvt);
  ~BulletBroadPhase() override;

  // boxes: one per body, m, all coordinates finite (std::invalid_argument otherwise); the
  // list may grow between calls. A shorter list than last time starts over from scratch.
  void find_pairs(const std::vector<Aabb>& boxes, std::vector<std::pair<int, int>>& pairs) override;
  // "bullet_dbvt" or "bullet_sap".
  std::string name() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace clumpdem
