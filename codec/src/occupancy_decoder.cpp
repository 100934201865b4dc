#include "occupancy_decoder.h"

#include "chunk_models.h"
#include "occupancy_walk.h"

namespace ptz {

using namespace occupancy;

Status decode_occupancy(const uint8_t* data, size_t size, int bits, uint64_t unique_points, uint64_t memory,
                        std::vector<uint32_t>& q) {
  if (bits < kMinBits || bits > kMaxBits || unique_points == 0 || unique_points > (uint64_t(1) << 31))
    return Status::error(StatusCode::corrupt, "corrupt stream: occupancy chunk of impossible size");
  const size_t start = q.size();
  Walk<DecodingRc> walk(DecodingRc{RangeDecoder(data, size)}, bits, unique_points);
  Status s = walk.run(memory, q, nullptr);
  q.resize(s.ok() ? start + 3 * size_t(unique_points) : start);
  return s;
}

Status decode_occupancy_chunk(const ChunkEntry& chunk, const uint8_t* payload, int bits, std::vector<uint32_t>& q,
                              uint64_t memory) {
  if (chunk.geometry_bytes != 0)
    return Status::error(StatusCode::corrupt, "corrupt chunk: an occupancy chunk's stream 1 is not empty");
  const size_t start = q.size();
  const uint64_t unique = chunk.unique_points;
  if (Status s = decode_occupancy(payload, chunk.tree_bytes, bits, unique, memory, q); !s.ok()) return s;
  if (chunk.points == unique) return Status::success();
  // Each vertex's copies, then the vertices spread out from the last, each with
  // its copies after it (in place: a vertex never moves before where it was).
  auto corrupt = [&](const char* what) {
    q.resize(start);
    return Status::error(StatusCode::corrupt, what);
  };
  if (unique * sizeof(uint32_t) > memory)
    return Status::error(StatusCode::limit_exceeded, "decoding would need more memory than the limit");
  std::vector<uint32_t> extra(static_cast<size_t>(unique));
  RangeDecoder dup(payload + chunk.tree_bytes, chunk.duplicate_bytes);
  UIntModel models[3];
  uint32_t prev = 0;
  uint64_t points = unique;
  for (uint32_t& e : extra) {
    e = models[ChunkModels::duplicate_context(prev)].decode(dup);
    prev = e;
    if (e > chunk.points - points) return corrupt("corrupt stream: too many duplicate points");
    points += e;
  }
  if (dup.failed()) return corrupt("corrupt or truncated stream");
  if (points != chunk.points) return corrupt("corrupt stream: point count does not match the header");
  q.resize(start + 3 * size_t(points));
  uint32_t* v = q.data() + start;
  size_t to = 3 * size_t(points);
  for (size_t i = size_t(unique); i-- > 0;) {
    const uint32_t x = v[3 * i], y = v[3 * i + 1], z = v[3 * i + 2];
    for (uint32_t c = 0; c <= extra[i]; ++c) {
      v[--to] = z;
      v[--to] = y;
      v[--to] = x;
    }
  }
  return Status::success();
}

}  // namespace ptz
