// The k nearest neighbours of every point, the first half of the paper's step 1:
// its graph of short edges is built from them (edge_graph).
//
// Distances are exact (integer), and equal distances are ordered by a grid of
// cubic cells that finds them: cells in key order, each cell's points in rank
// order.  So a point's neighbours are the same whichever thread finds them, and the
// neighbours of points stored in one order and ranked in another are those of the
// points stored in rank order, renumbered.  A k-d tree (nanoflann) answers for the
// few outliers far from every block of cells, in its own order.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "geometry.h"

namespace ptz {

// The sizes of neighbour graph the encoder builds, as the k nearest each point
// keeps: effort 1 builds the first only, effort 2 each of them (tree_search).  The
// search keeps a list of fixed length, in registers, for each; any other k takes
// a slower general loop.  The format does not depend on them.
constexpr size_t kGraphSizes = 4;
constexpr int kGraphNeighbours[kGraphSizes] = {6, 4, 5, 8};

// The k nearest other points of every point: index[i * k .. i * k + count[i]).
struct NearestNeighbours {
  int k = 0;
  std::vector<uint32_t> index;
  std::vector<uint8_t> count;
  const uint32_t* of(uint32_t i) const { return index.data() + size_t(i) * size_t(k); }
  bool contains(uint32_t i, uint32_t j) const {
    const uint32_t* p = of(i);
    return std::find(p, p + count[i], j) != p + count[i];
  }
};

// The k nearest others of each of the distinct `pts`, ties broken by `rank` (a
// permutation of the indices, or the index where it is empty), on up to `threads`
// threads; the result does not depend on their number.
NearestNeighbours nearest_neighbours(const std::vector<Vec3i>& pts, const std::vector<uint32_t>& rank, int k,
                                     int threads);

}  // namespace ptz
