// The range coder is header-only so that its hot paths inline into the decoder.
#include "range_coder.h"

#include <array>
#include <cmath>

namespace ptz {
namespace {
// -log2(p / 2^16) for p quantised to 1/4096 (the midpoint of each step).
const std::array<float, 4096>& cost_table() {
  static const std::array<float, 4096> t = [] {
    std::array<float, 4096> c{};
    for (int i = 0; i < 4096; ++i) c[i] = float(-std::log2((i + 0.5) / 4096.0));
    return c;
  }();
  return t;
}
}  // namespace

float bit_cost(const BitModel& m, int bit) {
  const uint32_t p0 = m.p0();
  const uint32_t p = bit ? 65536 - p0 : p0;
  return cost_table()[p >> 4 > 4095 ? 4095 : p >> 4];
}
}  // namespace ptz
