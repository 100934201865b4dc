// The .ptz container, format version 1.1 (FORMAT.md section 1 is the byte-by-byte
// specification).
//
//   header (64) | attribute table (8 each) | chunk table (40 + 4 per attribute, each)
//   | chunk payloads | CRC-32
//
// A chunk is an independently decodable set of points with its own streams (two of
// positions, duplicate counts, one per attribute), each coded by its own range coder.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "ptz/ptz.h"

namespace ptz {

constexpr uint8_t kMagic[4] = {0x89, 'P', 'T', 'Z'};
constexpr size_t kFileHeaderBytes = 64;
constexpr size_t kAttributeEntryBytes = 8;
constexpr size_t kChunkEntryBytes = 40;  // without its attribute stream lengths
constexpr size_t kChecksumBytes = 4;
constexpr uint32_t kMaxChunks = 1u << 20;
constexpr size_t kPrefixCrcOffset = 56;  // the header's bytes [56, 64) are outside prefix_crc

constexpr uint16_t kFlagDuplicates = 1;  // some chunk has a non-empty duplicate stream

struct ChunkEntry {
  uint64_t points = 0;         // points the chunk decodes to, duplicates included
  uint64_t unique_points = 0;  // its vertices
  uint32_t parts = 0;          // trees in its forest; 0 for an occupancy chunk
  float max_L = 0;             // informational
  // Streams 0 and 1 (tree and geometry for a tree chunk), then the duplicate stream.
  uint32_t tree_bytes = 0, geometry_bytes = 0, duplicate_bytes = 0;
  uint32_t crc = 0;  // chunk_crc: of the whole payload (version 1.1)
  std::array<uint32_t, kMaxAttributes> attribute_bytes{};
  uint64_t geometry_stream_bytes() const { return uint64_t(tree_bytes) + geometry_bytes + duplicate_bytes; }
  uint64_t stream_bytes(size_t attributes) const {  // its whole payload
    uint64_t n = geometry_stream_bytes();
    for (size_t k = 0; k < attributes; ++k) n += attribute_bytes[k];
    return n;
  }
  GeometryCoder coder() const { return parts ? GeometryCoder::tree : GeometryCoder::occupancy; }
};

struct FileLayout {
  Header header;
  uint16_t flags = 0;
  int minor = 0;
  std::vector<ChunkEntry> chunks;
  std::vector<uint64_t> chunk_offset;  // each chunk's first payload byte, from the file's start
  size_t payload_offset = 0;           // first byte of chunk 0's payload: table_end
  size_t attributes() const { return header.attributes.size(); }
};

// The bytes from the file's start to the end of its chunk table, for a file of
// these many attributes and chunks.
uint64_t table_end(size_t attributes, uint64_t chunks);

// Writes a version 1.1 file: `streams` holds, chunk after chunk, its three
// position streams and then one stream per attribute of `header.attributes`.
// The entries' stream lengths and checksums are set from the streams.
void write_container(const Header& header, uint16_t flags, std::vector<ChunkEntry> chunks,
                     const std::vector<std::vector<uint8_t>>& streams, std::vector<uint8_t>& out);

// Validates a whole file: magic, version, every checksum (the file's; for version
// 1.1 also prefix_crc and each chunk_crc) and every field and size (FORMAT.md 1.4).
Status read_container(const uint8_t* data, size_t size, FileLayout& layout);

// Validates the first `size` bytes of a version 1.1 file that holds at least its
// header and tables (the rest may not have arrived yet), by prefix_crc: every field
// but the file's size and checksum.  `layout.header.file_bytes` is then the size
// the whole file will have.  Files of version 1.0 are refused as unsupported.
Status read_prefix(const uint8_t* data, size_t size, FileLayout& layout);

// Checks chunk i's payload, `size` bytes at `payload`, against its entry's length
// and chunk_crc (files of version 1.1).
Status check_chunk_payload(const FileLayout& layout, uint32_t i, const uint8_t* payload, size_t size);

// Recomputes a file's checksums where its fields let them be found: for version
// 1.1, prefix_crc if the tables fit and each chunk_crc while the payloads do; then
// the file's.  For the tests and the fuzzer, whose damaged files must get past the
// checksums to reach the rules behind them; the codec never calls it.
void seal_checksums(uint8_t* data, size_t size);

}  // namespace ptz
