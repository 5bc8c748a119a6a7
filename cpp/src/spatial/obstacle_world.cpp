#include "spatial/obstacle_world.hpp"

#include <box2d/box2d.h>

#include <algorithm>
#include <cfloat>

#include "spatial/polygon_ray_cast.hpp"

namespace swarmnav {
namespace {

b2Vec2 toB2(const Vec2& v) { return b2Vec2(static_cast<float>(v.x()), static_cast<float>(v.y())); }

/// Reads every leaf of the obstacle broad phase: piece index and the fat AABB Box2D stores.
struct LeafReader {
  const b2BroadPhase* broad_phase;
  std::vector<std::pair<int, b2AABB>>* out;
  bool QueryCallback(int32 proxy) {
    const auto* fp = static_cast<const b2FixtureProxy*>(broad_phase->GetUserData(proxy));
    out->emplace_back(static_cast<int>(fp->fixture->GetUserData().pointer), broad_phase->GetFatAABB(proxy));
    return true;
  }
};

/// The fixture of one piece on `body`, its user data the piece index.
b2Fixture* makeFixture(b2Body* body, const ObstaclePiece& piece, int piece_index) {
  b2FixtureDef fd;
  fd.userData.pointer = static_cast<uintptr_t>(piece_index);
  b2CircleShape circle;
  b2PolygonShape polygon;
  if (piece.is_circle) {
    circle.m_p = toB2(piece.center);
    circle.m_radius = static_cast<float>(piece.radius);
    fd.shape = &circle;
  } else {
    b2Vec2 pts[b2_maxPolygonVertices];
    for (std::size_t k = 0; k < piece.points.size(); ++k) pts[k] = toB2(piece.points[k]);
    polygon.Set(pts, static_cast<int32>(piece.points.size()));
    fd.shape = &polygon;
  }
  return body->CreateFixture(&fd);
}

}  // namespace

ObstacleWorld::ObstacleWorld() : world_(std::make_unique<b2World>(b2Vec2(0.0f, 0.0f))) {
  b2BodyDef def;
  def.type = b2_staticBody;
  body_ = world_->CreateBody(&def);
}

ObstacleWorld::~ObstacleWorld() = default;

void ObstacleWorld::add(const ObstaclePiece& piece, int piece_index) {
  if (static_cast<int>(fixtures_.size()) <= piece_index) {
    fixtures_.resize(piece_index + 1, nullptr);
    shapes_.resize(piece_index + 1);
  }
  fixtures_[piece_index] = makeFixture(body_, piece, piece_index);
  shapes_[piece_index] = piece;
  std::lock_guard<std::mutex> lock(index_mutex_);
  indexed_.store(false, std::memory_order_release);  // the index must be rebuilt
}

void ObstacleWorld::finalize(double cell, bool allow_dense) {
  std::lock_guard<std::mutex> lock(index_mutex_);
  allow_dense_ = allow_dense;
  recreateInCellOrder(cell);
  buildIndex(cell);
}

void ObstacleWorld::recreateInCellOrder(double cell) {
  // Box2D carves fixtures and shapes from its chunks in the order they are made. Made again in
  // the order of the pieces' cells, row by row, the pieces that neighbouring robots cast their
  // rays at lie side by side in memory, not scattered as the obstacles came (a cache and TLB miss
  // each in large fields). The same shapes give the same fat boxes and the same casts.
  const double inv = 1.0 / cell;
  std::vector<std::pair<std::array<std::int64_t, 2>, int>> order;
  order.reserve(fixtures_.size());
  for (int k = 0; k < size(); ++k) {
    if (!fixtures_[k]) continue;
    const ObstaclePiece& s = shapes_[k];
    Vec2 c = s.center;
    if (!s.is_circle && !s.points.empty()) {
      Vec2 lo = s.points[0], hi = s.points[0];
      for (const Vec2& v : s.points) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
      c = 0.5 * (lo + hi);
    }
    order.push_back({{floorTo<std::int64_t>(c.y() * inv), floorTo<std::int64_t>(c.x() * inv)}, k});
  }
  std::sort(order.begin(), order.end());
  auto world = std::make_unique<b2World>(b2Vec2(0.0f, 0.0f));
  b2BodyDef def;
  def.type = b2_staticBody;
  b2Body* body = world->CreateBody(&def);
  for (const auto& [key, k] : order) fixtures_[k] = makeFixture(body, shapes_[k], k);
  world_ = std::move(world);  // the old world and its fixtures go
  body_ = body;
}

void ObstacleWorld::ensureIndex() const {
  if (indexed_.load(std::memory_order_acquire)) return;
  std::lock_guard<std::mutex> lock(index_mutex_);
  if (!indexed_.load(std::memory_order_relaxed)) buildIndex(cell_);
}

void ObstacleWorld::buildIndex(double cell) const {
  cell_ = cell;
  inv_cell_ = 1.0 / cell;
  const int n = size();
  pieces_.assign(n, Piece{});
  // The fat AABBs exactly as Box2D's tree holds them (static bodies never move them again).
  std::vector<std::pair<int, b2AABB>> leaves;
  const b2BroadPhase& bp = world_->GetContactManager().m_broadPhase;
  LeafReader reader{&bp, &leaves};
  b2AABB all;
  all.lowerBound.Set(-FLT_MAX, -FLT_MAX);
  all.upperBound.Set(FLT_MAX, FLT_MAX);
  bp.Query(&reader, all);
  for (const auto& [k, fat] : leaves) {
    Piece& p = pieces_[k];
    p.lo_x = fat.lowerBound.x, p.lo_y = fat.lowerBound.y;
    p.hi_x = fat.upperBound.x, p.hi_y = fat.upperBound.y;
  }
  std::uint64_t count = 0;
  for (int k = 0; k < n; ++k) {
    Piece& p = pieces_[k];
    p.fixture = fixtures_[k];
    const ObstaclePiece& s = shapes_[k];
    if (s.is_circle) {
      p.cx = s.center.x();
      p.cy = s.center.y();
      p.radius = s.radius;
    } else {
      double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
      for (const Vec2& v : s.points) {
        x0 = std::min(x0, v.x()), y0 = std::min(y0, v.y());
        x1 = std::max(x1, v.x()), y1 = std::max(y1, v.y());
      }
      p.cx = 0.5 * (x0 + x1);
      p.cy = 0.5 * (y0 + y1);
      for (const Vec2& v : s.points) p.radius = std::max(p.radius, std::hypot(v.x() - p.cx, v.y() - p.cy));
    }
    count += static_cast<std::uint64_t>(cellOf(p.hi_x) - cellOf(p.lo_x) + 3) *
             static_cast<std::uint64_t>(cellOf(p.hi_y) - cellOf(p.lo_y) + 3);
  }
  std::uint64_t buckets = 16;
  while (buckets < 2 * count) buckets <<= 1;
  mask_ = buckets - 1;
  // Each piece goes into every cell whose 3×3 block its box overlaps: its own cells, dilated by one.
  struct Keyed {
    std::uint32_t bucket;
    std::int64_t cx, cy;
    int piece;
  };
  std::vector<Keyed> keyed;
  keyed.reserve(count);
  for (int k = 0; k < n; ++k) {
    const Piece& p = pieces_[k];
    for (std::int64_t y = cellOf(p.lo_y) - 1; y <= cellOf(p.hi_y) + 1; ++y)
      for (std::int64_t x = cellOf(p.lo_x) - 1; x <= cellOf(p.hi_x) + 1; ++x) keyed.push_back({bucket(x, y), x, y, k});
  }
  // Items in cell order, row by row (y, then x), so that robots sweeping a row of cells read
  // their lists from consecutive memory; within a cell, ascending piece order. The runs stay
  // grouped by bucket for the hashed lookup.
  std::sort(keyed.begin(), keyed.end(), [](const Keyed& a, const Keyed& b) {
    if (a.cy != b.cy) return a.cy < b.cy;
    if (a.cx != b.cx) return a.cx < b.cx;
    return a.piece < b.piece;
  });
  items_.clear();
  items_.reserve(keyed.size());
  std::vector<CellRun> cells;
  std::vector<std::uint32_t> cell_bucket;
  start_.assign(buckets + 1, 0);
  for (std::size_t e = 0; e < keyed.size(); ++e) {
    const Keyed& k = keyed[e];
    const Piece& p = pieces_[k.piece];
    if (e == 0 || k.cx != keyed[e - 1].cx || k.cy != keyed[e - 1].cy) {
      cells.push_back({k.cx, k.cy, static_cast<std::uint32_t>(e), static_cast<std::uint32_t>(e)});
      cell_bucket.push_back(k.bucket);
      ++start_[k.bucket + 1];
    }
    items_.push_back({p.cx, p.cy, p.radius, p.lo_x, p.lo_y, p.hi_x, p.hi_y, p.fixture, k.piece});
    cells.back().end = static_cast<std::uint32_t>(e + 1);
  }
  for (std::uint64_t b = 0; b < buckets; ++b) start_[b + 1] += start_[b];
  runs_.resize(cells.size());
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t c = 0; c < cells.size(); ++c) runs_[fill[cell_bucket[c]]++] = cells[c];
  // The dense view, when the runs' cells fill their bounding rectangle well enough (at most 16
  // cells a run, or 65,536 cells in all: 8 bytes a cell).
  dense_.clear();
  dense_w_ = dense_h_ = 0;
  if (allow_dense_ && !runs_.empty()) {
    std::int64_t x0 = runs_[0].cx, y0 = runs_[0].cy, x1 = x0, y1 = y0;
    for (const CellRun& r : runs_)
      x0 = std::min(x0, r.cx), y0 = std::min(y0, r.cy), x1 = std::max(x1, r.cx), y1 = std::max(y1, r.cy);
    const double cells = (static_cast<double>(x1 - x0) + 1) * (static_cast<double>(y1 - y0) + 1);
    if (cells <= std::max(16.0 * static_cast<double>(runs_.size()), 65536.0)) {
      dense_x0_ = x0, dense_y0_ = y0, dense_w_ = x1 - x0 + 1, dense_h_ = y1 - y0 + 1;
      dense_.assign(static_cast<std::size_t>(dense_w_ * dense_h_), {0u, 0u});
      for (const CellRun& r : runs_) dense_[static_cast<std::size_t>((r.cy - y0) * dense_w_ + (r.cx - x0))] = {r.begin, r.end};
    }
  }
  indexed_.store(true, std::memory_order_release);
}

