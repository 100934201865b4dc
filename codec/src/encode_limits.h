// What the encoder refuses before it allocates: options out of range, an input it
// cannot take, and a cloud whose encoding would need more memory than allowed.
#pragma once
#include <cstddef>
#include <cstdint>

#include "ptz/ptz.h"

namespace ptz {

// Success, or why encode() must refuse these points with these options.  The grid
// (bits, coordinates) is checked after, by make_grid.
Status check_encode_request(const double* xyz, size_t count, const EncodeOptions& opt);

}  // namespace ptz
