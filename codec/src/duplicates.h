// Merging duplicates (section 3): the spanning tree needs distinct points, so the
// quantised points that fall on one grid cell become one vertex, and the number of
// extra copies of each goes to the duplicate stream.
#pragma once
#include <cstdint>
#include <vector>

#include "geometry.h"

namespace ptz {

// The unique grid points and how many extra copies of each the input held.
struct UniquePoints {
  std::vector<Vec3i> points;  // sorted by (x, y, z), until put in another order
  std::vector<uint32_t> extra;
  bool has_duplicates = false;  // some extra is non-zero
};

// The distinct points of `q` (interleaved grid coordinates below 2^bits), sorted by
// (x, y, z), each with its count of extra copies.
UniquePoints merge_duplicates(const std::vector<uint32_t>& q, int bits);

}  // namespace ptz
