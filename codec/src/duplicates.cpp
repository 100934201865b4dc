#include "duplicates.h"

#include "radix_sort.h"

namespace ptz {

UniquePoints merge_duplicates(const std::vector<uint32_t>& q, int bits) {
  const size_t n = q.size() / 3;
  std::vector<uint64_t> keys(n);
  // (x, y, z) packed `bits` apart: sorting the keys sorts the points by x, y, then z.
  for (size_t i = 0; i < n; ++i)
    keys[i] = uint64_t(q[3 * i]) << (2 * bits) | uint64_t(q[3 * i + 1]) << bits | uint64_t(q[3 * i + 2]);
  radix_sort(keys, 3 * bits);
  UniquePoints u;
  u.points.reserve(n);
  u.extra.reserve(n);
  const uint64_t mask = (uint64_t(1) << bits) - 1;
  for (size_t i = 0; i < n; ++i) {
    if (i > 0 && keys[i] == keys[i - 1]) {
      ++u.extra.back();
      continue;
    }
    u.points.push_back({int32_t(keys[i] >> (2 * bits)), int32_t((keys[i] >> bits) & mask), int32_t(keys[i] & mask)});
    u.extra.push_back(0);
  }
  u.has_duplicates = u.points.size() < n;
  return u;
}

}  // namespace ptz
