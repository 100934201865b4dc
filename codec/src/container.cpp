#include "container.h"

#include <cmath>
#include <cstdint>
#include <cstring>

#include "byte_io.h"
#include "checksum.h"

namespace ptz {

namespace {

Status corrupt(std::string message) { return Status::error(StatusCode::corrupt, std::move(message)); }

uint32_t read_u32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

void write_u32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = uint8_t(v >> (8 * i));
}

// prefix_crc: the header but for its last 8 bytes, then both tables.
uint32_t prefix_crc(const uint8_t* data, size_t end) {
  return crc32(data + kFileHeaderBytes, end - kFileHeaderBytes, crc32(data, kPrefixCrcOffset));
}

void write_header(const Header& h, uint16_t flags, uint32_t chunks, ByteWriter& w) {
  w.bytes(kMagic, 4);
  w.u8(uint8_t(kFormatMajor));
  w.u8(uint8_t(kFormatMinor));
  w.u16(flags);
  w.u64(h.points);
  w.u8(uint8_t(h.bits));
  w.u8(uint8_t(h.coder));
  w.u8(uint8_t(h.attributes.size()));
  w.u8(uint8_t(h.contexts));
  w.u32(chunks);
  for (double o : h.origin) w.f64(o);
  w.f64(h.step);
  while (w.size() < kFileHeaderBytes) w.u8(0);  // prefix_crc, set once the tables are written; reserved
}

void write_attribute_table(const std::vector<AttributeInfo>& attributes, ByteWriter& w) {
  for (const AttributeInfo& a : attributes) {
    w.u8(uint8_t(a.kind));
    w.u8(uint8_t(a.components));
    w.u8(uint8_t(a.bits));
    w.u8(a.coding);
    w.u16(a.parameter);
    w.u8(a.space);
    w.u8(0);
  }
}

void write_chunk_entry(const ChunkEntry& c, size_t attributes, ByteWriter& w) {
  w.u64(c.points);
  w.u64(c.unique_points);
  w.u32(c.parts);
  w.f32(c.max_L);
  w.u32(c.tree_bytes);
  w.u32(c.geometry_bytes);
  w.u32(c.duplicate_bytes);
  w.u32(c.crc);
  for (size_t k = 0; k < attributes; ++k) w.u32(c.attribute_bytes[k]);
}

// The header's fields as stored, before they are checked.
struct RawHeader {
  uint8_t coder = 0, attributes = 0, contexts = 0;
  uint32_t chunks = 0;
};

// Magic and major version: what every other rule depends on.
Status check_identity(const uint8_t* data, size_t size) {
  if (size == 0) return corrupt("empty input: not a .ptz file");
  if (!data) return Status::error(StatusCode::invalid_argument, "null data with a non-zero size");
  if (size < 4 || std::memcmp(data, kMagic, 4) != 0) return corrupt("not a .ptz file (bad magic)");
  if (size < 5) return corrupt("truncated .ptz header");
  if (data[4] != kFormatMajor)
    return Status::error(StatusCode::unsupported, "unsupported .ptz version " + std::to_string(data[4]) +
                                                      " (this decoder reads version " + std::to_string(kFormatMajor) +
                                                      ")");
  return Status::success();
}

// The fixed header, `data` holding at least kFileHeaderBytes.
RawHeader parse_header(const uint8_t* data, FileLayout& L) {
  ByteReader r(data, kFileHeaderBytes);
  r.take(4);
  Header& h = L.header;
  h.version = r.u8();
  L.minor = h.version_minor = r.u8();
  L.flags = r.u16();
  h.points = r.u64();
  h.bits = r.u8();
  RawHeader raw;
  raw.coder = r.u8();
  raw.attributes = r.u8();
  raw.contexts = r.u8();
  raw.chunks = r.u32();
  for (double& o : h.origin) o = r.f64();
  h.step = r.f64();
  return raw;
}

Status check_header(const RawHeader& raw, Header& h) {
  if (raw.attributes != 0 && h.version_minor == 0)
    return corrupt("corrupt header: attributes in a file of version 1.0");
  if (h.bits < kMinBits || h.bits > kMaxBits) return corrupt("corrupt header: bits out of range");
  if (raw.coder > 1) return corrupt("corrupt header: unknown correction coder");
  h.coder = Coder(raw.coder);
  if (raw.contexts > 1) return corrupt("corrupt header: unknown context set");
  h.contexts = ContextSet(raw.contexts);
  if (raw.attributes > kMaxAttributes) return corrupt("corrupt header: more than 8 attributes");
  for (double o : h.origin)
    if (!std::isfinite(o)) return corrupt("corrupt header: origin is not finite");
  if (!std::isfinite(h.step) || !(h.step > 0)) return corrupt("corrupt header: step is not positive");
  const double extent = double((uint32_t(1) << h.bits) - 1) * h.step;
  for (double o : h.origin)
    if (!std::isfinite(o + extent)) return corrupt("corrupt header: the grid reaches infinite coordinates");
  if (raw.chunks == 0 || raw.chunks > kMaxChunks) return corrupt("corrupt header: bad chunk count");
  return Status::success();
}

Status parse_attribute_table(const uint8_t* table, size_t count, Header& h) {
  h.attributes.assign(count, {});
  bool seen[256] = {};
  for (size_t k = 0; k < count; ++k) {
    ByteReader r(table + k * kAttributeEntryBytes, kAttributeEntryBytes);
    const uint8_t kind = r.u8(), components = r.u8(), bits = r.u8(), coding = r.u8();
    const uint16_t parameter = r.u16();
    const uint8_t space = r.u8();
    if (kind != uint8_t(AttributeKind::colour) && kind != uint8_t(AttributeKind::intensity))
      return Status::error(StatusCode::unsupported, "unsupported attribute kind " + std::to_string(kind) +
                                                        " (this decoder reads colour and intensity)");
    if (seen[kind]) return corrupt("corrupt attribute table: two attributes of one kind");
    seen[kind] = true;
    AttributeInfo& a = h.attributes[k];
    a.kind = AttributeKind(kind);
    if (components != attribute_components(a.kind))
      return corrupt("corrupt attribute table: " + std::string(attribute_kind_name(a.kind)) + " with " +
                     std::to_string(components) + " components");
    if (bits < 1 || bits > kMaxAttributeBits) return corrupt("corrupt attribute table: bits out of range");
    if (space != 0) return corrupt("corrupt attribute table: unknown colour space");
    a.components = components;
    a.bits = bits;
    a.coding = coding;
    a.parameter = parameter;
    a.space = space;
  }
  return Status::success();
}

Status read_chunk_entry(ByteReader& t, size_t attributes, uint16_t flags, int minor, ChunkEntry& c) {
  c.points = t.u64();
  c.unique_points = t.u64();
  c.parts = t.u32();
  c.max_L = t.f32();
  c.tree_bytes = t.u32();
  c.geometry_bytes = t.u32();
  c.duplicate_bytes = t.u32();
  c.crc = t.u32();
  for (size_t k = 0; k < attributes; ++k) c.attribute_bytes[k] = t.u32();
  if (c.points == 0) return corrupt("corrupt chunk table: empty chunk");
  if (c.unique_points == 0 || c.unique_points > c.points || c.parts > c.unique_points)
    return corrupt("corrupt chunk table: inconsistent point counts");
  if (c.parts == 0 && minor == 0) return corrupt("corrupt chunk table: an occupancy chunk in a file of version 1.0");
  if (c.points > c.unique_points && !(flags & kFlagDuplicates))
    return corrupt("corrupt chunk table: duplicates without a duplicate stream");
  return Status::success();
}

// The chunk table at `table`, its entries into `L` and their sums into the header;
// `payload` receives the bytes all chunks' streams take.
Status parse_chunk_table(const uint8_t* table, uint32_t count, FileLayout& L, uint64_t& payload) {
  Header& h = L.header;
  const size_t attributes = L.attributes();
  const size_t entry = kChunkEntryBytes + 4 * attributes;
  ByteReader t(table, entry * count);
  L.chunks.assign(count, {});
  L.chunk_offset.assign(count, 0);
  h.chunk_table.assign(count, {});
  h.attribute_bytes.assign(attributes, 0);
  uint64_t points = 0, unique = 0, parts = 0;
  payload = 0;
  h.max_L = 0;
  h.tree_bytes = h.geometry_bytes = h.duplicate_bytes = h.occupancy_bytes = 0;
  for (uint32_t i = 0; i < count; ++i) {
    ChunkEntry& c = L.chunks[i];
    if (Status s = read_chunk_entry(t, attributes, L.flags, L.minor, c); !s.ok()) return s;
    L.chunk_offset[i] = L.payload_offset + payload;
    h.chunk_table[i] = {c.points,
                        c.unique_points,
                        c.parts,
                        c.coder(),
                        L.chunk_offset[i],
                        c.stream_bytes(attributes),
                        c.geometry_stream_bytes()};
    points += c.points;
    unique += c.unique_points;
    parts += c.parts;
    payload += c.stream_bytes(attributes);
    h.max_L = c.max_L > h.max_L ? c.max_L : h.max_L;
    (c.parts ? h.tree_bytes : h.occupancy_bytes) += c.tree_bytes;
    h.geometry_bytes += c.geometry_bytes;
    h.duplicate_bytes += c.duplicate_bytes;
    for (size_t k = 0; k < attributes; ++k) h.attribute_bytes[k] += c.attribute_bytes[k];
    if (points < c.points) return corrupt("corrupt chunk table: point count overflows");
  }
  if (points != h.points) return corrupt("corrupt header: chunk point counts do not add up");
  h.unique_points = unique;
  h.parts = parts;
  h.chunks = count;
  return Status::success();
}

// Everything of the header and both tables, `data` holding at least table_end bytes.
Status parse_prefix(const uint8_t* data, const RawHeader& raw, FileLayout& L, uint64_t& payload) {
  if (Status s = check_header(raw, L.header); !s.ok()) return s;
  if (Status s = parse_attribute_table(data + kFileHeaderBytes, raw.attributes, L.header); !s.ok()) return s;
  L.payload_offset = size_t(table_end(raw.attributes, raw.chunks));
  return parse_chunk_table(data + kFileHeaderBytes + kAttributeEntryBytes * raw.attributes, raw.chunks, L, payload);
}

// A failed checksum, said as a truncation where the chunk table (if it is all there)
// gives the streams more bytes than the file holds: a download or copy cut short is
// the commonest way to get a bad file, and "checksum mismatch" does not say so.
Status checksum_error(const uint8_t* data, size_t size, const RawHeader& raw) {
  const Status mismatch = corrupt("corrupt .ptz file (checksum mismatch)");
  if (raw.chunks == 0 || raw.chunks > kMaxChunks || raw.attributes > kMaxAttributes) return mismatch;
  const uint64_t end = table_end(raw.attributes, raw.chunks);
  if (end > size) return mismatch;
  uint64_t expected = end + kChecksumBytes;
  const size_t entry = kChunkEntryBytes + 4 * raw.attributes;
  for (uint32_t i = 0; i < raw.chunks; ++i) {
    const uint8_t* e = data + kFileHeaderBytes + kAttributeEntryBytes * raw.attributes + entry * i;
    for (size_t at : {size_t(24), size_t(28), size_t(32)}) expected += read_u32(e + at);
    for (size_t k = 0; k < raw.attributes; ++k) expected += read_u32(e + kChunkEntryBytes + 4 * k);
  }
  if (expected <= size) return mismatch;
  return corrupt("truncated .ptz file: " + std::to_string(size) + " of " + std::to_string(expected) +
                 " bytes (cut short in download or copy?)");
}

}  // namespace

