#include "chunking.h"

#include <algorithm>

#include "container.h"

namespace ptz {

size_t slab_count(uint64_t n, uint64_t per_chunk) {
  return size_t(std::min<uint64_t>((n + per_chunk - 1) / per_chunk, kMaxChunks));
}

namespace {

// The axis along which the points spread furthest (the first of equals).
int longest_axis(const std::vector<Vec3i>& points) {
  Vec3i lo = points[0], hi = points[0];
  for (const Vec3i& p : points)
    for (int a = 0; a < 3; ++a) {
      (&lo.x)[a] = std::min((&lo.x)[a], (&p.x)[a]);
      (&hi.x)[a] = std::max((&hi.x)[a], (&p.x)[a]);
    }
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if ((&hi.x)[a] - (&lo.x)[a] > (&hi.x)[axis] - (&lo.x)[axis]) axis = a;
  return axis;
}

// The first coordinate along `axis` of slabs 1 .. count - 1: cut k starts at the
// smallest coordinate with at least k n / count of the n points below it.
std::vector<int32_t> cuts(const std::vector<Vec3i>& points, int axis, size_t count, int bits) {
  std::vector<uint64_t> below(size_t(1) << bits, 0);  // points with each coordinate, then below it
  for (const Vec3i& p : points) ++below[size_t((&p.x)[axis])];
  uint64_t sum = 0;
  for (uint64_t& b : below) {
    const uint64_t here = b;
    b = sum;
    sum += here;
  }
  const uint64_t n = points.size();
  std::vector<int32_t> cut;
  for (size_t k = 1, v = 0; k < count; ++k) {
    while (v < below.size() && below[v] * count < k * n) ++v;
    cut.push_back(int32_t(v));
  }
  return cut;
}

}  // namespace

std::vector<UniquePoints> split_into_slabs(const UniquePoints& u, size_t count, int bits) {
  const int axis = longest_axis(u.points);
  const std::vector<int32_t> cut = cuts(u.points, axis, count, bits);
  std::vector<UniquePoints> slabs(count);
  for (size_t i = 0; i < u.points.size(); ++i) {
    const int32_t c = (&u.points[i].x)[axis];
    UniquePoints& s = slabs[size_t(std::upper_bound(cut.begin(), cut.end(), c) - cut.begin())];
    s.points.push_back(u.points[i]);
    s.extra.push_back(u.extra[i]);
    s.has_duplicates = s.has_duplicates || u.extra[i] != 0;
  }
  slabs.erase(std::remove_if(slabs.begin(), slabs.end(), [](const UniquePoints& s) { return s.points.empty(); }),
              slabs.end());
  return slabs;
}

}  // namespace ptz
