// The .ptz container, format version 1 (kFormatMajor; FORMAT.md is the byte-by-byte specification).
//
//   file header (64 bytes) | chunk table (40 bytes per chunk) | chunk payloads | CRC-32
//
// A chunk is an independently decodable set of points with its own three streams
// (tree symbols, geometry, duplicate counts), each coded by its own range coder.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "ptz/ptz.h"

namespace ptz {

constexpr uint8_t kMagic[4] = {0x89, 'P', 'T', 'Z'};
constexpr size_t kFileHeaderBytes = 64;
constexpr size_t kChunkEntryBytes = 40;
constexpr size_t kChecksumBytes = 4;
constexpr uint32_t kMaxChunks = 1u << 20;

constexpr uint16_t kFlagDuplicates = 1;  // some chunk has a non-empty duplicate stream

struct ChunkEntry {
  uint64_t points = 0;         // points the chunk decodes to, duplicates included
  uint64_t unique_points = 0;  // vertices of its spanning forest
  uint32_t parts = 0;          // trees in the forest
  float max_L = 0;             // informational
  uint32_t tree_bytes = 0, geometry_bytes = 0, duplicate_bytes = 0;
  uint64_t stream_bytes() const { return uint64_t(tree_bytes) + geometry_bytes + duplicate_bytes; }  // its payload
};

struct FileLayout {
  Header header;
  uint16_t flags = 0;
  std::vector<ChunkEntry> chunks;
  size_t payload_offset = 0;  // first byte of chunk 0's tree stream
};

void write_container(const Header& header, uint16_t flags, const std::vector<ChunkEntry>& chunks,
                     const std::vector<std::vector<uint8_t>>& streams, std::vector<uint8_t>& out);

// Validates magic, version, checksum and every size against the file length.
Status read_container(const uint8_t* data, size_t size, FileLayout& layout);

}  // namespace ptz