uint64_t table_end(size_t attributes, uint64_t chunks) {
  return kFileHeaderBytes + kAttributeEntryBytes * attributes + (kChunkEntryBytes + 4 * attributes) * chunks;
}

void write_container(const Header& h, uint16_t flags, std::vector<ChunkEntry> chunks,
                     const std::vector<std::vector<uint8_t>>& streams, std::vector<uint8_t>& out) {
  const size_t attributes = h.attributes.size();
  const size_t per_chunk = 3 + attributes;
  for (size_t i = 0; i < chunks.size(); ++i) {
    const std::vector<uint8_t>* s = &streams[i * per_chunk];
    ChunkEntry& c = chunks[i];
    c.tree_bytes = uint32_t(s[0].size());
    c.geometry_bytes = uint32_t(s[1].size());
    c.duplicate_bytes = uint32_t(s[2].size());
    c.crc = 0;
    for (size_t k = 0; k < per_chunk; ++k) {
      if (k >= 3) c.attribute_bytes[k - 3] = uint32_t(s[k].size());
      c.crc = crc32(s[k].data(), s[k].size(), c.crc);
    }
  }
  out.clear();
  ByteWriter w(out);
  write_header(h, flags, uint32_t(chunks.size()), w);
  write_attribute_table(h.attributes, w);
  for (const ChunkEntry& c : chunks) write_chunk_entry(c, attributes, w);
  write_u32(out.data() + kPrefixCrcOffset, prefix_crc(out.data(), out.size()));
  for (const auto& s : streams) w.bytes(s.data(), s.size());
  w.u32(crc32(out.data(), out.size()));
}

