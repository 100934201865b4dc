#include "encode_limits.h"

#include <algorithm>
#include <string>

#include "chunking.h"

namespace ptz {
namespace {

// "640 bytes", "12 KiB", "35 MiB": rounded up, so a need never reads as the limit.
std::string memory_text(uint64_t bytes) {
  if (bytes < 1024) return std::to_string(bytes) + " bytes";
  if (bytes < (uint64_t(1) << 20)) return std::to_string((bytes + 1023) >> 10) + " KiB";
  return std::to_string((bytes + (uint64_t(1) << 20) - 1) >> 20) + " MiB";
}

uint64_t add(uint64_t a, uint64_t b) { return a > UINT64_MAX - b ? UINT64_MAX : a + b; }
uint64_t mul(uint64_t a, uint64_t b) { return b && a > UINT64_MAX / b ? UINT64_MAX : a * b; }

Status too_much(uint64_t count, uint64_t unique, uint64_t need, const EncodeOptions& opt) {
  std::string what = "encoding " + std::to_string(count) + " points";
  if (unique && unique < count) what += " (" + std::to_string(unique) + " distinct)";
  return Status::error(StatusCode::limit_exceeded, "too many points for the memory limit: " + what + " needs about " +
                                                       memory_text(need) + ", the limit is " +
                                                       memory_text(opt.max_memory));
}

}  // namespace

uint64_t encoder_memory(uint64_t count, uint64_t unique, const EncodeOptions& opt) {
  // Quantising: the grid coordinates of every point and the unique points (at most
  // all of them before the merge).
  const uint64_t quantize = mul(count, kQuantizeBytesPerPoint + kUniqueBytesPerPoint);
  if (unique == 0) return add(opt.memory_in_use, quantize);
  const uint64_t per_chunk = opt.chunk_points ? opt.chunk_points : kDefaultChunkPoints;
  const uint64_t per_point = kChunkBytesPerPoint + (opt.effort >= 2 ? kEffort2BytesPerPoint : 0);
  uint64_t chunks = 1, chunk = unique, at_once = 1, cut_table = 0, slabs = 0;
  if (unique > per_chunk) {
    // The first chunk alone, then the others side by side on opt.threads threads,
    // the slabs they come from held beside the unique points.
    chunks = slab_count(unique, per_chunk);
    chunk = (unique + chunks - 1) / chunks;
    at_once = std::max<uint64_t>(1, std::min<uint64_t>(uint64_t(std::max(opt.threads, 1)), chunks - 1));
    const int bits = opt.bits >= kMinBits && opt.bits <= kMaxBits ? opt.bits : kMinBits;  // make_grid checks it
    cut_table = uint64_t(8) << bits;
    slabs = mul(unique, kUniqueBytesPerPoint);
  }
  const uint64_t chunking = add(add(slabs, mul(unique, kUniqueBytesPerPoint)), cut_table);
  const uint64_t encoding = add(mul(unique, kUniqueBytesPerPoint), mul(mul(chunk, at_once), per_point));
  return add(opt.memory_in_use, std::max({quantize, chunking, encoding}));
}

Status check_encode_request(const double* xyz, size_t count, const EncodeOptions& opt) {
  if (opt.coder != CoderChoice::automatic && opt.coder != CoderChoice::axial && opt.coder != CoderChoice::radial)
    return Status::error(StatusCode::invalid_argument, "unknown correction coder");
  if (opt.geometry != GeometryChoice::automatic && opt.geometry != GeometryChoice::tree &&
      opt.geometry != GeometryChoice::occupancy)
    return Status::error(StatusCode::invalid_argument, "unknown geometry coder");
  if (opt.effort < 1 || opt.effort > 2) return Status::error(StatusCode::invalid_argument, "effort must be 1 or 2");
  if (count == 0) return Status::error(StatusCode::invalid_argument, "no points to encode");
  if (count >= UINT32_MAX)
    return Status::error(StatusCode::limit_exceeded, "too many points for one file (at most 4294967294)");
  if (!xyz) return Status::error(StatusCode::invalid_argument, "null point buffer");
  // The whole encoding as if no point were a duplicate would refuse clouds that fit;
  // quantising alone is checked here, the rest once the distinct points are known.
  if (const uint64_t need = encoder_memory(count, 0, opt); opt.max_memory && need > opt.max_memory)
    return too_much(count, 0, need, opt);
  return Status::success();
}

Status check_encode_memory(uint64_t count, uint64_t unique, const EncodeOptions& opt) {
  if (const uint64_t need = encoder_memory(count, unique, opt); opt.max_memory && need > opt.max_memory)
    return too_much(count, unique, need, opt);
  return Status::success();
}

}  // namespace ptz
