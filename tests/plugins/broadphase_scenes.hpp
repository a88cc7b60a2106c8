// Shared by the broadphase tests (Bullet, ODE, the core's grid): the brute-force reference,
// a checker, the random-scene generator, and a battery of scenes any back end must get
// exactly right (same pair set as BruteForceBroadPhase).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <iterator>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "clumpdem/broadphase.hpp"

namespace clumpdem::bp_test {

using Pairs = std::vector<std::pair<int, int>>;

// The reference: every pair tested, sorted.
inline Pairs brute_pairs(const std::vector<Aabb>& boxes) {
  BruteForceBroadPhase brute;
  Pairs pairs;
  brute.find_pairs(boxes, pairs);
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

// Lists up to a few pairs of `a` that are not in `b` (both sorted).
inline std::string missing_from(const Pairs& a, const Pairs& b) {
  Pairs diff;
  std::set_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(diff));
  std::ostringstream os;
  os << diff.size();
  for (std::size_t k = 0; k < std::min<std::size_t>(diff.size(), 5); ++k)
    os << " (" << diff[k].first << "," << diff[k].second << ")";
  return os.str();
}

// Runs `bp` on `boxes`, checks it against the brute force (same set, i < j, no duplicates;
// sorted too if `sorted`) and returns the pairs.
inline Pairs check_against_brute(BroadPhase& bp, const std::vector<Aabb>& boxes, const std::string& where,
                                 bool sorted = true) {
  Pairs got = {{7, 3}, {1, 1}};  // stale content the call must clear
  bp.find_pairs(boxes, got);
  const Pairs want = brute_pairs(boxes);
  if (sorted) {
    EXPECT_TRUE(std::is_sorted(got.begin(), got.end())) << where << ": pairs not sorted";
  }
  for (const auto& p : got) {
    EXPECT_LT(p.first, p.second) << where;
    if (p.first >= p.second) break;
  }
  Pairs all = got;
  std::sort(all.begin(), all.end());
  const auto dup = std::adjacent_find(all.begin(), all.end());
  EXPECT_TRUE(dup == all.end()) << where << ": " << bp.name() << " reported (" << dup->first << "," << dup->second
                                << ") twice";
  EXPECT_TRUE(all == want) << where << ": " << bp.name() << " found " << got.size() << " pairs, brute force "
                           << want.size() << "; missed " << missing_from(want, all) << "; extra "
                           << missing_from(all, want);
  return got;
}

// A box of centre c and half-sizes h, m.
inline Aabb box_at(const Vec3& c, const Vec3& h) { return Aabb{c - h, c + h}; }

// Random boxes in a cube of side `domain`, m, half-sizes log-uniform in [h_min, h_max], m,
// plus exactly touching neighbours (faces, edges, corners) and identical copies of
// earlier boxes, and neighbours one ulp short of touching.
inline std::vector<Aabb> random_scene(std::mt19937_64& rng, int n, double domain, double h_min, double h_max) {
  std::uniform_real_distribution<double> pos(0.0, domain);
  std::uniform_real_distribution<double> log_h(std::log(h_min), std::log(h_max));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> axis_of(0, 2);
  std::vector<Aabb> boxes;
  boxes.reserve(n);
  for (int i = 0; i < n; ++i) {
    const double kind = unit(rng);
    if (i > 0 && kind < 0.06) {  // identical to an earlier box
      boxes.push_back(boxes[std::uniform_int_distribution<int>(0, i - 1)(rng)]);
    } else if (i > 0 && kind < 0.20) {  // touching an earlier box exactly, or one ulp short
      const Aabb& a = boxes[std::uniform_int_distribution<int>(0, i - 1)(rng)];
      Aabb b;
      const Vec3 h(std::exp(log_h(rng)), std::exp(log_h(rng)), std::exp(log_h(rng)));
      for (int d = 0; d < 3; ++d) {  // start overlapping a on every axis
        b.lower[d] = a.lower[d] + unit(rng) * (a.upper[d] - a.lower[d]);
        b.upper[d] = b.lower[d] + 2 * h[d];
      }
      const int touch_axes = 1 + (kind < 0.10 ? 2 : kind < 0.15 ? 1 : 0);  // face, edge or corner
      const bool short_by_ulp = unit(rng) < 0.3;
      for (int t = 0; t < touch_axes; ++t) {
        const int d = (axis_of(rng) + t) % 3;
        if (unit(rng) < 0.5) {  // b just above a
          b.lower[d] = short_by_ulp ? std::nextafter(a.upper[d], HUGE_VAL) : a.upper[d];
          b.upper[d] = b.lower[d] + 2 * h[d];
        } else {  // b just below a
          b.upper[d] = short_by_ulp ? std::nextafter(a.lower[d], -HUGE_VAL) : a.lower[d];
          b.lower[d] = b.upper[d] - 2 * h[d];
        }
      }
      boxes.push_back(b);
    } else {
      const Vec3 h(std::exp(log_h(rng)), std::exp(log_h(rng)), std::exp(log_h(rng)));
      boxes.push_back(box_at(Vec3(pos(rng), pos(rng), pos(rng)), h));
    }
  }
  return boxes;
}

// ---- The battery: each scene takes a factory of fresh broadphases of one kind. ----------

using Factory = std::function<std::unique_ptr<BroadPhase>()>;

inline void empty_and_single_box(const Factory& make) {
  auto bp = make();
  Pairs pairs = {{0, 1}};
  bp->find_pairs({}, pairs);
  EXPECT_TRUE(pairs.empty());
  const Aabb one{Vec3(0, 0, 0), Vec3(1, 1, 1)};
  pairs = {{0, 1}};
  bp->find_pairs({one}, pairs);
  EXPECT_TRUE(pairs.empty());
  bp->find_pairs({one}, pairs);
  EXPECT_TRUE(pairs.empty());
  bp->find_pairs({one, one}, pairs);  // appended: identical boxes overlap
  EXPECT_EQ(pairs, (Pairs{{0, 1}}));
  bp->find_pairs({}, pairs);  // a new, empty scene
  EXPECT_TRUE(pairs.empty());
  bp->find_pairs({one}, pairs);
  EXPECT_TRUE(pairs.empty());
}

inline void random_scenes(const Factory& make, bool sorted) {
  const int sizes[] = {2, 3, 10, 50, 200, 700, 2000};
  for (int n : sizes) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      std::mt19937_64 rng(seed * 1000003u + static_cast<std::uint64_t>(n));
      const double domain = 0.6 * std::cbrt(static_cast<double>(n)) + 0.5;
      const auto boxes = random_scene(rng, n, domain, 0.02, 0.4);
      auto bp = make();
      const Pairs got =
          check_against_brute(*bp, boxes, "n=" + std::to_string(n) + " seed=" + std::to_string(seed), sorted);
      if (n >= 200) {
        EXPECT_GT(got.size(), static_cast<std::size_t>(n) / 4) << "scene too sparse to test much";
      }
    }
  }
}

