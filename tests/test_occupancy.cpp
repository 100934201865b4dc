// The occupancy coder (FORMAT.md section 6): exact round trips, the encoder's
// choice between it and the spanning tree per chunk, and hostile occupancy chunks.
#include <catch2/catch.hpp>

#include <random>

#include "container.h"
#include "occupancy_decoder.h"
#include "occupancy_encoder.h"
#include "test_util.h"

using namespace ptz_test;

namespace {

std::vector<uint8_t> encode_with(const Points& p, ptz::GeometryChoice geometry, int bits = 12, int effort = 1,
                                 ptz::EncodeStats* stats = nullptr, uint64_t chunk_points = 0) {
  ptz::EncodeOptions o;
  o.bits = bits;
  o.geometry = geometry;
  o.effort = effort;
  o.chunk_points = chunk_points;
  std::vector<uint8_t> out;
  const ptz::Status s = ptz::encode(p.data(), p.size() / 3, o, out, stats);
  if (!s.ok()) throw std::runtime_error("encode failed: " + s.message);
  return out;
}

std::vector<uint8_t> occupancy_file(const Points& p, int bits = 12) {
  return encode_with(p, ptz::GeometryChoice::occupancy, bits);
}

// The decoded points are exactly the quantised input, as a multiset.
void check_exact(const std::vector<uint8_t>& file, const Points& p) {
  ptz::Cloud cloud;
  const ptz::Status s = ptz::decode(file.data(), file.size(), cloud);
  REQUIRE(s.ok());
  REQUIRE(cloud.header.points == p.size() / 3);
  CHECK(decoded_grid(cloud) == expected_grid(p, cloud.header));
}

// An airborne-scan-like cloud: a rough height field sampled at random, `size` across.
Points terrain(int n, unsigned seed = 3, double size = 100) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Points p;
  for (int i = 0; i < n; ++i) {
    const double x = size * u(rng), y = size * u(rng);
    p.insert(p.end(), {x, y, size * (0.05 * std::sin(x / size * 11) + 0.03 * std::cos(y / size * 8) + 0.002 * u(rng))});
  }
  return p;
}

void reseal(std::vector<uint8_t>& f) { ptz::seal_checksums(f.data(), f.size()); }

// The first chunk entry of a file without attributes, and its payload.
constexpr size_t kEntry = ptz::kFileHeaderBytes;
constexpr size_t kPayload = kEntry + ptz::kChunkEntryBytes;

uint32_t u32_at(const std::vector<uint8_t>& f, size_t at) {
  return uint32_t(f[at]) | uint32_t(f[at + 1]) << 8 | uint32_t(f[at + 2]) << 16 | uint32_t(f[at + 3]) << 24;
}
void set_u64(std::vector<uint8_t>& f, size_t at, uint64_t v) {
  for (int i = 0; i < 8; ++i) f[at + i] = uint8_t(v >> (8 * i));
}

}  // namespace

TEST_CASE("occupancy: every bit depth from 4 to 21 decodes to exactly the quantised points", "[occupancy]") {
  for (int bits = 4; bits <= 21; ++bits) {
    INFO("bits " << bits);
    for (const Points& p : {terrain(1500), random_sphere(800), wavy_grid(30, 30)}) {
      const std::vector<uint8_t> f = occupancy_file(p, bits);
      ptz::Header h;
      REQUIRE(ptz::read_header(f.data(), f.size(), h).ok());
      REQUIRE(h.chunk_table.size() == 1);
      CHECK(h.chunk_table[0].coder == ptz::GeometryCoder::occupancy);
      CHECK(h.parts == 0);
      check_exact(f, p);
    }
  }
}

TEST_CASE("occupancy: one point, two points and a cloud of one grid point decode exactly", "[occupancy]") {
  for (const Points& p : {Points{1.5, -2.0, 3.0}, Points{0, 0, 0, 1, 2, 3}, Points(3 * 500, 7.25),
                          Points{0, 0, 0, 1, 1, 1, 1, 0, 0, 0, 1, 0, 0, 0, 1}})
    for (int bits : {4, 12, 21}) check_exact(occupancy_file(p, bits), p);
}

