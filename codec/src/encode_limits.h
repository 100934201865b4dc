// What the encoder refuses before it allocates: options out of range, an input it
// cannot take, and a cloud whose encoding would need more memory than allowed.
#pragma once
#include <cstddef>
#include <cstdint>

#include "ptz/ptz.h"

namespace ptz {

// Peak bytes the encoder allocates per input point (measured on regular scans),
// and what effort 2 adds: it keeps the neighbour graph and one finished candidate
// while it tries the other trees.  EncodeOptions::max_memory is checked against
// them.
constexpr uint64_t kEncoderBytesPerPoint = 320;
constexpr uint64_t kEffort2BytesPerPoint = 100;

// Success, or why encode() must refuse these points with these options.  The grid
// (bits, coordinates) is checked after, by make_grid.
Status check_encode_request(const double* xyz, size_t count, const EncodeOptions& opt);

}  // namespace ptz