template <class F>
bool ObstacleWorld::forEachCandidate(const Vec2& c, double r, F&& f) const {
  const double m = slack(std::abs(c.x()) + std::abs(c.y()) + r);
  auto cellList = [&](std::int64_t x, std::int64_t y, auto&& g) {
    if (dense_w_ > 0) {  // the same run, found directly
      if (x < dense_x0_ || y < dense_y0_ || x >= dense_x0_ + dense_w_ || y >= dense_y0_ + dense_h_) return;
      const auto& run = dense_[static_cast<std::size_t>((y - dense_y0_) * dense_w_ + (x - dense_x0_))];
      for (std::uint32_t e = run[0]; e < run[1]; ++e) g(items_[e]);
      return;
    }
    const std::uint32_t b = bucket(x, y);
    for (std::uint32_t run = start_[b]; run < start_[b + 1]; ++run) {
      const CellRun& cr = runs_[run];
      if (cr.cx != x || cr.cy != y) continue;  // another cell in this bucket
      for (std::uint32_t e = cr.begin; e < cr.end; ++e) g(items_[e]);
      return;
    }
  };
  if (r + m <= cell_) {
    // The square lies inside the 3×3 cells around c's cell: that cell's list holds every candidate.
    cellList(cellOf(c.x()), cellOf(c.y()), f);
    return true;
  }
  // A larger square: lists of cells three apart tile it; a piece can come from several of them.
  const double x0 = c.x() - r - m, y0 = c.y() - r - m, x1 = c.x() + r + m, y1 = c.y() + r + m;
  const std::int64_t cx1 = cellOf(x1), cy1 = cellOf(y1);
  for (std::int64_t y = cellOf(y0) + 1;; y += 3) {
    for (std::int64_t x = cellOf(x0) + 1;; x += 3) {
      cellList(x, y, [&](const Item& it) {
        // Keep it from the first list that has it only: the one whose 3×3 block holds max(lo, x0).
        const std::int64_t fx = cellOf(std::max(it.lo_x, x0)), fy = cellOf(std::max(it.lo_y, y0));
        if (fx < x - 1 || fx > x + 1 || fy < y - 1 || fy > y + 1) return;
        f(it);
      });
      if (x + 1 >= cx1) break;
    }
    if (y + 1 >= cy1) break;
  }
  return false;
}

