// OdeBroadPhase: ODE's collision spaces as candidate generators, made exact by overlaps().
//
// Each box is an ODE geom of a custom class (dCreateGeomClass) whose AABB callback returns
// the box itself, so no rounding comes from building a shape around it. The geoms hold the
// boxes in a frame shifted so that every coordinate is positive (see below), by a point kept
// until a box leaves that frame: rounded subtraction is monotone, so a <= b stays true after
// the shift and no touching pair is lost; it keeps ODE's integer cell indices (hash) small
// and floats (sweep and prune) accurate far from the origin. How each space is kept from
// missing a pair:
// - dHashSpace (0.16.2) tests candidate AABBs with closed comparisons (collideAABBs) and
//   discretises with floor(x / 2^level), monotone: no padding is needed. But it misses
//   pairs whose cells straddle zero (found by the tests here: two boxes touching at
//   z = 0.137 in a frame with negative coordinates, reported once shifted to positive
//   ones), so the frame keeps all coordinates at least half the scene's size above zero. Its cell
//   indices are ints (and it hashes level*1000 + x*100 + y*10 + z), so the finest level is
//   chosen to keep |x| / 2^level below 2^22, and the coarsest to hold the whole scene (no
//   box goes to its quadratic "big boxes" list). It allocates an n x n bit table on every
//   call (n^2 / 8 bytes: 512 MB at 64,000 boxes), hence kMaxHashBoxes.
// - dSweepAndPruneSpace converts each box's lower end on the sorting axis to *float* for its
//   radix sort and compares it with the other box's upper end (double): a lower end that
//   rounds up could miss a touching pair. So the geoms hold each lower corner rounded down
//   to a float and each upper corner rounded up to one (a superset, and then exact in float).
//   Its other two axes are compared in double, closed.
// Candidates are then tested with overlaps() on the caller's boxes; an inverted box (lower >
// upper on an axis) is given to ODE with its corners sorted, a superset. Pairs come out
// sorted by (i, j), independent of ODE's order.
//
// Initialisation: dInitODE2 once per process, never dCloseODE. ODE counts its own
// initialisations, and dCloseODE, when it does close, also forgets every custom geom class,
// whose number a live OdeBroadPhase (or a second cycle) would still be using; an application
// that uses ODE itself keeps working whether it initialises ODE before or after us.
#include "clumpdem/ode_broadphase.hpp"

#include <ode/ode.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <mutex>

#include "clumpdem/error.hpp"

static_assert(sizeof(dReal) == sizeof(double), "clumpdem needs ODE's double-precision build (dDOUBLE)");

namespace clumpdem {

namespace {

// The geom class: its data are the box, (minx, maxx, miny, maxy, minz, maxz) as ODE wants.
void box_aabb(dGeomID g, dReal aabb[6]) { std::memcpy(aabb, dGeomGetClassData(g), 6 * sizeof(dReal)); }
dColliderFn* no_collider(int) { return nullptr; }

int geom_class() {
  static std::once_flag once;
  static int number = -1;
  std::call_once(once, [] {
    if (!dInitODE2(0)) throw std::runtime_error("OdeBroadPhase: dInitODE2 failed");
    dGeomClass c{};
    c.bytes = static_cast<int>(6 * sizeof(dReal));
    c.collider = &no_collider;
    c.aabb = &box_aabb;
    c.aabb_test = nullptr;
    c.dtor = nullptr;
    number = dCreateGeomClass(&c);
  });
  return number;
}

void* index_to_data(int i) { return reinterpret_cast<void*>(static_cast<std::intptr_t>(i) + 1); }
int data_to_index(dGeomID g) { return static_cast<int>(reinterpret_cast<std::intptr_t>(dGeomGetData(g)) - 1); }

// Largest float <= x, smallest float >= x (|x| below FLT_MAX).
double float_down(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) > x) f = std::nextafter(f, -HUGE_VALF);
  return f;
}
double float_up(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) < x) f = std::nextafter(f, HUGE_VALF);
  return f;
}

