// BulletBroadPhase: Bullet's broadphases as candidate generators, made exact by overlaps().
//
// How the result is made to equal BruteForceBroadPhase's exactly (closed intervals):
// - Bullet never misses a true pair. Both broadphases are conservative for boxes given as
//   doubles (double-precision build): btDbvtBroadphase tests its leaf volumes with closed
//   comparisons (a.min <= b.max; generic code, no SSE in double) and a leaf always
//   contains its box (grown by a margin, never shrunk below the box). bt32BitAxisSweep3
//   quantises a min down to an even integer and a max up to an odd one through monotone
//   floating-point steps, so a.min <= b.max (touching included) gives qmin(a) < qmax(b);
//   a box outside the world bounds is clamped, which only adds candidates. The dbvt's
//   coordinates are scaled by a power of two, which is exact. No padding is needed.
// - Bullet does report pairs that do not overlap: sweep and prune those closer than its
//   quantum, the dbvt those whose fat leaves overlap, and pairs whose leaves parted but
//   which its clean-up pass has not reached yet (10% of the cache a call by default, 100%
//   here so the cache stays small). So every candidate is tested with overlaps() on the
//   caller's own boxes, which also drops stale pairs.
// - An inverted box (lower > upper on an axis) is given to Bullet with its corners sorted,
//   a superset of what overlaps() accepts for it, so it too matches the brute force.
// Pairs come out sorted by (i, j), independent of Bullet's internal order, so results do
// not depend on the broadphase chosen or on when the sweep-and-prune bounds were refitted.
//
// dbvt margin: this Bullet (3.24) grows a moved leaf by gDbvtMargin, 0.05 *units*, fixed.
// For millimetre grains that covers whole scenes (thousands of candidates a pair), and
// refitting leaves exactly (setAabbForceUpdate) costs a tree reinsertion per box per call.
// Instead Bullet's units are metres times a power of two chosen so the margin is about a
// tenth of the median box half-size: a box then moves several calls before its leaf is
// refitted, for about 1.3 candidates a pair.
#include "clumpdem/bullet_broadphase.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>

#include <BulletCollision/BroadphaseCollision/btAxisSweep3.h>
#include <BulletCollision/BroadphaseCollision/btBroadphaseProxy.h>
#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/BroadphaseCollision/btOverlappingPairCache.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <LinearMath/btScalar.h>
#include <LinearMath/btVector3.h>

#include "clumpdem/error.hpp"

static_assert(sizeof(btScalar) == sizeof(double),
              "clumpdem needs Bullet's double-precision build (BT_USE_DOUBLE_PRECISION)");

