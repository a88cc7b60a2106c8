// BulletBroadPhase (both kinds) against BruteForceBroadPhase: same pairs, exactly, on random
// scenes, touching and identical boxes, moving and appended boxes, and large coordinates.
// The scene generator and the checker are shared with the other back ends' tests
// (../broadphase_scenes.hpp).
#include "clumpdem/bullet_broadphase.hpp"
#include "broadphase_scenes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <ostream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace clumpdem {

// gtest prints test parameters with this (found by argument-dependent lookup).
void PrintTo(const BulletBroadPhase::Kind& kind, std::ostream* os) {
  *os << (kind == BulletBroadPhase::Kind::dbvt ? "dbvt" : "sweep_and_prune");
}

namespace {

using Kind = BulletBroadPhase::Kind;
using bp_test::box_at;
using bp_test::check_against_brute;
using bp_test::Pairs;
using bp_test::random_scene;

class BulletKinds : public ::testing::TestWithParam<Kind> {};

TEST_P(BulletKinds, NameSaysWhichBroadphase) {
  BulletBroadPhase bp(GetParam());
  EXPECT_EQ(bp.name(), GetParam() == Kind::dbvt ? "bullet_dbvt" : "bullet_sap");
}

TEST(BulletBroadPhase, DefaultIsDbvt) { EXPECT_EQ(BulletBroadPhase().name(), "bullet_dbvt"); }

TEST_P(BulletKinds, EmptyAndSingleBoxGiveNoPairs) {
  BulletBroadPhase bp(GetParam());
  Pairs pairs = {{0, 1}};
  bp.find_pairs({}, pairs);
  EXPECT_TRUE(pairs.empty());
  const Aabb one{Vec3(0, 0, 0), Vec3(1, 1, 1)};
  pairs = {{0, 1}};
  bp.find_pairs({one}, pairs);
  EXPECT_TRUE(pairs.empty());
  bp.find_pairs({one}, pairs);  // again, with the proxy kept
  EXPECT_TRUE(pairs.empty());
  bp.find_pairs({one, one}, pairs);  // appended: identical boxes overlap
  EXPECT_EQ(pairs, (Pairs{{0, 1}}));
  bp.find_pairs({}, pairs);  // a new, empty scene
  EXPECT_TRUE(pairs.empty());
  bp.find_pairs({one}, pairs);
  EXPECT_TRUE(pairs.empty());
}

TEST_P(BulletKinds, RandomScenesMatchBruteForce) {
  const int sizes[] = {2, 3, 10, 50, 200, 700, 2000};
  for (int n : sizes) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      std::mt19937_64 rng(seed * 1000003u + static_cast<std::uint64_t>(n));
      // About a few neighbours per box: domain side ~ cbrt(n) * typical box size.
      const double domain = 0.6 * std::cbrt(static_cast<double>(n)) + 0.5;
      const auto boxes = random_scene(rng, n, domain, 0.02, 0.4);
      BulletBroadPhase bp(GetParam());
      const Pairs got = check_against_brute(bp, boxes, "n=" + std::to_string(n) + " seed=" + std::to_string(seed));
      if (n >= 200) {
        EXPECT_GT(got.size(), static_cast<std::size_t>(n) / 4) << "scene too sparse to test much";
      }
    }
  }
}

TEST_P(BulletKinds, TouchingLatticeMatchesBruteForce) {
  // k^3 boxes [x_i, x_{i+1}] per axis with x_i = 0.1 + 0.3 i: each touches its 26 neighbours.
  const int k = 6;
  auto x = [](int i) { return 0.1 + 0.3 * i; };
  std::vector<Aabb> touching, apart;
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j)
      for (int l = 0; l < k; ++l) {
        const Vec3 lo(x(i), x(j), x(l));
        const Vec3 hi(x(i + 1), x(j + 1), x(l + 1));
        touching.push_back(Aabb{lo, hi});
        // The same lattice with every box one ulp short of its upper neighbours.
        apart.push_back(Aabb{lo, Vec3(std::nextafter(hi[0], 0.0), std::nextafter(hi[1], 0.0),
                                      std::nextafter(hi[2], 0.0))});
      }
  BulletBroadPhase bp(GetParam());
  const Pairs got = check_against_brute(bp, touching, "touching lattice");
  EXPECT_EQ(got.size(), static_cast<std::size_t>(((3 * k - 2) * (3 * k - 2) * (3 * k - 2) - k * k * k) / 2));
  BulletBroadPhase bp2(GetParam());
  EXPECT_TRUE(check_against_brute(bp2, apart, "lattice one ulp apart").empty());
  // The same broadphase, boxes moving between the two lattices.
  for (int round = 0; round < 3; ++round) {
    check_against_brute(bp, apart, "moved apart, round " + std::to_string(round));
    check_against_brute(bp, touching, "moved back, round " + std::to_string(round));
  }
}

