// Correction coders (section 3.1).  A correction is the integer vector from the
// predicted to the actual position.
//
//  axial:  each coordinate on its own with an adaptive Exp-Golomb model, one model
//          per (predictor, axis).
//  radial: the length r = round(|c|) adaptively (per predictor), then the index of c
//          among the K(r) grid vectors whose rounded length is r, in log2 K(r) bits.
//          The table of those vectors grows as r^3, so it is built lazily shell by
//          shell and only up to kRadialMaxShell; a longer correction is coded
//          axially after its length (sparse scans fall back to axial this way).
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "geometry.h"
#include "predictors.h"
#include "range_coder.h"

namespace ptz {

constexpr int kRadialMaxShell = 64;  // part of format v1

// Rounded Euclidean length of an integer vector, exactly: r with (r-1/2)^2 <= |c|^2 < (r+1/2)^2.
uint32_t rounded_length(Vec3i c);

// The grid vectors of one rounded length, in (x, y, z) lexicographic order.
class ShellTable {
 public:
  struct Entry { int8_t x, y, z; };
  const std::vector<Entry>& shell(uint32_t r);  // r <= kRadialMaxShell
  uint32_t index_of(Vec3i c, uint32_t r);       // c must have rounded length r

 private:
  std::array<std::vector<Entry>, kRadialMaxShell + 1> shells_;
  std::array<bool, kRadialMaxShell + 1> built_{};
};

class AxialCoder {
 public:
  void encode(RangeEncoder& rc, Predictor p, Vec3i c) {
    axis_[p][0].encode(rc, c.x); axis_[p][1].encode(rc, c.y); axis_[p][2].encode(rc, c.z);
  }
  Vec3i decode(RangeDecoder& rc, Predictor p) {
    Vec3i c;
    c.x = axis_[p][0].decode(rc); c.y = axis_[p][1].decode(rc); c.z = axis_[p][2].decode(rc);
    return c;
  }
 private:
  IntModel axis_[kPredictors][3];
};

class RadialCoder {
 public:
  void encode(RangeEncoder& rc, Predictor p, Vec3i c);
  Vec3i decode(RangeDecoder& rc, Predictor p);
 private:
  UIntModel length_[kPredictors];
  AxialCoder escape_;
  ShellTable table_;
};

}  // namespace ptz
