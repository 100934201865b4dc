// Normal propagation (section 3.1, equations 1 and 2).
//
// Each vertex carries a unit normal estimate n_v computed only from data the
// decoder already has: the parent's normal n_v', the parent's edge d_v' and the
// vertex's own edge d_v.  Doubles with plain IEEE operations (no FMA contraction,
// no fast-math: see CMakeLists.txt) give the same bits natively and in WebAssembly.
#pragma once
#include <cmath>

#include "geometry.h"

namespace ptz {

// The normal of the root, which has no edge: any fixed unit vector will do.
constexpr Vec3d kRootNormal{0, 0, 1};

// The helpers of propagate_normal.
namespace normal_detail {

PTZ_ALWAYS_INLINE Vec3d normalized_or_zero(double x, double y, double z) {
  double len2 = x * x + y * y + z * z;
  if (!(len2 > 1e-24)) return {0, 0, 0};
  double inv = 1.0 / std::sqrt(len2);
  return {x * inv, y * inv, z * inv};
}

// A unit vector orthogonal to e (e != 0): e crossed with the axis it is least aligned with.
PTZ_INLINE Vec3d perpendicular(Vec3i e) {
  int64_t ax = e.x < 0 ? -int64_t(e.x) : e.x, ay = e.y < 0 ? -int64_t(e.y) : e.y, az = e.z < 0 ? -int64_t(e.z) : e.z;
  double x = e.x, y = e.y, z = e.z;
  if (ax <= ay && ax <= az) return normalized_or_zero(0, z, -y);  // e x (1,0,0)
  if (ay <= az) return normalized_or_zero(-z, 0, x);              // e x (0,1,0)
  return normalized_or_zero(y, -x, 0);                            // e x (0,0,1)
}

PTZ_ALWAYS_INLINE bool at_least_30_degrees(Vec3i a, Vec3i b) {
  double d = double(dot(a, b));
  if (d <= 0) return true;
  // cos(angle) <= cos(30) = sqrt(3)/2  <=>  4 d^2 <= 3 |a|^2 |b|^2
  return 4.0 * d * d <= 3.0 * double(norm2(a)) * double(norm2(b));
}

}  // namespace normal_detail

// n_v from n_v' (unit), d_v' and d_v.
//  - d_v = 0 (a zero-length edge carries no direction): n_v = n_v'.
//  - angle(d_v', d_v) >= 30 degrees: n_v = d_v' x d_v (eq. 1), oriented to agree with
//    n_v' so that "left" keeps meaning the same side along a walk.
//  - otherwise: n_v' projected onto the plane orthogonal to d_v (eq. 2).
// The result is normalised; a degenerate result falls back to a fixed perpendicular of d_v.
//
// Inline: it runs once per point in the decoder's walk, where a call made the
// compiler save and restore the walk's live state around it.
PTZ_ALWAYS_INLINE Vec3d propagate_normal(const Vec3d& n, Vec3i dp, Vec3i d) {
  using namespace normal_detail;
  if (is_zero(d)) return n;
  if (!is_zero(dp) && at_least_30_degrees(dp, d)) {
    // Exact integer cross product (|d| < 2^23 so each term fits in 2^47).
    double cx = double(int64_t(dp.y) * d.z - int64_t(dp.z) * d.y);
    double cy = double(int64_t(dp.z) * d.x - int64_t(dp.x) * d.z);
    double cz = double(int64_t(dp.x) * d.y - int64_t(dp.y) * d.x);
    if (cx * n.x + cy * n.y + cz * n.z < 0) {
      cx = -cx;
      cy = -cy;
      cz = -cz;
    }
    Vec3d r = normalized_or_zero(cx, cy, cz);
    if (r.x != 0 || r.y != 0 || r.z != 0) return r;
  }
  double dd = double(norm2(d));
  double t = (n.x * d.x + n.y * d.y + n.z * d.z) / dd;
  Vec3d r = normalized_or_zero(n.x - t * d.x, n.y - t * d.y, n.z - t * d.z);
  if (r.x != 0 || r.y != 0 || r.z != 0) return r;
  return perpendicular(d);
}

}  // namespace ptz