TEST_P(BulletKinds, IdenticalAndPointBoxesAllPair) {
  const int n = 40;
  std::vector<Aabb> same(n, Aabb{Vec3(0.3, -0.2, 5.0), Vec3(0.7, 0.1, 5.5)});
  BulletBroadPhase bp(GetParam());
  EXPECT_EQ(check_against_brute(bp, same, "identical boxes").size(), static_cast<std::size_t>(n * (n - 1) / 2));
  // Zero-size boxes at one point: a degenerate scene with no extent at all.
  std::vector<Aabb> points(n, Aabb{Vec3(2.5, 2.5, 2.5), Vec3(2.5, 2.5, 2.5)});
  BulletBroadPhase bp2(GetParam());
  EXPECT_EQ(check_against_brute(bp2, points, "point boxes").size(), static_cast<std::size_t>(n * (n - 1) / 2));
  std::vector<Aabb> origin(3, Aabb{Vec3::Zero(), Vec3::Zero()});
  BulletBroadPhase bp3(GetParam());
  EXPECT_EQ(check_against_brute(bp3, origin, "point boxes at the origin").size(), 3u);
}

TEST_P(BulletKinds, FlatSceneMatchesBruteForce) {
  // Every box has zero thickness in z, at z = 0: no extent on one axis.
  std::mt19937_64 rng(77);
  auto boxes = random_scene(rng, 500, 8.0, 0.05, 0.4);
  for (auto& b : boxes) b.lower[2] = b.upper[2] = 0.0;
  BulletBroadPhase bp(GetParam());
  check_against_brute(bp, boxes, "flat scene");
}

TEST_P(BulletKinds, MovingAndAppendedBoxesStillAgree) {
  std::mt19937_64 rng(20240611);
  const double domain = 6.0;
  auto boxes = random_scene(rng, 600, domain, 0.03, 0.35);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> step(0.0, 1.0);
  BulletBroadPhase bp(GetParam());
  for (int call = 0; call < 40; ++call) {
    check_against_brute(bp, boxes, "call " + std::to_string(call));
    for (auto& b : boxes) {
      const double r = unit(rng);
      const Vec3 size = b.upper - b.lower;
      if (r < 0.05) {  // teleport
        const Vec3 c(unit(rng) * domain, unit(rng) * domain, unit(rng) * domain);
        b = Aabb{c - 0.5 * size, c + 0.5 * size};
      } else if (r < 0.10) {  // grow or shrink about its centre
        const Vec3 c = 0.5 * (b.lower + b.upper);
        const double f = 0.5 + unit(rng);
        b = Aabb{c - 0.5 * f * size, c + 0.5 * f * size};
      } else if (r < 0.15) {  // stay exactly where it is
      } else {  // a small move, a tenth of its size
        const Vec3 d = 0.1 * size.cwiseProduct(Vec3(step(rng), step(rng), step(rng)));
        b.lower += d;
        b.upper += d;
      }
    }
    if (call % 5 == 4) {  // new bodies, some touching or copying old ones
      auto more = random_scene(rng, 80, domain, 0.03, 0.35);
      for (std::size_t k = 0; k < more.size(); k += 4) more[k] = boxes[k * 7 % boxes.size()];
      for (std::size_t k = 2; k < more.size(); k += 8) {
        const Aabb& a = boxes[k * 13 % boxes.size()];
        more[k].lower[0] = a.upper[0];
        more[k].upper[0] = a.upper[0] + 0.1;
        more[k].lower[1] = a.lower[1];
        more[k].upper[1] = a.upper[1];
        more[k].lower[2] = a.lower[2];
        more[k].upper[2] = a.upper[2];
      }
      boxes.insert(boxes.end(), more.begin(), more.end());
    }
  }
}

