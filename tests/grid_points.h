// Shared helpers of the tests of the codec's internal stages, which work on the
// integer grid points (Vec3i) after quantisation.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "geometry.h"

namespace ptz_test {

// A wavy sheet on the integer grid (spacing 3); its regular spacing makes many
// neighbours tie.
inline std::vector<ptz::Vec3i> grid_sheet(int nx, int ny) {
  std::vector<ptz::Vec3i> p;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      p.push_back({3 * i + 5, 3 * j + 5, int(40 + 20 * std::sin(i * 0.05) * std::cos(j * 0.07))});
  return p;
}

// The points in (x, y, z) order without repeats, as the encoder hands them on.
inline std::vector<ptz::Vec3i> sorted_unique(std::vector<ptz::Vec3i> p) {
  std::sort(p.begin(), p.end(), [](const ptz::Vec3i& a, const ptz::Vec3i& b) {
    return a.x != b.x ? a.x < b.x : a.y != b.y ? a.y < b.y : a.z < b.z;
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  return p;
}

// The points a random permutation apart: stored in shuffled order, ranked by
// their place in `pts` (as the encoder stores a chunk in Morton order and ranks it
// in (x, y, z) order).
struct Shuffled {
  std::vector<ptz::Vec3i> pts;
  std::vector<uint32_t> rank;  // of each stored point: its index in the original
};
inline Shuffled shuffled(const std::vector<ptz::Vec3i>& pts, unsigned seed) {
  std::vector<uint32_t> order(pts.size());
  for (uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), std::mt19937(seed));
  Shuffled s;
  for (uint32_t o : order) s.pts.push_back(pts[o]);
  s.rank = order;
  return s;
}

}  // namespace ptz_test
