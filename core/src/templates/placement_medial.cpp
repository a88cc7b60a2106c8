// Sphere placement, medial algorithm (PlacementOptions::Algorithm::medial, docs/templates.md).
#include <algorithm>
#include <cmath>
#include <vector>

#include "clumpdem/error.hpp"
#include "clumpdem/progress.hpp"
#include "placement_common.hpp"

namespace clumpdem::placement_internal {

// ---------------------------------------------------------------------------------------
// Medial: inscribed spheres at voxel centres, largest first, with a minimum spacing.
//
// Candidate v: the centre c_v of an occupied voxel, radius r_v = EDT(v) - h/2, where EDT(v)
// is the distance to the nearest empty voxel centre. Along a face of the image the sphere then
// reaches the voxel boundary (half way to the empty centre), which is where the true surface
// lies on average, and no empty voxel centre is closer than r_v + h/2 to the centre.
//
// Candidates are grouped in orbits under the image's symmetry group G (GridSymmetry; a single
// voxel each when G is trivial) and taken orbit by orbit: by descending radius, ties broken by
// local maxima of the EDT first, then nearer the centre of the occupied bounding box, then by
// the smallest voxel index in the orbit. All of these but the last are invariant under G, so
// the order does not favour any side of a symmetry plane. With s = sparsity / 100, an orbit
// is rejected when its first member has an accepted sphere j with |c_v - c_j| < s r_v;
// otherwise all its members are accepted. The accepted set is a union of orbits, hence
// G-invariant, so the first member's test decides it for every member (exactly: the test is
// integer arithmetic on voxel offsets). Since r_j >= r_v and s <= 1, every rejected
// candidate's voxel centre lies inside some accepted sphere, so without a stopping rule every
// occupied voxel centre ends inside the union; two accepted centres of different orbits are at
// least s min(r_i, r_j) apart, two of the same orbit at least one voxel.
SpherePacking place_medial(const VoxelGrid& g, const PlacementOptions& o) {
  const double h = g.voxel_size;
  const double s = o.sparsity / 100.0;
  progress_stage(0.15, 0.25);
  const std::vector<double> edt = g.distance_transform();
  if (edt.size() != g.occupied.size())
    fail("distance transform has ", edt.size(), " values for ", g.occupied.size(), " voxels");
  auto value = [&](int i, int j, int k) { return g.at(i, j, k) ? edt[g.index(i, j, k)] : 0.0; };
  progress_stage(0.25, 0.3);
  const GridSymmetry sym(g);
  progress_stage(0.3, 0.4);

  struct Candidate {
    double r;           // m
    bool peak;          // a local maximum of the EDT over the 26 neighbours
    long long centre2;  // squared distance from the bounding box centre, in half voxels
    std::size_t orbit;  // smallest voxel index among the images of this voxel
    std::size_t index;
    int i, j, k;
  };
  std::vector<Candidate> cands;
  cands.reserve(g.count());
  for (int i = 0; i < g.nx; ++i, progress_tick(i, g.nx))
    for (int j = 0; j < g.ny; ++j)
      for (int k = 0; k < g.nz; ++k) {
        if (!g.at(i, j, k)) continue;
        const std::size_t idx = g.index(i, j, k);
        const double d = edt[idx];
        bool peak = true;
        for (int a = -1; a <= 1 && peak; ++a)
          for (int b = -1; b <= 1 && peak; ++b)
            for (int c = -1; c <= 1; ++c)
              if ((a || b || c) && value(i + a, j + b, k + c) > d) {
                peak = false;
                break;
              }
        long long off[3];
        sym.offset(i, j, k, off);
        std::size_t orbit = idx;
        for (std::size_t n = 1; n < sym.order(); ++n) {
          int q[3];
          sym.image(n, i, j, k, q);
          orbit = std::min(orbit, g.index(q[0], q[1], q[2]));
        }
        // A voxel of the image has at least one voxel between it and an empty centre: EDT >= h.
        cands.push_back({std::max(d - 0.5 * h, 0.5 * h), peak, off[0] * off[0] + off[1] * off[1] + off[2] * off[2],
                         orbit, idx, i, j, k});
      }
  std::sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) {
    if (a.r != b.r) return a.r > b.r;
    if (a.peak != b.peak) return a.peak;
    if (a.centre2 != b.centre2) return a.centre2 < b.centre2;
    if (a.orbit != b.orbit) return a.orbit < b.orbit;
    return a.index < b.index;
  });

  // Accepted centres binned in cubic blocks of B voxels (a linked list per block). The spacing
  // radius s r_v / h only decreases along the candidate order, so the blocks are rebuilt
  // smaller whenever it falls below half a block: every query visits at most 3^3 to 5^3 blocks.
  std::vector<int> ai, aj, ak, next;
  std::vector<int> head;
  int B = 0, nbx = 0, nby = 0, nbz = 0;
  auto block = [&](int i, int j, int k) { return (static_cast<std::size_t>(i / B) * nby + j / B) * nbz + k / B; };
  auto rebuild = [&](int new_b) {
    B = new_b;
    nbx = (g.nx + B - 1) / B;
    nby = (g.ny + B - 1) / B;
    nbz = (g.nz + B - 1) / B;
    head.assign(static_cast<std::size_t>(nbx) * nby * nbz, -1);
    for (std::size_t n = 0; n < ai.size(); ++n) {
      const std::size_t b = block(ai[n], aj[n], ak[n]);
      next[n] = head[b];
      head[b] = static_cast<int>(n);
    }
  };

  // Is voxel (i, j, k) closer than rho voxels to an accepted centre?
  auto conflicts = [&](int ci, int cj, int ck, double rho) {
    // Distinct voxel centres are at least one voxel apart: a spacing of at most one voxel
    // never rejects.
    if (!(rho > 1.0) || ai.empty()) return false;
    const int want = std::max(1, static_cast<int>(std::ceil(rho)));
    if (B == 0 || (B > 1 && 2 * rho < B)) rebuild(want);
    const double rho2 = rho * rho;
    const int r = static_cast<int>(std::ceil(rho));
    const int bi0 = std::max(0, ci - r) / B, bi1 = std::min(g.nx - 1, ci + r) / B;
    const int bj0 = std::max(0, cj - r) / B, bj1 = std::min(g.ny - 1, cj + r) / B;
    const int bk0 = std::max(0, ck - r) / B, bk1 = std::min(g.nz - 1, ck + r) / B;
    for (int bi = bi0; bi <= bi1; ++bi)
      for (int bj = bj0; bj <= bj1; ++bj)
        for (int bk = bk0; bk <= bk1; ++bk)
          for (int n = head[(static_cast<std::size_t>(bi) * nby + bj) * nbz + bk]; n >= 0; n = next[n]) {
            const double di = ai[n] - ci, dj = aj[n] - cj, dk = ak[n] - ck;
            if (di * di + dj * dj + dk * dk < rho2) return true;
          }
    return false;
  };

  progress_stage(0.4, 0.6);
  SpherePacking out;
  Stopper stop(g, o);
  for (std::size_t first = 0, orbits = 0; first < cands.size(); ++orbits) {
    if ((orbits & 1023) == 0) progress_tick(static_cast<double>(first), static_cast<double>(cands.size()));
    std::size_t end = first + 1;
    while (end < cands.size() && cands[end].orbit == cands[first].orbit) ++end;
    const Candidate& c0 = cands[first];
    const bool reject = conflicts(c0.i, c0.j, c0.k, s * c0.r / h);
    if (!reject) {
      bool stopped = false;
      for (std::size_t m = first; m < end && !stopped; ++m) {
        const Candidate& c = cands[m];
        ai.push_back(c.i);
        aj.push_back(c.j);
        ak.push_back(c.k);
        next.push_back(-1);
        if (B > 0) {
          const std::size_t b = block(c.i, c.j, c.k);
          next.back() = head[b];
          head[b] = static_cast<int>(ai.size() - 1);
        }
        out.centers.push_back(g.center(c.i, c.j, c.k));
        out.radii.push_back(c.r);
        // max_spheres is a hard cap, so it may cut an orbit; the volume target is checked
        // once the whole orbit is in.
        if (o.max_spheres > 0 && out.radii.size() >= static_cast<std::size_t>(o.max_spheres))
          stopped = true;
        else if (stop.accept(out.centers.back(), c.r, out.radii.size()) && m + 1 == end)
          stopped = true;
      }
      if (stopped) break;
    }
    first = end;
  }
  return out;
}

}  // namespace clumpdem::placement_internal
