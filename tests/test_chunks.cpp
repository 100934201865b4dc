// Chunks: a cloud over EncodeOptions::chunk_points unique points is cut into
// slabs, each an independently decodable chunk; the decoder may take them on
// threads (DecodeLimits::threads) and gives the same points in the same order, and
// decode_chunks() decodes a range of them (for workers that share no memory).
#include <catch2/catch.hpp>

#include <algorithm>

#include "container.h"
#include "test_util.h"

using namespace ptz_test;

namespace {

struct Encoded {
  std::vector<uint8_t> file;
  ptz::EncodeStats stats;
};

Encoded encode_chunked(const Points& p, uint64_t chunk_points, ptz::CoderChoice coder = ptz::CoderChoice::automatic,
                       int effort = 1, int threads = 1) {
  ptz::EncodeOptions o;
  o.coder = coder;
  o.chunk_points = chunk_points;
  o.effort = effort;
  o.threads = threads;
  Encoded e;
  ptz::Status s = ptz::encode(p.data(), p.size() / 3, o, e.file, &e.stats);
  if (!s.ok()) throw std::runtime_error("encode failed: " + s.message);
  return e;
}

ptz::Cloud decode_or_fail(const std::vector<uint8_t>& f, int threads = 1) {
  ptz::Cloud c;
  ptz::DecodeLimits limits;
  limits.threads = threads;
  ptz::Status s = ptz::decode(f.data(), f.size(), c, limits);
  if (!s.ok()) throw std::runtime_error("decode failed: " + s.message);
  return c;
}

}  // namespace

TEST_CASE("chunks: a cloud over chunk_points becomes slabs that decode to exactly its points", "[chunks]") {
  const Points p = wavy_grid(120, 100);  // 12,000 points
  for (ptz::CoderChoice coder : {ptz::CoderChoice::axial, ptz::CoderChoice::radial, ptz::CoderChoice::automatic}) {
    INFO(ptz::coder_choice_name(coder));
    const Encoded e = encode_chunked(p, 2500, coder);
    CHECK(e.stats.chunks == 5);
    ptz::Header h;
    REQUIRE(ptz::read_header(e.file.data(), e.file.size(), h).ok());
    CHECK(h.chunks == 5);
    CHECK(h.parts >= 5);  // at least a tree per chunk
    const ptz::Cloud c = decode_or_fail(e.file);
    CHECK(decoded_grid(c) == expected_grid(p, c.header));
    if (coder != ptz::CoderChoice::automatic) CHECK(only(h.coder) == coder);
  }
}

TEST_CASE("chunks: up to chunk_points unique points stay one chunk, byte for byte as before", "[chunks]") {
  const Points p = wavy_grid(60, 50);  // 3,000 points
  const Encoded one = encode_chunked(p, 3000);
  CHECK(one.stats.chunks == 1);
  const Encoded deflt = encode_chunked(p, 0);  // the default, a million
  CHECK(deflt.stats.chunks == 1);
  CHECK(one.file == deflt.file);
}

TEST_CASE("chunks: decoding on threads gives the same points in the same order", "[chunks]") {
  const Points p = concat(wavy_grid(100, 90), random_sphere(3000));
  const Encoded e = encode_chunked(p, 2000);
  REQUIRE(e.stats.chunks >= 6);
  const ptz::Cloud one = decode_or_fail(e.file, 1);
  for (int threads : {2, 3, 8}) {
    INFO(threads << " threads");
    const ptz::Cloud many = decode_or_fail(e.file, threads);
    CHECK(many.q == one.q);
  }
  {  // a memory limit that holds the output once, not twice: one chunk at a time, the same points
    ptz::Cloud c;
    ptz::DecodeLimits limits;
    limits.threads = 4;
    limits.max_memory = one.header.points * 12 + one.header.unique_points * 70;  // a frame is 65 bytes a vertex
    REQUIRE(ptz::decode(e.file.data(), e.file.size(), c, limits).ok());
    CHECK(c.q == one.q);
  }
  // A chunk that claims one tree more than it holds (the checksum re-sealed, so
  // that the chunk's own decoder meets it) fails the decode on any thread count.
  std::vector<uint8_t> bad = e.file;
  const size_t parts_at = 64 + 40 * 3 + 16;  // chunk 3's tree count (FORMAT.md 1.2)
  bad[parts_at] = uint8_t(bad[parts_at] + 1);
  ptz::seal_checksums(bad.data(), bad.size());
  for (int threads : {1, 4}) {
    ptz::Cloud c;
    ptz::DecodeLimits limits;
    limits.threads = threads;
    const ptz::Status s = ptz::decode(bad.data(), bad.size(), c, limits);
    CHECK(s.code == ptz::StatusCode::corrupt);
    CHECK(s.message.find("corrupt") != std::string::npos);
    CHECK(c.q.empty());
  }
}

TEST_CASE("chunks: the same bytes on any number of encoder threads, at effort 1 and 2", "[chunks]") {
  const Points p = wavy_grid(110, 90);
  for (int effort : {1, 2}) {
    INFO("effort " << effort);
    const Encoded a = encode_chunked(p, 3000, ptz::CoderChoice::automatic, effort, 1);
    const Encoded b = encode_chunked(p, 3000, ptz::CoderChoice::automatic, effort, 4);
    CHECK(a.file == b.file);
    CHECK(a.stats.chunks == 4);
    const ptz::Cloud c = decode_or_fail(a.file);
    CHECK(decoded_grid(c) == expected_grid(p, c.header));
  }
}

