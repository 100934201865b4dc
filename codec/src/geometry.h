// Small integer and double vector helpers shared by the stages.
#pragma once
#include <cmath>
#include <cstdint>

// Forcing functions inline.  The decoder's walk is meant to be one function, so
// that its copies of the range decoders' state stay in registers: calls made the
// compilers keep that state, and the walk's other live values, in memory.
//  - PTZ_ALWAYS_INLINE, on every target: a binary decision, its model update and
//    the byte refill; a signed value and an Exp-Golomb value's first two decisions;
//    a tree symbol, a child list, a vertex's copies; a correction; the normal.  In
//    WebAssembly neither clang nor Binaryen inlined these on their own, and the
//    calls were most of a V8 profile.
//  - PTZ_INLINE, forced in native builds only: the rest of an Exp-Golomb value
//    (length 2 or more) and the walk's own pieces.  Forced in WebAssembly too, they
//    made one function so large that V8 ran it slower.
#define PTZ_ALWAYS_INLINE inline __attribute__((always_inline))
#ifdef __EMSCRIPTEN__
#define PTZ_INLINE inline
#else
#define PTZ_INLINE PTZ_ALWAYS_INLINE
#endif

namespace ptz {

struct Vec3i {
  int32_t x = 0, y = 0, z = 0;
};
struct Vec3d {
  double x = 0, y = 0, z = 0;
};

inline Vec3i operator+(Vec3i a, Vec3i b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3i operator-(Vec3i a, Vec3i b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3i operator-(Vec3i a) { return {-a.x, -a.y, -a.z}; }
inline bool operator==(Vec3i a, Vec3i b) { return a.x == b.x && a.y == b.y && a.z == b.z; }
inline bool is_zero(Vec3i a) { return a.x == 0 && a.y == 0 && a.z == 0; }
inline int64_t dot(Vec3i a, Vec3i b) { return int64_t(a.x) * b.x + int64_t(a.y) * b.y + int64_t(a.z) * b.z; }
inline int64_t norm2(Vec3i a) { return dot(a, a); }

// Bits needed to write v: 0 for 0, else the position of its top bit plus one.
inline int bit_length(uint64_t v) { return v ? 64 - __builtin_clzll(v) : 0; }

}  // namespace ptz
