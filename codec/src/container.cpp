#include "container.h"

#include <cmath>
#include <cstring>

#include "byte_io.h"
#include "checksum.h"

namespace ptz {

void write_container(const Header& h, uint16_t flags, const std::vector<ChunkEntry>& chunks,
                     const std::vector<std::vector<uint8_t>>& streams, std::vector<uint8_t>& out) {
  out.clear();
  ByteWriter w(out);
  w.bytes(kMagic, 4);
  w.u8(uint8_t(kFormatMajor));
  w.u8(uint8_t(kFormatMinor));
  w.u16(flags);
  w.u64(h.points);
  w.u8(uint8_t(h.bits));
  w.u8(uint8_t(h.coder));
  w.u8(0);  // attribute count: positions only in v1
  w.u8(uint8_t(h.contexts));
  w.u32(uint32_t(chunks.size()));
  for (double o : h.origin) w.f64(o);
  w.f64(h.step);
  while (w.size() < kFileHeaderBytes) w.u8(0);  // reserved
  for (const ChunkEntry& c : chunks) {
    w.u64(c.points);
    w.u64(c.unique_points);
    w.u32(c.parts);
    w.f32(c.max_L);
    w.u32(c.tree_bytes);
    w.u32(c.geometry_bytes);
    w.u32(c.duplicate_bytes);
    w.u32(0);  // reserved
  }
  for (const auto& s : streams) w.bytes(s.data(), s.size());
  w.u32(crc32(out.data(), out.size()));
}

// A failed checksum, said as a truncation where the chunk table (if it is all there)
// gives the streams more bytes than the file holds: a download or copy cut short is
// the commonest way to get a bad file, and "checksum mismatch" does not say so.
static Status checksum_error(const uint8_t* data, size_t size, uint32_t nchunks) {
  const Status corrupt = Status::error(StatusCode::corrupt, "corrupt .ptz file (checksum mismatch)");
  if (nchunks == 0 || nchunks > kMaxChunks) return corrupt;
  const uint64_t table_end = kFileHeaderBytes + uint64_t(nchunks) * kChunkEntryBytes;
  if (table_end > size) return corrupt;
  uint64_t expected = table_end + kChecksumBytes;
  ByteReader t(data + kFileHeaderBytes, size_t(table_end - kFileHeaderBytes));
  for (uint32_t i = 0; i < nchunks; ++i) {
    t.take(24);                                                      // points, unique points, parts, L
    for (int stream = 0; stream < 3; ++stream) expected += t.u32();  // tree, geometry, duplicate bytes
    t.u32();
  }
  if (t.failed || expected <= size) return corrupt;
  return Status::error(StatusCode::corrupt, "truncated .ptz file: " + std::to_string(size) + " of " +
                                                std::to_string(expected) + " bytes (cut short in download or copy?)");
}

Status read_container(const uint8_t* data, size_t size, FileLayout& L) {
  if (size == 0) return Status::error(StatusCode::corrupt, "empty input: not a .ptz file");
  if (!data) return Status::error(StatusCode::invalid_argument, "null data with a non-zero size");
  if (size < 4 || std::memcmp(data, kMagic, 4) != 0)
    return Status::error(StatusCode::corrupt, "not a .ptz file (bad magic)");
  ByteReader r(data, size);
  r.take(4);
  Header& h = L.header;
  h.version = r.u8();
  int minor = r.u8();
  (void)minor;  // minor versions only add meaning to reserved fields
  L.flags = r.u16();
  h.points = r.u64();
  h.bits = r.u8();
  uint8_t coder = r.u8();
  uint8_t attributes = r.u8();
  uint8_t contexts = r.u8();
  uint32_t nchunks = r.u32();
  for (double& o : h.origin) o = r.f64();
  h.step = r.f64();
  if (r.failed || size < kFileHeaderBytes + kChecksumBytes)
    return Status::error(StatusCode::corrupt, "truncated .ptz header");
  if (h.version != kFormatMajor)
    return Status::error(StatusCode::unsupported, "unsupported .ptz version " + std::to_string(h.version) +
                                                      " (this decoder reads version " + std::to_string(kFormatMajor) +
                                                      ")");
  uint32_t stored = uint32_t(data[size - 4]) | uint32_t(data[size - 3]) << 8 | uint32_t(data[size - 2]) << 16 |
                    uint32_t(data[size - 1]) << 24;
  if (crc32(data, size - 4) != stored) return checksum_error(data, size, nchunks);
  if (h.bits < kMinBits || h.bits > kMaxBits)
    return Status::error(StatusCode::corrupt, "corrupt header: bits out of range");
  if (coder > 1) return Status::error(StatusCode::corrupt, "corrupt header: unknown correction coder");
  h.coder = Coder(coder);
  if (contexts > 1) return Status::error(StatusCode::corrupt, "corrupt header: unknown context set");
  h.contexts = ContextSet(contexts);
  if (attributes != 0)
    return Status::error(StatusCode::unsupported,
                         "unsupported: this decoder reads positions only (file has attributes)");
  for (double o : h.origin)
    if (!std::isfinite(o)) return Status::error(StatusCode::corrupt, "corrupt header: origin is not finite");
  if (!std::isfinite(h.step) || !(h.step > 0))
    return Status::error(StatusCode::corrupt, "corrupt header: step is not positive");
  if (nchunks == 0 || nchunks > kMaxChunks)
    return Status::error(StatusCode::corrupt, "corrupt header: bad chunk count");
  size_t body = size - kFileHeaderBytes - kChecksumBytes;
  if (uint64_t(nchunks) * kChunkEntryBytes > body)
    return Status::error(StatusCode::corrupt, "truncated .ptz file (chunk table)");
  ByteReader t(data + kFileHeaderBytes, body);
  L.chunks.assign(nchunks, {});
  uint64_t points = 0, unique = 0, parts = 0, payload = 0;
  h.max_L = 0;
  h.tree_bytes = h.geometry_bytes = h.duplicate_bytes = 0;
  for (ChunkEntry& c : L.chunks) {
    c.points = t.u64();
    c.unique_points = t.u64();
    c.parts = t.u32();
    c.max_L = t.f32();
    c.tree_bytes = t.u32();
    c.geometry_bytes = t.u32();
    c.duplicate_bytes = t.u32();
    t.u32();
    if (c.points == 0) return Status::error(StatusCode::corrupt, "corrupt chunk table: empty chunk");
    if (c.unique_points > c.points || c.parts > c.unique_points || !c.parts)
      return Status::error(StatusCode::corrupt, "corrupt chunk table: inconsistent point counts");
    if (c.points > c.unique_points && !(L.flags & kFlagDuplicates))
      return Status::error(StatusCode::corrupt, "corrupt chunk table: duplicates without a duplicate stream");
    points += c.points;
    unique += c.unique_points;
    parts += c.parts;
    payload += c.stream_bytes();
    h.max_L = c.max_L > h.max_L ? c.max_L : h.max_L;
    h.tree_bytes += c.tree_bytes;
    h.geometry_bytes += c.geometry_bytes;
    h.duplicate_bytes += c.duplicate_bytes;
    if (points < c.points) return Status::error(StatusCode::corrupt, "corrupt chunk table: point count overflows");
  }
  if (points != h.points) return Status::error(StatusCode::corrupt, "corrupt header: chunk point counts do not add up");
  L.payload_offset = kFileHeaderBytes + size_t(nchunks) * kChunkEntryBytes;
  if (payload != size - L.payload_offset - kChecksumBytes)
    return Status::error(StatusCode::corrupt, "corrupt .ptz file: stream sizes do not match the file size");
  h.unique_points = unique;
  h.parts = parts;
  h.chunks = nchunks;
  h.file_bytes = size;
  return Status::success();
}

}  // namespace ptz
