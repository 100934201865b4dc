// Small integer and double vector helpers shared by the stages.
#pragma once
#include <cmath>
#include <cstdint>

// Forcing functions inline.  The decoder's walk is meant to be one function, so
// that its copies of the range decoders' state stay in registers: calls made the
// compilers keep that state, and the walk's other live values, in memory.
//  - PTZ_ALWAYS_INLINE, on every target, for the small functions: one binary
//    decision, its model update, the byte refill, a signed integer, a tree symbol,
//    a child list, a vertex's copies.  In WebAssembly neither clang nor Binaryen
//    inlined decode_bit on their own, and its call was the largest item of a V8
//    profile; forced, Node decodes 3-8% faster than before (6 models, interleaved).
//  - PTZ_INLINE, for the larger per-point functions (an Exp-Golomb magnitude, a
//    correction, the normal), in native builds only (igea: 20.5 -> 16.0 ms with GCC, 21.9 -> 18.8 ms
//    with clang).  V8 ran WebAssembly forced this way up to 10% slower (one large
//    function), and the module was 29 KB bigger, so there the compiler chooses.
#define PTZ_ALWAYS_INLINE inline __attribute__((always_inline))
#ifdef __EMSCRIPTEN__
#define PTZ_INLINE inline
#else
#define PTZ_INLINE PTZ_ALWAYS_INLINE
#endif

namespace ptz {

struct Vec3i { int32_t x = 0, y = 0, z = 0; };
struct Vec3d { double x = 0, y = 0, z = 0; };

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
