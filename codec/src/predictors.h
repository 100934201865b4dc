// The four predictors of section 3.1 (figure 2).  A child v of u is predicted at
// u + p, where p is one of
//   base:    0                  (sharp changes of the surface)
//   left:    l_u = n_u x d_u    (the parent edge turned 90 degrees about the normal)
//   right:  -l_u
//   forward: d_u                (the parent edge repeated)
#pragma once
#include <cmath>

#include "geometry.h"

namespace ptz {

enum Predictor : uint8_t { kBase = 0, kLeft = 1, kRight = 2, kForward = 3 };
constexpr int kPredictors = 4;

// Rounds half up; written out so that it does not depend on the FP rounding mode.
inline int32_t round_to_grid(double v) { return int32_t(std::floor(v + 0.5)); }

// All four predicted edges for a child of a vertex with edge d and normal n.
struct Predictions {
  Vec3i p[kPredictors];
};

inline Vec3i left_of(Vec3i d, const Vec3d& n) {
  return Vec3i{round_to_grid(n.y * d.z - n.z * d.y), round_to_grid(n.z * d.x - n.x * d.z),
               round_to_grid(n.x * d.y - n.y * d.x)};
}

inline Predictions predict(Vec3i d, const Vec3d& n) {
  Vec3i left = left_of(d, n);
  return Predictions{{Vec3i{0, 0, 0}, left, -left, d}};
}

// The one prediction the decoder needs.
inline Vec3i predict_one(Predictor p, Vec3i d, const Vec3d& n) {
  switch (p) {
    case kForward: return d;
    case kLeft: return left_of(d, n);
    case kRight: return -left_of(d, n);
    default: return Vec3i{};
  }
}

}  // namespace ptz
