// OdeBroadPhase (hash space and sweep and prune) against BruteForceBroadPhase: the same pairs,
// exactly, on the shared battery of scenes (../broadphase_scenes.hpp): random scenes of varied
// sizes, touching and one-ulp-apart boxes, boxes moving and appended between calls, huge and
// zero-size boxes, inverted boxes and large coordinates.
#include "clumpdem/ode_broadphase.hpp"
#include "broadphase_scenes.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <ostream>
#include <string>
#include <thread>

namespace clumpdem {

void PrintTo(const OdeBroadPhase::Kind& kind, std::ostream* os) {
  *os << (kind == OdeBroadPhase::Kind::hash ? "hash" : "sweep_and_prune");
}

namespace {

using Kind = OdeBroadPhase::Kind;
using bp_test::Pairs;

class OdeKinds : public ::testing::TestWithParam<Kind> {
 protected:
  bp_test::Factory factory() const {
    const Kind kind = GetParam();
    return [kind] { return std::make_unique<OdeBroadPhase>(kind); };
  }
};

TEST_P(OdeKinds, NameSaysWhichSpace) {
  OdeBroadPhase bp(GetParam());
  EXPECT_EQ(bp.name(), GetParam() == Kind::hash ? "ode_hash" : "ode_sap");
}

TEST(OdeBroadPhase, DefaultIsHash) { EXPECT_EQ(OdeBroadPhase().name(), "ode_hash"); }

TEST_P(OdeKinds, EmptyAndSingleBoxGiveNoPairs) { bp_test::empty_and_single_box(factory()); }
TEST_P(OdeKinds, RandomScenesMatchBruteForce) { bp_test::random_scenes(factory(), true); }
TEST_P(OdeKinds, TouchingLatticeMatchesBruteForce) { bp_test::touching_lattice(factory(), true); }
TEST_P(OdeKinds, IdenticalAndPointBoxesAllPair) { bp_test::identical_and_point_boxes(factory(), true); }
TEST_P(OdeKinds, DegenerateBoxesAmongOthersMatchBruteForce) { bp_test::degenerate_boxes_among_others(factory(), true); }
TEST_P(OdeKinds, HugeBoxesAmongSmallMatchBruteForce) { bp_test::huge_boxes_among_small(factory(), true); }
TEST_P(OdeKinds, FlatSceneMatchesBruteForce) { bp_test::flat_scene(factory(), true); }
TEST_P(OdeKinds, MovingAndAppendedBoxesStillAgree) { bp_test::moving_and_appended(factory(), true); }
TEST_P(OdeKinds, SlowDriftOverManyCallsStillAgrees) { bp_test::slow_drift(factory(), true); }
TEST_P(OdeKinds, WallsFirstThenGrainsAgree) { bp_test::walls_first_then_grains(factory(), true); }
TEST_P(OdeKinds, PairsThatSeparateAreDropped) { bp_test::pairs_that_separate(factory()); }
TEST_P(OdeKinds, LargeCoordinatesMatchBruteForce) { bp_test::large_coordinates(factory(), true); }
TEST_P(OdeKinds, InvertedBoxesMatchBruteForce) { bp_test::inverted_boxes(factory(), true); }
TEST_P(OdeKinds, ShorterListStartsANewScene) { bp_test::shorter_list(factory(), true); }
TEST_P(OdeKinds, NonFiniteBoxIsRejected) { bp_test::non_finite_rejected(factory(), true); }
TEST_P(OdeKinds, DensePackingMatchesBruteForce) { bp_test::dense_packing(factory(), true); }

TEST_P(OdeKinds, ManyInstancesAndThreads) {
  // ODE is initialised once for all instances; instances live and die independently, and a
  // broadphase may be used from another thread than the one that made it.
  std::mt19937_64 rng(3);
  const auto boxes = bp_test::random_scene(rng, 300, 3.0, 0.05, 0.3);
  for (int round = 0; round < 3; ++round) {
    auto a = factory()();
    {
      auto b = factory()();
      bp_test::check_against_brute(*b, boxes, "second instance");
    }
    std::thread worker([&] { bp_test::check_against_brute(*a, boxes, "from a thread"); });
    worker.join();
    bp_test::check_against_brute(*a, boxes, "back on the main thread");
  }
}

INSTANTIATE_TEST_SUITE_P(Both, OdeKinds, ::testing::Values(Kind::hash, Kind::sweep_and_prune),
                         [](const ::testing::TestParamInfo<Kind>& info) {
                           return info.param == Kind::hash ? std::string("hash") : std::string("sap");
                         });

}  // namespace
}  // namespace clumpdem