TEST_P(BulletKinds, SlowDriftOverManyCallsStillAgrees) {
  // Millimetre grains, as a DEM step sees them: each call every box drifts by about 1% of
  // its size and its size wobbles (a rotating clump's box), so Bullet's leaves and
  // quantised edges lag behind the boxes and many cached pairs go stale.
  std::mt19937_64 rng(4242);
  auto boxes = random_scene(rng, 800, 0.02, 4e-4, 1.2e-3);
  std::vector<Vec3> drift(boxes.size());
  std::normal_distribution<double> normal(0.0, 1.0);
  for (auto& d : drift) d = 1e-5 * Vec3(normal(rng), normal(rng), normal(rng));
  const auto start = boxes;
  BulletBroadPhase bp(GetParam());
  for (int call = 0; call < 60; ++call) {
    for (std::size_t k = 0; k < boxes.size(); ++k) {
      const Vec3 c = 0.5 * (start[k].lower + start[k].upper) + call * drift[k];
      const Vec3 h = 0.5 * (start[k].upper - start[k].lower) * (1.0 + 0.15 * std::sin(0.4 * call + k));
      boxes[k] = Aabb{c - h, c + h};
    }
    check_against_brute(bp, boxes, "call " + std::to_string(call));
  }
}

TEST_P(BulletKinds, WallsFirstThenGrainsAgree) {
  // A few metre-sized walls alone, then millimetre grains appended in growing batches.
  std::vector<Aabb> boxes{Aabb{Vec3(-1, -1, -0.1), Vec3(1, 1, 0)}, Aabb{Vec3(-1, -1, 0), Vec3(-0.9, 1, 2)},
                          Aabb{Vec3(0.9, -1, 0), Vec3(1, 1, 2)}};
  BulletBroadPhase bp(GetParam());
  check_against_brute(bp, boxes, "walls alone");
  std::mt19937_64 rng(31);
  for (int batch : {10, 40, 200, 800}) {
    auto grains = random_scene(rng, batch, 0.03, 3e-4, 1e-3);
    for (auto& g : grains) {  // in a corner, some touching the floor (z = 0) exactly
      const double lift = g.lower[2];
      g.lower += Vec3(0.88, 0.5, -lift);
      g.upper += Vec3(0.88, 0.5, -lift);
    }
    boxes.insert(boxes.end(), grains.begin(), grains.end());
    check_against_brute(bp, boxes, std::to_string(boxes.size()) + " boxes");
    check_against_brute(bp, boxes, std::to_string(boxes.size()) + " boxes, again");
  }
}

TEST_P(BulletKinds, PairsThatSeparateAreDropped) {
  BulletBroadPhase bp(GetParam());
  const Aabb a{Vec3(0, 0, 0), Vec3(1, 1, 1)};
  std::vector<Aabb> boxes{a, Aabb{Vec3(0.5, 0.5, 0.5), Vec3(1.5, 1.5, 1.5)}, Aabb{Vec3(5, 5, 5), Vec3(6, 6, 6)}};
  Pairs pairs;
  for (int round = 0; round < 4; ++round) {
    boxes[1] = Aabb{Vec3(0.5, 0.5, 0.5), Vec3(1.5, 1.5, 1.5)};  // overlapping a
    bp.find_pairs(boxes, pairs);
    EXPECT_EQ(pairs, (Pairs{{0, 1}}));
    boxes[1] = Aabb{Vec3(std::nextafter(1.0, 2.0), 0.5, 0.5), Vec3(2, 1.5, 1.5)};  // one ulp clear of a
    bp.find_pairs(boxes, pairs);
    EXPECT_TRUE(pairs.empty());
    boxes[1] = Aabb{Vec3(1.0, 0.5, 0.5), Vec3(2, 1.5, 1.5)};  // touching a
    bp.find_pairs(boxes, pairs);
    EXPECT_EQ(pairs, (Pairs{{0, 1}}));
    boxes[1] = Aabb{Vec3(5.5, 5.5, 5.5), Vec3(7, 7, 7)};  // jumps onto box 2
    bp.find_pairs(boxes, pairs);
    EXPECT_EQ(pairs, (Pairs{{1, 2}}));
    boxes[1] = Aabb{Vec3(10, 10, 10), Vec3(11, 11, 11)};  // alone
    bp.find_pairs(boxes, pairs);
    EXPECT_TRUE(pairs.empty());
  }
}

