#pragma once
/// @file sensed_map.hpp
/// A robot's own map of what its rays have hit (memory, SPEC section 3: nothing it did not sense),
/// and the shortest way to its goal over that map with every unseen cell assumed free.
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "swarmnav/floor_to.hpp"
#include "swarmnav/vec2.hpp"

namespace swarmnav {

/// Square cells `cell` metres wide. A cell that a ray hit is a wall cell; its 8 neighbours are
/// closed too (a robot's centre does not go there, and gaps of up to two unseen cells in a
/// sensed wall stay shut); cells two away cost extra (paths keep off walls).
class SensedMap {
 public:
  static constexpr std::uint8_t kNear = 1, kClosed = 2, kWall = 3;

  explicit SensedMap(double cell = 0.5) : cell_(cell), inverse_cell_(exactInverse(cell)) {}
  double cell() const { return cell_; }
  /// 1 / cell when cell is a power of two (then v · (1 / cell) is v / cell exactly), else 0.
  static double exactInverse(double cell) {
    int exponent;
    return std::frexp(cell, &exponent) == 0.5 ? 1.0 / cell : 0.0;
  }
  bool empty() const { return tiles_ == 0; }
  /// Number of wall cells; grows whenever a ray hits a cell never hit before.
  int wallCells() const { return walls_; }

  /// Records a ray hit at `point` (world coordinates). @return true when the cell is new.
  bool addHit(const Vec2& point);
  /// 0 free or unseen, kNear, kClosed or kWall.
  std::uint8_t level(const Vec2& point) const { return levelAt(cellOf(point.x()), cellOf(point.y())); }
  /// True when no closed or wall cell lies on the straight segment a→b.
  bool segmentOpen(const Vec2& a, const Vec2& b) const;
  /// Shortest path of cell centres from `from` into the disc (goal, goal_radius), over the cells
  /// that are not closed, unseen cells free, searched inside the box around the known cells, `from`
  /// and `goal` grown by `margin` metres. The start cell may be closed (a robot next to a wall).
  /// Steps cost 70 straight and 99 diagonal (×3 next to a wall, ×6 in a closed cell); ties go to
  /// the deeper cell, then the lower index, so a plan depends on the map alone.
  /// @param expanded when given, set to the number of cells the search expanded
  /// @return false when the known map leaves no way (then `path` is empty).
  bool plan(const Vec2& from, const Vec2& goal, double goal_radius, double margin, std::vector<Vec2>& path,
            long* expanded = nullptr) const;

 private:
  // v / cell_, as a product when that is the same number (a cell of a power of two: the default).
  int cellOf(double v) const { return floorTo<int>(inverse_cell_ != 0 ? v * inverse_cell_ : v / cell_); }