inline void touching_lattice(const Factory& make, bool sorted) {
  const int k = 6;
  auto x = [](int i) { return 0.1 + 0.3 * i; };
  std::vector<Aabb> touching, apart;
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j)
      for (int l = 0; l < k; ++l) {
        const Vec3 lo(x(i), x(j), x(l));
        const Vec3 hi(x(i + 1), x(j + 1), x(l + 1));
        touching.push_back(Aabb{lo, hi});
        apart.push_back(
            Aabb{lo, Vec3(std::nextafter(hi[0], 0.0), std::nextafter(hi[1], 0.0), std::nextafter(hi[2], 0.0))});
      }
  auto bp = make();
  const Pairs got = check_against_brute(*bp, touching, "touching lattice", sorted);
  EXPECT_EQ(got.size(), static_cast<std::size_t>(((3 * k - 2) * (3 * k - 2) * (3 * k - 2) - k * k * k) / 2));
  auto bp2 = make();
  EXPECT_TRUE(check_against_brute(*bp2, apart, "lattice one ulp apart", sorted).empty());
  for (int round = 0; round < 3; ++round) {
    check_against_brute(*bp, apart, "moved apart, round " + std::to_string(round), sorted);
    check_against_brute(*bp, touching, "moved back, round " + std::to_string(round), sorted);
  }
}

