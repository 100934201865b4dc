#include "morton_order.h"

#include "radix_sort.h"

namespace ptz {
namespace {

// Bits 0..20 of v spread out to every third bit (bit i to bit 3 i).
inline uint64_t spread3(uint32_t v) {
  uint64_t x = v & 0x1FFFFF;
  x = (x | x << 32) & 0x1F00000000FFFFull;
  x = (x | x << 16) & 0x1F0000FF0000FFull;
  x = (x | x << 8) & 0x100F00F00F00F00Full;
  x = (x | x << 4) & 0x10C30C30C30C30C3ull;
  x = (x | x << 2) & 0x1249249249249249ull;
  return x;
}

inline uint32_t compact3(uint64_t x) {  // the inverse of spread3
  x &= 0x1249249249249249ull;
  x = (x | x >> 2) & 0x10C30C30C30C30C3ull;
  x = (x | x >> 4) & 0x100F00F00F00F00Full;
  x = (x | x >> 8) & 0x1F0000FF0000FFull;
  x = (x | x >> 16) & 0x1F00000000FFFFull;
  x = (x | x >> 32) & 0x1FFFFF;
  return uint32_t(x);
}
inline uint64_t morton_key(const Vec3i& p) {
  return spread3(uint32_t(p.x)) << 2 | spread3(uint32_t(p.y)) << 1 | spread3(uint32_t(p.z));
}
inline Vec3i morton_point(uint64_t k) {
  return {int32_t(compact3(k >> 2)), int32_t(compact3(k >> 1)), int32_t(compact3(k))};
}

}  // namespace

UniquePoints in_morton_order(UniquePoints u, int bits, std::vector<uint32_t>& rank) {
  const size_t n = u.points.size();
  std::vector<uint64_t> keys(n);
  rank.resize(n);
  for (size_t i = 0; i < n; ++i) {
    keys[i] = morton_key(u.points[i]);
    rank[i] = uint32_t(i);
  }
  radix_sort(keys, 3 * bits, &rank);
  // The points come back from their keys in order, rather than from `u` by rank,
  // which would read it all over (a large cloud's points do not stay in the caches).
  for (size_t v = 0; v < n; ++v) u.points[v] = morton_point(keys[v]);
  keys = {};
  if (u.has_duplicates) {  // else every count is 0, in any order
    std::vector<uint32_t> extra(n);
    for (size_t v = 0; v < n; ++v) extra[v] = u.extra[rank[v]];
    u.extra.swap(extra);
  }
  return u;
}

}  // namespace ptz