namespace clumpdem {

namespace {

// Proxies carry their box index + 1 as Bullet's user pointer (so index 0 is not null).
void* index_to_user(int i) { return reinterpret_cast<void*>(static_cast<std::intptr_t>(i) + 1); }
int user_to_index(const btBroadphaseProxy* proxy) {
  return static_cast<int>(reinterpret_cast<std::intptr_t>(proxy->m_clientObject) - 1);
}

btVector3 to_bt(const Vec3& v) { return btVector3(v[0], v[1], v[2]); }
bool finite(const btVector3& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

// The dispatcher only frees narrowphase algorithms, which these pairs never have: tiny pools.
btDefaultCollisionConstructionInfo small_pools() {
  btDefaultCollisionConstructionInfo info;
  info.m_defaultMaxPersistentManifoldPoolSize = 1;
  info.m_defaultMaxCollisionAlgorithmPoolSize = 1;
  return info;
}

// Sweep and prune: world bounds are refitted when the boxes outgrow them or fill less than
// 1/kShrink of them (quantisation resolution is the bounds' size / 2^31).
constexpr double kShrink = 32.0;
// Sweep and prune: fewest handles allocated, and most (its edge indices are 32-bit).
constexpr std::size_t kMinCapacity = 64;
constexpr std::size_t kMaxCapacity = std::size_t{1} << 30;

// bt32BitAxisSweep3 that can fill an empty instance in one go. Bullet inserts a handle by
// shifting its edges down three sorted lists: O(n) a handle, O(n^2) for a scene (7 s for
// 20 000 boxes). load() sorts each list once and finds the first pairs with one sweep,
// O(n log n + candidates), leaving the state that one-at-a-time insertion would (up to the
// order of equal edges, which no overlap test depends on: a min is even, a max odd).
class LoadableSweep3 : public bt32BitAxisSweep3 {
 public:
  using bt32BitAxisSweep3::bt32BitAxisSweep3;
  // Adds a handle for each box, index k's user pointer index_to_user(k), and appends it to
  // `proxies`. The broadphase must be empty and have room for every box.
  void load(const std::vector<btVector3>& lower, const std::vector<btVector3>& upper,
            std::vector<btBroadphaseProxy*>& proxies);
};

void LoadableSweep3::load(const std::vector<btVector3>& lower, const std::vector<btVector3>& upper,
                          std::vector<btBroadphaseProxy*>& proxies) {
  const unsigned n = static_cast<unsigned>(lower.size());
  if (m_numHandles != 0 || n + 1 > m_maxHandles) fail("BulletBroadPhase: internal error, sweep and prune not empty");

  // Handles 1..n, set up as addHandle would; quantised corners, min even and max odd.
  std::vector<unsigned> qmin(3 * std::size_t{n}), qmax(3 * std::size_t{n});
  for (unsigned i = 0; i < n; ++i) {
    const unsigned id = allocHandle();
    Handle* handle = getHandle(id);
    handle->m_uniqueId = static_cast<int>(id);
    handle->m_clientObject = index_to_user(static_cast<int>(i));
    handle->m_collisionFilterGroup = btBroadphaseProxy::DefaultFilter;
    handle->m_collisionFilterMask = btBroadphaseProxy::AllFilter;
    handle->m_aabbMin = lower[i];
    handle->m_aabbMax = upper[i];
    handle->m_dbvtProxy = nullptr;
    quantize(&qmin[3 * std::size_t{i}], lower[i], 0);
    quantize(&qmax[3 * std::size_t{i}], upper[i], 1);
    proxies.push_back(handle);
  }

  // Each axis: the 2n edges sorted by position, between the sentinels at 0 and 2n + 1.
  std::vector<Edge> edges(2 * std::size_t{n});
  unsigned spread[3];
  for (int axis = 0; axis < 3; ++axis) {
    for (unsigned i = 0; i < n; ++i) {
      edges[2 * std::size_t{i}] = Edge{qmin[3 * std::size_t{i} + axis], i + 1};
      edges[2 * std::size_t{i} + 1] = Edge{qmax[3 * std::size_t{i} + axis], i + 1};
    }
    std::sort(edges.begin(), edges.end(), [](const Edge& a, const Edge& b) {
      return a.m_pos != b.m_pos ? a.m_pos < b.m_pos : a.m_handle < b.m_handle;
    });
    Edge* list = m_pEdges[axis];
    for (std::size_t k = 0; k < edges.size(); ++k) {
      const unsigned at = static_cast<unsigned>(k + 1);
      list[at] = edges[k];
      Handle* handle = getHandle(edges[k].m_handle);
      if (edges[k].IsMax())
        handle->m_maxEdges[axis] = at;
      else
        handle->m_minEdges[axis] = at;
    }
    list[2 * n + 1] = Edge{m_handleSentinel, 0};
    m_pHandles[0].m_maxEdges[axis] = 2 * n + 1;
    spread[axis] = n > 0 ? edges.back().m_pos - edges.front().m_pos : 0;
  }

  // The first pairs: sweep the axis the boxes spread most along, test the other two.
  const int sweep = spread[0] >= spread[1] ? (spread[0] >= spread[2] ? 0 : 2) : (spread[1] >= spread[2] ? 1 : 2);
  std::vector<unsigned> active;       // handles whose interval on `sweep` is open
  std::vector<unsigned> slot(n + 1);  // each active handle's place in `active`
  const Edge* list = m_pEdges[sweep];
  for (unsigned k = 1; k <= 2 * n; ++k) {
    const unsigned id = list[k].m_handle;
    if (list[k].IsMax()) {
      const unsigned last = active.back();
      active[slot[id]] = last;
      slot[last] = slot[id];
      active.pop_back();
    } else {
      Handle* a = getHandle(id);
      for (unsigned other : active) {
        Handle* b = getHandle(other);
        if (testOverlap2D(a, b, (sweep + 1) % 3, (sweep + 2) % 3)) m_pairCache->addOverlappingPair(a, b);
      }
      slot[id] = static_cast<unsigned>(active.size());
      active.push_back(id);
    }
  }
}

// dbvt: Bullet units per metre, a power of two (so scaling is exact), that makes Bullet's
// leaf margin gDbvtMargin about kMarginFraction of the median box half-size.
constexpr double kMarginFraction = 0.1;
double dbvt_scale(const std::vector<btVector3>& lower, const std::vector<btVector3>& upper) {
  std::vector<double> half(lower.size());  // largest half-size of each box, m
  for (std::size_t i = 0; i < lower.size(); ++i) {
    const btVector3 size = upper[i] - lower[i];
    half[i] = 0.5 * std::max({size.x(), size.y(), size.z()});
  }
  if (half.empty() || !(gDbvtMargin > 0)) return 1.0;
  std::nth_element(half.begin(), half.begin() + half.size() / 2, half.end());
  const double median = half[half.size() / 2];
  if (!(median > 0) || !std::isfinite(median)) return 1.0;
  const double exponent = std::round(std::log2(gDbvtMargin / (kMarginFraction * median)));
  return std::ldexp(1.0, static_cast<int>(std::clamp(exponent, -200.0, 200.0)));
}

}  // namespace

struct BulletBroadPhase::Impl {
  explicit Impl(Kind k) : kind(k), config(small_pools()), dispatcher(&config) {}
  ~Impl() { destroy_broadphase(); }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  void find_pairs(const std::vector<Aabb>& boxes, std::vector<std::pair<int, int>>& pairs);
  // Sweep and prune: drops the broadphase if the boxes need other bounds or more handles.
  void fit_world(const Vec3& scene_lo, const Vec3& scene_hi, std::size_t n);
  void create_broadphase();
  void destroy_broadphase();