inline void identical_and_point_boxes(const Factory& make, bool sorted) {
  const int n = 40;
  std::vector<Aabb> same(n, Aabb{Vec3(0.3, -0.2, 5.0), Vec3(0.7, 0.1, 5.5)});
  auto bp = make();
  EXPECT_EQ(check_against_brute(*bp, same, "identical boxes", sorted).size(),
            static_cast<std::size_t>(n * (n - 1) / 2));
  std::vector<Aabb> points(n, Aabb{Vec3(2.5, 2.5, 2.5), Vec3(2.5, 2.5, 2.5)});
  auto bp2 = make();
  EXPECT_EQ(check_against_brute(*bp2, points, "point boxes", sorted).size(), static_cast<std::size_t>(n * (n - 1) / 2));
  std::vector<Aabb> origin(3, Aabb{Vec3::Zero(), Vec3::Zero()});
  auto bp3 = make();
  EXPECT_EQ(check_against_brute(*bp3, origin, "point boxes at the origin", sorted).size(), 3u);
}

// Zero-size boxes scattered among ordinary ones, some on their corners and faces exactly.
inline void degenerate_boxes_among_others(const Factory& make, bool sorted) {
  std::mt19937_64 rng(123);
  auto boxes = random_scene(rng, 900, 5.0, 0.05, 0.3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (std::size_t k = 0; k < boxes.size(); k += 3) {
    const Aabb& other = boxes[(k * 7 + 1) % boxes.size()];
    Vec3 p;
    if (k % 2 == 0)
      p = other.upper;  // on a corner
    else
      p = Vec3(other.lower[0], other.lower[1] + unit(rng) * (other.upper[1] - other.lower[1]),
               other.upper[2]);  // on an edge
    boxes[k] = Aabb{p, p};
  }
  for (std::size_t k = 1; k < boxes.size(); k += 11) boxes[k].upper[k % 3] = boxes[k].lower[k % 3];  // flat boxes
  auto bp = make();
  check_against_brute(*bp, boxes, "points and flat boxes among others", sorted);
  // All of them zero-size, on a lattice of spacing 0.25 shared with some unit boxes' corners.
  std::vector<Aabb> grid_points;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j)
      for (int l = 0; l < 4; ++l) {
        const Vec3 p(0.25 * i, 0.25 * j, 0.25 * l);
        grid_points.push_back(Aabb{p, p});
      }
  grid_points.push_back(Aabb{Vec3(0.5, 0.5, 0.25), Vec3(0.75, 1.0, 0.5)});
  grid_points.push_back(Aabb{Vec3(1.0, 0.0, 0.0), Vec3(1.0, 2.75, 0.75)});
  auto bp2 = make();
  check_against_brute(*bp2, grid_points, "zero-size boxes on a lattice", sorted);
}

