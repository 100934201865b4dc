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
#include <cmath>
#include <cstdint>
#include <vector>

#include "geometry.h"
#include "predictors.h"
#include "ptz/ptz.h"
#include "range_coder.h"

namespace ptz {

constexpr int kRadialMaxShell = 64;  // part of format v1

// Rounded Euclidean length of an integer vector, exactly: r with (r-1/2)^2 <= |c|^2 < (r+1/2)^2.
uint32_t rounded_length(Vec3i c);

// The grid vectors of one rounded length, in (x, y, z) lexicographic order.  One
// table per process; each shell is built on first use (thread-safe), so small
// corrections never pay for the big shells.  The decoder reads the table; the
// encoder needs only each vector's place in it and the shell's size, which come
// from a directory of the shell's columns instead (see corrections.cpp).
namespace shells {
struct Entry {
  int8_t x, y, z;
};
const std::vector<Entry>& shell(uint32_t r);  // r <= kRadialMaxShell
uint32_t size(uint32_t r);                    // shell(r).size(), without the table
uint32_t index_of(Vec3i c, uint32_t r);       // c's place in shell(r); c must have rounded length r
}  // namespace shells

// What encoder and decoder both know about a correction before it is coded: the
// predictor used and the parent's normal, edge and correction size.
struct CorrectionContext {
  Predictor predictor = kBase;
  Vec3d normal{0, 0, 1};
  Vec3i edge{};
  uint8_t parent_class = 0;  // magnitude_class of the parent's correction (0 for a root)
};

constexpr int kMagnitudeClasses = 6;
// 0, 1, 2-3, 4-7, 8-15, 16+: the bit length of the L1 size, capped.
inline uint8_t magnitude_class(uint64_t l1) {
  const int k = bit_length(l1);
  return uint8_t(k < kMagnitudeClasses - 1 ? k : kMagnitudeClasses - 1);
}
inline uint8_t magnitude_class(Vec3i c) {
  return magnitude_class(uint64_t(c.x < 0 ? -int64_t(c.x) : c.x) + uint64_t(c.y < 0 ? -int64_t(c.y) : c.y) +
                         uint64_t(c.z < 0 ? -int64_t(c.z) : c.z));
}

// The context frame of the axial coder, shared by its coding and its cost.
namespace frame {
struct AxisFrame {
  int axis[3];
  int32_t sign[3];
};

constexpr AxisFrame kGridAxes{{0, 1, 2}, {1, 1, 1}};

// The axis most aligned with the normal (the first of equals), then the other two
// in grid order; written with selects rather than a loop, as it runs per point.
inline AxisFrame axis_frame(const CorrectionContext& ctx) {
  const Vec3d& n = ctx.normal;
  const double ax = std::fabs(n.x), ay = std::fabs(n.y), az = std::fabs(n.z);
  const int a01 = ay > ax ? 1 : 0;
  const int a0 = az > (a01 ? ay : ax) ? 2 : a01;
  static constexpr int kOthers[3][2] = {{1, 2}, {0, 2}, {0, 1}};
  const int32_t e[3] = {ctx.edge.x, ctx.edge.y, ctx.edge.z};
  const double na0 = a0 == 0 ? n.x : a0 == 1 ? n.y : n.z;
  const int i1 = kOthers[a0][0], i2 = kOthers[a0][1];
  return AxisFrame{{a0, i1, i2}, {na0 < 0 ? -1 : 1, e[i1] < 0 ? -1 : 1, e[i2] < 0 ? -1 : 1}};
}

inline int32_t& component(Vec3i& v, int i) { return i == 0 ? v.x : i == 1 ? v.y : v.z; }
inline uint64_t magnitude(int32_t v) { return v < 0 ? uint64_t(-int64_t(v)) : uint64_t(v); }
}  // namespace frame

// A cut-off for the encoder's pricing: the bits a correction costs will have
// `first` and then `then_end` added (in that order, in float) and be compared with
// `best`.  A cost may stop as soon as that sum is sure to reach `best`, and return
// its partial sum, which then reaches it too (adding bits that are never negative
// cannot lower a float sum).  The default never stops.
struct CostCutoff {
  float first = 0, then_end = 0, best = INFINITY;
  bool reached(float bits) const { return bits + first + then_end >= best; }
};

// The axial coder works in a signed permutation of the grid axes fixed by the
// context: first the axis closest to the estimated normal, signed along the normal
// (a curved surface bends the forward prediction to one side of it), then the other
// two, signed along the parent edge.  A permutation keeps corrections integer.  Each
// component's model is chosen by predictor, position and the size of what came
// before it (the parent's correction, then this correction's earlier components).
class AxialCoder {
 public:
  explicit AxialCoder(ContextSet c) : rich_(c == ContextSet::rich) {}
  void encode(RangeEncoder& rc, const CorrectionContext& ctx, Vec3i c);
  Vec3i decode(RangeDecoder& rc, const CorrectionContext& ctx);
  float cost(const CorrectionContext& ctx, Vec3i c) const {
    return cost(frame_of(ctx), ctx, c);
  }  // bits encode would take now
  // The frame this coder uses in `ctx`: the same for every predictor and child of
  // one parent, so the encoder's pricing computes it once per parent.
  frame::AxisFrame frame_of(const CorrectionContext& ctx) const {
    return rich_ ? frame::axis_frame(ctx) : frame::kGridAxes;
  }
  float cost(const frame::AxisFrame& f, const CorrectionContext& ctx, Vec3i c, const CostCutoff& cut = {}) const;

