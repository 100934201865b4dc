// Chunking: a cloud of more unique points than EncodeOptions::chunk_points is cut
// across its longest axis into slabs, each an independent chunk of the file, which
// the encoder and the decoder can work on in parallel.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "duplicates.h"

namespace ptz {

// Unique points per chunk when EncodeOptions::chunk_points is 0.  A million points
// keep a chunk's own costs (models that learn afresh, a root, the edges across a
// cut) small beside its points, and still give a large scan chunks to spread over
// the cores.
constexpr uint64_t kDefaultChunkPoints = uint64_t(1) << 20;

// How many slabs `n` unique points make at about `per_chunk` each: never more than
// kMaxChunks, the most a decoder accepts (a tiny per_chunk would ask for more).
size_t slab_count(uint64_t n, uint64_t per_chunk);

// The unique points cut across their longest axis into `count` slabs of about
// equal size (points of one coordinate stay together, so a slab may come out
// empty, and is dropped), each in the (x, y, z) order of `u`.
std::vector<UniquePoints> split_into_slabs(const UniquePoints& u, size_t count, int bits);

}  // namespace ptz
