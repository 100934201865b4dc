// Small integer and double vector helpers shared by the stages.
#pragma once
#include <cmath>
#include <cstdint>

// Forces a function inline in native builds.  The decoder's per-point and
// per-decision functions use it so that its walk is one function: there its copies
// of the range decoders' state stay in registers, where calls made GCC keep that
// state, and the walk's other live values, in memory (igea: 20.5 -> 16.0 ms with
// GCC, 21.9 -> 18.8 ms with clang).  WebAssembly is left to the compiler's own
// choice: V8 ran the forced build up to 10% slower (one large function), and it
// made the module 29 KB bigger.
#ifdef __EMSCRIPTEN__
#define PTZ_INLINE inline
#else
#define PTZ_INLINE inline __attribute__((always_inline))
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
