// Normal propagation (section 3.1, equations 1 and 2).
//
// Each vertex carries a unit normal estimate n_v computed only from data the
// decoder already has: the parent's normal n_v', the parent's edge d_v' and the
// vertex's own edge d_v.  Doubles with plain IEEE operations (no FMA contraction,
// no fast-math: see CMakeLists.txt) give the same bits natively and in WebAssembly.
#pragma once
#include "geometry.h"

namespace ptz {

// The normal of the root, which has no edge: any fixed unit vector will do.
constexpr Vec3d kRootNormal{0, 0, 1};

// n_v from n_v' (unit), d_v' and d_v.
//  - d_v = 0 (a zero-length edge carries no direction): n_v = n_v'.
//  - angle(d_v', d_v) >= 30 degrees: n_v = d_v' x d_v (eq. 1), oriented to agree with
//    n_v' so that "left" keeps meaning the same side along a walk.
//  - otherwise: n_v' projected onto the plane orthogonal to d_v (eq. 2).
// The result is normalised; a degenerate result falls back to a fixed perpendicular of d_v.
Vec3d propagate_normal(const Vec3d& parent_normal, Vec3i parent_edge, Vec3i edge);

}  // namespace ptz
