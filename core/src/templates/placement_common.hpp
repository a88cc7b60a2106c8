// Private to the sphere placement files (core/src/templates/placement_*.cpp), not installed:
// the stopping rules and the image's symmetries, which both algorithms use, and the two
// algorithms, which place_spheres (placement_common.cpp) calls on a checked grid.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "clumpdem/progress.hpp"
#include "clumpdem/sphere_placement.hpp"

namespace clumpdem::placement_internal {

// The stopping rule's measure of the volume error, on the voxel image: every voxel carries
// 2 x 2 x 2 sample points (at its centre +- a quarter voxel; only its centre on grids above
// 2^28 samples, to bound the memory), over the grid and a margin of one voxel. With N the
// samples in occupied voxels, `missing` those of them outside every sphere and `spill` the
// samples of empty voxels inside some sphere,
//   error = (missing + spill) / N,
// the relative volume of the symmetric difference between the union and the image: it bounds
// |union volume - image volume| / image volume from above (both measured on the samples).
class CoverageTracker {
 public:
  explicit CoverageTracker(const VoxelGrid& g) : g_(g) {
    const double padded = static_cast<double>(g.nx + 2) * (g.ny + 2) * (g.nz + 2);
    m_ = padded * 8.0 <= 268435456.0 ? 2 : 1;
    n_[0] = m_ * (g.nx + 2);
    n_[1] = m_ * (g.ny + 2);
    n_[2] = m_ * (g.nz + 2);
    covered_.assign(static_cast<std::size_t>(n_[0]) * n_[1] * n_[2], 0);
    inside_total_ = static_cast<long long>(m_ * m_ * m_) * static_cast<long long>(g.count());
    missing_ = inside_total_;
  }

  // Marks the samples inside the closed ball (c, r).
  void add(const Vec3& c, double r) {
    const double h = g_.voxel_size;
    int lo[3], hi[3];
    const Vec3 q = (c - g_.origin) / h;  // in voxels
    const double rv = r / h;
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max(0, static_cast<int>(std::ceil(index_at(q[a] - rv))));
      hi[a] = std::min(n_[a] - 1, static_cast<int>(std::floor(index_at(q[a] + rv))));
    }
    const double r2 = rv * rv;
    for (int u = lo[0]; u <= hi[0]; ++u) {
      const double dx = pos(u) - q[0];
      for (int v = lo[1]; v <= hi[1]; ++v) {
        const double dy = pos(v) - q[1];
        const double rest = r2 - dx * dx - dy * dy;
        if (rest < 0.0) continue;
        const double dz = std::sqrt(rest);
        const int w0 = std::max(lo[2], static_cast<int>(std::ceil(index_at(q[2] - dz))));
        const int w1 = std::min(hi[2], static_cast<int>(std::floor(index_at(q[2] + dz))));
        for (int w = w0; w <= w1; ++w) {
          const double ddz = pos(w) - q[2];
          if (dx * dx + dy * dy + ddz * ddz > r2) continue;  // rounding at the ends of the run
          std::uint8_t& flag = covered_[(static_cast<std::size_t>(u) * n_[1] + v) * n_[2] + w];
          if (flag) continue;
          flag = 1;
          if (g_.at(u / m_ - 1, v / m_ - 1, w / m_ - 1))
            --missing_;
          else
            ++spill_;
        }
      }
    }
  }

  double error() const { return static_cast<double>(missing_ + spill_) / static_cast<double>(inside_total_); }

 private:
  // Sample u of an axis sits (u + 0.5) / m - 1 voxels from the origin.
  double pos(int u) const { return (u + 0.5) / m_ - 1.0; }
  double index_at(double x) const { return m_ * (x + 1.0) - 0.5; }
  const VoxelGrid& g_;
  int m_ = 2;
  int n_[3];
  std::vector<std::uint8_t> covered_;
  long long inside_total_ = 0, missing_ = 0, spill_ = 0;
};

// Both stopping rules, checked after each accepted sphere.
class Stopper {
 public:
  Stopper(const VoxelGrid& g, const PlacementOptions& o) : o_(o) {
    if (o.target_volume_error > 0.0) tracker_.reset(new CoverageTracker(g));
  }
  // True when placement must stop after this sphere.
  bool accept(const Vec3& c, double r, std::size_t n_accepted) {
    if (o_.max_spheres > 0 && n_accepted >= static_cast<std::size_t>(o_.max_spheres)) return true;
    if (tracker_) {
      tracker_->add(c, r);
      if (tracker_->error() <= o_.target_volume_error) return true;
    }
    return false;
  }

 private:
  const PlacementOptions& o_;
  std::unique_ptr<CoverageTracker> tracker_;
};

