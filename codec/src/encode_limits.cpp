#include "encode_limits.h"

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

// The bytes the encoding of `count` points needs, as EncodeOptions::max_memory
// counts them.
uint64_t encoder_memory(size_t count, const EncodeOptions& opt) {
  const uint64_t per_point = kEncoderBytesPerPoint + (opt.effort >= 2 ? kEffort2BytesPerPoint : 0);
  const uint64_t per_chunk = opt.chunk_points ? opt.chunk_points : kDefaultChunkPoints;
  const int bits_asked = opt.bits >= kMinBits && opt.bits <= kMaxBits ? opt.bits : kMinBits;  // make_grid checks it
  return uint64_t(count) * per_point + (count > per_chunk ? uint64_t(8) << bits_asked : 0);
}

}  // namespace

Status check_encode_request(const double* xyz, size_t count, const EncodeOptions& opt) {
  if (opt.coder != CoderChoice::automatic && opt.coder != CoderChoice::axial && opt.coder != CoderChoice::radial)
    return Status::error(StatusCode::invalid_argument, "unknown correction coder");
  if (opt.effort < 1 || opt.effort > 2) return Status::error(StatusCode::invalid_argument, "effort must be 1 or 2");
  if (count == 0) return Status::error(StatusCode::invalid_argument, "no points to encode");
  if (count >= UINT32_MAX)
    return Status::error(StatusCode::limit_exceeded, "too many points for one file (at most 4294967294)");
  if (!xyz) return Status::error(StatusCode::invalid_argument, "null point buffer");
  const uint64_t need = encoder_memory(count, opt);
  if (opt.max_memory && need > opt.max_memory)
    return Status::error(StatusCode::limit_exceeded, "too many points for the memory limit: encoding " +
                                                         std::to_string(count) + " points needs about " +
                                                         memory_text(need) + ", the limit is " +
                                                         memory_text(opt.max_memory));
  return Status::success();
}

}  // namespace ptz
