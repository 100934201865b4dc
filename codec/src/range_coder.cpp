// The range coder is header-only so that its hot paths inline into the decoder.
#include "range_coder.h"

#include <array>
#include <cmath>

namespace ptz {
// -log2(p / 2^16) at the midpoint of each 1/4096 step.
const float* bit_cost_table() {
  static const std::array<float, 4096> t = [] {
    std::array<float, 4096> c{};
    for (int i = 0; i < 4096; ++i) c[i] = float(-std::log2((i + 0.5) / 4096.0));
    return c;
  }();
  return t.data();
}
}  // namespace ptz
