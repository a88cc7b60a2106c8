// GridBroadPhase: a uniform grid keyed by each box's lower corner, exact by construction.
//
// Why no pair is missed, in floating point. Let c be the cell size, ext_max the largest
// extent of the grid's ("small") boxes, c = ext_max (1 + 2^-20), and the cell of a point x on
// an axis g(x) = clamp(floor((x - o) / c), 0, D - 1) computed in doubles. g is monotone
// (rounded subtraction, multiplication by 1/c > 0, floor and clamp all are). If y - x <= ext_max
// exactly, then g(y) - g(x) <= 1: near the grid (|t| <= 2^25 cells) the computed
// (y - x) / c is below 1 - 2^-21 plus a rounding error under 2^-26, so the floors differ by at
// most 1; far outside it both points clamp to the same border cell; clamping never widens a
// gap. Hence two overlapping small boxes (closed intervals: their lower corners differ by at
// most ext_max on every axis) have cells at most 1 apart on every axis, and a small box s that
// overlaps a big box b has g(b.lower) - 1 <= g(s.lower) <= g(b.upper). Each pair of cells is
// visited once (a cell with itself and 13 of its 26 neighbours, read as runs of consecutive
// cells along x) and each small box is in one cell, so every pair is tested exactly once. The test itself is overlaps()
// on the caller's coordinates; an inverted box (lower > upper on an axis) is placed by its sorted corners, a superset
// of what overlaps() accepts for it.
#include "clumpdem/grid_broadphase.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>

#include "clumpdem/error.hpp"

