#include "occupancy_encoder.h"

#include <algorithm>

#include "chunk_models.h"
#include "occupancy_walk.h"

namespace ptz {
namespace {

using namespace occupancy;

// Bits 0..20 of v spread to every third bit.
inline uint64_t spread3(uint32_t v) {
  uint64_t x = v & 0x1FFFFF;
  x = (x | x << 32) & 0x1F00000000FFFFull;
  x = (x | x << 16) & 0x1F0000FF0000FFull;
  x = (x | x << 8) & 0x100F00F00F00F00Full;
  x = (x | x << 4) & 0x10C30C30C30C30C3ull;
  x = (x | x << 2) & 0x1249249249249249ull;
  return x;
}

}  // namespace

// The Morton codes of `points`: at each level from the top, x << 2 | y << 1 | z of
// the bit that level adds, the child index the walk uses.  False if a point is off
// the grid.
bool morton_codes(const std::vector<Vec3i>& points, int bits, std::vector<uint64_t>& codes) {
  codes.resize(points.size());
  const int32_t limit = int32_t(1) << bits;
  for (size_t i = 0; i < points.size(); ++i) {
    const Vec3i& p = points[i];
    if (p.x < 0 || p.y < 0 || p.z < 0 || p.x >= limit || p.y >= limit || p.z >= limit) return false;
    codes[i] = spread3(uint32_t(p.x)) << 2 | spread3(uint32_t(p.y)) << 1 | spread3(uint32_t(p.z));
  }
  return true;
}

Status encode_occupancy(const std::vector<Vec3i>& points, int bits, std::vector<uint8_t>& out) {
  out.clear();
  if (bits < kMinBits || bits > kMaxBits || points.empty())
    return Status::error(StatusCode::invalid_argument, "occupancy coder: bits out of range or no points");
  std::vector<uint64_t> codes;
  if (!morton_codes(points, bits, codes))
    return Status::error(StatusCode::invalid_argument, "occupancy coder: point outside the grid");
  std::sort(codes.begin(), codes.end());
  if (std::adjacent_find(codes.begin(), codes.end()) != codes.end())
    return Status::error(StatusCode::invalid_argument, "occupancy coder: points are not unique");
  std::vector<uint32_t> leaves;
  RangeEncoder rc(out);
  Walk<EncodingRc> walk(EncodingRc{&rc}, bits, points.size());
  Status s = walk.run(UINT64_MAX, leaves, &codes);
  if (s.ok())
    rc.finish();
  else
    out.clear();
  return s;
}

Status write_occupancy_chunk(const UniquePoints& u, int bits, std::vector<std::vector<uint8_t>>& streams) {
  streams.assign(3, {});
  if (Status s = encode_occupancy(u.points, bits, streams[0]); !s.ok()) return s;
  if (!u.has_duplicates) return Status::success();
  // The duplicate counts in the decoder's vertex order, the points' Morton order.
  std::vector<uint64_t> codes;
  morton_codes(u.points, bits, codes);
  std::vector<uint32_t> order(u.points.size());
  for (uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return codes[a] < codes[b]; });
  RangeEncoder dup(streams[2]);
  UIntModel models[3];
  uint32_t prev = 0;
  for (uint32_t i : order) {
    models[ChunkModels::duplicate_context(prev)].encode(dup, u.extra[i]);
    prev = u.extra[i];
  }
  dup.finish();
  return Status::success();
}

}  // namespace ptz