// frexp exponent: 0.5 * 2^level <= q < 2^level (q > 0), as ODE's hash space picks a level.
int level_of(double q) {
  int level = 0;
  std::frexp(q, &level);
  return level;
}

struct Collected {
  const std::vector<Aabb>* boxes;
  std::vector<std::pair<int, int>>* pairs;
};

void near_callback(void* data, dGeomID a, dGeomID b) {
  auto* out = static_cast<Collected*>(data);
  int i = data_to_index(a), j = data_to_index(b);
  if (i == j) return;
  if (i > j) std::swap(i, j);
  if (overlaps((*out->boxes)[i], (*out->boxes)[j])) out->pairs->emplace_back(i, j);
}

}  // namespace

struct OdeBroadPhase::Impl {
  explicit Impl(Kind k) : kind(k), klass(geom_class()) {}
  ~Impl() { destroy_space(); }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  void destroy_space() {
    if (space) dSpaceDestroy(space);  // cleanup mode: destroys the geoms too
    space = nullptr;
    geoms.clear();
    held.clear();
  }
  void find_pairs(const std::vector<Aabb>& boxes, std::vector<std::pair<int, int>>& pairs);

  Kind kind;
  int klass;
  dSpaceID space = nullptr;
  Vec3 shift = Vec3::Zero();   // the scene point subtracted from every coordinate, m
  std::vector<dGeomID> geoms;  // one per box index, owned by the space
  std::vector<double> held;    // the 6 values each geom holds
  std::vector<double> fresh;   // scratch: this call's 6 values per box
};

