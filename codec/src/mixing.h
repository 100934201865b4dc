// Logistic mixing of binary predictions (as in the PAQ family of coders), in
// integers only so that every platform computes the same probabilities:
// probabilities in 1/4096, logits stretch(p) = ln(p / (1 - p)) in 1/256.
#pragma once
#include <cstdint>

#include "geometry.h"  // PTZ_ALWAYS_INLINE

namespace ptz::mixing {

// squash(d) = 4096 / (1 + e^(-d / 256)) for d in [-2047, 2047], by linear
// interpolation between 33 integer knots, so no libm value enters the format.
inline constexpr int kSquashKnots[33] = {1,    2,    3,    6,    10,   16,   27,   45,   73,   120,  194,
                                         310,  488,  747,  1101, 1546, 2047, 2549, 2994, 3348, 3607, 3785,
                                         3901, 3975, 4024, 4050, 4068, 4079, 4085, 4089, 4092, 4093, 4094};
constexpr int squash(int d) {
  const int* kKnots = kSquashKnots;
  if (d > 2047) d = 2047;
  if (d < -2047) d = -2047;
  const int w = d & 127, i = (d >> 7) + 16;
  return (kKnots[i] * (128 - w) + kKnots[i + 1] * w + 64) >> 7;
}

// stretch, the inverse of squash, tabulated from squash itself (integers only).
struct StretchTable {
  int16_t v[4096];
  constexpr StretchTable() : v() {
    int next = 0;
    for (int x = -2047; x <= 2047; ++x) {
      const int s = squash(x);
      for (int j = next; j <= s; ++j) v[j] = int16_t(x);
      next = s + 1;
    }
    for (int j = next; j < 4096; ++j) v[j] = 2047;
  }
};
inline constexpr StretchTable kStretch{};

// squash over its whole domain, so that a mixed decision needs one load.
struct SquashTable {
  int16_t v[4095];
  constexpr SquashTable() : v() {
    for (int d = -2047; d <= 2047; ++d) v[d + 2047] = int16_t(squash(d));
  }
};
inline constexpr SquashTable kSquash{};

// One adaptive probability, P(1) in 1/65536, that moves by 1/2^rate of the
// distance to each bit it sees; the rate starts at 1/2 and slows by one step with
// every bit seen, to 1/2^kSlowest.
struct Prob {
  static constexpr int kSlowest = 5;
  uint16_t p = 32768;
  uint8_t rate = 1;
  PTZ_ALWAYS_INLINE void update(int bit) {
    const int target = bit ? 65535 : 0;
    p = uint16_t(int(p) + ((target - int(p)) >> rate));
    rate = uint8_t(rate + (rate < kSlowest));
  }
  PTZ_ALWAYS_INLINE int logit() const { return kStretch.v[p >> 4]; }
};

// Three predictions mixed by one adaptive weight set: p = squash(sum w_i st_i).
// Weights are 16.16 fixed point, start at 1/3 each and follow the gradient of the
// coding cost, w_i += st_i (bit - p) / 2^10.
struct Mixer3 {
  int32_t w[3] = {21845, 21845, 21845};
  // P(1) in 1/4096, within [1, 4094], of the logits s0..s2.
  PTZ_ALWAYS_INLINE int mix(int s0, int s1, int s2) const {
    const int64_t dot = int64_t(w[0]) * s0 + int64_t(w[1]) * s1 + int64_t(w[2]) * s2;
    int d = int(dot >> 16);
    d = d < -2047 ? -2047 : d > 2047 ? 2047 : d;
    return kSquash.v[d + 2047];
  }
  // The sums wrap modulo 2^32 (as two's complement): no real stream comes near,
  // but a hostile one could push a weight that far, and must not overflow.
  PTZ_ALWAYS_INLINE void learn(int s0, int s1, int s2, int p1, int bit) {
    const int err = (bit << 12) - p1;
    w[0] = wrapped(w[0], (s0 * err) >> 10);
    w[1] = wrapped(w[1], (s1 * err) >> 10);
    w[2] = wrapped(w[2], (s2 * err) >> 10);
  }
  static PTZ_ALWAYS_INLINE int32_t wrapped(int32_t w, int32_t delta) { return int32_t(uint32_t(w) + uint32_t(delta)); }
};

}  // namespace ptz::mixing