void ObstacleWorld::gather(const Vec2& c, double r, std::vector<int>& out) const {
  out.clear();
  if (fixtures_.empty()) return;
  ensureIndex();
  // The query box exactly as b2World::QueryAABB would receive it (float32), and Box2D's overlap
  // test (b2TestOverlap: no gap on either axis; on float32 values widened to double, exact).
  const b2Vec2 lo = toB2(Vec2(c.x() - r, c.y() - r)), hi = toB2(Vec2(c.x() + r, c.y() + r));
  const double lx = lo.x, ly = lo.y, hx = hi.x, hy = hi.y;
  const bool sorted = forEachCandidate(c, r, [&](const Item& it) {  // the item carries the piece's fat box
    if (!(lx > it.hi_x || ly > it.hi_y || it.lo_x > hx || it.lo_y > hy)) out.push_back(it.piece);
  });
  if (!sorted) std::sort(out.begin(), out.end());
}

void ObstacleWorld::gatherDisk(const Vec2& c, double r, std::vector<int>& out) const {
  out.clear();
  if (fixtures_.empty()) return;
  ensureIndex();
  const double m = slack(std::abs(c.x()) + std::abs(c.y()) + r);
  const bool sorted = forEachCandidate(c, r, [&](const Item& it) {
    if (circleWithin(it.cx - c.x(), it.cy - c.y(), it.radius, r, m)) out.push_back(it.piece);
  });
  if (!sorted) std::sort(out.begin(), out.end());
}

