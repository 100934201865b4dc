// What the encoder refuses before it allocates: options out of range, an input it
// cannot take, and a cloud whose encoding would need more memory than allowed.
#pragma once
#include <cstddef>
#include <cstdint>

#include "ptz/ptz.h"

namespace ptz {

// The peak bytes the encoder allocates, as EncodeOptions::max_memory counts them,
// fitted to the peak resident memory of `ptz encode` on the shared models and on
// synthetic scans of 1 to 16 M points (docs/engineering-log.md).  Quantising holds
// each input point's grid coordinates beside the unique points (kQuantizeBytes);
// the unique points stay while the chunks are encoded (kUniqueBytes), as do the
// slabs they are cut into; each chunk being encoded holds its graph, forest and
// candidate streams (kChunkBytesPerPoint a unique point; effort 2 adds
// kEffort2BytesPerPoint for its other graphs and the finished candidate it keeps).
constexpr uint64_t kQuantizeBytesPerPoint = 12;
constexpr uint64_t kUniqueBytesPerPoint = 16;
constexpr uint64_t kChunkBytesPerPoint = 160;
constexpr uint64_t kEffort2BytesPerPoint = 60;

// The bytes encoding `count` points of which `unique` are distinct grid points
// needs, EncodeOptions::memory_in_use included.  Before quantising, `unique` is
// not known: with unique = 0 this is the quantising stage alone.
uint64_t encoder_memory(uint64_t count, uint64_t unique, const EncodeOptions& opt);

// Success, or why encode() must refuse these points with these options: the
// options, the count, and the memory quantising needs.  The grid (bits,
// coordinates) is checked after, by make_grid.
Status check_encode_request(const double* xyz, size_t count, const EncodeOptions& opt);

// Success, or limit_exceeded when encoding the `unique` distinct grid points of
// `count` points needs more than EncodeOptions::max_memory: checked once the
// duplicates are merged, before the graph is built.
Status check_encode_memory(uint64_t count, uint64_t unique, const EncodeOptions& opt);

}  // namespace ptz
