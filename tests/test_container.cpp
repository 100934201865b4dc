// The container of format 1.1 (FORMAT.md section 1): its checksums, the prefix a
// download can trust before the rest arrives, the attribute table's rules, and the
// files of version 1.0 that must decode as before.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

#include "checksum.h"
#include "container.h"
#include "test_util.h"

using namespace ptz_test;

namespace {

uint32_t u32_at(const std::vector<uint8_t>& f, size_t at) {
  return uint32_t(f[at]) | uint32_t(f[at + 1]) << 8 | uint32_t(f[at + 2]) << 16 | uint32_t(f[at + 3]) << 24;
}

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<uint8_t> chunked_file(uint64_t chunk_points) {
  ptz::EncodeOptions opt;
  opt.chunk_points = chunk_points;
  std::vector<double> pts = wavy_grid(60, 60);
  std::vector<uint8_t> f;
  REQUIRE(ptz::encode(pts.data(), pts.size() / 3, opt, f).ok());
  return f;
}

// A one-chunk file of `attributes`, written by the container alone (no coder yet
// fills attribute streams): each attribute stream is `attribute_bytes` zero bytes.
std::vector<uint8_t> file_with_attributes(const std::vector<ptz::AttributeInfo>& attributes) {
  std::vector<uint8_t> f = encode_or_fail(wavy_grid(10, 10), ptz::Coder::axial);
  ptz::FileLayout L;
  REQUIRE(ptz::read_container(f.data(), f.size(), L).ok());
  ptz::Header h = L.header;
  h.attributes = attributes;
  const uint8_t* p = f.data() + L.chunk_offset[0];
  const ptz::ChunkEntry& c = L.chunks[0];
  std::vector<std::vector<uint8_t>> streams = {
      {p, p + c.tree_bytes}, {p + c.tree_bytes, p + c.tree_bytes + c.geometry_bytes}, {}};
  for (size_t k = 0; k < attributes.size(); ++k) streams.push_back(std::vector<uint8_t>(5, 0));
  std::vector<uint8_t> out;
  ptz::write_container(h, L.flags, L.chunks, streams, out);
  return out;
}

}  // namespace

TEST_CASE("container: files are version 1.1 and carry a prefix and a chunk checksum", "[container]") {
  const std::vector<uint8_t> f = chunked_file(900);
  CHECK(f[4] == 1);
  CHECK(f[5] == 1);
  const uint32_t chunks = u32_at(f, 20);
  REQUIRE(chunks > 1);
  const size_t end = 64 + 40 * chunks;
  // FORMAT.md 1.1: bytes [0, 56) then [64, table_end).
  CHECK(u32_at(f, 56) == ptz::crc32(f.data() + 64, end - 64, ptz::crc32(f.data(), 56)));
  size_t at = end;
  for (uint32_t i = 0; i < chunks; ++i) {
    const size_t e = 64 + 40 * i;
    const size_t bytes = size_t(u32_at(f, e + 24)) + u32_at(f, e + 28) + u32_at(f, e + 32);
    CHECK(u32_at(f, e + 36) == ptz::crc32(f.data() + at, bytes));
    at += bytes;
  }
  CHECK(at + 4 == f.size());
}

TEST_CASE("container: a chunk whose bytes fail its checksum is corrupt, and named", "[container]") {
  std::vector<uint8_t> f = chunked_file(900);
  ptz::FileLayout L;
  REQUIRE(ptz::read_container(f.data(), f.size(), L).ok());
  f[L.chunk_offset[1] + 3] ^= 0x10;
  const uint32_t crc = ptz::crc32(f.data(), f.size() - 4);  // the file's checksum alone re-sealed
  std::memcpy(&f[f.size() - 4], &crc, 4);
  ptz::Cloud c;
  const ptz::Status s = ptz::decode(f.data(), f.size(), c);
  CHECK(s.code == ptz::StatusCode::corrupt);
  CHECK(s.message.find("chunk 1") != std::string::npos);
  CHECK(c.q.empty());
}

TEST_CASE("container: a table entry that fails the prefix checksum is corrupt", "[container]") {
  std::vector<uint8_t> f = chunked_file(900);
  f[64 + 40 + 20] ^= 0x01;  // chunk 1's max_L, which nothing else checks
  const uint32_t crc = ptz::crc32(f.data(), f.size() - 4);
  std::memcpy(&f[f.size() - 4], &crc, 4);
  ptz::Cloud c;
  const ptz::Status s = ptz::decode(f.data(), f.size(), c);
  CHECK(s.code == ptz::StatusCode::corrupt);
  CHECK(s.message.find("header checksum") != std::string::npos);
}