TEST_CASE("occupancy: duplicates keep every copy, each after its vertex", "[occupancy]") {
  const Points base = terrain(2000);
  Points p = concat(base, base);                                                            // every point twice
  for (int i = 0; i < 300; i += 3) p.insert(p.end(), {base[i], base[i + 1], base[i + 2]});  // some three times
  const std::vector<uint8_t> f = occupancy_file(p);
  check_exact(f, p);
  ptz::Cloud cloud;
  REQUIRE(ptz::decode(f.data(), f.size(), cloud).ok());
  // The copies of a vertex come out in a row, and the vertices in Morton order.
  auto morton_less = [](const uint32_t* a, const uint32_t* b) {
    for (int bit = 20; bit >= 0; --bit)
      for (int k = 0; k < 3; ++k) {
        const uint32_t x = (a[k] >> bit) & 1, y = (b[k] >> bit) & 1;
        if (x != y) return x < y;
      }
    return false;
  };
  size_t runs = 1;
  for (size_t i = 3; i < cloud.q.size(); i += 3) {
    const uint32_t* prev = &cloud.q[i - 3];
    const uint32_t* here = &cloud.q[i];
    if (prev[0] == here[0] && prev[1] == here[1] && prev[2] == here[2]) continue;
    ++runs;
    CHECK(morton_less(prev, here));
  }
  CHECK(runs == cloud.header.unique_points);
}

TEST_CASE("occupancy: a chunked file mixes both coders and decodes to the same points", "[occupancy]") {
  // Along x: a dense regular sheet, where the tree wins, then a sparse rough terrain.
  const Points p = concat(wavy_grid(200, 200), translated(terrain(20000, 3, 2.0), 2.0));
  ptz::EncodeStats st;
  const std::vector<uint8_t> f = encode_with(p, ptz::GeometryChoice::automatic, 12, 1, &st, 10000);
  REQUIRE(st.chunks > 2);
  REQUIRE(st.chunk_coders.size() == st.chunks);
  CHECK(std::count(st.chunk_coders.begin(), st.chunk_coders.end(), ptz::GeometryCoder::tree) > 0);
  CHECK(std::count(st.chunk_coders.begin(), st.chunk_coders.end(), ptz::GeometryCoder::occupancy) > 0);
  check_exact(f, p);
  ptz::Header h;
  REQUIRE(ptz::read_header(f.data(), f.size(), h).ok());
  for (size_t i = 0; i < h.chunk_table.size(); ++i) CHECK(h.chunk_table[i].coder == st.chunk_coders[i]);
  // Chunk by chunk, and on threads, the same points in the same order.
  ptz::Cloud whole, threaded;
  REQUIRE(ptz::decode(f.data(), f.size(), whole).ok());
  ptz::DecodeLimits four;
  four.threads = 4;
  REQUIRE(ptz::decode(f.data(), f.size(), threaded, four).ok());
  CHECK(threaded.q == whole.q);
  std::vector<uint32_t> joined;
  for (uint32_t i = 0; i < h.chunks; ++i) {
    ptz::Cloud part;
    REQUIRE(ptz::decode_chunks(f.data(), f.size(), i, 1, part).ok());
    joined.insert(joined.end(), part.q.begin(), part.q.end());
  }
  CHECK(joined == whole.q);
}

TEST_CASE("occupancy: effort 1 and effort 2 give the same points, effort 2 never a larger file", "[occupancy]") {
  for (const Points& p : {terrain(12000), concat(random_sphere(3000), plane_grid(40, 40)), depth_image(120, 90)}) {
    const std::vector<uint8_t> one = encode_with(p, ptz::GeometryChoice::automatic, 12, 1);
    const std::vector<uint8_t> two = encode_with(p, ptz::GeometryChoice::automatic, 12, 2);
    CHECK(two.size() <= one.size());
    check_exact(one, p);
    check_exact(two, p);
  }
}

