// What the encoder's rate-based choices price symbols with: the bits each coder
// would spend on a value in its models' current state.  Encoder only (the
// decoder library does not link this file).
#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>

#include "corrections.h"
#include "range_coder.h"

namespace ptz {

namespace {
// -log2(p / 2^16) at the midpoint of each 1/4096 step, laid out for bit_cost.
const float* make_bit_costs() {
  static std::array<float, 2 * 4097> t;
  auto step = [](int i) { return float(-std::log2((std::min(i, 4095) + 0.5) / 4096.0)); };
  for (int j = 0; j <= 4096; ++j) {
    t[j] = step(j);                // bit 0: j = p0 >> 4 (at most 4095)
    t[4097 + j] = step(4096 - j);  // bit 1: j = (p0 + 15) >> 4
  }
  return t.data();
}
}  // namespace

// Built during static initialisation: nothing prices a decision before main.
const float* const kBitCost = make_bit_costs();

namespace {
// log2 K(r), the bits of a radial index on shell r.
float shell_bits(uint32_t r) {
  static std::array<float, kRadialMaxShell + 1> bits;
  static std::array<std::once_flag, kRadialMaxShell + 1> done;
  std::call_once(done[r], [r] { bits[r] = float(std::log2(double(shells::size(r)))); });
  return bits[r];
}
}  // namespace

float AxialCoder::cost(const frame::AxisFrame& f, const CorrectionContext& ctx, Vec3i c, const CostCutoff& cut) const {
  uint8_t cls = rich_ ? ctx.parent_class : 0;
  uint64_t sum = 0;
  float bits = 0;
  for (int k = 0; k < 3; ++k) {
    int32_t v = frame::component(c, f.axis[k]) * f.sign[k];
    bits += model_[ctx.predictor][k][cls].cost(v);
    if (k < 2 && cut.reached(bits)) return bits;
    sum += frame::magnitude(v);
    cls = rich_ ? magnitude_class(sum) : 0;
  }
  return bits;
}

float RadialCoder::cost(const CorrectionContext& ctx, Vec3i c) const { return cost(escape_.frame_of(ctx), ctx, c); }

float RadialCoder::cost(const frame::AxisFrame& f, const CorrectionContext& ctx, Vec3i c, const CostCutoff& cut) const {
  uint32_t r = rounded_length(c);
  float bits = length_[ctx.predictor][rich_ ? ctx.parent_class : 0].cost(r);
  if (cut.reached(bits)) return bits;
  if (r > uint32_t(kRadialMaxShell)) return bits + escape_.cost(f, ctx, c);
  return bits + shell_bits(r);
}

}  // namespace ptz
