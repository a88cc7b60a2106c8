// GridBroadPhase against BruteForceBroadPhase: the same pair set, exactly, on the shared
// battery of scenes (tests/plugins/broadphase_scenes.hpp; the grid makes no promise of order),
// plus scenes aimed at the grid: its big-box levels, a spread-out scene whose outliers are
// clamped into border cells, and the settle_spheres lattice at full size.
#include "clumpdem/grid_broadphase.hpp"
#include "../plugins/broadphase_scenes.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <random>

namespace clumpdem {
namespace {

using bp_test::Pairs;

bp_test::Factory grid() {
  return [] { return std::make_unique<GridBroadPhase>(); };
}

TEST(GridBroadPhase, Name) { EXPECT_EQ(GridBroadPhase().name(), "grid"); }
TEST(GridBroadPhase, EmptyAndSingleBoxGiveNoPairs) { bp_test::empty_and_single_box(grid()); }
TEST(GridBroadPhase, RandomScenesMatchBruteForce) { bp_test::random_scenes(grid(), false); }
TEST(GridBroadPhase, TouchingLatticeMatchesBruteForce) { bp_test::touching_lattice(grid(), false); }
TEST(GridBroadPhase, IdenticalAndPointBoxesAllPair) { bp_test::identical_and_point_boxes(grid(), false); }
TEST(GridBroadPhase, DegenerateBoxesAmongOthersMatchBruteForce) {
  bp_test::degenerate_boxes_among_others(grid(), false);
}
TEST(GridBroadPhase, HugeBoxesAmongSmallMatchBruteForce) { bp_test::huge_boxes_among_small(grid(), false); }
TEST(GridBroadPhase, FlatSceneMatchesBruteForce) { bp_test::flat_scene(grid(), false); }
TEST(GridBroadPhase, MovingAndAppendedBoxesStillAgree) { bp_test::moving_and_appended(grid(), false); }
TEST(GridBroadPhase, SlowDriftOverManyCallsStillAgrees) { bp_test::slow_drift(grid(), false); }
TEST(GridBroadPhase, WallsFirstThenGrainsAgree) { bp_test::walls_first_then_grains(grid(), false); }
TEST(GridBroadPhase, LargeCoordinatesMatchBruteForce) { bp_test::large_coordinates(grid(), false); }
TEST(GridBroadPhase, InvertedBoxesMatchBruteForce) { bp_test::inverted_boxes(grid(), false); }
TEST(GridBroadPhase, ShorterListStartsANewScene) { bp_test::shorter_list(grid(), false); }
TEST(GridBroadPhase, NonFiniteBoxIsRejected) { bp_test::non_finite_rejected(grid(), false); }
TEST(GridBroadPhase, DensePackingMatchesBruteForce) { bp_test::dense_packing(grid(), false); }

TEST(GridBroadPhase, PairsThatSeparateAreDropped) {
  GridBroadPhase bp;
  const Aabb a{Vec3(0, 0, 0), Vec3(1, 1, 1)};
  std::vector<Aabb> boxes{a, Aabb{Vec3(1.0, 0.5, 0.5), Vec3(2, 1.5, 1.5)}, Aabb{Vec3(5, 5, 5), Vec3(6, 6, 6)}};
  bp_test::check_against_brute(bp, boxes, "touching", false);
  boxes[1] = Aabb{Vec3(std::nextafter(1.0, 2.0), 0.5, 0.5), Vec3(2, 1.5, 1.5)};
  EXPECT_TRUE(bp_test::check_against_brute(bp, boxes, "one ulp apart", false).empty());
}

TEST(GridBroadPhase, NestedBigBoxLevels) {
  // Boxes in four size classes, a decade apart, each class touching the others: every level
  // of big boxes, and the pairs across levels.
  std::mt19937_64 rng(41);
  std::vector<Aabb> boxes;
  for (double h : {1e-3, 1e-2, 1e-1, 1.0}) {
    const int count = h < 5e-3 ? 3000 : h < 5e-2 ? 300 : h < 0.5 ? 30 : 4;
    auto some = bp_test::random_scene(rng, count, 2.0, 0.8 * h, h);
    boxes.insert(boxes.end(), some.begin(), some.end());
  }
  for (std::size_t k = 0; k < boxes.size(); k += 97) {  // some exactly touching a bigger one
    Aabb& b = boxes[k];
    const Aabb& big = boxes[boxes.size() - 1 - k % 30];
    const double w = b.upper[0] - b.lower[0];
    b.lower[0] = big.upper[0];
    b.upper[0] = big.upper[0] + w;
  }
  GridBroadPhase bp;
  bp_test::check_against_brute(bp, boxes, "four size classes", false);
}

TEST(GridBroadPhase, SettleSpheresLatticeAtFullSize) {
  // The settle_spheres benchmark's boxes, 40 x 40 x 10 (half-extent R + skin/2 = 1.1 mm on a
  // 2.2 mm lattice: every box touches its 26 neighbours' boxes exactly or nearly).
  std::vector<Aabb> boxes;
  for (int k = 0; k < 10; ++k)
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 40; ++i) {
        const Vec3 c((i + 0.5) * 2.2e-3, (j + 0.5) * 2.2e-3, (k + 0.5) * 2.2e-3);
        boxes.push_back(bp_test::box_at(c, Vec3::Constant(1e-3 + 1e-4)));
      }
  GridBroadPhase bp;
  bp_test::check_against_brute(bp, boxes, "settle_spheres lattice", false);
}

}  // namespace
}  // namespace clumpdem
