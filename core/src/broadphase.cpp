#include "clumpdem/broadphase.hpp"

namespace clumpdem {

void BruteForceBroadPhase::find_pairs(const std::vector<Aabb>& boxes, std::vector<std::pair<int, int>>& pairs) {
  pairs.clear();
  const int n = static_cast<int>(boxes.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (overlaps(boxes[i], boxes[j])) pairs.emplace_back(i, j);
}

}  // namespace clumpdem