 private:
  bool rich_;
  IntModel model_[kPredictors][3][kMagnitudeClasses];
};

class RadialCoder {
 public:
  explicit RadialCoder(ContextSet c) : rich_(c == ContextSet::rich), escape_(c) {}
  void encode(RangeEncoder& rc, const CorrectionContext& ctx, Vec3i c);
  Vec3i decode(RangeDecoder& rc, const CorrectionContext& ctx);
  float cost(const CorrectionContext& ctx, Vec3i c) const;
  // The same, with the escape's axial frame given (AxialCoder::frame_of).
  float cost(const frame::AxisFrame& f, const CorrectionContext& ctx, Vec3i c, const CostCutoff& cut = {}) const;
  const AxialCoder& escape() const { return escape_; }

 private:
  bool rich_;
  UIntModel length_[kPredictors][kMagnitudeClasses];
  AxialCoder escape_;
};

// The decoders are inline: they run once per point inside the decoder's walk.
PTZ_ALWAYS_INLINE Vec3i AxialCoder::decode(RangeDecoder& rc, const CorrectionContext& ctx) {
  const frame::AxisFrame f = rich_ ? frame::axis_frame(ctx) : frame::kGridAxes;
  uint8_t cls = rich_ ? ctx.parent_class : 0;
  uint64_t sum = 0;
  Vec3i c;
  for (int k = 0; k < 3; ++k) {
    int32_t v = model_[ctx.predictor][k][cls].decode(rc);
    if (v == INT32_MIN) {
      rc.invalid = true;
      v = 0;
    }
    frame::component(c, f.axis[k]) = v * f.sign[k];
    sum += frame::magnitude(v);
    cls = rich_ ? magnitude_class(sum) : 0;
  }
  return c;
}

PTZ_ALWAYS_INLINE Vec3i RadialCoder::decode(RangeDecoder& rc, const CorrectionContext& ctx) {
  uint32_t r = length_[ctx.predictor][rich_ ? ctx.parent_class : 0].decode(rc);
  if (r > uint32_t(kRadialMaxShell)) {
    Vec3i c = escape_.decode(rc, ctx);
    // A real correction spans at most the 2^21 grid twice over; anything larger is
    // corrupt (and would overflow the squared length below).
    constexpr int32_t kMax = 1 << 23;
    if (c.x > kMax || c.x < -kMax || c.y > kMax || c.y < -kMax || c.z > kMax || c.z < -kMax || rounded_length(c) != r) {
      rc.invalid = true;
      return Vec3i{};
    }
    return c;
  }
  const auto& s = shells::shell(r);
  const shells::Entry& e = s[rc.decode_uniform(uint32_t(s.size()))];
  return Vec3i{e.x, e.y, e.z};
}

}  // namespace ptz
