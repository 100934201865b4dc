// libFuzzer target for the encoder: whatever cloud and options it is given, an
// encode either fails with a message or gives a file that decodes to exactly the
// quantised points (build and run: scripts/fuzz.sh).
//
// The first three bytes choose the options and how the rest becomes points:
//   byte 0: bits per coordinate, 4 to 21 (byte 0 mod 18), and the geometry coder
//           (byte 0 / 18 mod 3: automatic, tree, occupancy);
//   byte 1: coder (axial, radial, automatic), effort (1, 2), encoder threads (1, 2),
//           and small chunks (so that clouds of a few hundred points are cut into
//           slabs too, which the default of a million points never does here);
//   byte 2: the points: int8 or int16 triples (grid-like clouds, duplicates, lines
//           and planes come easily), int8 steps of a walk (curves and sheets), or
//           raw doubles (anything, NaN, infinities and extreme ranges included),
//           and a power-of-two scale, so that tiny and huge extents are covered
//           (make_corpus --roundtrip writes its seeds in this layout).
// Checked (a broken promise is a crash, __builtin_trap, so libFuzzer keeps it):
//   * a failed encode says why, and only for input the API rejects: no points,
//     a non-finite coordinate, or a box too large or too small to quantise;
//   * a file decodes, on one thread and on three, to the same points, whose
//     multiset is the input's quantised with the header's origin and step;
//   * the header agrees with what the encoder reported (points, unique points,
//     chunks) and with the file's size.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "ptz/ptz.h"

namespace {

[[noreturn]] void fail() { __builtin_trap(); }

using Grid = std::vector<std::array<uint32_t, 3>>;

std::vector<double> points_from(const uint8_t* d, size_t n, int mode, int scale_exp) {
  std::vector<double> p;
  const double scale = std::ldexp(1.0, scale_exp);
  switch (mode) {
    case 0:  // int8 triples
      for (size_t i = 0; i + 3 <= n; i += 3)
        for (int a = 0; a < 3; ++a) p.push_back(double(int8_t(d[i + a])) * scale);
      break;
    case 1:  // int16 triples
      for (size_t i = 0; i + 6 <= n; i += 6)
        for (int a = 0; a < 3; ++a)
          p.push_back(double(int16_t(uint16_t(d[i + 2 * a] | d[i + 2 * a + 1] << 8))) * scale);
      break;
    case 2: {  // a walk of int8 steps
      double at[3] = {0, 0, 0};
      for (size_t i = 0; i + 3 <= n; i += 3)
        for (int a = 0; a < 3; ++a) {
          at[a] += double(int8_t(d[i + a]) / 16);  // mostly 0 and small steps
          p.push_back(at[a] * scale);
        }
      break;
    }
    default:  // raw doubles
      for (size_t i = 0; i + 24 <= n; i += 24)
        for (int a = 0; a < 3; ++a) {
          double v;
          std::memcpy(&v, d + i + 8 * a, 8);
          p.push_back(v);
        }
      break;
  }
  return p;
}

// Why the API may refuse a cloud; anything else is a defect.
bool refusal_expected(const std::vector<double>& p, int bits) {
  if (p.empty()) return true;
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < p.size(); ++i) {
    if (!std::isfinite(p[i])) return true;
    lo[i % 3] = std::min(lo[i % 3], p[i]);
    hi[i % 3] = std::max(hi[i % 3], p[i]);
  }
  double extent = 0;
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(hi[a] - lo[a])) return true;
    extent = std::max(extent, hi[a] - lo[a]);
  }
  const double step = extent > 0 ? extent / double((1u << bits) - 1) : 1.0;
  return !(step >= 1e-300);
}

Grid expected_grid(const std::vector<double>& p, const ptz::Header& h) {
  Grid v;
  const double maxq = double((1u << h.bits) - 1);
  for (size_t i = 0; i < p.size(); i += 3) {
    std::array<uint32_t, 3> q;
    for (int a = 0; a < 3; ++a) {
      const double t = std::floor((p[i + a] - h.origin[a]) / h.step + 0.5);
      q[a] = uint32_t(std::min(std::max(t, 0.0), maxq));
    }
    v.push_back(q);
  }
  std::sort(v.begin(), v.end());
  return v;
}

Grid decoded_grid(const ptz::Cloud& c) {
  Grid v;
  for (size_t i = 0; i + 3 <= c.q.size(); i += 3) v.push_back({c.q[i], c.q[i + 1], c.q[i + 2]});
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 3) return 0;
  ptz::EncodeOptions o;
  o.bits = ptz::kMinBits + data[0] % (ptz::kMaxBits - ptz::kMinBits + 1);
  const int geometry = (data[0] / (ptz::kMaxBits - ptz::kMinBits + 1)) % 3;
  o.geometry = geometry == 1   ? ptz::GeometryChoice::tree
               : geometry == 2 ? ptz::GeometryChoice::occupancy
                               : ptz::GeometryChoice::automatic;
  const uint8_t b = data[1];
  o.coder = b % 3 == 0 ? ptz::CoderChoice::axial : b % 3 == 1 ? ptz::CoderChoice::radial : ptz::CoderChoice::automatic;
  o.effort = (b >> 2) & 1 ? 2 : 1;
  o.threads = (b >> 3) & 1 ? 2 : 1;
  if ((b >> 4) & 1) o.chunk_points = 1 + (b >> 5) * 40;              // 1 to 281 points per chunk
  const int mode = data[2] & 3, scale_exp = int(data[2] >> 2) - 32;  // 2^-32 .. 2^31
  const std::vector<double> p = points_from(data + 3, size - 3, mode, scale_exp);
  const size_t count = p.size() / 3;

  std::vector<uint8_t> file;
  ptz::EncodeStats st;
  const ptz::Status s = ptz::encode(p.data(), count, o, file, &st);
  if (!s.ok()) {
    if (s.message.empty() || !refusal_expected(p, o.bits)) fail();
    return 0;
  }
  if (refusal_expected(p, o.bits)) fail();

  ptz::Cloud one, three;
  ptz::DecodeLimits parallel;
  parallel.threads = 3;
  if (!ptz::decode(file.data(), file.size(), one).ok()) fail();
  if (!ptz::decode(file.data(), file.size(), three, parallel).ok()) fail();
  if (one.q != three.q) fail();
  const ptz::Header& h = one.header;
  if (h.points != count || st.points != count || h.unique_points != st.unique_points) fail();
  if (h.chunks != st.chunks || h.file_bytes != file.size() || st.total_bytes != file.size()) fail();
  bool has_tree = false;
  for (size_t i = 0; i < h.chunk_table.size(); ++i) {
    const ptz::GeometryCoder c = h.chunk_table[i].coder;
    if (i >= st.chunk_coders.size() || st.chunk_coders[i] != c) fail();
    if ((o.geometry == ptz::GeometryChoice::tree && c != ptz::GeometryCoder::tree) ||
        (o.geometry == ptz::GeometryChoice::occupancy && c != ptz::GeometryCoder::occupancy))
      fail();
    has_tree = has_tree || c == ptz::GeometryCoder::tree;
  }
  if (has_tree && o.coder != ptz::CoderChoice::automatic &&
      (h.coder == ptz::Coder::axial) != (o.coder == ptz::CoderChoice::axial))
    fail();
  if (decoded_grid(one) != expected_grid(p, h)) fail();
  return 0;
}