void ObstacleWorld::gatherWithin(const Vec2& c, double reach, std::vector<int>& out) const {
  gatherDisk(c, reach, out);  // the same test: bounding circle within reach (plus slack) of c
}

void ObstacleWorld::around(const Vec2& c, double length, Around& out) const {
  out.origin = c;
  out.length = length;
  out.one_list = false;
  out.items.clear();
  if (fixtures_.empty()) return;
  ensureIndex();
  const double base = std::abs(c.x()) + std::abs(c.y()) + length;
  const double m = slack(base);
  if (length + m <= cell_) {  // one cell list, already in ascending piece order
    out.one_list = true;
    forEachCandidate(c, length, [&](const Item& it) {
      const double dx = it.cx - c.x(), dy = it.cy - c.y();
      if (circleWithin(dx, dy, it.radius, length, m))
        out.items.push_back({dx, dy, it.radius + slack(base + it.radius), it.lo_x - c.x() - m, it.lo_y - c.y() - m,
                             it.hi_x - c.x() + m, it.hi_y - c.y() + m, it.fixture, it.radius, it.piece});
    });
    return;
  }
  std::vector<int> order;
  gatherDisk(c, length, order);
  for (int k : order) {
    const Piece& p = pieces_[k];
    out.items.push_back({p.cx - c.x(), p.cy - c.y(), p.radius + slack(base + p.radius), p.lo_x - c.x() - m,
                         p.lo_y - c.y() - m, p.hi_x - c.x() + m, p.hi_y - c.y() + m, p.fixture, p.radius, k});
  }
}

void ObstacleWorld::within(const Around& a, double reach, std::vector<int>& out) const {
  // gatherDisk's test with its slack: an item's (vx, vy) is the centre minus the origin, the very
  // difference gatherDisk forms. When both queries read the one cell list of the origin's cell,
  // the candidates are the same, and every piece that passes for `reach` passed for a.length.
  const Vec2& c = a.origin;
  const double m = slack(std::abs(c.x()) + std::abs(c.y()) + reach);
  if (!a.one_list || reach > a.length || reach + m > cell_) return gatherDisk(c, reach, out);
  out.clear();
  for (const Around::Item& n : a.items)
    if (circleWithin(n.vx, n.vy, n.radius, reach, m)) out.push_back(n.piece);
}

