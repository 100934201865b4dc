#include "corrections.h"

#include <algorithm>
#include <cmath>
#include <mutex>

namespace ptz {
namespace {
int64_t isqrt_floor(int64_t v) {
  if (v <= 0) return 0;
  int64_t r = int64_t(std::sqrt(double(v)));
  while (r * r > v) --r;
  while ((r + 1) * (r + 1) <= v) ++r;
  return r;
}
}  // namespace

uint32_t rounded_length(Vec3i c) {
  int64_t s = norm2(c);
  int64_t r = isqrt_floor(s);
  // s in [r^2, (r+1)^2): it rounds up when s >= (r + 1/2)^2, i.e. s > r^2 + r.
  if (s > r * r + r) ++r;
  return uint32_t(r);
}

namespace shells {
namespace {
std::array<std::vector<Entry>, kRadialMaxShell + 1> g_shells;
std::array<std::once_flag, kRadialMaxShell + 1> g_built;

// floor(sqrt(v)) for every v a shell can ask about (v <= 2 * 64^2 + 64).
constexpr int kMaxSquare = kRadialMaxShell * kRadialMaxShell + kRadialMaxShell;
const std::array<uint8_t, kMaxSquare + 1>& small_sqrt() {
  static const std::array<uint8_t, kMaxSquare + 1> table = [] {
    std::array<uint8_t, kMaxSquare + 1> t{};
    for (int v = 0, r = 0; v <= kMaxSquare; ++v) {
      while ((r + 1) * (r + 1) <= v) ++r;
      t[v] = uint8_t(r);
    }
    return t;
  }();
  return table;
}

// The column (x, y) of shell r: its vectors' z run over [-b, -a] and [a, b] (one run
// [-b, b] when a is 0), or none when a > b.  |c|^2 in [lo, hi] is exactly "rounds
// to r".
struct Column {
  int a, b;
};
Column column(int R, int x, int y) {
  const auto& isqrt = small_sqrt();
  const int lo = R == 0 ? 0 : R * R - R + 1, hi = R * R + R;
  const int t = x * x + y * y;
  if (t > hi) return {1, 0};
  const int zlo2 = lo > t ? lo - t : 0, zhi2 = hi - t;
  int a = isqrt[zlo2];
  if (a * a < zlo2) ++a;  // ceil
  return {a, isqrt[zhi2]};
}
int column_size(Column c) { return c.a > c.b ? 0 : c.a == 0 ? 2 * c.b + 1 : 2 * (c.b - c.a + 1); }

void build(uint32_t r) {
  std::vector<Entry>& out = g_shells[r];
  out.reserve(size_t(12.6 * r * r * 1.05) + 8);  // about 4 pi r^2 vectors
  const int R = int(r);
  for (int x = -R; x <= R; ++x)
    for (int y = -R; y <= R; ++y) {
      const auto [a, b] = column(R, x, y);
      if (a > b) continue;
      for (int z = -b; z <= -a; ++z)
        if (z != 0) out.push_back({int8_t(x), int8_t(y), int8_t(z)});
      if (a == 0) out.push_back({int8_t(x), int8_t(y), 0});
      for (int z = a > 1 ? a : 1; z <= b; ++z) out.push_back({int8_t(x), int8_t(y), int8_t(z)});
    }
}

// The encoder's directory of shell r: the place in the table of each column's first
// vector, columns in (x, y) order, and the shell's size after the last.  (2r + 1)^2
// + 1 counts: under half the table's memory for all 65 shells, and several times
// quicker to build, so the encoder never builds the table itself (on a small cloud
// that took a large share of the whole encoding).
std::array<std::vector<uint32_t>, kRadialMaxShell + 1> g_directory;
std::array<std::once_flag, kRadialMaxShell + 1> g_directory_built;

void build_directory(uint32_t r) {
  const int R = int(r), side = 2 * R + 1;
  std::vector<uint32_t>& d = g_directory[r];
  d.resize(size_t(side) * size_t(side) + 1);
  uint32_t at = 0;
  for (int x = -R; x <= R; ++x)
    for (int y = -R; y <= R; ++y) {
      d[size_t(x + R) * size_t(side) + size_t(y + R)] = at;
      at += uint32_t(column_size(column(R, x, y)));
    }
  d.back() = at;
}

const std::vector<uint32_t>& directory(uint32_t r) {
  std::call_once(g_directory_built[r], build_directory, r);
  return g_directory[r];
}
}  // namespace

const std::vector<Entry>& shell(uint32_t r) {
  std::call_once(g_built[r], build, r);
  return g_shells[r];
}

uint32_t size(uint32_t r) { return directory(r).back(); }

uint32_t index_of(Vec3i c, uint32_t r) {
  const int R = int(r), side = 2 * R + 1;
  const uint32_t first = directory(r)[size_t(c.x + R) * size_t(side) + size_t(c.y + R)];
  const auto [a, b] = column(R, c.x, c.y);
  // The column lists z = -b .. -a, then a .. b (one run from -b when a is 0).
  if (c.z < 0 || a == 0) return first + uint32_t(c.z + b);
  return first + uint32_t(b - a + 1) + uint32_t(c.z - a);
}
}  // namespace shells

void AxialCoder::encode(RangeEncoder& rc, const CorrectionContext& ctx, Vec3i c) {
  const frame::AxisFrame f = rich_ ? frame::axis_frame(ctx) : frame::kGridAxes;
  uint8_t cls = rich_ ? ctx.parent_class : 0;
  uint64_t sum = 0;
  for (int k = 0; k < 3; ++k) {
    int32_t v = frame::component(c, f.axis[k]) * f.sign[k];
    model_[ctx.predictor][k][cls].encode(rc, v);
    sum += frame::magnitude(v);
    cls = rich_ ? magnitude_class(sum) : 0;
  }
}

void RadialCoder::encode(RangeEncoder& rc, const CorrectionContext& ctx, Vec3i c) {
  uint32_t r = rounded_length(c);
  length_[ctx.predictor][rich_ ? ctx.parent_class : 0].encode(rc, r);
  if (r > uint32_t(kRadialMaxShell)) {
    escape_.encode(rc, ctx, c);
    return;
  }
  rc.encode_uniform(shells::index_of(c, r), shells::size(r));
}

}  // namespace ptz