TEST_CASE("occupancy: the chooser keeps the tree where it is smaller, the octree where that is", "[occupancy]") {
  struct Expect {
    const char* name;
    Points points;
    ptz::GeometryCoder coder;
  };
  for (const Expect& e : {Expect{"smooth sheet", wavy_grid(200, 180), ptz::GeometryCoder::tree},
                          Expect{"rough terrain", terrain(30000), ptz::GeometryCoder::occupancy}}) {
    INFO(e.name);
    ptz::EncodeStats st;
    const std::vector<uint8_t> chosen = encode_with(e.points, ptz::GeometryChoice::automatic, 12, 1, &st);
    const size_t tree = encode_with(e.points, ptz::GeometryChoice::tree).size();
    const size_t occupancy = encode_with(e.points, ptz::GeometryChoice::occupancy).size();
    REQUIRE(st.chunk_coders == std::vector<ptz::GeometryCoder>{e.coder});
    CHECK(chosen.size() == std::min(tree, occupancy));
    CHECK(chosen.size() == (e.coder == ptz::GeometryCoder::tree ? tree : occupancy));
  }
}

TEST_CASE("occupancy: encoding is deterministic, on any number of threads", "[occupancy]") {
  const Points p = concat(wavy_grid(200, 200), translated(terrain(15000, 3, 2.0), 2.0));
  ptz::EncodeOptions o;
  o.chunk_points = 8000;
  std::vector<uint8_t> one, many;
  REQUIRE(ptz::encode(p.data(), p.size() / 3, o, one).ok());
  o.threads = 4;
  REQUIRE(ptz::encode(p.data(), p.size() / 3, o, many).ok());
  CHECK(one == many);
}

TEST_CASE("occupancy: every truncation of a stream, resealed, is an error or loses no point", "[occupancy][hostile]") {
  const std::vector<uint8_t> good = occupancy_file(terrain(600));
  ptz::Cloud original;
  REQUIRE(ptz::decode(good.data(), good.size(), original).ok());
  uint32_t failed = 0;
  const uint32_t stream0 = u32_at(good, kEntry + 24);
  REQUIRE(u32_at(good, kEntry + 16) == 0);  // parts: an occupancy chunk
  // Shorter occupancy streams: the chunk entry and the file shrink with it.
  for (uint32_t keep = 0; keep < stream0; ++keep) {
    std::vector<uint8_t> f(good.begin(), good.begin() + long(kPayload + keep));
    f.insert(f.end(), good.begin() + long(kPayload + stream0), good.end());
    for (int i = 0; i < 4; ++i) f[kEntry + 24 + i] = uint8_t(keep >> (8 * i));
    reseal(f);
    ptz::Cloud c;
    const ptz::Status s = ptz::decode(f.data(), f.size(), c);
    if (s.ok()) {  // only the flush's last bytes, which decoding never needs
      CHECK(keep + 2 >= stream0);
      CHECK(c.q == original.q);
      continue;
    }
    ++failed;
    CHECK(s.code == ptz::StatusCode::corrupt);
    CHECK(c.q.empty());
  }
  CHECK(failed + 2 >= stream0);
}

TEST_CASE("occupancy: flipped bytes behind valid checksums fail or decode to the counts the chunk gives",
          "[occupancy][hostile]") {
  const Points p = concat(terrain(800), terrain(800));  // duplicates too
  const std::vector<uint8_t> good = occupancy_file(p);
  std::mt19937 rng(11);
  int failed = 0;
  for (size_t at = kPayload; at < good.size() - 4; ++at)
    for (uint8_t flip : {uint8_t(0x01), uint8_t(0x80), uint8_t(rng() | 1)}) {
      std::vector<uint8_t> f = good;
      f[at] ^= flip;
      reseal(f);
      ptz::Cloud c;
      const ptz::Status s = ptz::decode(f.data(), f.size(), c);
      if (s.ok()) {
        CHECK(c.size() == c.header.points);
        for (uint32_t v : c.q) CHECK(v < (1u << c.header.bits));
      } else {
        ++failed;
        CHECK(s.code == ptz::StatusCode::corrupt);
        CHECK(c.q.empty());
      }
    }
  CHECK(failed > 0);
}