// ---------------------------------------------------------------------------------------
// Symmetries of the image (docs/templates.md, "Symmetry"): the signed axis permutations about
// the centre of the occupied voxels' bounding box that map the occupied set onto itself,
// detected exactly on the flags. Offsets from that centre are kept in half voxels, so every
// map is exact integer arithmetic.
class GridSymmetry {
 public:
  explicit GridSymmetry(const VoxelGrid& g) : g_(g) {
    lo_[0] = lo_[1] = lo_[2] = std::numeric_limits<int>::max();
    hi_[0] = hi_[1] = hi_[2] = std::numeric_limits<int>::min();
    for (int i = 0; i < g.nx; ++i)
      for (int j = 0; j < g.ny; ++j)
        for (int k = 0; k < g.nz; ++k)
          if (g.at(i, j, k)) {
            const int v[3] = {i, j, k};
            for (int a = 0; a < 3; ++a) {
              lo_[a] = std::min(lo_[a], v[a]);
              hi_[a] = std::max(hi_[a], v[a]);
            }
          }
    static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    // perms[0] with no flips, the identity, is tried first and always kept.
    for (const auto& p : perms) {
      bool fits = true;  // a permutation needs equal extents along the axes it exchanges
      for (int a = 0; a < 3; ++a) fits = fits && hi_[p[a]] - lo_[p[a]] == hi_[a] - lo_[a];
      if (!fits) continue;
      for (int flips = 0; flips < 8; ++flips) {
        Map m;
        for (int a = 0; a < 3; ++a) {
          m.from[a] = p[a];
          m.sign[a] = (flips >> a) & 1 ? -1 : 1;
        }
        if (m.identity() || preserves(m)) maps_.push_back(m);
      }
    }
  }

  // Number of maps, identity included (1: no symmetry). Map 0 is the identity.
  std::size_t order() const { return maps_.size(); }

  // The centre of the bounding box, m.
  Vec3 centre() const {
    Vec3 c;
    for (int a = 0; a < 3; ++a) c[a] = g_.origin[a] + g_.voxel_size * (0.5 * (lo_[a] + hi_[a]) + 0.5);
    return c;
  }
  // Map n applied to a vector and to a point (about centre()).
  Vec3 vector(std::size_t n, const Vec3& d) const {
    const Map& m = maps_[n];
    return Vec3(m.sign[0] * d[m.from[0]], m.sign[1] * d[m.from[1]], m.sign[2] * d[m.from[2]]);
  }
  Vec3 point(std::size_t n, const Vec3& p) const {
    const Vec3 c = centre();
    return c + vector(n, p - c);
  }

  // Twice the offset of voxel (i, j, k) from the centre of the bounding box.
  void offset(int i, int j, int k, long long o[3]) const {
    const int v[3] = {i, j, k};
    for (int a = 0; a < 3; ++a) o[a] = 2LL * v[a] - lo_[a] - hi_[a];
  }
  // Image of voxel (i, j, k) under map n.
  void image(std::size_t n, int i, int j, int k, int out[3]) const {
    long long o[3];
    offset(i, j, k, o);
    const Map& m = maps_[n];
    for (int a = 0; a < 3; ++a) out[a] = static_cast<int>((m.sign[a] * o[m.from[a]] + lo_[a] + hi_[a]) / 2);
  }

 private:
  struct Map {
    int from[3];  // image axis a takes the offset along axis from[a] ...
    int sign[3];  // ... times sign[a]
    bool identity() const {
      for (int a = 0; a < 3; ++a)
        if (from[a] != a || sign[a] != 1) return false;
      return true;
    }
  };
  bool preserves(const Map& m) {
    maps_.push_back(m);
    const std::size_t n = maps_.size() - 1;
    bool ok = true;
    for (int i = lo_[0]; i <= hi_[0] && ok; ++i, progress_tick(i - lo_[0], hi_[0] - lo_[0] + 1))
      for (int j = lo_[1]; j <= hi_[1] && ok; ++j)
        for (int k = lo_[2]; k <= hi_[2]; ++k) {
          int q[3];
          image(n, i, j, k, q);
          if (g_.at(i, j, k) != g_.at(q[0], q[1], q[2])) {
            ok = false;
            break;
          }
        }
    maps_.pop_back();
    return ok;
  }
  const VoxelGrid& g_;
  int lo_[3], hi_[3];
  std::vector<Map> maps_;
};

// placement_medial.cpp and placement_surface.cpp.
SpherePacking place_medial(const VoxelGrid& g, const PlacementOptions& o);
SpherePacking place_surface(const VoxelGrid& g, const PlacementOptions& o);

}  // namespace clumpdem::placement_internal