Status read_container(const uint8_t* data, size_t size, FileLayout& L) {
  if (Status s = check_identity(data, size); !s.ok()) return s;
  if (size < kFileHeaderBytes + kChecksumBytes) return corrupt("truncated .ptz header");
  const RawHeader raw = parse_header(data, L);
  if (crc32(data, size - kChecksumBytes) != read_u32(data + size - kChecksumBytes))
    return checksum_error(data, size, raw);
  if (Status s = check_header(raw, L.header); !s.ok()) return s;
  if (table_end(raw.attributes, raw.chunks) > size - kChecksumBytes)
    return corrupt("truncated .ptz file (chunk table)");
  uint64_t payload = 0;
  if (Status s = parse_prefix(data, raw, L, payload); !s.ok()) return s;
  if (payload != size - L.payload_offset - kChecksumBytes)
    return corrupt("corrupt .ptz file: stream sizes do not match the file size");
  L.header.file_bytes = size;
  if (L.minor < 1) return Status::success();  // version 1.0 has no other checksums
  if (prefix_crc(data, L.payload_offset) != read_u32(data + kPrefixCrcOffset))
    return corrupt("corrupt .ptz file (header checksum mismatch)");
  for (uint32_t i = 0; i < L.chunks.size(); ++i)
    if (Status s = check_chunk_payload(L, i, data + L.chunk_offset[i], L.chunks[i].stream_bytes(L.attributes()));
        !s.ok())
      return s;
  return Status::success();
}

