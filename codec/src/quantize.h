// Global quantisation (section 3): one cubic grid over the bounding box, so that a
// decoded cloud re-encodes to the same grid points ("PNG-lossless").
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace ptz {

struct Grid {
  double origin[3] = {0, 0, 0};  // world position of cell (0,0,0): the bounding-box minimum
  double step = 1;               // world size of a cell: longest extent / (2^bits - 1)
  int bits = 12;
};

// Chooses the grid for the points; fails on non-finite coordinates or extents.
std::string make_grid(const double* xyz, size_t count, int bits, Grid& grid);
// Grid coordinates in [0, 2^bits - 1], interleaved.
void quantize(const double* xyz, size_t count, const Grid& grid, std::vector<uint32_t>& q);

}  // namespace ptz