TEST_P(BulletKinds, LargeCoordinatesAndBoxesLeavingTheBounds) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto boxes = random_scene(rng, 400, 4.0, 0.05, 0.3);
  BulletBroadPhase bp(GetParam());
  check_against_brute(bp, boxes, "unit scene");
  // A tenth of the boxes, in pairs, go far outside the first scene's bounds.
  for (std::size_t k = 0; k + 1 < boxes.size(); k += 20) {
    const Vec3 far(1e6 + unit(rng), -2e6, 3e6 * unit(rng));
    boxes[k] = box_at(far, Vec3(0.5, 0.5, 0.5));
    boxes[k + 1] = box_at(far + Vec3(0.9, 0.0, 0.0), Vec3(0.4, 0.4, 0.4));
  }
  check_against_brute(bp, boxes, "some boxes far away");
  // Back near the origin, then appended boxes that are far again.
  auto back = random_scene(rng, static_cast<int>(boxes.size()), 4.0, 0.05, 0.3);
  check_against_brute(bp, back, "all back");
  auto far_more = random_scene(rng, 100, 4.0, 0.05, 0.3);
  for (auto& b : far_more) {
    b.lower += Vec3(-5e5, 5e5, 1e5);
    b.upper += Vec3(-5e5, 5e5, 1e5);
  }
  back.insert(back.end(), far_more.begin(), far_more.end());
  check_against_brute(bp, back, "appended far away");
  // Millimetre boxes around 1e7 m, touching exactly or one ulp apart.
  auto tiny = random_scene(rng, 1500, 0.05, 2e-4, 2e-3);
  for (auto& b : tiny) {
    b.lower += Vec3(1e7, -1e7, 3e7);
    b.upper += Vec3(1e7, -1e7, 3e7);
  }
  BulletBroadPhase bp2(GetParam());
  const Pairs got = check_against_brute(bp2, tiny, "mm boxes at 1e7 m");
  EXPECT_GT(got.size(), 100u);
  check_against_brute(bp, tiny, "mm boxes at 1e7 m, reusing the broadphase");
}

TEST_P(BulletKinds, InvertedBoxesMatchBruteForce) {
  std::mt19937_64 rng(5);
  auto boxes = random_scene(rng, 400, 4.0, 0.05, 0.8);
  for (std::size_t k = 0; k < boxes.size(); k += 7) std::swap(boxes[k].lower[k % 3], boxes[k].upper[k % 3]);
  BulletBroadPhase bp(GetParam());
  check_against_brute(bp, boxes, "some boxes inverted on one axis");
}

TEST_P(BulletKinds, ShorterListStartsANewScene) {
  std::mt19937_64 rng(11);
  BulletBroadPhase bp(GetParam());
  check_against_brute(bp, random_scene(rng, 300, 4.0, 0.05, 0.3), "first scene");
  check_against_brute(bp, random_scene(rng, 100, 3.0, 0.05, 0.3), "shorter scene");
  check_against_brute(bp, random_scene(rng, 250, 3.0, 0.05, 0.3), "longer again");
}

TEST_P(BulletKinds, NonFiniteBoxIsRejected) {
  BulletBroadPhase bp(GetParam());
  std::vector<Aabb> boxes{Aabb{Vec3(0, 0, 0), Vec3(1, 1, 1)}, Aabb{Vec3(0.5, 0, 0), Vec3(2, 1, 1)}};
  check_against_brute(bp, boxes, "before");
  auto bad = boxes;
  bad.push_back(Aabb{Vec3(0, std::numeric_limits<double>::quiet_NaN(), 0), Vec3(1, 1, 1)});
  Pairs pairs;
  EXPECT_THROW(bp.find_pairs(bad, pairs), std::invalid_argument);
  bad.back() = Aabb{Vec3(0, 0, 0), Vec3(1, std::numeric_limits<double>::infinity(), 1)};
  EXPECT_THROW(bp.find_pairs(bad, pairs), std::invalid_argument);
  check_against_brute(bp, boxes, "after");  // state left usable
}

// Scenes of the shared battery the tests above do not cover.
TEST_P(BulletKinds, DegenerateBoxesAmongOthersMatchBruteForce) {
  const Kind kind = GetParam();
  bp_test::degenerate_boxes_among_others([kind] { return std::make_unique<BulletBroadPhase>(kind); }, true);
}

TEST_P(BulletKinds, HugeBoxesAmongSmallMatchBruteForce) {
  const Kind kind = GetParam();
  bp_test::huge_boxes_among_small([kind] { return std::make_unique<BulletBroadPhase>(kind); }, true);
}

TEST_P(BulletKinds, DensePackingMatchesBruteForce) {
  const Kind kind = GetParam();
  bp_test::dense_packing([kind] { return std::make_unique<BulletBroadPhase>(kind); }, true);
}

INSTANTIATE_TEST_SUITE_P(Both, BulletKinds, ::testing::Values(Kind::dbvt, Kind::sweep_and_prune),
                         [](const ::testing::TestParamInfo<Kind>& info) {
                           return info.param == Kind::dbvt ? std::string("dbvt") : std::string("sap");
                         });

}  // namespace
}  // namespace clumpdem