Status read_prefix(const uint8_t* data, size_t size, FileLayout& L) {
  if (Status s = check_identity(data, size); !s.ok()) return s;
  if (size < kFileHeaderBytes) return corrupt("truncated .ptz header");
  const RawHeader raw = parse_header(data, L);
  if (L.minor < 1)
    return Status::error(StatusCode::unsupported, "a .ptz file of version 1.0 can only be decoded whole");
  if (raw.chunks == 0 || raw.chunks > kMaxChunks || raw.attributes > kMaxAttributes)
    return corrupt("corrupt header: bad chunk or attribute count");
  const uint64_t end = table_end(raw.attributes, raw.chunks);
  if (end > size) return corrupt("truncated .ptz file (chunk table)");
  if (prefix_crc(data, size_t(end)) != read_u32(data + kPrefixCrcOffset))
    return corrupt("corrupt .ptz file (header checksum mismatch)");
  uint64_t payload = 0;
  if (Status s = parse_prefix(data, raw, L, payload); !s.ok()) return s;
  if (end + payload + kChecksumBytes > SIZE_MAX)
    return Status::error(StatusCode::limit_exceeded, "a .ptz file this large cannot be held in memory here");
  L.header.file_bytes = size_t(end + payload + kChecksumBytes);
  return Status::success();
}

Status check_chunk_payload(const FileLayout& L, uint32_t i, const uint8_t* payload, size_t size) {
  const ChunkEntry& c = L.chunks[i];
  if (size != c.stream_bytes(L.attributes()))
    return corrupt("corrupt .ptz file: chunk " + std::to_string(i) + " has " + std::to_string(size) + " bytes, not " +
                   std::to_string(c.stream_bytes(L.attributes())));
  if (L.minor >= 1 && crc32(payload, size) != c.crc)
    return corrupt("corrupt .ptz file: chunk " + std::to_string(i) + " fails its checksum");
  return Status::success();
}

void seal_checksums(uint8_t* data, size_t size) {
  if (size < kFileHeaderBytes + kChecksumBytes) return;
  const size_t body = size - kChecksumBytes;
  const uint8_t attributes = data[18];
  const uint32_t chunks = read_u32(data + 20);
  const uint64_t end = table_end(attributes, chunks);
  if (data[5] >= 1 && attributes <= kMaxAttributes && chunks <= kMaxChunks && end <= body) {
    const size_t entry = kChunkEntryBytes + 4 * attributes;
    uint64_t at = end;
    for (uint32_t i = 0; i < chunks; ++i) {
      uint8_t* e = data + kFileHeaderBytes + kAttributeEntryBytes * attributes + entry * i;
      uint64_t bytes = uint64_t(read_u32(e + 24)) + read_u32(e + 28) + read_u32(e + 32);
      for (size_t k = 0; k < attributes; ++k) bytes += read_u32(e + kChunkEntryBytes + 4 * k);
      if (at + bytes > body) break;
      write_u32(e + 36, crc32(data + at, size_t(bytes)));
      at += bytes;
    }
    write_u32(data + kPrefixCrcOffset, prefix_crc(data, size_t(end)));
  }
  write_u32(data + body, crc32(data, body));
}

}  // namespace ptz
