#include "quantize.h"

#include <cmath>

#include "ptz/ptz.h"

namespace ptz {

std::string make_grid(const double* xyz, size_t count, int bits, Grid& grid) {
  if (bits < kMinBits || bits > kMaxBits) return "bits must be between 4 and 21";
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < count; ++i)
    for (int a = 0; a < 3; ++a) {
      double v = xyz[3 * i + a];
      if (!std::isfinite(v)) return "point " + std::to_string(i) + " has a non-finite coordinate";
      lo[a] = v < lo[a] ? v : lo[a];
      hi[a] = v > hi[a] ? v : hi[a];
    }
  double extent = 0;
  for (int a = 0; a < 3; ++a) {
    double e = hi[a] - lo[a];
    if (!std::isfinite(e)) return "bounding box is too large to represent (coordinates near the double limits)";
    extent = e > extent ? e : extent;
  }
  grid.bits = bits;
  for (int a = 0; a < 3; ++a) grid.origin[a] = count ? lo[a] : 0;
  double cells = double((1u << bits) - 1);
  grid.step = extent > 0 ? extent / cells : 1.0;
  // The step must survive being multiplied back: a denormal step loses precision.
  if (!(grid.step >= 1e-300)) return "bounding box is too small to quantise";
  return {};
}

void quantize(const double* xyz, size_t count, const Grid& grid, std::vector<uint32_t>& q) {
  const double maxq = double((1u << grid.bits) - 1);
  q.resize(3 * count);
  for (size_t i = 0; i < count; ++i)
    for (int a = 0; a < 3; ++a) {
      double t = std::floor((xyz[3 * i + a] - grid.origin[a]) / grid.step + 0.5);
      t = t < 0 ? 0 : (t > maxq ? maxq : t);
      q[3 * i + a] = uint32_t(t);
    }
}

}  // namespace ptz