// A few boxes thousands of times larger than the rest (walls, a container), touching some.
inline void huge_boxes_among_small(const Factory& make, bool sorted) {
  std::mt19937_64 rng(2024);
  auto boxes = random_scene(rng, 1500, 0.05, 3e-4, 1e-3);
  boxes.push_back(Aabb{Vec3(-10, -10, -1), Vec3(10, 10, 0.0)});        // floor below z = 0
  boxes.push_back(Aabb{Vec3(-10, -10, 0.05), Vec3(10, 10, 1.0)});      // lid on top
  boxes.push_back(Aabb{Vec3(0.02, -1, -1), Vec3(0.021, 1, 1)});        // a slab through the middle
  boxes.push_back(Aabb{Vec3(-1e3, -1e3, -1e3), Vec3(1e3, 1e3, 1e3)});  // everything
  const double floor_top = boxes[boxes.size() - 4].upper[2];
  for (std::size_t k = 0; k < 200; ++k) {  // resting exactly on the floor
    Aabb& b = boxes[k];
    const double h = b.upper[2] - b.lower[2];
    b.lower[2] = floor_top;
    b.upper[2] = floor_top + h;
  }
  auto bp = make();
  check_against_brute(*bp, boxes, "huge boxes among small ones", sorted);
  // Sizes spread over six decades.
  auto spread = random_scene(rng, 1200, 20.0, 1e-4, 1e2);
  auto bp2 = make();
  check_against_brute(*bp2, spread, "sizes over six decades", sorted);
}

inline void flat_scene(const Factory& make, bool sorted) {
  std::mt19937_64 rng(77);
  auto boxes = random_scene(rng, 500, 8.0, 0.05, 0.4);
  for (auto& b : boxes) b.lower[2] = b.upper[2] = 0.0;
  auto bp = make();
  check_against_brute(*bp, boxes, "flat scene", sorted);
}

