// Encoding an occupancy chunk (FORMAT.md section 6), the inverse of
// occupancy_decoder.h: the octree stream of the chunk's unique points, and their
// duplicate counts in the order the decoder makes the points (Morton order).
#pragma once
#include <cstdint>
#include <vector>

#include "duplicates.h"
#include "geometry.h"
#include "ptz/ptz.h"

namespace ptz {

// Codes `points` (unique, each coordinate in [0, 2^bits), any order) into `out`,
// which it replaces.
Status encode_occupancy(const std::vector<Vec3i>& points, int bits, std::vector<uint8_t>& out);

// The three streams of an occupancy chunk of `u`: the octree stream, an empty
// stream 1, and the duplicate stream (empty without duplicates).
Status write_occupancy_chunk(const UniquePoints& u, int bits, std::vector<std::vector<uint8_t>>& streams);

}  // namespace ptz