void OdeBroadPhase::Impl::find_pairs(const std::vector<Aabb>& boxes, std::vector<std::pair<int, int>>& pairs) {
  pairs.clear();
  if (boxes.size() > static_cast<std::size_t>(INT_MAX)) fail("OdeBroadPhase: ", boxes.size(), " boxes is too many");
  const int n = static_cast<int>(boxes.size());
  if (kind == Kind::hash && n > kMaxHashBoxes)
    fail("OdeBroadPhase (hash space): ", n, " boxes is more than ", kMaxHashBoxes,
         " (ODE allocates n^2/8 bytes a call); use the sweep and prune space or the grid");

  // Check every box and find the scene's bounds before touching ODE's state.
  Vec3 scene_lo = Vec3::Constant(HUGE_VAL), scene_hi = Vec3::Constant(-HUGE_VAL);
  for (int i = 0; i < n; ++i) {
    const Aabb& b = boxes[i];
    if (!all_finite(b.lower) || !all_finite(b.upper))
      fail("OdeBroadPhase: box ", i, " is not finite: lower ", fmt(b.lower), ", upper ", fmt(b.upper));
    scene_lo = scene_lo.cwiseMin(b.lower.cwiseMin(b.upper));
    scene_hi = scene_hi.cwiseMax(b.lower.cwiseMax(b.upper));
  }
  if (boxes.size() < geoms.size()) destroy_space();  // a new scene
  if (n == 0) return;
  dAllocateODEDataForThread(dAllocateMaskAll);

  // The shift puts every box at non-negative coordinates, half the scene's size clear of
  // zero; when a box moves below that, all geoms are shifted anew (they all differ from
  // what they hold then, so all are updated below).
  const double extent = (scene_hi - scene_lo).maxCoeff();
  if (!space || ((scene_lo - shift).array() < 0.0).any()) shift = (scene_lo.array() - 0.5 * extent).matrix();
  if (!space) {
    if (kind == Kind::hash) {
      space = dHashSpaceCreate(nullptr);
    } else {
      const Vec3 spread = scene_hi - scene_lo;  // sort along the widest axis, then the next
      int order[3] = {0, 1, 2};
      std::sort(order, order + 3, [&](int a, int b) { return spread[a] > spread[b]; });
      space = dSweepAndPruneSpaceCreate(nullptr, order[0] | (order[1] << 2) | (order[2] << 4));
    }
    dSpaceSetCleanup(space, 1);
  }

  // The boxes as ODE will hold them: shifted, corners sorted, rounded out to floats for SAP.
  const double far = (scene_hi - shift).maxCoeff();  // the largest coordinate ODE sees, m
  if (!std::isfinite(far) || (kind == Kind::sweep_and_prune && !(far < 1e37)))
    fail("OdeBroadPhase: the boxes span more than ODE's space can hold (", fmt(scene_lo), " to ", fmt(scene_hi), ")");
  fresh.resize(6 * boxes.size());
  for (int i = 0; i < n; ++i) {
    const Aabb& b = boxes[i];
    for (int a = 0; a < 3; ++a) {
      double lo = std::min(b.lower[a], b.upper[a]) - shift[a];
      double hi = std::max(b.lower[a], b.upper[a]) - shift[a];
      if (kind == Kind::sweep_and_prune) {
        lo = float_down(lo);
        hi = float_up(hi);
      }
      fresh[6 * static_cast<std::size_t>(i) + 2 * a] = lo;
      fresh[6 * static_cast<std::size_t>(i) + 2 * a + 1] = hi;
    }
  }

  if (kind == Kind::hash) {
    // Finest level: a tenth-ish of the median box (boxes smaller than a cell share it), but
    // coarse enough that cell indices stay far below int range. Coarsest: the whole scene.
    std::vector<double> size(boxes.size());
    for (int i = 0; i < n; ++i) {
      const double* f = &fresh[6 * static_cast<std::size_t>(i)];
      size[i] = std::max({f[1] - f[0], f[3] - f[2], f[5] - f[4]});
    }
    std::nth_element(size.begin(), size.begin() + n / 2, size.end());
    const double median = size[n / 2];
    int finest = median > 0 ? level_of(median) - 1 : (far > 0 ? level_of(far) - 10 : 0);
    finest = std::max(finest, (far > 0 ? level_of(far) : 0) - 22);
    const int coarsest = std::max(finest, (extent > 0 ? level_of(extent) : 0) + 1);
    dHashSpaceSetLevels(space, finest, coarsest);
  }

  // Update the geoms whose boxes changed (dGeomSetPosition marks one moved), add new ones.
  const int existing = static_cast<int>(geoms.size());
  for (int i = 0; i < existing; ++i) {
    double* h = &held[6 * static_cast<std::size_t>(i)];
    const double* f = &fresh[6 * static_cast<std::size_t>(i)];
    if (std::equal(f, f + 6, h)) continue;
    std::copy(f, f + 6, h);
    std::memcpy(dGeomGetClassData(geoms[i]), f, 6 * sizeof(dReal));
    dGeomSetPosition(geoms[i], 0, 0, 0);
  }
  geoms.reserve(boxes.size());
  held.resize(6 * boxes.size());
  for (int i = existing; i < n; ++i) {
    const double* f = &fresh[6 * static_cast<std::size_t>(i)];
    std::copy(f, f + 6, &held[6 * static_cast<std::size_t>(i)]);
    dGeomID g = dCreateGeom(klass);
    std::memcpy(dGeomGetClassData(g), f, 6 * sizeof(dReal));
    dGeomSetData(g, index_to_data(i));
    dSpaceAdd(space, g);
    geoms.push_back(g);
  }

  Collected out{&boxes, &pairs};
  dSpaceCollide(space, &out, &near_callback);
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
}

OdeBroadPhase::OdeBroadPhase(Kind kind) : impl_(std::make_unique<Impl>(kind)) {}

OdeBroadPhase::~OdeBroadPhase() = default;

void OdeBroadPhase::find_pairs(const std::vector<Aabb>& boxes, std::vector<std::pair<int, int>>& pairs) {
  impl_->find_pairs(boxes, pairs);
}

std::string OdeBroadPhase::name() const { return impl_->kind == Kind::hash ? "ode_hash" : "ode_sap"; }

}  // namespace clumpdem
