#include "corrections.h"

#include <algorithm>
#include <cmath>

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

const std::vector<ShellTable::Entry>& ShellTable::shell(uint32_t r) {
  if (built_[r]) return shells_[r];
  std::vector<Entry>& out = shells_[r];
  const int64_t R = r;
  // |c|^2 in [lo, hi] is exactly "rounds to r".
  const int64_t lo = R == 0 ? 0 : R * R - R + 1, hi = R * R + R;
  for (int64_t x = -R; x <= R; ++x)
    for (int64_t y = -R; y <= R; ++y) {
      int64_t t = x * x + y * y;
      if (t > hi) continue;
      int64_t zlo2 = std::max<int64_t>(0, lo - t), zhi2 = hi - t;
      int64_t a = isqrt_floor(zlo2);
      if (a * a < zlo2) ++a;  // ceil
      int64_t b = isqrt_floor(zhi2);
      if (a > b) continue;
      for (int64_t z = -b; z <= -a; ++z) if (z != 0) out.push_back({int8_t(x), int8_t(y), int8_t(z)});
      if (a == 0) out.push_back({int8_t(x), int8_t(y), 0});
      for (int64_t z = std::max<int64_t>(a, 1); z <= b; ++z) out.push_back({int8_t(x), int8_t(y), int8_t(z)});
    }
  built_[r] = true;
  return out;
}

uint32_t ShellTable::index_of(Vec3i c, uint32_t r) {
  const auto& s = shell(r);
  auto less = [](const Entry& e, const Vec3i& v) {
    if (e.x != v.x) return e.x < v.x;
    if (e.y != v.y) return e.y < v.y;
    return e.z < v.z;
  };
  return uint32_t(std::lower_bound(s.begin(), s.end(), c, less) - s.begin());
}

void RadialCoder::encode(RangeEncoder& rc, Predictor p, Vec3i c) {
  uint32_t r = rounded_length(c);
  length_[p].encode(rc, r);
  if (r > uint32_t(kRadialMaxShell)) { escape_.encode(rc, p, c); return; }
  const auto& s = table_.shell(r);
  rc.encode_uniform(table_.index_of(c, r), uint32_t(s.size()));
}

Vec3i RadialCoder::decode(RangeDecoder& rc, Predictor p) {
  uint32_t r = length_[p].decode(rc);
  if (r > uint32_t(kRadialMaxShell)) {
    Vec3i c = escape_.decode(rc, p);
    if (rounded_length(c) != r) rc.invalid = true;
    return c;
  }
  const auto& s = table_.shell(r);
  const ShellTable::Entry& e = s[rc.decode_uniform(uint32_t(s.size()))];
  return Vec3i{e.x, e.y, e.z};
}

}  // namespace ptz