TEST_CASE("chunks: duplicates stay with their point, counts add up across chunks", "[chunks]") {
  const Points p = concat(concat(plane_grid(80, 60), plane_grid(80, 60)), plane_grid(40, 30));
  const Encoded e = encode_chunked(p, 1000);
  CHECK(e.stats.chunks == 5);
  CHECK(e.stats.unique_points == 4800);
  const ptz::Cloud c = decode_or_fail(e.file, 2);
  CHECK(c.size() == p.size() / 3);
  CHECK(decoded_grid(c) == expected_grid(p, c.header));
}

TEST_CASE("chunks: a cut never splits one coordinate, so slabs may be fewer than asked", "[chunks]") {
  // The longest axis (y, 50 units) holds only two values: six slabs are asked for,
  // two can be made.
  Points p;
  for (int i = 0; i < 3000; ++i) p.insert(p.end(), {double(i % 2), 50.0 * double(i % 2), double(i) * 0.01});
  const Encoded e = encode_chunked(p, 500);
  CHECK(e.stats.chunks == 2);
  const ptz::Cloud c = decode_or_fail(e.file);
  CHECK(decoded_grid(c) == expected_grid(p, c.header));
}

TEST_CASE("chunks: decode_chunks gives a range of chunks, and a partition's ranges in order are decode()", "[chunks]") {
  const Points p =
      concat(wavy_grid(120, 100), plane_grid(20, 20, 0.01));  // a sheet and a plane across it: 12,400 points
  const Encoded e = encode_chunked(p, 2000, ptz::CoderChoice::radial);
  ptz::Header h;
  REQUIRE(ptz::read_header(e.file.data(), e.file.size(), h).ok());
  REQUIRE(h.chunks >= 6);
  const ptz::Cloud whole = decode_or_fail(e.file);
  for (int threads : {1, 3}) {
    INFO("threads " << threads);
    ptz::DecodeLimits limits;
    limits.threads = threads;
    // Three uneven ranges covering every chunk.
    const uint32_t cuts[] = {0, 1, h.chunks - 2, h.chunks};
    std::vector<uint32_t> joined;
    uint64_t points = 0;
    for (int r = 0; r < 3; ++r) {
      ptz::Cloud part;
      ptz::Status s = ptz::decode_chunks(e.file.data(), e.file.size(), cuts[r], cuts[r + 1] - cuts[r], part, limits);
      REQUIRE(s.ok());
      CHECK(part.header.points == h.points);  // the file's header
      points += part.size();
      joined.insert(joined.end(), part.q.begin(), part.q.end());
    }
    CHECK(points == h.points);
    CHECK(joined == whole.q);
  }
  // One chunk alone is what its slice of decode()'s output is.
  ptz::Cloud second;
  REQUIRE(ptz::decode_chunks(e.file.data(), e.file.size(), 1, 1, second).ok());
  ptz::Cloud first;
  REQUIRE(ptz::decode_chunks(e.file.data(), e.file.size(), 0, 1, first).ok());
  REQUIRE(first.q.size() + second.q.size() <= whole.q.size());
  CHECK(std::equal(second.q.begin(), second.q.end(), whole.q.begin() + long(first.q.size())));

  // Ranges outside the file, and limits that apply to the range only.
  ptz::Cloud out;
  out.q.assign(30, 7);
  for (auto [f, n] : {std::pair<uint32_t, uint32_t>{0, 0}, {h.chunks, 1}, {h.chunks - 1, 2}, {1, UINT32_MAX}}) {
    INFO(f << " + " << n);
    ptz::Status s = ptz::decode_chunks(e.file.data(), e.file.size(), f, n, out);
    CHECK_FALSE(s.ok());
    CHECK(s.code == ptz::StatusCode::invalid_argument);
    CHECK(s.message.find("asked for, but the file holds " + std::to_string(h.chunks)) != std::string::npos);
    CHECK(out.q.empty());
  }
  ptz::DecodeLimits tight;
  tight.max_points = second.size();
  CHECK(ptz::decode_chunks(e.file.data(), e.file.size(), 1, 1, out, tight).ok());
  CHECK_FALSE(ptz::decode(e.file.data(), e.file.size(), out, tight).ok());
  // The whole file is checked: a damaged byte in another chunk fails the range too.
  std::vector<uint8_t> bad = e.file;
  bad[bad.size() - 10] ^= 0x20;
  CHECK_FALSE(ptz::decode_chunks(bad.data(), bad.size(), 0, 1, out).ok());
}

TEST_CASE("chunks: a chunk counts as at least 256 points against the point limit", "[chunks]") {
  ptz_test::Points line;
  for (int i = 0; i < 600; ++i) line.insert(line.end(), {double(i), 0.0, 0.0});
  ptz::EncodeOptions o;
  o.chunk_points = 1;  // one point a chunk: 600 chunks
  std::vector<uint8_t> file;
  REQUIRE(ptz::encode(line.data(), 600, o, file).ok());
  ptz::Header h;
  REQUIRE(ptz::read_header(file.data(), file.size(), h).ok());
  REQUIRE(h.chunks == 600);
  ptz::DecodeLimits limits;
  limits.max_points = 600 * 256 - 1;  // far more than the points, less than the chunks' cost
  ptz::Cloud out;
  const ptz::Status s = ptz::decode(file.data(), file.size(), out, limits);
  CHECK(s.code == ptz::StatusCode::limit_exceeded);
  CHECK(s.message.find("600 chunks, which count as 153600") != std::string::npos);
  limits.max_points = 600 * 256;
  CHECK(ptz::decode(file.data(), file.size(), out, limits).ok());
  CHECK(out.size() == 600);
}