TEST_CASE("container: the prefix alone gives the header, the chunk table and the file's size", "[container]") {
  const std::vector<uint8_t> f = chunked_file(900);
  ptz::FileLayout whole, prefix;
  REQUIRE(ptz::read_container(f.data(), f.size(), whole).ok());
  const size_t end = whole.payload_offset;
  REQUIRE(ptz::read_prefix(f.data(), end, prefix).ok());
  CHECK(prefix.header.file_bytes == f.size());
  CHECK(prefix.header.points == whole.header.points);
  REQUIRE(prefix.header.chunk_table.size() == whole.header.chunk_table.size());
  for (size_t i = 0; i < prefix.chunks.size(); ++i) {
    CHECK(prefix.header.chunk_table[i].offset == whole.header.chunk_table[i].offset);
    CHECK(prefix.header.chunk_table[i].bytes == whole.header.chunk_table[i].bytes);
    const uint8_t* p = f.data() + prefix.chunk_offset[i];
    CHECK(ptz::check_chunk_payload(prefix, uint32_t(i), p, size_t(prefix.chunks[i].stream_bytes(0))).ok());
    CHECK(ptz::check_chunk_payload(prefix, uint32_t(i), p, size_t(prefix.chunks[i].stream_bytes(0)) - 1).code ==
          ptz::StatusCode::corrupt);
  }
  ptz::FileLayout short_prefix;
  CHECK(ptz::read_prefix(f.data(), end - 1, short_prefix).code == ptz::StatusCode::corrupt);
  std::vector<uint8_t> damaged(f.begin(), f.begin() + end);
  damaged[30] ^= 1;  // the origin
  CHECK(ptz::read_prefix(damaged.data(), damaged.size(), short_prefix).code == ptz::StatusCode::corrupt);
}

TEST_CASE("container: files of version 1.0 decode to the points they always did", "[container]") {
  const std::string dir = PTZ_TEST_DATA "/v1.0/";
  for (const char* name : {"warmup-axial.ptz", "warmup-radial.ptz", "warmup-chunks.ptz"}) {
    INFO(name);
    const std::vector<uint8_t> old = read_file(dir + name);
    REQUIRE(old.size() > 68);
    CHECK(old[5] == 0);
    ptz::Cloud c;
    REQUIRE(ptz::decode(old.data(), old.size(), c).ok());
    CHECK(c.header.version_minor == 0);
    // A 1.1 encoder writes the same streams; only the version and checksums differ.
    std::vector<uint8_t> now = old;
    now[5] = 1;
    ptz::seal_checksums(now.data(), now.size());
    ptz::Cloud d;
    REQUIRE(ptz::decode(now.data(), now.size(), d).ok());
    CHECK(d.q == c.q);
    ptz::FileLayout L;
    CHECK(ptz::read_prefix(old.data(), old.size(), L).code == ptz::StatusCode::unsupported);
  }
}

TEST_CASE("container: a grid that reaches an infinite coordinate is corrupt", "[container]") {
  std::vector<uint8_t> f = encode_or_fail(wavy_grid(10, 10), ptz::Coder::axial);
  const double huge = 1e306;  // finite, but 4095 steps of it are not
  std::memcpy(&f[48], &huge, 8);
  ptz::seal_checksums(f.data(), f.size());
  ptz::Cloud c;
  const ptz::Status s = ptz::decode(f.data(), f.size(), c);
  CHECK(s.code == ptz::StatusCode::corrupt);
  CHECK(s.message.find("infinite") != std::string::npos);
  ptz::Header h;
  CHECK(ptz::read_header(f.data(), f.size(), h).code == ptz::StatusCode::corrupt);
}

TEST_CASE("container: the attribute table is read and checked", "[container]") {
  ptz::AttributeInfo colour, intensity;
  colour.kind = ptz::AttributeKind::colour;
  intensity.kind = ptz::AttributeKind::intensity;
  intensity.components = 1;
  intensity.bits = 16;
  std::vector<uint8_t> f = file_with_attributes({colour, intensity});
  ptz::FileLayout L;
  REQUIRE(ptz::read_container(f.data(), f.size(), L).ok());
  REQUIRE(L.header.attributes.size() == 2);
  CHECK(L.header.attributes[1].kind == ptz::AttributeKind::intensity);
  CHECK(L.header.attributes[1].bits == 16);
  CHECK(L.header.attribute_bytes == std::vector<size_t>{5, 5});
  CHECK(L.header.chunk_table[0].bytes == L.header.chunk_table[0].geometry_bytes + 10);

  struct Edit {
    size_t at;
    uint8_t value;
    const char* what;
    ptz::StatusCode code;
  };
  constexpr ptz::StatusCode corrupt = ptz::StatusCode::corrupt;
  const Edit edits[] = {{64 + 0, 7, "a kind this decoder does not know", ptz::StatusCode::unsupported},
                        {64 + 8, 1, "two colours", corrupt},
                        {64 + 1, 1, "colour of one component", corrupt},
                        {64 + 2, 0, "0 bits", corrupt},
                        {64 + 2, 17, "17 bits", corrupt},
                        {64 + 6, 1, "an unknown colour space", corrupt}};
  for (const Edit& e : edits) {
    INFO(e.what);
    std::vector<uint8_t> g = f;
    g[e.at] = e.value;
    ptz::seal_checksums(g.data(), g.size());
    ptz::FileLayout M;
    CHECK(ptz::read_container(g.data(), g.size(), M).code == e.code);
  }
}

TEST_CASE("container: a chunk of no trees is an occupancy chunk", "[container]") {
  std::vector<uint8_t> f = encode_or_fail(wavy_grid(10, 10), ptz::Coder::axial);
  std::memset(&f[64 + 16], 0, 4);  // parts = 0
  ptz::seal_checksums(f.data(), f.size());
  ptz::FileLayout L;
  REQUIRE(ptz::read_container(f.data(), f.size(), L).ok());
  CHECK(L.header.chunk_table[0].coder == ptz::GeometryCoder::occupancy);
  CHECK(L.header.chunk_table[0].parts == 0);
}
