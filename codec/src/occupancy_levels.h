// The octree's levels as the occupancy coder walks them, and the plane buffer.
//
// A level's nodes are kept in Morton order.  A child's index in its parent is
// x << 2 | y << 1 | z, so axis a's bit in it is 4 >> a, and children appended in
// index order keep the next level in Morton order too.  A node's face neighbour
// towards -a precedes it in that order (so it is coded first), the one towards +a
// follows it.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>

#include "geometry.h"  // PTZ_ALWAYS_INLINE

namespace ptz::occupancy {

inline constexpr int axis_bit(int a) { return 4 >> a; }
// Children on the low side of each axis.
constexpr uint8_t kLowSide[3] = {0x0F, 0x33, 0x55};

// Byte popcount by table: native x86-64 builds have no popcnt instruction by default.
struct PopcountTable {
  uint8_t v[256];
  constexpr PopcountTable() : v() {
    for (int i = 0; i < 256; ++i) v[i] = uint8_t(i == 0 ? 0 : (i & 1) + v[i >> 1]);
  }
};
inline constexpr PopcountTable kPopcount{};
inline int popcount8(uint32_t v) { return kPopcount.v[v & 0xFF]; }

// Index of child c among the occupied children of a node with occupancy `occ`.
inline int child_rank(uint32_t occ, int c) { return popcount8(occ & ((1u << c) - 1)); }

// One level's nodes, structure of arrays, in storage that is allocated for the
// largest level it will hold and never zero-filled: every element of a node is
// written when the node is made (zeroing level by level cost a third of decoding).
struct Level {
  std::unique_ptr<uint32_t[]> xyz;    // 3 a node: its coordinates at this level
  std::unique_ptr<int32_t[]> low;     // 3 a node: index of its face neighbour towards -a, or -1
  std::unique_ptr<uint8_t[]> high;    // bit a: its face neighbour towards +a exists
  std::unique_ptr<uint8_t[]> occ;     // child occupancy, once coded
  std::unique_ptr<uint8_t[]> sib;     // occupied children of its parent, itself included
  std::unique_ptr<uint32_t[]> first;  // index of its first child in the next level, once coded
  size_t nodes = 0, capacity = 0;
  // Room for `n` nodes (the contents are lost).
  void reserve(size_t n);
  static constexpr size_t kBytesPerNode = 12 + 12 + 1 + 1 + 1 + 4;
};

// Per axis, the last coded node of the level in each plane across that axis (its
// coordinate along the axis): where its children lay along the axis predicts where
// a node in the same plane puts its own (the planar buffer of G-PCC, here with the
// plane's previous node as well).  Entries are tagged with their level and
// coordinate, so the buffer needs no clearing between levels.
class PlaneBuffer {
 public:
  static constexpr int kBits = 12;  // entries per axis: 4096, indexed by the coordinate's low bits

  struct Entry {
    uint32_t key;    // level << 21 | the node's coordinate along the axis; ~0 for none
    uint32_t v, w;   // its other two coordinates
    uint8_t plane;   // 1: children on the low side only, 2: high only, 3: both
    uint8_t before;  // the plane's previous node's, or 0
  };
  // What the buffer knows of the plane of a node across axis a: context 0 for
  // nothing, else 3 (1 + 3 dist + plane - 1) + agreement, 3..47 (dist: the
  // distance class, 0..4; agreement: 0 no previous node, 1 it agreed, 2 not); hint
  // 0 for nothing within distance class 2, else 1 both sides, 2 low side only, 3
  // high side only.
  struct View {
    int context, hint;
  };

  PlaneBuffer();
  Entry* entries() { return entries_.get(); }
  static View view(const Entry* entries, uint32_t level, const uint32_t* xyz, int a);
  static void remember(Entry* entries, uint32_t level, const uint32_t* xyz, uint8_t occ);

 private:
  std::unique_ptr<Entry[]> entries_;
};

// Which sides of axis a the children of `occ` occupy: 1 low, 2 high, 3 both.
inline uint8_t plane_state(uint32_t occ, int a) {
  return uint8_t(((occ & kLowSide[a]) ? 1 : 0) | ((occ & ~kLowSide[a] & 0xFF) ? 2 : 0));
}

namespace plane_detail {

// Manhattan distance in the plane, 0..9 (9 for more), in five classes: 1, 2, 3-4, 5-8, more.
constexpr uint8_t kDistanceClass[10] = {0, 0, 1, 2, 2, 3, 3, 3, 3, 4};

// The view of an entry, by distance class, plane and before: context | hint << 8.
struct ViewTable {
  uint16_t v[5][4][4];
  constexpr ViewTable() : v() {
    for (int dc = 0; dc < 5; ++dc)
      for (int plane = 1; plane < 4; ++plane)
        for (int before = 0; before < 4; ++before) {
          const int agreement = before == 0 ? 0 : before == plane ? 1 : 2;
          const int hint = dc > 2 ? 0 : plane == 3 ? 1 : plane == 1 ? 2 : 3;
          v[dc][plane][before] = uint16_t((1 + 3 * dc + plane - 1) * 3 + agreement + (hint << 8));
        }
  }
};
inline constexpr ViewTable kViews{};

inline uint32_t distance(uint32_t a, uint32_t b) { return a > b ? a - b : b - a; }

}  // namespace plane_detail

PTZ_ALWAYS_INLINE PlaneBuffer::View PlaneBuffer::view(const Entry* entries, uint32_t level, const uint32_t* xyz,
                                                      int a) {
  using namespace plane_detail;
  const uint32_t u = xyz[a];
  const Entry& e = entries[(size_t(a) << kBits) | (u & ((1u << kBits) - 1))];
  if (e.key != (level << 21 | u)) return {0, 0};
  uint32_t d = distance(xyz[a == 2 ? 0 : a + 1], e.v) + distance(xyz[a == 0 ? 2 : a - 1], e.w);
  d = d < 9 ? d : 9;
  const uint32_t t = kViews.v[kDistanceClass[d]][e.plane][e.before];
  return {int(t & 0xFF), int(t >> 8)};
}

PTZ_ALWAYS_INLINE void PlaneBuffer::remember(Entry* entries, uint32_t level, const uint32_t* xyz, uint8_t occ) {
  for (int a = 0; a < 3; ++a) {
    const uint32_t u = xyz[a], key = level << 21 | u;
    Entry& e = entries[(size_t(a) << kBits) | (u & ((1u << kBits) - 1))];
    e.before = e.key == key ? e.plane : 0;
    e.key = key;
    e.v = xyz[a == 2 ? 0 : a + 1];
    e.w = xyz[a == 0 ? 2 : a - 1];
    e.plane = plane_state(occ, a);
  }
}

}  // namespace ptz::occupancy