TEST_CASE("occupancy: counts that lie about the chunk's points are caught", "[occupancy][hostile]") {
  const Points p = terrain(500);
  const std::vector<uint8_t> good = occupancy_file(p);
  ptz::Header h;
  REQUIRE(ptz::read_header(good.data(), good.size(), h).ok());
  const uint64_t n = h.points;
  for (uint64_t unique : {n - 1, n + 1, n * 2, n * 1000}) {
    std::vector<uint8_t> f = good;
    set_u64(f, kEntry + 0, unique);  // points, and the header's, with it
    set_u64(f, kEntry + 8, unique);
    set_u64(f, 8, unique);
    reseal(f);
    ptz::Cloud c;
    const ptz::Status s = ptz::decode(f.data(), f.size(), c);
    CHECK(s.code == ptz::StatusCode::corrupt);
    CHECK(c.q.empty());
  }
  // More points than unique ones with no duplicate stream: the copies are missing.
  std::vector<uint8_t> f = good;
  set_u64(f, kEntry + 0, n + 5);
  set_u64(f, 8, n + 5);
  f[6] |= 1;  // flag: duplicates
  reseal(f);
  ptz::Cloud c;
  CHECK(ptz::decode(f.data(), f.size(), c).code == ptz::StatusCode::corrupt);
}

TEST_CASE("occupancy: a chunk whose stream 1 is not empty is invalid", "[occupancy][hostile]") {
  const std::vector<uint8_t> good = occupancy_file(terrain(300));
  const uint32_t stream0 = u32_at(good, kEntry + 24);
  REQUIRE(stream0 > 2);
  std::vector<uint8_t> f = good;  // the stream's last byte, given to stream 1
  const uint32_t shorter = stream0 - 1, one = 1;
  for (int i = 0; i < 4; ++i) {
    f[kEntry + 24 + i] = uint8_t(shorter >> (8 * i));
    f[kEntry + 28 + i] = uint8_t(one >> (8 * i));
  }
  reseal(f);
  ptz::Cloud c;
  const ptz::Status s = ptz::decode(f.data(), f.size(), c);
  CHECK(s.code == ptz::StatusCode::corrupt);
  CHECK(s.message.find("stream 1") != std::string::npos);
}

TEST_CASE("occupancy: the octree's levels stay within the memory limit", "[occupancy][hostile]") {
  const Points p = terrain(20000);
  const std::vector<uint8_t> f = occupancy_file(p);
  ptz::DecodeLimits tight;
  tight.max_memory = 20000 * 12 + 100000;  // the output, and not two levels of 62 bytes a node
  ptz::Cloud c;
  CHECK(ptz::decode(f.data(), f.size(), c, tight).code == ptz::StatusCode::limit_exceeded);
  CHECK(c.q.empty());
  tight.max_memory = 20000 * (12 + 2 * 31 + 4) + 100000;
  CHECK(ptz::decode(f.data(), f.size(), c, tight).ok());
}

TEST_CASE("occupancy: random bytes as a stream end in an error or the points asked for", "[occupancy][hostile]") {
  std::mt19937 rng(5);
  for (int round = 0; round < 300; ++round) {
    std::vector<uint8_t> bytes(rng() % 64);
    for (uint8_t& b : bytes) b = uint8_t(rng());
    const uint64_t unique = 1 + rng() % 2000;
    const int bits = 4 + int(rng() % 18);
    std::vector<uint32_t> q{7, 7, 7};
    const ptz::Status s = ptz::decode_occupancy(bytes.data(), bytes.size(), bits, unique, uint64_t(1) << 30, q);
    if (s.ok()) {
      REQUIRE(q.size() == 3 + 3 * unique);
      for (size_t i = 3; i < q.size(); ++i) CHECK(q[i] < (1u << bits));
    } else {
      CHECK(s.code == ptz::StatusCode::corrupt);
      CHECK(q == std::vector<uint32_t>{7, 7, 7});
    }
  }
}