inline void moving_and_appended(const Factory& make, bool sorted) {
  std::mt19937_64 rng(20240611);
  const double domain = 6.0;
  auto boxes = random_scene(rng, 600, domain, 0.03, 0.35);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> step(0.0, 1.0);
  auto bp = make();
  for (int call = 0; call < 40; ++call) {
    check_against_brute(*bp, boxes, "call " + std::to_string(call), sorted);
    for (auto& b : boxes) {
      const double r = unit(rng);
      const Vec3 size = b.upper - b.lower;
      if (r < 0.05) {
        const Vec3 c(unit(rng) * domain, unit(rng) * domain, unit(rng) * domain);
        b = Aabb{c - 0.5 * size, c + 0.5 * size};
      } else if (r < 0.10) {
        const Vec3 c = 0.5 * (b.lower + b.upper);
        const double f = 0.5 + unit(rng);
        b = Aabb{c - 0.5 * f * size, c + 0.5 * f * size};
      } else if (r < 0.15) {
      } else {
        const Vec3 d = 0.1 * size.cwiseProduct(Vec3(step(rng), step(rng), step(rng)));
        b.lower += d;
        b.upper += d;
      }
    }
    if (call % 5 == 4) {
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

inline void slow_drift(const Factory& make, bool sorted) {
  std::mt19937_64 rng(4242);
  auto boxes = random_scene(rng, 800, 0.02, 4e-4, 1.2e-3);
  std::vector<Vec3> drift(boxes.size());
  std::normal_distribution<double> normal(0.0, 1.0);
  for (auto& d : drift) d = 1e-5 * Vec3(normal(rng), normal(rng), normal(rng));
  const auto start = boxes;
  auto bp = make();
  for (int call = 0; call < 60; ++call) {
    for (std::size_t k = 0; k < boxes.size(); ++k) {
      const Vec3 c = 0.5 * (start[k].lower + start[k].upper) + call * drift[k];
      const Vec3 h = 0.5 * (start[k].upper - start[k].lower) * (1.0 + 0.15 * std::sin(0.4 * call + k));
      boxes[k] = Aabb{c - h, c + h};
    }
    check_against_brute(*bp, boxes, "call " + std::to_string(call), sorted);
  }
}

inline void walls_first_then_grains(const Factory& make, bool sorted) {
  std::vector<Aabb> boxes{Aabb{Vec3(-1, -1, -0.1), Vec3(1, 1, 0)}, Aabb{Vec3(-1, -1, 0), Vec3(-0.9, 1, 2)},
                          Aabb{Vec3(0.9, -1, 0), Vec3(1, 1, 2)}};
  auto bp = make();
  check_against_brute(*bp, boxes, "walls alone", sorted);
  std::mt19937_64 rng(31);
  for (int batch : {10, 40, 200, 800}) {
    auto grains = random_scene(rng, batch, 0.03, 3e-4, 1e-3);
    for (auto& g : grains) {
      const double lift = g.lower[2];
      g.lower += Vec3(0.88, 0.5, -lift);
      g.upper += Vec3(0.88, 0.5, -lift);
    }
    boxes.insert(boxes.end(), grains.begin(), grains.end());
    check_against_brute(*bp, boxes, std::to_string(boxes.size()) + " boxes", sorted);
    check_against_brute(*bp, boxes, std::to_string(boxes.size()) + " boxes, again", sorted);
  }
}

inline void pairs_that_separate(const Factory& make) {
  auto bp = make();
  const Aabb a{Vec3(0, 0, 0), Vec3(1, 1, 1)};
  std::vector<Aabb> boxes{a, Aabb{Vec3(0.5, 0.5, 0.5), Vec3(1.5, 1.5, 1.5)}, Aabb{Vec3(5, 5, 5), Vec3(6, 6, 6)}};
  Pairs pairs;
  for (int round = 0; round < 4; ++round) {
    boxes[1] = Aabb{Vec3(0.5, 0.5, 0.5), Vec3(1.5, 1.5, 1.5)};
    bp->find_pairs(boxes, pairs);
    EXPECT_EQ(pairs, (Pairs{{0, 1}}));
    boxes[1] = Aabb{Vec3(std::nextafter(1.0, 2.0), 0.5, 0.5), Vec3(2, 1.5, 1.5)};
    bp->find_pairs(boxes, pairs);
    EXPECT_TRUE(pairs.empty());
    boxes[1] = Aabb{Vec3(1.0, 0.5, 0.5), Vec3(2, 1.5, 1.5)};
    bp->find_pairs(boxes, pairs);
    EXPECT_EQ(pairs, (Pairs{{0, 1}}));
    boxes[1] = Aabb{Vec3(5.5, 5.5, 5.5), Vec3(7, 7, 7)};
    bp->find_pairs(boxes, pairs);
    EXPECT_EQ(pairs, (Pairs{{1, 2}}));
    boxes[1] = Aabb{Vec3(10, 10, 10), Vec3(11, 11, 11)};
    bp->find_pairs(boxes, pairs);
    EXPECT_TRUE(pairs.empty());
  }
}

inline void large_coordinates(const Factory& make, bool sorted) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto boxes = random_scene(rng, 400, 4.0, 0.05, 0.3);
  auto bp = make();
  check_against_brute(*bp, boxes, "unit scene", sorted);
  for (std::size_t k = 0; k + 1 < boxes.size(); k += 20) {
    const Vec3 far(1e6 + unit(rng), -2e6, 3e6 * unit(rng));
    boxes[k] = box_at(far, Vec3(0.5, 0.5, 0.5));
    boxes[k + 1] = box_at(far + Vec3(0.9, 0.0, 0.0), Vec3(0.4, 0.4, 0.4));
  }
  check_against_brute(*bp, boxes, "some boxes far away", sorted);
  auto back = random_scene(rng, static_cast<int>(boxes.size()), 4.0, 0.05, 0.3);
  check_against_brute(*bp, back, "all back", sorted);
  auto far_more = random_scene(rng, 100, 4.0, 0.05, 0.3);
  for (auto& b : far_more) {
    b.lower += Vec3(-5e5, 5e5, 1e5);
    b.upper += Vec3(-5e5, 5e5, 1e5);
  }
  back.insert(back.end(), far_more.begin(), far_more.end());
  check_against_brute(*bp, back, "appended far away", sorted);
  auto tiny = random_scene(rng, 1500, 0.05, 2e-4, 2e-3);
  for (auto& b : tiny) {
    b.lower += Vec3(1e7, -1e7, 3e7);
    b.upper += Vec3(1e7, -1e7, 3e7);
  }
  auto bp2 = make();
  const Pairs got = check_against_brute(*bp2, tiny, "mm boxes at 1e7 m", sorted);
  EXPECT_GT(got.size(), 100u);
  check_against_brute(*bp, tiny, "mm boxes at 1e7 m, reusing the broadphase", sorted);
  // A millimetre packing with one box a kilometre off (an escaped grain).
  auto packing = random_scene(rng, 3000, 0.03, 5e-4, 1e-3);
  packing[17] = box_at(Vec3(1e3, -2e3, 5e2), Vec3(1e-3, 1e-3, 1e-3));
  auto bp3 = make();
  check_against_brute(*bp3, packing, "packing with one box far away", sorted);
}

inline void inverted_boxes(const Factory& make, bool sorted) {
  std::mt19937_64 rng(5);
  auto boxes = random_scene(rng, 400, 4.0, 0.05, 0.8);
  for (std::size_t k = 0; k < boxes.size(); k += 7) std::swap(boxes[k].lower[k % 3], boxes[k].upper[k % 3]);
  auto bp = make();
  check_against_brute(*bp, boxes, "some boxes inverted on one axis", sorted);
}

inline void shorter_list(const Factory& make, bool sorted) {
  std::mt19937_64 rng(11);
  auto bp = make();
  check_against_brute(*bp, random_scene(rng, 300, 4.0, 0.05, 0.3), "first scene", sorted);
  check_against_brute(*bp, random_scene(rng, 100, 3.0, 0.05, 0.3), "shorter scene", sorted);
  check_against_brute(*bp, random_scene(rng, 250, 3.0, 0.05, 0.3), "longer again", sorted);
}

inline void non_finite_rejected(const Factory& make, bool sorted) {
  auto bp = make();
  std::vector<Aabb> boxes{Aabb{Vec3(0, 0, 0), Vec3(1, 1, 1)}, Aabb{Vec3(0.5, 0, 0), Vec3(2, 1, 1)}};
  check_against_brute(*bp, boxes, "before", sorted);
  auto bad = boxes;
  bad.push_back(Aabb{Vec3(0, std::numeric_limits<double>::quiet_NaN(), 0), Vec3(1, 1, 1)});
  Pairs pairs;
  EXPECT_THROW(bp->find_pairs(bad, pairs), std::invalid_argument);
  bad.back() = Aabb{Vec3(0, 0, 0), Vec3(1, std::numeric_limits<double>::infinity(), 1)};
  EXPECT_THROW(bp->find_pairs(bad, pairs), std::invalid_argument);
  check_against_brute(*bp, boxes, "after", sorted);
}

// A dense packing like a settled bed: equal spheres' boxes, many touching exactly.
inline void dense_packing(const Factory& make, bool sorted) {
  std::vector<Aabb> boxes;
  const double r = 1.1e-3, spacing = 2.2e-3;
  for (int k = 0; k < 12; ++k)
    for (int j = 0; j < 12; ++j)
      for (int i = 0; i < 12; ++i) {
        const Vec3 c((i + 0.5) * spacing, (j + 0.5) * spacing, (k + 0.5) * spacing);
        boxes.push_back(box_at(c, Vec3::Constant(r)));  // faces touch their neighbours'
      }
  auto bp = make();
  check_against_brute(*bp, boxes, "lattice of touching sphere boxes", sorted);
  std::mt19937_64 rng(8);
  std::normal_distribution<double> jitter(0.0, 2e-4);
  for (auto& b : boxes) {
    const Vec3 d(jitter(rng), jitter(rng), jitter(rng));
    b.lower += d;
    b.upper += d;
  }
  check_against_brute(*bp, boxes, "jittered lattice", sorted);
}

}  // namespace clumpdem::bp_test