  // Both halves as unsigned 32-bit words (shifting a negative signed value is undefined).
  static std::uint64_t key(int x, int y) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(x)) << 32) | static_cast<std::uint32_t>(y);
  }
  static int keyX(std::uint64_t k) { return static_cast<std::int32_t>(static_cast<std::uint32_t>(k >> 32)); }
  static int keyY(std::uint64_t k) { return static_cast<std::int32_t>(static_cast<std::uint32_t>(k & 0xffffffffu)); }
  // Cells are kept in tiles of 8 × 8, each tile's 64 levels in two 64-bit words (2 bits a cell):
  // the 5 × 5 cells a new wall raises lie in at most 4 tiles, one probe each instead of 25.
  static constexpr int kTile = 8;
  static int tileOf(int v) { return v >= 0 ? v / kTile : -((-(v + 1)) / kTile) - 1; }  // floor(v / 8)
  /// Slot of the table where tile key k is, or the empty slot where it would go (table not empty).
  /// A slot's byte holds 7 bits of its key's hash over a low 1 (0: an empty slot): the probe reads
  /// a key only when those match (each key read is a cache miss of its own).
  std::size_t slotOf(std::uint64_t k) const {
    const std::size_t mask = capacity_ - 1;
    const std::uint64_t h = mix(k);
    const std::uint8_t tag = tagOf(h);
    const std::uint64_t* keys = table_.data();
    const std::uint8_t* slots = slotBytes();
    std::size_t i = static_cast<std::size_t>(h) & mask;
    while (slots[i] != 0 && (slots[i] != tag || keys[i] != k)) i = (i + 1) & mask;
    return i;
  }
  // The table is one block: capacity_ tile keys, then 2 level words a tile, then capacity_ slot
  // bytes (capacity_ / 8 words).
  const std::uint64_t* levelWords(std::size_t slot) const { return table_.data() + capacity_ + 2 * slot; }
  std::uint64_t* levelWords(std::size_t slot) { return table_.data() + capacity_ + 2 * slot; }
  const std::uint8_t* slotBytes() const { return reinterpret_cast<const std::uint8_t*>(table_.data() + 3 * capacity_); }
  std::uint8_t* slotBytes() { return reinterpret_cast<std::uint8_t*>(table_.data() + 3 * capacity_); }
  static std::uint8_t tagOf(std::uint64_t h) { return static_cast<std::uint8_t>((h >> 56) | 1); }  // never 0
  /// The first of cell (x, y)'s two level bits in its tile's two words (word bit / 64, shift bit % 64).
  static int cellBit(int x, int y) { return 2 * ((y - tileOf(y) * kTile) * kTile + (x - tileOf(x) * kTile)); }
  static std::uint64_t mix(std::uint64_t k) {  // murmur3's finaliser: neighbouring tiles spread out
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdull;
    k ^= k >> 33;
    return k;
  }
  std::uint8_t levelAt(int x, int y) const {
    if (x < lo_x_ || x > hi_x_ || y < lo_y_ || y > hi_y_) return 0;  // also when nothing is known
    const std::size_t i = slotOf(key(tileOf(x), tileOf(y)));
    if (slotBytes()[i] == 0) return 0;
    const int bit = cellBit(x, y);
    return static_cast<std::uint8_t>((levelWords(i)[bit >> 6] >> (bit & 63)) & 3);
  }
  /// The slot of tile (tx, ty), made (all its cells unknown) if it was not there.
  std::size_t tileSlot(int tx, int ty);
  /// Raises the 5 × 5 cells round a new wall cell (cx, cy): 3 on it, 2 next to it, 1 two off.
  void raiseAround(int cx, int cy);
  void grow();
  /// Whether cell (x, y) is among the recent wall cells; if not, it becomes one (addHit makes it a wall).
  bool recentWall(int x, int y);

  double cell_;
  double inverse_cell_;  // exactInverse(cell_)
  // The known cells' tiles, an open-addressing table with linear probing (a robot's map is small
  // and there are many robots: 25 bytes a tile of 64 cells, at most 3/4 full, instead of a heap
  // node per cell). A level of 0 is a cell not known (free or unseen); every known cell has at
  // least kNear. Only looked up, and iterated where the order does not matter. Keys, levels and
  // slot bytes share one vector (one header a robot).
  std::vector<std::uint64_t> table_;
  std::uint32_t capacity_ = 0;  // slots: a power of two (0: no table yet)
  int tiles_ = 0;
  int walls_ = 0;
  int lo_x_ = 0, lo_y_ = 0, hi_x_ = -1, hi_y_ = -1;  // bounds of the known cells
  // The wall cells hit last, kept beside the robot's memory: a robot's rays mostly hit the cells
  // they hit a step before, and a cell once a wall stays one, so a hit found here is answered
  // without the table's probe (a cache miss of its own: every robot's table lies elsewhere).
  // 16 cells, each as 16-bit offsets from the first one kept (64 bytes a robot: 16 cells catch
  // nearly twice the probes that 4 do), filled round-robin. An empty entry holds offsets
  // (−32768, −32768), which no kept cell has, so the test is 16 plain compares.
  static constexpr int kRecent = 16;
  static constexpr std::uint32_t kNoCell = 0x80008000u;
  static constexpr std::array<std::uint32_t, kRecent> noCells() {
    std::array<std::uint32_t, kRecent> a{};
    for (auto& e : a) e = kNoCell;
    return a;
  }
  std::array<std::uint32_t, kRecent> recent_walls_ = noCells();
  int recent_base_x_ = 0, recent_base_y_ = 0;
  bool recent_based_ = false;
  std::uint8_t recent_next_ = 0;
};

}  // namespace swarmnav