bool ObstacleWorld::blocked(const Around& a, const Vec2& to, double distance) const {
  if (a.items.empty()) return false;
  const double dx = to.x() - a.origin.x(), dy = to.y() - a.origin.y();
  const double len = distance, len2 = dx * dx + dy * dy;
  for (const Around::Item& n : a.items) {
    // As mayHit, with the centre relative to the origin already at hand.
    const double along = n.vx * dx + n.vy * dy;
    if (along < -n.reach * len || along > len2 + n.reach * len) continue;
    const double across = n.vx * dy - n.vy * dx;
    if (!(across * across <= n.reach * n.reach * len2 || len2 == 0.0)) continue;
    if (segmentMeets(n, a.origin, to)) return true;
  }
  return false;
}

bool ObstacleWorld::segmentMeets(const Around::Item& n, const Vec2& from, const Vec2& to) {
  // A call of its own (not inlined): the box test's terms would otherwise be worked out ahead of
  // the loop above for every segment, though most segments pass every piece by before this.
  if (!n.boxMayMeet(to.x() - from.x(), to.y() - from.y())) return false;
  b2RayCastInput in;
  in.p1.Set(static_cast<float>(from.x()), static_cast<float>(from.y()));
  in.p2.Set(static_cast<float>(to.x()), static_cast<float>(to.y()));
  in.maxFraction = 1.0f;
  b2RayCastOutput hit;
  return n.fixture->RayCast(&hit, in, 0);
}

bool ObstacleWorld::mayHit(int k, const Vec2& from, const Vec2& to) const {
  // Segment against the piece's bounding circle grown by a slack that covers Box2D's float rounding.
  const Piece& p = pieces_[k];
  const double dx = to.x() - from.x(), dy = to.y() - from.y();
  const double vx = p.cx - from.x(), vy = p.cy - from.y();
  const double len2 = dx * dx + dy * dy;
  const double len = std::sqrt(len2);
  const double reach = p.radius + slack(std::abs(from.x()) + std::abs(from.y()) + len + p.radius);
  const double along = vx * dx + vy * dy;  // |d| × projection of the centre on the segment's line
  if (along < -reach * len || along > len2 + reach * len) return false;
  const double across = vx * dy - vy * dx;  // |d| × distance of the centre from the line
  return across * across <= reach * reach * len2 || len2 == 0.0;
}

double ObstacleWorld::rayCast(const std::vector<int>& pieces, const Vec2& from, const Vec2& to) const {
  b2RayCastInput in;
  in.p1 = toB2(from);
  in.p2 = toB2(to);
  in.maxFraction = 1.0f;
  double best = 2.0;
  if (!pieces.empty()) ensureIndex();
  for (int k : pieces) {
    if (!mayHit(k, from, to)) continue;  // Box2D would report no hit: skipping it changes nothing
    b2RayCastOutput hit;
    // Each piece is one child; keep the closest hit whatever the order (clip the ray as we go).
    if (fixtures_[k]->RayCast(&hit, in, 0) && hit.fraction < best) {
      best = hit.fraction;
      in.maxFraction = hit.fraction;
    }
  }
  return best;
}

