// Sphere placement, surface algorithm (PlacementOptions::Algorithm::surface, docs/templates.md).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

#include "clumpdem/error.hpp"
#include "clumpdem/progress.hpp"
#include "placement_common.hpp"

namespace clumpdem::placement_internal {

// ---------------------------------------------------------------------------------------
// Surface: after Ferellec & McDowell, Granular Matter 12:459-467 (2010): spheres tangent to the
// surface at surface points, centred on the inward normal and grown until they meet the surface
// elsewhere; surface points already close to an accepted sphere are skipped.
//
// On a voxel image (docs/templates.md, "surface"):
// - surface points: one per boundary face (VoxelGrid::boundary_samples). The staircase of the
//   voxel boundary is smoothed first: the outward normal n_f is the direction in which the
//   image blurred by a Gaussian of width 2h falls fastest at the face centre, and the point T_f
//   is the face centre moved along n_f to the level 1/2 of the image blurred with width h;
// - growth: the sphere tangent at T_f, centre C = T_f - r n_f, grows until another surface point
//   lies more than tau = h/4 inside it (the residual roughness of the smoothed staircase would
//   otherwise stop it after a few voxels; the closed form below replaces the stepwise growth);
// - safety: its centre must lie in an occupied voxel, and its radius is cut to the distance
//   from C to the nearest empty voxel centre (no empty voxel centre inside a sphere);
// - skip rule: a surface point is skipped when it lies within delta of an accepted sphere,
//   |T - C_j| < r_j + delta, delta = (sparsity / 100) h; spheres smaller than h/2 are not kept
//   (Ferellec & McDowell's minimum radius);
// - points are visited in a fixed pseudo-random order (the paper picks them at random; the
//   seed is fixed here, so the result is deterministic);
// - symmetry: on an image with symmetries (GridSymmetry), the smoothed points and normals are
//   computed for one face per orbit and mapped to its images; the done marks, the accepted
//   spheres and the holes go by whole orbits, so the sphere set has the image's symmetries;
// - holes: an occupied voxel centre farther than one voxel from every sphere gets its medial
//   sphere (only thin walls and parts that no tangent sphere reached need this).

namespace {

// splitmix64 (Steele, Lea & Flood 2014), for a permutation that is the same on every platform.
std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Cells of one voxel over the image and a margin of one voxel: image cell (i, j, k), -1 .. n.
struct PaddedGrid {
  int px, py, pz;
  explicit PaddedGrid(const VoxelGrid& g) : px(g.nx + 2), py(g.ny + 2), pz(g.nz + 2) {}
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(i + 1) * py + (j + 1)) * pz + (k + 1);
  }
  std::size_t size() const { return static_cast<std::size_t>(px) * py * pz; }
};

// Points binned by cell (counting sort): visits the points in a ball.
class PointBins {
 public:
  PointBins(const VoxelGrid& g, const std::vector<Vec3>& pts) : g_(g), pad_(g) {
    std::vector<std::size_t> cell(pts.size());
    start_.assign(pad_.size() + 1, 0);
    for (std::size_t n = 0; n < pts.size(); ++n) {
      cell[n] = pad_.index(clamp_cell(pts[n], 0, g.nx), clamp_cell(pts[n], 1, g.ny), clamp_cell(pts[n], 2, g.nz));
      ++start_[cell[n] + 1];
    }
    for (std::size_t c = 0; c < pad_.size(); ++c) start_[c + 1] += start_[c];
    items_.resize(pts.size());
    std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t n = 0; n < pts.size(); ++n) items_[fill[cell[n]]++] = n;
  }
  // Calls fn(index) for every point p with |p - c| <= rad (and possibly a few more).
  template <typename Fn>
  void in_ball(const Vec3& c, double rad, Fn&& fn) const {
    const double h = g_.voxel_size;
    const Vec3 q = (c - g_.origin) / h;
    const double rv = rad / h;
    const int i0 = std::max(-1, static_cast<int>(std::floor(q[0] - rv)));
    const int i1 = std::min(g_.nx, static_cast<int>(std::floor(q[0] + rv)));
    for (int i = i0; i <= i1; ++i) {
      // Distance from q to the cell's slab along x, and so on: cells wholly outside are skipped.
      const double dx = std::max({0.0, i - q[0], q[0] - (i + 1)});
      const double restx = rv * rv - dx * dx;
      if (restx < 0.0) continue;
      const double ry = std::sqrt(restx);
      const int j0 = std::max(-1, static_cast<int>(std::floor(q[1] - ry)));
      const int j1 = std::min(g_.ny, static_cast<int>(std::floor(q[1] + ry)));
      for (int j = j0; j <= j1; ++j) {
        const double dy = std::max({0.0, j - q[1], q[1] - (j + 1)});
        const double rest = restx - dy * dy;
        if (rest < 0.0) continue;
        const double rz = std::sqrt(rest);
        const int k0 = std::max(-1, static_cast<int>(std::floor(q[2] - rz)));
        const int k1 = std::min(g_.nz, static_cast<int>(std::floor(q[2] + rz)));
        if (k0 > k1) continue;
        const std::size_t c0 = pad_.index(i, j, k0), c1 = pad_.index(i, j, k1);
        for (std::size_t n = start_[c0]; n < start_[c1 + 1]; ++n) fn(items_[n]);
      }
    }
  }

 private:
  int clamp_cell(const Vec3& p, int axis, int n) const {
    const double v = std::floor((p[axis] - g_.origin[axis]) / g_.voxel_size);
    return static_cast<int>(std::min(std::max(v, -1.0), static_cast<double>(n)));
  }
  const VoxelGrid& g_;
  PaddedGrid pad_;
  std::vector<std::size_t> start_, items_;
};

}  // namespace

