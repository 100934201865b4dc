// Decoding an occupancy chunk (FORMAT.md section 6): the second geometry coder, for
// sparse and irregular scans.  The chunk's unique points are the leaves of an
// octree over the grid, coded breadth first, one level at a time, each level's
// nodes in Morton order (occupancy_walk.h); its vertices come out in that order,
// each followed by its copies from the duplicate stream (section 5).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "container.h"
#include "ptz/ptz.h"

namespace ptz {

// Decodes exactly `unique_points` points (x, y, z interleaved, in Morton order) from
// an occupancy stream, appended to `q`.  Reads only [data, data + size); allocates,
// besides `q`, at most `memory` bytes for the octree's levels (limit_exceeded
// beyond; about 62 bytes a point); fails, with `q` as it was, on a stream that is
// truncated or that describes another number of points.
Status decode_occupancy(const uint8_t* data, size_t size, int bits, uint64_t unique_points, uint64_t memory,
                        std::vector<uint32_t>& q);

// An occupancy chunk whose payload starts at `payload`: its points, copies
// included, appended to `q`, with at most `memory` bytes besides `q`.
Status decode_occupancy_chunk(const ChunkEntry& chunk, const uint8_t* payload, int bits, std::vector<uint32_t>& q,
                              uint64_t memory);

}  // namespace ptz
