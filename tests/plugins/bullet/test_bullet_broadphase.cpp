// BulletBroadPhase (both kinds) against BruteForceBroadPhase: the same pairs, exactly, on the
// shared battery of scenes (../broadphase_scenes.hpp, also run by the ODE and grid suites):
// random scenes of varied sizes, touching and one-ulp-apart boxes, identical and point boxes,
// boxes moving and appended between calls, huge and zero-size boxes, inverted boxes, large
// coordinates and boxes leaving the sweep-and-prune bounds, non-finite boxes refused.
#include "clumpdem/bullet_broadphase.hpp"
#include "broadphase_scenes.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <ostream>
#include <string>

namespace clumpdem {

// gtest prints test parameters with this (found by argument-dependent lookup).
void PrintTo(const BulletBroadPhase::Kind& kind, std::ostream* os) {
  *os << (kind == BulletBroadPhase::Kind::dbvt ? "dbvt" : "sweep_and_prune");
}

namespace {

using Kind = BulletBroadPhase::Kind;

class BulletKinds : public ::testing::TestWithParam<Kind> {
 protected:
  bp_test::Factory factory() const {
    const Kind kind = GetParam();
    return [kind] { return std::make_unique<BulletBroadPhase>(kind); };
  }
};

TEST_P(BulletKinds, NameSaysWhichBroadphase) {
  BulletBroadPhase bp(GetParam());
  EXPECT_EQ(bp.name(), GetParam() == Kind::dbvt ? "bullet_dbvt" : "bullet_sap");
}

TEST(BulletBroadPhase, DefaultIsDbvt) { EXPECT_EQ(BulletBroadPhase().name(), "bullet_dbvt"); }

// The World sorts the pairs itself; Bullet's output is sorted too, and the checks ask for it.
TEST_P(BulletKinds, EmptyAndSingleBoxGiveNoPairs) { bp_test::empty_and_single_box(factory()); }
TEST_P(BulletKinds, RandomScenesMatchBruteForce) { bp_test::random_scenes(factory(), true); }
TEST_P(BulletKinds, TouchingLatticeMatchesBruteForce) { bp_test::touching_lattice(factory(), true); }
TEST_P(BulletKinds, IdenticalAndPointBoxesAllPair) { bp_test::identical_and_point_boxes(factory(), true); }
TEST_P(BulletKinds, DegenerateBoxesAmongOthersMatchBruteForce) {
  bp_test::degenerate_boxes_among_others(factory(), true);
}
TEST_P(BulletKinds, HugeBoxesAmongSmallMatchBruteForce) { bp_test::huge_boxes_among_small(factory(), true); }
TEST_P(BulletKinds, FlatSceneMatchesBruteForce) { bp_test::flat_scene(factory(), true); }
TEST_P(BulletKinds, MovingAndAppendedBoxesStillAgree) { bp_test::moving_and_appended(factory(), true); }
TEST_P(BulletKinds, SlowDriftOverManyCallsStillAgrees) { bp_test::slow_drift(factory(), true); }
TEST_P(BulletKinds, WallsFirstThenGrainsAgree) { bp_test::walls_first_then_grains(factory(), true); }
TEST_P(BulletKinds, PairsThatSeparateAreDropped) { bp_test::pairs_that_separate(factory()); }
TEST_P(BulletKinds, LargeCoordinatesAndBoxesLeavingTheBounds) { bp_test::large_coordinates(factory(), true); }
TEST_P(BulletKinds, InvertedBoxesMatchBruteForce) { bp_test::inverted_boxes(factory(), true); }
TEST_P(BulletKinds, ShorterListStartsANewScene) { bp_test::shorter_list(factory(), true); }
TEST_P(BulletKinds, NonFiniteBoxIsRejected) { bp_test::non_finite_rejected(factory(), true); }
TEST_P(BulletKinds, DensePackingMatchesBruteForce) { bp_test::dense_packing(factory(), true); }

INSTANTIATE_TEST_SUITE_P(Both, BulletKinds, ::testing::Values(Kind::dbvt, Kind::sweep_and_prune),
                         [](const ::testing::TestParamInfo<Kind>& info) {
                           return info.param == Kind::dbvt ? std::string("dbvt") : std::string("sap");
                         });

}  // namespace
}  // namespace clumpdem