namespace {

/// Casts the ring; then calls hits(count) with the number of rays that hit and hit(k, fraction)
/// for each of them, in ray order.
template <class Count, class F>
void castRingWith(const ObstacleWorld::Around& a, const Vec2* dirs, int rays, Count&& hits_are, F&& hit) {
  if (a.items.empty()) return;
  const double length = a.length;
  const Vec2& from = a.origin;
  // Per-ray state of the closest-hit search; the pieces come in ascending order (outer loop),
  // so each ray sees them in the order rayCast would, with the same clipping.
  constexpr int kStack = 64;
  double best_stack[kStack];
  float clip_stack[kStack];
  std::vector<double> best_heap;
  std::vector<float> clip_heap;
  double* best = best_stack;
  float* clip = clip_stack;
  if (rays > kStack) {
    best_heap.resize(rays), clip_heap.resize(rays);
    best = best_heap.data(), clip = clip_heap.data();
  }
  std::fill(best, best + rays, 2.0);
  std::fill(clip, clip + rays, 1.0f);
  const b2Vec2 p1(static_cast<float>(from.x()), static_cast<float>(from.y()));
  const double per_step = rays / (2 * M_PI);  // rays per radian
  std::uint64_t hits = 0;  // rays (below 64) that hit something
  auto tryRay = [&](const ObstacleWorld::Around::Item& n, PieceRayCaster& caster, int r) {
    const double dx = dirs[r].x(), dy = dirs[r].y();
    const double along = n.vx * dx + n.vy * dy;
    if (along < -n.reach || along > length + n.reach) return;
    const double across = n.vx * dy - n.vy * dx;
    if (std::abs(across) > n.reach) return;  // Box2D would report no hit: skipping changes nothing
    if (!n.boxMayMeet(dx * length, dy * length)) return;
    const Vec2 to = from + dirs[r] * length;  // the ray's end, computed as the caller would
    float fraction;
    if (caster.cast(b2Vec2(static_cast<float>(to.x()), static_cast<float>(to.y())), clip[r], fraction) &&
        fraction < best[r]) {
      best[r] = fraction;
      clip[r] = fraction;
      if (r < 64) hits |= std::uint64_t{1} << r;
    }
  };
  for (const ObstacleWorld::Around::Item& n : a.items) {
    PieceRayCaster caster(*n.fixture, p1);
    const double d2 = n.vx * n.vx + n.vy * n.vy;
    const double d = std::sqrt(d2);
    if (d <= 1.001 * n.reach) {  // the origin is at (or inside) the circle: any ray may hit
      for (int r = 0; r < rays; ++r) tryRay(n, caster, r);
      continue;
    }
    // The rays within the circle's angular extent: the centre's direction (to 2e-6 rad) give or
    // take asin(reach/d) ≤ x/√(1−x²), widened by 1e-4 rad and one ray either side; the exact
    // test then runs on each candidate.
    const double x = n.reach / d;
    const double centre = ObstacleWorld::fastAtan2(n.vy, n.vx), half = x / std::sqrt(1 - x * x) + 1e-4;
    // (A product for the quotient: an ulp either way moves no bound by the ray it is widened by.)
    const int k0 = floorTo<int>((centre - half) * per_step) - 1;
    const int k1 = -floorTo<int>(-((centre + half) * per_step)) + 1;  // ceil(v) = −floor(−v), exactly
    if (k1 - k0 + 1 >= rays) {
      for (int r = 0; r < rays; ++r) tryRay(n, caster, r);
      continue;
    }
    int r = k0;  // ray k mod rays, for k from k0 to k1 (k stays within a turn or so either side)
    while (r < 0) r += rays;
    while (r >= rays) r -= rays;
    for (int k = k0; k <= k1; ++k) {
      tryRay(n, caster, r);
      if (++r == rays) r = 0;
    }
  }
  if (rays <= 64) {
    int count = 0;  // (a loop over the set bits: x86-64's baseline has no popcount instruction)
    for (std::uint64_t h = hits; h; h &= h - 1) ++count;
    hits_are(count);
    for (; hits; hits &= hits - 1) {  // the rays that hit, in ray order
      const int r = __builtin_ctzll(hits);
      hit(r, best[r]);
    }
    return;
  }
  int count = 0;
  for (int r = 0; r < rays; ++r) count += best[r] <= 1.0;
  hits_are(count);
  for (int r = 0; r < rays; ++r)
    if (best[r] <= 1.0) hit(r, best[r]);
}

}  // namespace

void ObstacleWorld::castRing(const Around& a, const Vec2* dirs, int rays, std::vector<ObstacleReading>& readings) const {
  const double length = a.length;
  // Sized for every hit at once, then plain stores: no capacity test and call a hit. Resized from
  // what the record held a step before, it mostly shrinks or stays: no new element to set up.
  std::size_t next = 0;
  bool cast = false;
  castRingWith(
      a, dirs, rays, [&](int count) { readings.resize(static_cast<std::size_t>(count)), cast = true; },
      [&](int k, double f) { readings[next++] = {dirs[k] * (f * length), f * length, k}; });
  if (!cast) readings.clear();  // no piece around: no reading
}

void ObstacleWorld::castRing(const Around& a, const Vec2* dirs, int rays, double* fraction) const {
  castRingWith(a, dirs, rays, [](int) {}, [&](int k, double f) { fraction[k] = f; });
}

}  // namespace swarmnav
