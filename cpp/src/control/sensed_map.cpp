#include "swarmnav/control/sensed_map.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <cmath>

namespace swarmnav {

void SensedMap::grow() {
  const std::vector<std::uint64_t> old = std::move(table_);
  const std::size_t old_capacity = capacity_;
  const std::uint8_t* old_slots = reinterpret_cast<const std::uint8_t*>(old.data() + 3 * old_capacity);
  capacity_ = old_capacity == 0 ? 8 : static_cast<std::uint32_t>(2 * old_capacity);
  table_.assign(3 * capacity_ + capacity_ / 8, 0);
  for (std::size_t i = 0; i < old_capacity; ++i)
    if (old_slots[i] != 0) {
      const std::size_t j = slotOf(old[i]);
      table_[j] = old[i];
      levelWords(j)[0] = old[old_capacity + 2 * i], levelWords(j)[1] = old[old_capacity + 2 * i + 1];
      slotBytes()[j] = old_slots[i];
    }
}

std::size_t SensedMap::tileSlot(int tx, int ty) {
  const std::uint64_t k = key(tx, ty);
  if (capacity_ == 0) grow();
  std::size_t i = slotOf(k);
  if (slotBytes()[i] == 0) {  // a new tile
    if (4 * (static_cast<std::size_t>(tiles_) + 1) > 3 * static_cast<std::size_t>(capacity_)) grow(), i = slotOf(k);
    table_[i] = k;
    slotBytes()[i] = tagOf(mix(k));
    ++tiles_;
  }
  return i;
}

namespace {
/// Each 2-bit field of a and b, the larger of the two: the high bit is either's; the low bit is
/// both lows' or where the high bits agree, else the low bit of the one whose high bit is set.
std::uint64_t fieldMax(std::uint64_t a, std::uint64_t b) {
  constexpr std::uint64_t kLow = 0x5555555555555555ull;
  const std::uint64_t a_hi = (a >> 1) & kLow, b_hi = (b >> 1) & kLow, a_lo = a & kLow, b_lo = b & kLow;
  const std::uint64_t differ = a_hi ^ b_hi;
  const std::uint64_t lo = (~differ & (a_lo | b_lo)) | (differ & a_hi & a_lo) | (differ & b_hi & b_lo);
  return ((a_hi | b_hi) << 1) | lo;
}
}  // namespace

void SensedMap::raiseAround(int cx, int cy) {
  // Tile by tile over the 5 × 5 cells: a wall on (cx, cy), closed cells round it, near cells
  // round those; each cell keeps the highest level it was given. A tile row is 16 bits of one
  // word, so each row of the 5 × 5 is raised at once: its five levels from cx − 2 on, as 2-bit
  // fields, moved to where cell cx − 2 lies in the row (cut at the tile's edges).
  static constexpr std::uint32_t kRowLevels[3] = {
      kNear | kClosed << 2 | kWall << 4 | kClosed << 6 | kNear << 8,     // the wall's own row
      kNear | kClosed << 2 | kClosed << 4 | kClosed << 6 | kNear << 8,   // a row next to it
      kNear | kNear << 2 | kNear << 4 | kNear << 6 | kNear << 8};        // two rows off
  for (int ty = tileOf(cy - 2); ty <= tileOf(cy + 2); ++ty)
    for (int tx = tileOf(cx - 2); tx <= tileOf(cx + 2); ++tx) {
      std::uint64_t* words = levelWords(tileSlot(tx, ty));
      const int shift = 2 * (cx - 2 - tx * kTile);  // of cell cx − 2 in a row of this tile: −8 .. 14
      for (int y = std::max(cy - 2, ty * kTile); y <= std::min(cy + 2, ty * kTile + kTile - 1); ++y) {
        const std::uint32_t levels = kRowLevels[std::abs(y - cy)];
        const std::uint64_t row = (shift >= 0 ? levels << shift : levels >> -shift) & 0xffffu;
        const int bit = 2 * kTile * (y - ty * kTile);  // the row's first bit in the tile's two words
        std::uint64_t& word = words[bit >> 6];
        word = fieldMax(word, row << (bit & 63));
      }
    }
  if (hi_x_ < lo_x_) {
    lo_x_ = cx - 2, hi_x_ = cx + 2;
    lo_y_ = cy - 2, hi_y_ = cy + 2;
  } else {
    lo_x_ = std::min(lo_x_, cx - 2), hi_x_ = std::max(hi_x_, cx + 2);
    lo_y_ = std::min(lo_y_, cy - 2), hi_y_ = std::max(hi_y_, cy + 2);
  }
}

namespace {
/// Whether `v` is one of the entries: four 4-lane compares where SSE2 is there (every x86-64).
template <std::size_t N>
bool contains(const std::array<std::uint32_t, N>& entries, std::uint32_t v) {
#if defined(__SSE2__)
  static_assert(N == 16, "four compares of four entries");
  const __m128i want = _mm_set1_epi32(static_cast<int>(v));
  const auto* p = reinterpret_cast<const __m128i*>(entries.data());
  const __m128i hit = _mm_or_si128(_mm_or_si128(_mm_cmpeq_epi32(_mm_loadu_si128(p), want), _mm_cmpeq_epi32(_mm_loadu_si128(p + 1), want)),
                                   _mm_or_si128(_mm_cmpeq_epi32(_mm_loadu_si128(p + 2), want), _mm_cmpeq_epi32(_mm_loadu_si128(p + 3), want)));
  return _mm_movemask_epi8(hit) != 0;
#else
  bool seen = false;
  for (std::uint32_t e : entries) seen |= e == v;
  return seen;
#endif
}
}  // namespace

bool SensedMap::recentWall(int x, int y) {
  if (!recent_based_) recent_base_x_ = x, recent_base_y_ = y, recent_based_ = true;
  const std::int64_t dx = std::int64_t{x} - recent_base_x_, dy = std::int64_t{y} - recent_base_y_;
  if (dx <= INT16_MIN || dx > INT16_MAX || dy <= INT16_MIN || dy > INT16_MAX) return false;  // 32,768 cells off
  const std::uint32_t packed = static_cast<std::uint32_t>(static_cast<std::uint16_t>(dx)) << 16 |
                               static_cast<std::uint16_t>(dy);
  if (contains(recent_walls_, packed)) return true;
  recent_walls_[recent_next_] = packed;
  recent_next_ = static_cast<std::uint8_t>((recent_next_ + 1) % kRecent);
  return false;
}

bool SensedMap::addHit(const Vec2& point) {
  const int cx = cellOf(point.x()), cy = cellOf(point.y());
  if (recentWall(cx, cy)) return false;  // and if not, it is one of them now: a wall either way
  if (levelAt(cx, cy) == kWall) return false;
  ++walls_;
  raiseAround(cx, cy);
  return true;
}

bool SensedMap::segmentOpen(const Vec2& a, const Vec2& b) const {
  // Samples every quarter cell, so the segment cannot slip between two closed cells. A closed
  // stretch at the very start (within two cells of a, no wall cell but a's own) is allowed: the
  // robot may stand next to a wall, and may leave it, but not look through it.
  if (tiles_ == 0) return true;
  const double length = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(length / (0.25 * cell_))));
  // Only the samples inside the known cells' box can meet a closed cell; the ones before it are
  // unseen (free), which ends a start in a closed zone. Clipped with a cell to spare either way.
  double t0 = 0.0, t1 = 1.0;
  const double lo[2] = {(lo_x_ - 1) * cell_, (lo_y_ - 1) * cell_}, hi[2] = {(hi_x_ + 2) * cell_, (hi_y_ + 2) * cell_};
  for (int axis = 0; axis < 2; ++axis) {
    const double from = a[axis], delta = b[axis] - a[axis];
    if (std::abs(delta) < 1e-300) {
      if (from < lo[axis] || from > hi[axis]) return true;
      continue;
    }
    double u = (lo[axis] - from) / delta, v = (hi[axis] - from) / delta;
    if (u > v) std::swap(u, v);
    t0 = std::max(t0, u), t1 = std::min(t1, v);
  }
  if (t0 > t1) return true;
  const int k0 = std::max(0, static_cast<int>(std::floor(t0 * n)) - 1);
  const int k1 = std::min(n, static_cast<int>(std::ceil(t1 * n)) + 1);
  int last_x = 1 << 30, last_y = 0;
  bool leaving = k0 == 0;
  for (int k = k0; k <= k1; ++k) {
    const double t = static_cast<double>(k) / n;
    const Vec2 p = a + (b - a) * t;
    const int x = cellOf(p.x()), y = cellOf(p.y());
    if (x == last_x && y == last_y) continue;
    last_x = x, last_y = y;
    const std::uint8_t l = levelAt(x, y);
    if (l < kClosed) {
      leaving = false;
    } else if (!leaving || t * length > 2.0 * cell_ || (l >= kWall && k > 0)) {
      return false;  // a wall cell is passable only as the robot's own cell
    }
  }
  return true;
}

