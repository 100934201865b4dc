// Morton (Z-order) order of a chunk's points, for memory locality.  Every stage
// after the merge reads each point's neighbours: in (x, y, z) order a neighbour one
// step along x lies a whole slab of the cloud away in memory, while in Morton order
// most of a point's neighbours lie near it and stay in the caches.  The file does
// not depend on it: ties are still broken by the (x, y, z) rank.
#pragma once
#include <cstdint>
#include <vector>

#include "duplicates.h"

namespace ptz {

// The points of `u` (in (x, y, z) order, on a grid of `bits` bits) in Morton order,
// with their extra copies; `rank` receives each point's place in the (x, y, z)
// order, which build_edge_graph and build_spanning_forest break ties by.
UniquePoints in_morton_order(UniquePoints u, int bits, std::vector<uint32_t>& rank);

}  // namespace ptz