  Kind kind;
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher;
  // Declared after the dispatcher, so destroyed before it.
  std::unique_ptr<btBroadphaseInterface> broadphase;
  LoadableSweep3* sap = nullptr;  // the same object, when sweep and prune
  // Bullet units per metre: 1 for sweep and prune, dbvt_scale() for the dbvt, chosen
  // when there were scale_count boxes.
  double scale = 1.0;
  std::size_t scale_count = 0;
  // One proxy per box index, owned by the broadphase.
  std::vector<btBroadphaseProxy*> proxies;
  // Scratch: this call's boxes as given to Bullet (corners sorted per axis), Bullet units.
  std::vector<btVector3> lower, upper;
  // The boxes Bullet holds, one per proxy, Bullet units.
  std::vector<btVector3> held_lower, held_upper;
  // Sweep and prune: world bounds of the current broadphase, m, and its handle count.
  btVector3 world_min{0, 0, 0}, world_max{0, 0, 0};
  double world_half = 0.0;  // half the side of the (cubic) bounds, m
  std::size_t capacity = 0;
};

void BulletBroadPhase::Impl::create_broadphase() {
  if (kind == Kind::dbvt) {
    auto* dbvt = new btDbvtBroadphase();
    // Check every cached pair for separation on each call, not 10% of them.
    dbvt->m_cupdates = 100;
    broadphase.reset(dbvt);
  } else {
    // No ray-cast accelerator: it would mirror every proxy in a second (dbvt) broadphase.
    sap = new LoadableSweep3(world_min, world_max, static_cast<unsigned>(capacity), nullptr,
                             /*disableRaycastAccelerator=*/true);
    broadphase.reset(sap);
  }
}

void BulletBroadPhase::Impl::destroy_broadphase() {
  if (!broadphase) return;
  if (kind == Kind::dbvt) {
    // The dbvt does not free its proxies itself. Empty the pair cache first, one O(1)
    // removal a pair: destroyProxy would otherwise scan the whole cache once per proxy.
    btOverlappingPairCache* cache = broadphase->getOverlappingPairCache();
    for (int left = cache->getNumOverlappingPairs(); left > 0;) {
      const btBroadphasePair& last = cache->getOverlappingPairArrayPtr()[left - 1];
      cache->removeOverlappingPair(last.m_pProxy0, last.m_pProxy1, &dispatcher);
      const int now = cache->getNumOverlappingPairs();
      if (now >= left) break;  // not removed: leave the rest to destroyProxy
      left = now;
    }
    for (btBroadphaseProxy* proxy : proxies) broadphase->destroyProxy(proxy, &dispatcher);
  }
  // Sweep and prune keeps its handles in one array that its destructor frees.
  proxies.clear();
  held_lower.clear();
  held_upper.clear();
  broadphase.reset();
  sap = nullptr;
}

void BulletBroadPhase::Impl::fit_world(const Vec3& scene_lo, const Vec3& scene_hi, std::size_t n) {
  if (n > kMaxCapacity) fail("BulletBroadPhase (sweep and prune): ", n, " boxes is more than ", kMaxCapacity);
  // Wanted bounds: a cube around the boxes, twice their largest extent, m.
  const Vec3 centre = 0.5 * scene_lo + 0.5 * scene_hi;
  double half = (scene_hi - scene_lo).maxCoeff();
  if (!std::isfinite(half)) fail("BulletBroadPhase (sweep and prune): boxes span more than a double can hold");
  half = std::max(half, std::ldexp(centre.cwiseAbs().maxCoeff(), -40));  // bounds of nonzero size
  if (!(half > 0.0)) half = 1.0;                                         // all boxes at the origin

  const bool outside =
      broadphase && ((scene_lo.array() < Eigen::Array3d(world_min[0], world_min[1], world_min[2])).any() ||
                     (scene_hi.array() > Eigen::Array3d(world_max[0], world_max[1], world_max[2])).any());
  const bool too_big = broadphase && world_half > kShrink * half;
  if (broadphase && !outside && !too_big && n <= capacity) return;

  destroy_broadphase();
  world_half = half;
  world_min = to_bt((centre.array() - half).matrix());
  world_max = to_bt((centre.array() + half).matrix());
  capacity = std::min(kMaxCapacity, std::max(kMinCapacity, 2 * n));
}

void BulletBroadPhase::Impl::find_pairs(const std::vector<Aabb>& boxes, std::vector<std::pair<int, int>>& pairs) {
  pairs.clear();
  if (boxes.size() > static_cast<std::size_t>(INT_MAX)) fail("BulletBroadPhase: ", boxes.size(), " boxes is too many");
  const int n = static_cast<int>(boxes.size());

  // Check and convert every box, in metres, before touching Bullet's state.
  lower.resize(boxes.size());
  upper.resize(boxes.size());
  Vec3 scene_lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 scene_hi = -scene_lo;
  for (int i = 0; i < n; ++i) {
    const Aabb& b = boxes[i];
    if (!all_finite(b.lower) || !all_finite(b.upper))
      fail("BulletBroadPhase: box ", i, " is not finite: lower ", fmt(b.lower), ", upper ", fmt(b.upper));
    const Vec3 lo = b.lower.cwiseMin(b.upper);
    const Vec3 hi = b.lower.cwiseMax(b.upper);
    lower[i] = to_bt(lo);
    upper[i] = to_bt(hi);
    scene_lo = scene_lo.cwiseMin(lo);
    scene_hi = scene_hi.cwiseMax(hi);
  }

  // Bodies are only ever appended; a shorter list is a new scene.
  if (boxes.size() < proxies.size()) destroy_broadphase();
  if (n == 0) return;
  if (kind == Kind::sweep_and_prune) {
    fit_world(scene_lo, scene_hi, boxes.size());
  } else {
    // The dbvt in its own units (see the top of this file). The scale is chosen when the
    // tree is built and checked again each time the boxes double (walls first, grains
    // later); the tree is rebuilt if it is off by 4 or more.
    if (broadphase && boxes.size() >= 2 * scale_count) {
      const double fresh = dbvt_scale(lower, upper);
      if (fresh >= 4 * scale || fresh <= scale / 4)
        destroy_broadphase();
      else
        scale_count = boxes.size();
    }
    if (!broadphase) {
      scale = dbvt_scale(lower, upper);
      scale_count = boxes.size();
    }
    for (int i = 0; i < n; ++i) {
      lower[i] *= scale;
      upper[i] *= scale;
      if (!finite(lower[i]) || !finite(upper[i]))
        fail("BulletBroadPhase: box ", i, " is too far out for the dbvt's scale ", scale, ": lower ",
             fmt(boxes[i].lower), ", upper ", fmt(boxes[i].upper));
    }
  }
  if (!broadphase) create_broadphase();

  // A new sweep and prune: all boxes at once.
  if (sap && proxies.empty()) {
    sap->load(lower, upper, proxies);
    held_lower = lower;
    held_upper = upper;
  }

  // Move the proxies whose boxes changed (an unchanged one may rest in the dbvt's static
  // tree), then add one for each new box.
  const int existing = static_cast<int>(proxies.size());
  for (int i = 0; i < existing; ++i) {
    if (lower[i] == held_lower[i] && upper[i] == held_upper[i]) continue;
    broadphase->setAabb(proxies[i], lower[i], upper[i], &dispatcher);
    held_lower[i] = lower[i];
    held_upper[i] = upper[i];
  }
  proxies.reserve(boxes.size());
  for (int i = existing; i < n; ++i) {
    proxies.push_back(broadphase->createProxy(lower[i], upper[i], BOX_SHAPE_PROXYTYPE, index_to_user(i),
                                              btBroadphaseProxy::DefaultFilter, btBroadphaseProxy::AllFilter,
                                              &dispatcher));
    held_lower.push_back(lower[i]);
    held_upper.push_back(upper[i]);
  }
  broadphase->calculateOverlappingPairs(&dispatcher);

  // Bullet's candidates, kept if they truly overlap (closed intervals).
  const btOverlappingPairCache* cache = broadphase->getOverlappingPairCache();
  const btBroadphasePair* candidates = cache->getOverlappingPairArrayPtr();
  const int count = cache->getNumOverlappingPairs();
  pairs.reserve(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    int i = user_to_index(candidates[k].m_pProxy0);
    int j = user_to_index(candidates[k].m_pProxy1);
    if (i > j) std::swap(i, j);
    if (overlaps(boxes[i], boxes[j])) pairs.emplace_back(i, j);
  }
  std::sort(pairs.begin(), pairs.end());
  // The pair cache holds each proxy pair once; this only guards that promise.
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
}

BulletBroadPhase::BulletBroadPhase(Kind kind) : impl_(std::make_unique<Impl>(kind)) {}

BulletBroadPhase::~BulletBroadPhase() = default;

void BulletBroadPhase::find_pairs(const std::vector<Aabb>& boxes, std::vector<std::pair<int, int>>& pairs) {
  impl_->find_pairs(boxes, pairs);
}

std::string BulletBroadPhase::name() const { return impl_->kind == Kind::dbvt ? "bullet_dbvt" : "bullet_sap"; }

}  // namespace clumpdem