namespace {

// Step costs in whole units, straight 70 and diagonal 99 (99/70 is √2 to 0.005 %): ways of equal
// cost then cost exactly the same, ties break by the rule below and not by float rounding, and no
// cell is expanded twice (in floats, one 1-ulp-cheaper way to a cell re-expanded everything behind
// it: a plan across a 2,000 × 120 box expanded each cell about five times).
constexpr std::uint32_t kStraight = 70, kDiagonal = 99;

struct Node {
  std::uint32_t f, g;
  std::int32_t cell;
};
// The heap's order: lower f first; on equal f the deeper node (higher g), then the lower cell.
// (A type, not a function: the heap's sift loops then compare inline instead of by a call.)
struct After {
  bool operator()(const Node& a, const Node& b) const {
    if (a.f != b.f) return a.f > b.f;
    if (a.g != b.g) return a.g < b.g;
    return a.cell > b.cell;
  }
};

// One thread's search scratch, kept between plans. A cell's entries belong to the current plan
// only when its stamp is the plan's, so a plan touches the cells it searches, not the whole box.
struct PlanScratch {
  std::vector<std::uint32_t> level_stamp, seen_stamp, g;
  std::vector<std::int32_t> parent;
  std::vector<std::uint8_t> level;
  std::vector<Node> open;
  std::uint32_t stamp = 0;