namespace clumpdem {

namespace {

constexpr int kBrute = 24;                // sets this small: every pair tested
constexpr int kMaxDepth = 6;              // levels of big boxes before all are put in one grid
constexpr double kPercentile = 0.9;       // cell size: this quantile of the largest extents ...
constexpr double kAllIfWithin = 2.0;      // ... or the largest, if within this factor of it
constexpr double kMaxCells = 16777216.0;  // 2^24, keeps |cell index| far below 2^25
constexpr int kParallelBoxes = 4096;      // fewer grid boxes: the pair loop runs on one thread

inline void emit(int i, int j, std::vector<std::pair<int, int>>& pairs) {
  if (i < j)
    pairs.emplace_back(i, j);
  else
    pairs.emplace_back(j, i);
}

}  // namespace

void GridBroadPhase::find_pairs(const std::vector<Aabb>& boxes, std::vector<std::pair<int, int>>& pairs) {
  pairs.clear();
  if (boxes.size() > static_cast<std::size_t>(INT_MAX)) fail("GridBroadPhase: ", boxes.size(), " boxes is too many");
  const int n = static_cast<int>(boxes.size());
  for (int i = 0; i < n; ++i)
    if (!all_finite(boxes[i].lower) || !all_finite(boxes[i].upper))
      fail("GridBroadPhase: box ", i, " is not finite: lower ", fmt(boxes[i].lower), ", upper ", fmt(boxes[i].upper));
  pairs_of(0, n, boxes, pairs);
  // The scratch (about 64 bytes per box) is kept for the next call: returning it and taking it
  // afresh (page faults) made the 64,000-sphere rebuild's broadphase a third slower.
}

void GridBroadPhase::pairs_of(int depth, int m, const std::vector<Aabb>& boxes,
                              std::vector<std::pair<int, int>>& pairs) {
  if (levels_.size() < static_cast<std::size_t>(depth) + 2) levels_.resize(depth + 2);
  Level& L = levels_[depth];
  if (m < 2) return;
  // The level's boxes: all of them at depth 0, else those in ids.
  auto box_of = [&](int k) { return depth == 0 ? k : L.ids[k]; };
  if (m <= kBrute) {
    for (int a = 0; a < m; ++a)
      for (int b = a + 1; b < m; ++b)
        if (overlaps(boxes[box_of(a)], boxes[box_of(b)])) emit(box_of(a), box_of(b), pairs);
    return;
  }

  // Largest extent of a box (corners sorted), and the cell size.
  auto extent = [&](int k) {
    const Aabb& b = boxes[box_of(k)];
    return (b.upper - b.lower).cwiseAbs().maxCoeff();  // may be +inf for huge boxes
  };
  double largest = 0.0;
  for (int k = 0; k < m; ++k) largest = std::max(largest, extent(k));
  double limit = largest;  // small boxes: extent <= limit
  if (depth < kMaxDepth) {
    // The quantile of an evenly strided sample (any limit is exact; this one only sets speed).
    const int stride = std::max(1, m / 4096);
    L.scratch.clear();
    for (int k = 0; k < m; k += stride) L.scratch.push_back(extent(k));
    const auto at = L.scratch.begin() + static_cast<std::ptrdiff_t>(kPercentile * (L.scratch.size() - 1));
    std::nth_element(L.scratch.begin(), at, L.scratch.end());
    if (!(largest <= kAllIfWithin * *at)) limit = *at;
  }
  if (!std::isfinite(limit)) {  // boxes too large to grid: every pair tested
    for (int a = 0; a < m; ++a)
      for (int b = a + 1; b < m; ++b)
        if (overlaps(boxes[box_of(a)], boxes[box_of(b)])) emit(box_of(a), box_of(b), pairs);
    return;
  }
  L.small.clear();
  L.big.clear();
  for (int k = 0; k < m; ++k) (extent(k) <= limit ? L.small : L.big).push_back(box_of(k));
  const int ns = static_cast<int>(L.small.size());

  // The grid spans the small boxes' lower corners (sorted corners).
  Vec3 o = Vec3::Constant(HUGE_VAL), top = Vec3::Constant(-HUGE_VAL);
  for (int k : L.small) {
    const Aabb& b = boxes[k];
    const Vec3 lower = b.lower.cwiseMin(b.upper);
    o = o.cwiseMin(lower);
    top = top.cwiseMax(lower);
  }
  const double cap = std::min(kMaxCells, std::max(64.0, 2.0 * ns));
  auto cells_for = [&](const Vec3& lo, const Vec3& hi, double size, double dims[3]) {
    double total = 1.0;
    for (int a = 0; a < 3; ++a) {
      dims[a] = std::floor((hi[a] - lo[a]) / size) + 1.0;
      if (!std::isfinite(dims[a])) dims[a] = HUGE_VAL;
      total *= dims[a];
    }
    return total;
  };
  double c = limit * (1.0 + std::ldexp(1.0, -20));
  const double span = (top - o).maxCoeff();
  if (!(c > 0.0)) c = span > 0.0 ? span / std::cbrt(static_cast<double>(ns)) : 1.0;  // all extents zero
  if (!std::isfinite(1.0 / c)) c = std::numeric_limits<double>::min();               // subnormal sizes
  double dims[3];
  double total = cells_for(o, top, c, dims);
  if (total > cap) {
    // Spread out (a few boxes far away): the grid spans the central 99% on each axis and the
    // others are clamped into its border cells.
    const int lo_rank = static_cast<int>(0.005 * (ns - 1)), hi_rank = static_cast<int>(0.995 * (ns - 1));
    for (int a = 0; a < 3; ++a) {
      L.scratch.resize(ns);
      for (int s = 0; s < ns; ++s) {
        const Aabb& b = boxes[L.small[s]];
        L.scratch[s] = std::min(b.lower[a], b.upper[a]);
      }
      std::nth_element(L.scratch.begin(), L.scratch.begin() + lo_rank, L.scratch.end());
      o[a] = L.scratch[lo_rank];
      std::nth_element(L.scratch.begin(), L.scratch.begin() + hi_rank, L.scratch.end());
      top[a] = L.scratch[hi_rank];
    }
    total = cells_for(o, top, c, dims);
    for (int guard = 0; total > cap && guard < 64; ++guard) {
      c *= std::max(1.01, 1.01 * std::cbrt(total / cap));
      total = cells_for(o, top, c, dims);
    }
  }
  if (!(total <= cap) || !std::isfinite(1.0 / c) || !std::isfinite(c)) {
    // Cannot build a sane grid (spread beyond a double's range): every pair tested.
    for (int a = 0; a < m; ++a)
      for (int b = a + 1; b < m; ++b)
        if (overlaps(boxes[box_of(a)], boxes[box_of(b)])) emit(box_of(a), box_of(b), pairs);
    return;
  }
  const int dx = static_cast<int>(dims[0]), dy = static_cast<int>(dims[1]), dz = static_cast<int>(dims[2]);
  const int n_cells = dx * dy * dz;
  const double inv = 1.0 / c;
  const double dmax[3] = {dims[0] - 1.0, dims[1] - 1.0, dims[2] - 1.0};
  auto cell_of = [&](double x, int a) {
    const double t = std::floor((x - o[a]) * inv);
    return static_cast<int>(std::clamp(t, 0.0, dmax[a]));  // NaN-free: x and o finite, inv finite
  };

  // The cell of a small box (its lower corner's).
  auto cell_id = [&](const Aabb& b) {
    const int ix = cell_of(std::min(b.lower[0], b.upper[0]), 0);
    const int iy = cell_of(std::min(b.lower[1], b.upper[1]), 1);
    const int iz = cell_of(std::min(b.lower[2], b.upper[2]), 2);
    return ix + dx * (iy + dy * iz);
  };
  // Counting sort of the small boxes by cell (the cells found again in the scatter, not kept).
  L.start.assign(static_cast<std::size_t>(n_cells) + 1, 0);
  for (int s = 0; s < ns; ++s) ++L.start[cell_id(boxes[L.small[s]]) + 1];
  for (int k = 0; k < n_cells; ++k) L.start[k + 1] += L.start[k];
  L.order.resize(ns);
  for (int a = 0; a < 3; ++a) {
    L.lo[a].resize(ns);
    L.hi[a].resize(ns);
  }
  {
    // Scatter; start[] is used as the running cursor and restored afterwards.
    for (int s = 0; s < ns; ++s) {
      const int box = L.small[s];
      const Aabb& b = boxes[box];
      const int slot = L.start[cell_id(b)]++;
      L.order[slot] = box;
      for (int a = 0; a < 3; ++a) {
        L.lo[a][slot] = b.lower[a];
        L.hi[a][slot] = b.upper[a];
      }
    }
    for (int k = n_cells; k > 0; --k) L.start[k] = L.start[k - 1];
    L.start[0] = 0;
  }

  const double* lx = L.lo[0].data();
  const double* ly = L.lo[1].data();
  const double* lz = L.lo[2].data();
  const double* hx = L.hi[0].data();
  const double* hy = L.hi[1].data();
  const double* hz = L.hi[2].data();
  const int* order = L.order.data();
  const std::int32_t* start = L.start.data();

  // Pairs are written branch-free into an output list, grown ahead of each run of tests. The
  // size is kept a little ahead of the pairs written (not doubled): the slots a resize fills
  // are written, and so resident, whether used or not. With set_threads() > 1 (and enough boxes)
  // the layers of cells are cut into one slab per thread, each with its own list (the first
  // is `pairs`), appended in order afterwards; the pairs found are the same either way.
  static constexpr int kRows[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
  const int pieces = depth == 0 && ns >= kParallelBoxes ? std::max(1, std::min(threads_, dz)) : 1;
  std::vector<std::vector<std::pair<int, int>>> piece_pairs(pieces - 1);
  auto slab = [&](int piece) {
    std::vector<std::pair<int, int>>& out_pairs = piece == 0 ? pairs : piece_pairs[piece - 1];
    std::size_t count = out_pairs.size();
    auto reserve = [&](std::size_t more) {
      if (count + more > out_pairs.size()) out_pairs.resize(count + more + 4096);
    };
    // Box in slot a against the boxes in slots [b0, b1).
    auto against = [&](int a, int b0, int b1) {
      if (b0 >= b1) return;
      reserve(static_cast<std::size_t>(b1 - b0));
      const double ax0 = lx[a], ax1 = hx[a], ay0 = ly[a], ay1 = hy[a], az0 = lz[a], az1 = hz[a];
      const int ia = order[a];
      std::pair<int, int>* out = out_pairs.data();
      for (int b = b0; b < b1; ++b) {
        const bool hit =
            (ax0 <= hx[b]) & (lx[b] <= ax1) & (ay0 <= hy[b]) & (ly[b] <= ay1) & (az0 <= hz[b]) & (lz[b] <= az1);
        const int ib = order[b];
        out[count] = std::make_pair(std::min(ia, ib), std::max(ia, ib));
        count += hit;
      }
    };
    // Cells are numbered x fastest, so the cells ix-1..ix+1 of a row are one run of slots. Each
    // cell pair once: the cell itself and the next in its row (slots after a), then the runs of
    // three cells in the rows (dy, dz) = (1, 0), (-1, 1), (0, 1), (1, 1).
    const int z_end = static_cast<int>(static_cast<long>(dz) * (piece + 1) / pieces);
    for (int iz = static_cast<int>(static_cast<long>(dz) * piece / pieces); iz < z_end; ++iz)
      for (int iy = 0; iy < dy; ++iy) {
        int first[4];  // per neighbour row: the cell index of its x = 0, if the row exists
        bool have[4];
        for (int r = 0; r < 4; ++r) {
          const int jy = iy + kRows[r][0], jz = iz + kRows[r][1];
          have[r] = jy >= 0 && jy < dy && jz < dz;
          first[r] = have[r] ? dx * (jy + dy * jz) : 0;
        }
        const int row = dx * (iy + dy * iz);
        for (int ix = 0; ix < dx; ++ix) {
          const int id = row + ix;
          const int s0 = start[id], s1 = start[id + 1];
          if (s0 == s1) continue;
          const int same_end = start[id + (ix + 1 < dx ? 2 : 1)];
          const int lo_x = std::max(ix - 1, 0), hi_x = std::min(ix + 1, dx - 1);
          for (int a = s0; a < s1; ++a) against(a, a + 1, same_end);
          for (int r = 0; r < 4; ++r) {
            if (!have[r]) continue;
            const int t0 = start[first[r] + lo_x], t1 = start[first[r] + hi_x + 1];
            for (int a = s0; a < s1; ++a) against(a, t0, t1);
          }
        }
      }
    out_pairs.resize(count);
  };
#ifdef CLUMPDEM_OPENMP
#pragma omp parallel for schedule(static, 1) num_threads(pieces) if (pieces > 1)
#endif
  for (int piece = 0; piece < pieces; ++piece) slab(piece);
  for (std::vector<std::pair<int, int>>& part : piece_pairs) {
    pairs.insert(pairs.end(), part.begin(), part.end());
    std::vector<std::pair<int, int>>().swap(part);
  }

  // Big boxes against the small ones in the cells they cover (one cell lower included).
  for (int id : L.big) {
    const Aabb& b = boxes[id];
    int from[3], to[3];
    for (int a = 0; a < 3; ++a) {
      from[a] = std::max(0, cell_of(std::min(b.lower[a], b.upper[a]), a) - 1);
      to[a] = cell_of(std::max(b.lower[a], b.upper[a]), a);
    }
    for (int iz = from[2]; iz <= to[2]; ++iz)
      for (int iy = from[1]; iy <= to[1]; ++iy) {
        const int row = dx * (iy + dy * iz);
        const int s0 = start[row + from[0]], s1 = start[row + to[0] + 1];  // a run of cells
        for (int s = s0; s < s1; ++s)
          if (lx[s] <= b.upper[0] && b.lower[0] <= hx[s] && ly[s] <= b.upper[1] && b.lower[1] <= hy[s] &&
              lz[s] <= b.upper[2] && b.lower[2] <= hz[s])
            emit(order[s], id, pairs);
      }
  }

  // The big boxes among themselves, one level up (L is not used after this).
  if (L.big.size() >= 2) {
    std::vector<int>& next = levels_[depth + 1].ids;
    next.assign(L.big.begin(), L.big.end());
    pairs_of(depth + 1, static_cast<int>(next.size()), boxes, pairs);
  }
}

}  // namespace clumpdem