SpherePacking place_surface(const VoxelGrid& g, const PlacementOptions& o) {
  const double h = g.voxel_size;
  const double sigma_n = 2.0 * h;               // blur for the normals
  const double sigma_p = 1.0 * h;               // blur for the surface position
  const double tau = 0.25 * h;                  // growth tolerance
  const double delta = o.sparsity / 100.0 * h;  // skip distance
  const double r_min = 0.5 * h;                 // smallest sphere kept
  const SurfaceSamples surf = g.boundary_samples();
  const std::size_t nf = surf.points.size();
  if (nf == 0 || surf.normals.size() != nf) fail("voxel boundary has no faces");

  // Blurred occupancy at x (Gaussian of width sigma, m, truncated at 3 sigma): the ratio of the
  // occupied to the total kernel weight, and, if asked, the direction in which it falls fastest.
  // The window holds the voxel centres within `reach` voxels of x along each axis, the same
  // number on both sides, so that the blur of a symmetric image is symmetric.
  auto blur = [&](const Vec3& x, double sigma, Vec3* descent) {
    const double reach = std::ceil(3.0 * sigma / h);
    const Vec3 q = (x - g.origin) / h - Vec3::Constant(0.5);  // in voxel-centre units
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = static_cast<int>(std::ceil(q[a] - reach));
      hi[a] = static_cast<int>(std::floor(q[a] + reach));
    }
    const double inv = h * h / (2.0 * sigma * sigma);
    double occ = 0.0, all = 0.0;
    Vec3 down = Vec3::Zero();
    for (int i = lo[0]; i <= hi[0]; ++i)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int k = lo[2]; k <= hi[2]; ++k) {
          const Vec3 d(q[0] - i, q[1] - j, q[2] - k);
          const double w = std::exp(-d.squaredNorm() * inv);
          all += w;
          if (g.at(i, j, k)) {
            occ += w;
            down += w * d;
          }
        }
    if (descent) *descent = down;
    return occ / all;
  };

  // Symmetry (as for medial): face f's images, image[f * ng + n] under map n, found by the key
  // voxel index * 6 + direction (2 axis + 1 for the positive side).
  const GridSymmetry sym(g);
  const std::size_t ng = sym.order();
  std::vector<std::uint32_t> image;  // 4 bytes: up to 48 entries per face
  if (ng > 1) {
    if (nf > std::numeric_limits<std::uint32_t>::max()) fail("too many boundary faces (", nf, ")");
    auto face_key = [&](const Vec3& p, const Vec3& nrm, int vox[3]) {
      int axis = 0;
      for (int a = 1; a < 3; ++a)
        if (std::abs(nrm[a]) > std::abs(nrm[axis])) axis = a;
      const Vec3 q = (p - 0.5 * h * nrm - g.origin) / h;
      for (int a = 0; a < 3; ++a) vox[a] = static_cast<int>(std::floor(q[a]));
      return g.index(vox[0], vox[1], vox[2]) * 6 + 2 * axis + (nrm[axis] > 0.0 ? 1 : 0);
    };
    std::vector<std::pair<std::size_t, std::size_t>> keys(nf);
    for (std::size_t f = 0; f < nf; ++f) {
      int vox[3];
      keys[f] = {face_key(surf.points[f], surf.normals[f], vox), f};
    }
    std::sort(keys.begin(), keys.end());
    image.assign(nf * ng, 0);
    for (std::size_t f = 0; f < nf; ++f) {
      int vox[3];
      face_key(surf.points[f], surf.normals[f], vox);
      for (std::size_t n = 0; n < ng; ++n) {
        int q[3];
        sym.image(n, vox[0], vox[1], vox[2], q);
        const Vec3 c = g.center(q[0], q[1], q[2]) + 0.5 * h * sym.vector(n, surf.normals[f]);
        int w[3];
        const std::size_t k = face_key(c, sym.vector(n, surf.normals[f]), w);
        const auto it = std::lower_bound(keys.begin(), keys.end(), std::make_pair(k, std::size_t{0}));
        if (it == keys.end() || it->first != k) fail("boundary face without its mirror image on a symmetric grid");
        image[f * ng + n] = static_cast<std::uint32_t>(it->second);
      }
    }
  }

  // Smoothed surface points and normals. On a symmetric image, computed for one face of each
  // orbit and carried to the others by the symmetry (the blurs are symmetric only up to
  // rounding).
  std::vector<Vec3> point(nf), normal(nf);
  std::vector<std::uint8_t> have(ng > 1 ? nf : 0, 0);
  for (std::size_t f = 0; f < nf; ++f) {
    if (ng > 1 && have[f]) continue;
    Vec3 down;
    blur(surf.points[f], sigma_n, &down);
    Vec3 n = surf.normals[f];
    if (down.norm() > 0.0 && down.dot(surf.normals[f]) > 0.0) n = down.normalized();
    // Newton steps along n towards the level 1/2 of the finer blur, at most half a voxel each
    // and one voxel in all (a thin wall never reaches 1/2: its face centre stays).
    Vec3 x = surf.points[f];
    for (int it = 0; it < 4; ++it) {
      const double e = 0.05 * h;
      const double v = blur(x, sigma_p, nullptr) - 0.5;
      const double slope = (blur(x + e * n, sigma_p, nullptr) - blur(x - e * n, sigma_p, nullptr)) / (2.0 * e);
      if (!(slope < 0.0)) break;
      const double t = std::min(std::max(-v / slope, -0.5 * h), 0.5 * h);
      x += t * n;
      if (std::abs(t) < 1e-3 * h) break;
    }
    point[f] = (x - surf.points[f]).norm() <= h ? x : surf.points[f];
    normal[f] = n;
    if (ng > 1) {
      have[f] = 1;
      for (std::size_t m = 1; m < ng; ++m) {
        const std::size_t e = image[f * ng + m];
        if (have[e]) continue;
        have[e] = 1;
        point[e] = sym.point(m, point[f]);
        normal[e] = sym.vector(m, normal[f]);
      }
    }
  }
  const PointBins points(g, point);

  // Empty voxel centres next to a boundary face (the nearest empty centre to any point of an
  // occupied voxel is one of them), for the safety rule.
  std::vector<Vec3> empties;
  {
    const PaddedGrid pad(g);
    std::vector<std::uint8_t> seen(pad.size(), 0);
    for (std::size_t f = 0; f < nf; ++f) {
      const Vec3 q = (surf.points[f] + 0.5 * h * surf.normals[f] - g.origin) / h;
      const int i = static_cast<int>(std::floor(q[0])), j = static_cast<int>(std::floor(q[1])),
                k = static_cast<int>(std::floor(q[2]));
      if (i < -1 || j < -1 || k < -1 || i > g.nx || j > g.ny || k > g.nz || g.at(i, j, k)) continue;
      std::uint8_t& s = seen[pad.index(i, j, k)];
      if (s) continue;
      s = 1;
      empties.push_back(g.center(i, j, k));
    }
  }
  if (empties.empty()) fail("voxel boundary has no empty neighbour voxels");
  const PointBins empty_bins(g, empties);
  const double max_radius = 0.5 * h * Vec3(g.nx + 2, g.ny + 2, g.nz + 2).norm();

  // Largest r such that no surface point lies deeper than tau inside the sphere (t - r n, r):
  // a point at d = p - t with a = -tau - d.n > 0 bounds r <= (|d|^2 - tau^2) / (2 a), other
  // points never bind. Searched in balls (t - r n, r - tau) of doubling r: a point binds below
  // r exactly when it lies in that ball.
  auto grow = [&](std::size_t f) {
    const Vec3& t = point[f];
    const Vec3& n = normal[f];
    double best = std::numeric_limits<double>::infinity();
    for (double r_try = 2.0 * h;; r_try *= 2.0) {
      points.in_ball(t - r_try * n, r_try - tau, [&](std::size_t e) {
        const Vec3 d = point[e] - t;
        const double a = -tau - d.dot(n);
        if (a > 0.0) best = std::min(best, (d.squaredNorm() - tau * tau) / (2.0 * a));
      });
      if (best <= r_try || r_try > max_radius) break;
    }
    return std::min(best, max_radius);
  };
  // Distance from c to the nearest empty voxel centre, or `cap` if none is nearer.
  auto nearest_empty = [&](const Vec3& c, double cap) {
    double best2 = cap * cap;
    empty_bins.in_ball(c, cap, [&](std::size_t e) { best2 = std::min(best2, (empties[e] - c).squaredNorm()); });
    return std::sqrt(best2);
  };

  // Visit order: a Fisher-Yates shuffle driven by splitmix64 from a fixed seed.
  std::vector<std::size_t> order(nf);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::uint64_t state = 0x636c756d7064656dULL;  // "clumpdem"
  for (std::size_t m = nf; m > 1; --m) std::swap(order[m - 1], order[splitmix64(state) % m]);

  SpherePacking out;
  Stopper stop(g, o);
  std::vector<std::uint8_t> done(nf, 0);  // skipped (near an accepted sphere) or tried
  // Marks face e done, with its images: the done set stays a union of orbits.
  auto mark_done = [&](std::size_t e) {
    done[e] = 1;
    for (std::size_t m = 1; m < ng; ++m) done[image[e * ng + m]] = 1;
  };
  progress_stage(0.2, 0.5);
  for (std::size_t tried = 0; tried < order.size(); ++tried) {
    if ((tried & 255) == 0) progress_tick(static_cast<double>(tried), static_cast<double>(order.size()));
    const std::size_t f = order[tried];
    if (done[f]) continue;
    mark_done(f);
    const double r_grown = grow(f);
    Vec3 c = point[f] - r_grown * normal[f];
    // On a symmetric image: the sphere's images, one per distinct image face (maps that fix the
    // face fix the sphere), with map_of[k] the map that gives image k. Images closer than one
    // voxel to each other (linked in chains) are one sphere at their mean: a face near a
    // symmetry plane, or a large sphere grown to near the centre, would otherwise give
    // near-copies of one sphere.
    std::vector<std::size_t> map_of{0};
    bool merged = false;
    if (ng > 1) {
      std::vector<std::size_t> faces{f};
      std::vector<Vec3> imgs{c};
      for (std::size_t m = 1; m < ng; ++m) {
        const std::size_t e = image[f * ng + m];
        if (std::find(faces.begin(), faces.end(), e) != faces.end()) continue;
        faces.push_back(e);
        imgs.push_back(sym.point(m, c));
        map_of.push_back(m);
      }
      // Single-linkage groups by a flood fill from image 0 and then from each ungrouped image.
      std::vector<int> group(imgs.size(), -1);
      int n_groups = 0;
      for (std::size_t k0 = 0; k0 < imgs.size(); ++k0) {
        if (group[k0] >= 0) continue;
        std::vector<std::size_t> stack{k0};
        group[k0] = n_groups;
        while (!stack.empty()) {
          const std::size_t u = stack.back();
          stack.pop_back();
          for (std::size_t v = 0; v < imgs.size(); ++v)
            if (group[v] < 0 && (imgs[v] - imgs[u]).norm() < h) {
              group[v] = n_groups;
              stack.push_back(v);
            }
        }
        ++n_groups;
      }
      // The group of image 0 gives the merged centre; the others are its images.
      Vec3 mean = Vec3::Zero();
      int count = 0;
      for (std::size_t k = 0; k < imgs.size(); ++k)
        if (group[k] == 0) {
          mean += imgs[k];
          ++count;
        }
      if (count > 1) {
        c = mean / count;
        merged = true;
      }
      std::vector<std::size_t> keep;
      for (int gi = 0; gi < n_groups; ++gi)
        for (std::size_t k = 0; k < imgs.size(); ++k)
          if (group[k] == gi) {
            keep.push_back(map_of[k]);
            break;
          }
      map_of.swap(keep);
    }
    // The centre must lie in an occupied voxel (then its nearest empty voxel centre is one of
    // `empties`); the sphere must not hold an empty voxel centre.
    const Vec3 q = (c - g.origin) / h;
    if (!g.at(static_cast<int>(std::floor(q[0])), static_cast<int>(std::floor(q[1])),
              static_cast<int>(std::floor(q[2]))))
      continue;
    const double r = std::min(r_grown, nearest_empty(c, r_grown + h));
    if (!(r >= r_min)) continue;
    // A merged sphere that nearly repeats an accepted one (centres and radii both within one
    // voxel; later faces of a round solid grow to the same central sphere) is dropped.
    if (merged) {
      bool repeat = false;
      for (std::size_t j = 0; j < out.radii.size() && !repeat; ++j)
        repeat = (out.centers[j] - c).norm() < h && std::abs(out.radii[j] - r) < h;
      if (repeat) continue;
    }
    std::vector<Vec3> centres{c};
    for (std::size_t k = 1; k < map_of.size(); ++k) centres.push_back(sym.point(map_of[k], c));
    for (std::size_t k = 0; k < centres.size(); ++k) {
      const Vec3& ck = centres[k];
      out.centers.push_back(ck);
      out.radii.push_back(r);
      if (o.max_spheres > 0 && out.radii.size() >= static_cast<std::size_t>(o.max_spheres)) return out;
      points.in_ball(ck, r + delta, [&](std::size_t e) {
        if ((point[e] - ck).norm() < r + delta) mark_done(e);
      });
      if (stop.accept(ck, r, out.radii.size()) && k + 1 == centres.size()) return out;
    }
  }

  // Holes: an occupied voxel centre farther than one voxel from every sphere (thin walls, where the
  // blurred surface is lost, or a part no tangent sphere reached) gets its medial sphere,
  // r = EDT - h/2, by descending EDT (ties by index).
  progress_stage(0.5, 0.55);
  const std::vector<double> edt = g.distance_transform();
  progress_stage(0.55, 0.6);
  std::vector<std::size_t> cand;
  for (std::size_t v = 0; v < g.occupied.size(); ++v)
    if (g.occupied[v]) cand.push_back(v);
  std::stable_sort(cand.begin(), cand.end(), [&](std::size_t a, std::size_t b) { return edt[a] > edt[b]; });
  std::vector<Vec3> centres_of(cand.size());
  std::vector<std::uint8_t> near(cand.size(), 0);
  for (std::size_t n = 0; n < cand.size(); ++n) {
    const std::size_t v = cand[n];
    centres_of[n] = g.center(static_cast<int>(v / (static_cast<std::size_t>(g.ny) * g.nz)),
                             static_cast<int>((v / g.nz) % g.ny), static_cast<int>(v % g.nz));
  }
  const PointBins voxel_bins(g, centres_of);
  // On a symmetric image the near set is kept closed under the symmetry, and a hole gets its
  // sphere together with its images.
  std::vector<std::size_t> slot;  // voxel index -> position in cand
  if (ng > 1) {
    slot.assign(g.occupied.size(), 0);
    for (std::size_t n = 0; n < cand.size(); ++n) slot[cand[n]] = n;
  }
  auto image_slots = [&](std::size_t n) {
    std::vector<std::size_t> all{n};
    const std::size_t v = cand[n];
    const int i = static_cast<int>(v / (static_cast<std::size_t>(g.ny) * g.nz)),
              j = static_cast<int>((v / g.nz) % g.ny), k = static_cast<int>(v % g.nz);
    for (std::size_t m = 1; m < ng; ++m) {
      int q[3];
      sym.image(m, i, j, k, q);
      const std::size_t s2 = slot[g.index(q[0], q[1], q[2])];
      if (std::find(all.begin(), all.end(), s2) == all.end()) all.push_back(s2);
    }
    return all;
  };
  auto mark_near = [&](const Vec3& c, double r) {
    voxel_bins.in_ball(c, r + h, [&](std::size_t n) {
      if (near[n] || !((centres_of[n] - c).norm() <= r + h)) return;
      near[n] = 1;
      if (ng > 1)
        for (std::size_t s2 : image_slots(n)) near[s2] = 1;
    });
  };
  for (std::size_t s = 0; s < out.radii.size(); ++s) mark_near(out.centers[s], out.radii[s]);
  for (std::size_t n = 0; n < cand.size(); ++n) {
    if ((n & 1023) == 0) progress_tick(static_cast<double>(n), static_cast<double>(cand.size()));
    if (near[n]) continue;
    const double r = std::max(edt[cand[n]] - 0.5 * h, 0.5 * h);
    const std::vector<std::size_t> members = ng > 1 ? image_slots(n) : std::vector<std::size_t>{n};
    for (std::size_t k = 0; k < members.size(); ++k) {
      const Vec3& c = centres_of[members[k]];
      out.centers.push_back(c);
      out.radii.push_back(r);
      if (o.max_spheres > 0 && out.radii.size() >= static_cast<std::size_t>(o.max_spheres)) return out;
      mark_near(c, r);
      if (stop.accept(c, r, out.radii.size()) && k + 1 == members.size()) return out;
    }
  }
  return out;
}

}  // namespace clumpdem::placement_internal