  void begin(std::size_t cells) {
    if (level.size() < cells) {
      level_stamp.resize(cells, 0), seen_stamp.resize(cells, 0), g.resize(cells), parent.resize(cells);
      level.resize(cells);
    }
    if (++stamp == 0) {  // wrapped round: forget every old stamp
      std::fill(level_stamp.begin(), level_stamp.end(), 0u);
      std::fill(seen_stamp.begin(), seen_stamp.end(), 0u);
      stamp = 1;
    }
    open.clear();
  }
  std::uint8_t levelOf(std::size_t i) const { return level_stamp[i] == stamp ? level[i] : 0; }
  bool seen(std::size_t i) const { return seen_stamp[i] == stamp; }
};

}  // namespace

bool SensedMap::plan(const Vec2& from, const Vec2& goal, double goal_radius, double margin,
                     std::vector<Vec2>& path, long* expanded) const {
  path.clear();
  if (expanded) *expanded = 0;
  const int m = static_cast<int>(std::ceil(margin / cell_));
  const int sx = cellOf(from.x()), sy = cellOf(from.y());
  const int gx = cellOf(goal.x()), gy = cellOf(goal.y());
  int lx = std::min(sx, gx), ly = std::min(sy, gy), hx = std::max(sx, gx), hy = std::max(sy, gy);
  if (hi_x_ >= lo_x_) lx = std::min(lx, lo_x_), ly = std::min(ly, lo_y_), hx = std::max(hx, hi_x_), hy = std::max(hy, hi_y_);
  lx -= m, ly -= m, hx += m, hy += m;
  const int w = hx - lx + 1, h = hy - ly + 1;
  const long cells = static_cast<long>(w) * h;
  if (cells > 1'000'000) return false;  // a map this large is not searched (17 MB of scratch)

  thread_local PlanScratch s;
  s.begin(static_cast<std::size_t>(cells));
  // The known cells into the box (order-independent: each cell gets its own level).
  const std::uint8_t* slots = slotBytes();
  for (std::size_t k = 0; k < capacity_; ++k) {
    if (slots[k] == 0) continue;
    const int tx = keyX(table_[k]) * kTile, ty = keyY(table_[k]) * kTile;
    if (tx + kTile - 1 < lx || tx > hx || ty + kTile - 1 < ly || ty > hy) continue;
    for (int c = 0; c < kTile * kTile; ++c) {
      const int level = static_cast<int>((levelWords(k)[c >> 5] >> (2 * (c & 31))) & 3);
      const int x = tx + c % kTile, y = ty + c / kTile;
      if (level == 0 || x < lx || x > hx || y < ly || y > hy) continue;
      const std::size_t i = static_cast<std::size_t>(y - ly) * w + (x - lx);
      s.level[i] = static_cast<std::uint8_t>(level), s.level_stamp[i] = s.stamp;
    }
  }
  const auto centre = [&](int i) { return Vec2((lx + i % w + 0.5) * cell_, (ly + i / w + 0.5) * cell_); };
  const double reach = std::max(goal_radius * 0.6, 0.5 * cell_);
  // Octile distance to the goal less the goal disc's reach (an octile way is at most 8.24 % longer
  // than a straight one): never more than the cost left, and whole, so consistent.
  const double slack = 1.0824 * reach / cell_;
  const auto heuristic = [&](int i) -> std::uint32_t {
    const Vec2 c = centre(i);
    const double dx = std::abs(c.x() - goal.x()) / cell_, dy = std::abs(c.y() - goal.y()) / cell_;
    const double lo = std::min(dx, dy), hi = std::max(dx, dy);
    const double cost = kStraight * (hi - lo - slack) + kDiagonal * lo;
    return cost > 0 ? static_cast<std::uint32_t>(cost) : 0u;
  };
  const auto push = [&](const Node& node) {
    s.open.push_back(node);
    std::push_heap(s.open.begin(), s.open.end(), After{});
  };
  const int start = (sy - ly) * w + (sx - lx);
  s.seen_stamp[start] = s.stamp, s.g[start] = 0, s.parent[start] = -1;
  push({heuristic(start), 0, start});
  const auto inGoal = [&](int i) { return (centre(i) - goal).norm() <= reach; };
  static const int DX[8] = {1, -1, 0, 0, 1, 1, -1, -1}, DY[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  // The search ends when it reaches a goal cell, not when it takes one off the heap: the goal disc
  // lies below the heuristic's reach, so a goal cell's f is a little above the f that the cells
  // on the way share, and waiting for it would expand every one of them first (the band between
  // the straight and the diagonal way, 140,000 cells on a 2,000-cell way).
  //
  // The best node an expansion pushes is held out of the heap while it still comes before the
  // heap's top, and taken next: on the way to the goal it usually does (same f, deeper), and
  // would otherwise climb the whole heap only to leave it at once. Which node comes next is
  // decided by the same order either way, so the search expands the same cells in the same order.
  int found = inGoal(start) ? start : -1;
  Node held{};
  bool holding = false;
  while (found < 0 && (holding || !s.open.empty())) {
    Node top;
    if (holding) {
      top = held, holding = false;
    } else {
      std::pop_heap(s.open.begin(), s.open.end(), After{});
      top = s.open.back();
      s.open.pop_back();
    }
    const int i = top.cell;
    if (top.g > s.g[i]) continue;  // a way to it that was cheaper came first
    if (expanded) ++*expanded;
    const int x = i % w, y = i / w;
    const std::uint8_t here = s.levelOf(i);
    for (int k = 0; k < 8; ++k) {
      const int nx = x + DX[k], ny = y + DY[k];
      if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
      const int j = ny * w + nx;
      const std::uint8_t there = s.levelOf(j);
      // Closed cells are passable only while leaving the closed zone the robot stands in.
      const bool leaving = here >= kClosed && there < kWall;
      if (there >= kClosed && !leaving) continue;
      if (k >= 4 && (s.levelOf(y * w + nx) >= kWall || s.levelOf(ny * w + x) >= kWall)) continue;  // no corner cutting
      const std::uint32_t step = (k >= 4 ? kDiagonal : kStraight) * (there == kNear ? 3u : there >= kClosed ? 6u : 1u);
      const std::uint32_t ng = top.g + step;
      if (!s.seen(j) || ng < s.g[j]) {
        s.seen_stamp[j] = s.stamp, s.g[j] = ng, s.parent[j] = i;
        if (inGoal(j)) {
          found = j;
          break;
        }
        const Node node{ng + heuristic(j), ng, j};
        if (!holding) {
          held = node, holding = true;
        } else if (After{}(held, node)) {
          push(held), held = node;
        } else {
          push(node);
        }
      }
    }
    if (holding && !s.open.empty() && After{}(held, s.open.front())) push(held), holding = false;
  }
  if (found < 0) return false;
  for (int i = found; i >= 0; i = s.parent[i]) path.push_back(centre(i));
  std::reverse(path.begin(), path.end());
  path.front() = from;
  path.push_back(goal);
  return true;
}

}  // namespace swarmnav
