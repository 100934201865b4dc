// The decoder treats every byte as hostile: damaged files give an error, never a
// crash, an out-of-bounds access or an unbounded allocation.
#include <catch2/catch.hpp>

#include <dirent.h>

#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <random>

#include "checksum.h"
#include "container.h"
#include "test_util.h"

using namespace ptz_test;

namespace {
std::vector<uint8_t> sample_file(ptz::Coder coder) {
  return encode_or_fail(concat(concat(wavy_grid(30, 30), random_noise(100)), plane_grid(5, 5)), coder);
}
// Re-seals a modified file with valid checksums, so the damage reaches the streams.
void reseal(std::vector<uint8_t>& f) { ptz::seal_checksums(f.data(), f.size()); }
}  // namespace

TEST_CASE("decoder: empty input is an error", "[hostile]") {
  ptz::Cloud c;
  ptz::Status s = ptz::decode(nullptr, 0, c);
  CHECK(s.code == ptz::StatusCode::corrupt);
  CHECK(s.message.find("empty") != std::string::npos);
}

TEST_CASE("decoder: a null pointer with a size is an error, not a crash", "[hostile]") {
  ptz::Cloud c;
  ptz::Header h;
  for (size_t size : {size_t(1), size_t(68), size_t(100)}) {
    for (const ptz::Status& s : {ptz::decode(nullptr, size, c), ptz::read_header(nullptr, size, h),
                                 ptz::decode_chunks(nullptr, size, 0, 1, c)}) {
      CHECK(s.code == ptz::StatusCode::invalid_argument);
      CHECK(s.message == "null data with a non-zero size");
    }
  }
}

TEST_CASE("decoder and encoder: a failed call leaves header, stats and outputs reset", "[hostile]") {
  const std::vector<uint8_t> good = sample_file(ptz::Coder::axial);
  const std::vector<uint8_t> bad(good.begin(), good.begin() + 100);
  ptz::Header h;
  h.points = 42;
  h.bits = 9;
  CHECK_FALSE(ptz::read_header(bad.data(), bad.size(), h).ok());
  CHECK(h.points == 0);
  CHECK(h.bits == 0);
  ptz::Cloud c;
  ptz::DecodeStats ds;
  ds.predictors = {5, 5, 5, 5};
  CHECK_FALSE(ptz::decode(bad.data(), bad.size(), c, {}, &ds).ok());
  CHECK(ds.predictors == (std::array<uint64_t, 4>{0, 0, 0, 0}));
  // Damage behind a valid checksum: the walk fails part-way, its partial counts go.
  std::vector<uint8_t> damaged = good;
  bool failed_in_walk = false;
  for (size_t i = 64 + 40 + 20; i < damaged.size() - 4 && !failed_in_walk; i += 7) {
    damaged = good;
    damaged[i] ^= 0x5a;
    reseal(damaged);
    ds.predictors = {5, 5, 5, 5};
    if (const ptz::Status s = ptz::decode(damaged.data(), damaged.size(), c, {}, &ds); !s.ok()) {
      failed_in_walk = true;
      CHECK(s.code == ptz::StatusCode::corrupt);  // a stream that describes impossible points
      CHECK(ds.predictors == (std::array<uint64_t, 4>{0, 0, 0, 0}));
      CHECK(c.q.empty());
    }
  }
  CHECK(failed_in_walk);
  ptz::EncodeStats es;
  es.points = 7;
  std::vector<uint8_t> out{1, 2, 3};
  const double nan_point[3] = {NAN, 0, 0};
  CHECK_FALSE(ptz::encode(nan_point, 1, {}, out, &es).ok());
  CHECK(es.points == 0);
  CHECK(out.empty());
}

// A file of many copies of few points is short for its point count, so its output
// is not reserved whole but grows as it decodes: the limit allows for the move.
TEST_CASE("decoder: the memory limit counts the output's growth where it cannot be reserved", "[hostile]") {
  Points copies;
  for (int i = 0; i < 200000; ++i) copies.insert(copies.end(), {double(i % 3), 0.0, 0.0});
  const std::vector<uint8_t> f = encode_or_fail(copies, ptz::Coder::axial);
  ptz::Header h;
  REQUIRE(ptz::read_header(f.data(), f.size(), h).ok());
  REQUIRE(h.points == 200000);
  REQUIRE(f.size() * 64 < h.points);  // not plausible from its size: grown, not reserved
  const uint64_t need = h.points * 12 * 2 + 3 * h.unique_points;
  ptz::DecodeLimits limits;
  ptz::Cloud c;
  limits.max_memory = need - 1;
  const ptz::Status over = ptz::decode(f.data(), f.size(), c, limits);
  CHECK(over.code == ptz::StatusCode::limit_exceeded);
  CHECK(over.message.find("for the memory limit") != std::string::npos);
  limits.max_memory = need + 64 * 64;  // and the walk's first frames
  REQUIRE(ptz::decode(f.data(), f.size(), c, limits).ok());
  CHECK(c.size() == 200000);
  CHECK(c.q.capacity() == c.q.size());  // grown to the output exactly, not past it
}

TEST_CASE("decoder: every truncation of a file is an error", "[hostile]") {
  for (ptz::Coder coder : {ptz::Coder::axial, ptz::Coder::radial}) {
    std::vector<uint8_t> f = sample_file(coder);
    for (size_t n = 0; n < f.size(); ++n) {
      ptz::Cloud c;
      REQUIRE_FALSE(ptz::decode(f.data(), n, c).ok());
      REQUIRE(c.q.empty());
    }
  }
}

// A file cut short after its chunk table is named as truncated, with both sizes;
// one of full length with a changed byte is a checksum mismatch.
TEST_CASE("decoder: a cut-off file says it is truncated, a changed one that it is corrupt", "[hostile]") {
  std::vector<uint8_t> f = sample_file(ptz::Coder::axial);
  const size_t table_end = 64 + 40;  // one chunk
  REQUIRE(f.size() > table_end + 8);
  for (size_t n : {table_end, table_end + 1, f.size() / 2, f.size() - 1}) {
    INFO(n << " of " << f.size() << " bytes");
    ptz::Cloud c;
    ptz::Status s = ptz::decode(f.data(), n, c);
    CHECK(s.code == ptz::StatusCode::corrupt);
    CHECK(s.message == "truncated .ptz file: " + std::to_string(n) + " of " + std::to_string(f.size()) +
                           " bytes (cut short in download or copy?)");
  }
  std::vector<uint8_t> g = f;
  g[g.size() / 2] ^= 0x10;
  ptz::Cloud c;
  ptz::Status changed = ptz::decode(g.data(), g.size(), c);
  CHECK(changed.code == ptz::StatusCode::corrupt);
  CHECK(changed.message == "corrupt .ptz file (checksum mismatch)");
  g = f;
  g.push_back(0);  // longer than its table says: not a truncation
  CHECK(ptz::decode(g.data(), g.size(), c).message == "corrupt .ptz file (checksum mismatch)");
}

TEST_CASE("decoder: a changed byte anywhere fails the checksum", "[hostile]") {
  std::vector<uint8_t> f = sample_file(ptz::Coder::radial);
  for (size_t i = 0; i < f.size(); ++i) {
    std::vector<uint8_t> g = f;
    g[i] ^= 0x10;
    ptz::Cloud c;
    ptz::Status s = ptz::decode(g.data(), g.size(), c);
    REQUIRE_FALSE(s.ok());
  }
}

TEST_CASE("decoder: damage behind a valid checksum is caught or decodes to valid points", "[hostile]") {
  std::mt19937 rng(7);
  for (ptz::Coder coder : {ptz::Coder::axial, ptz::Coder::radial}) {
    const std::vector<uint8_t> f = sample_file(coder);
    ptz::Header h;
    REQUIRE(ptz::read_header(f.data(), f.size(), h).ok());
    int rejected = 0;
    for (int trial = 0; trial < 3000; ++trial) {
      std::vector<uint8_t> g = f;
      int flips = 1 + int(rng() % 4);
      for (int k = 0; k < flips; ++k) g[rng() % (g.size() - 4)] ^= uint8_t(1 + rng() % 255);
      reseal(g);
      ptz::Cloud c;
      const ptz::Status s = ptz::decode(g.data(), g.size(), c);
      if (!s.ok()) {
        ++rejected;
        REQUIRE(c.q.empty());
        // A damaged file is corrupt; damage to the version, the attribute count or a
        // point count may also make a file this decoder cannot take.
        INFO(s.message);
        REQUIRE((s.code == ptz::StatusCode::corrupt || s.code == ptz::StatusCode::unsupported ||
                 s.code == ptz::StatusCode::limit_exceeded));
        continue;
      }
      const uint32_t maxq = (1u << c.header.bits) - 1;
      REQUIRE(c.q.size() == 3 * c.header.points);
      for (uint32_t v : c.q) REQUIRE(v <= maxq);
    }
    CHECK(rejected > 1500);  // most damage is detected as such
  }
}

TEST_CASE("decoder: impossible header fields are rejected", "[hostile]") {
  const std::vector<uint8_t> f = sample_file(ptz::Coder::axial);
  struct Edit {
    size_t offset;
    uint8_t value;
    const char* what;
    ptz::StatusCode code;
  };
  constexpr ptz::StatusCode corrupt = ptz::StatusCode::corrupt, unsupported = ptz::StatusCode::unsupported;
  const Edit edits[] = {
      {4, 2, "version", unsupported}, {16, 3, "bits below 4", corrupt},           {16, 30, "bits above 21", corrupt},
      {17, 7, "coder", corrupt},      {18, 9, "more than 8 attributes", corrupt}, {20, 0, "chunk count", corrupt},
      {15, 0x40, "points", corrupt},  {71, 0x7f, "chunk points", corrupt}};
  for (const Edit& e : edits) {
    std::vector<uint8_t> g = f;
    g[e.offset] = e.value;
    reseal(g);
    ptz::Cloud c;
    INFO(e.what);
    CHECK(ptz::decode(g.data(), g.size(), c).code == e.code);
  }
  std::vector<uint8_t> nan = f;
  const double bad = std::nan("");
  std::memcpy(&nan[24], &bad, 8);
  reseal(nan);
  ptz::Cloud c;
  CHECK(ptz::decode(nan.data(), nan.size(), c).code == ptz::StatusCode::corrupt);
}

TEST_CASE("decoder: the point limit is enforced before decoding", "[hostile]") {
  const std::vector<uint8_t> f = sample_file(ptz::Coder::axial);
  ptz::DecodeLimits limits;
  limits.max_points = 10;
  ptz::Cloud c;
  ptz::Status s = ptz::decode(f.data(), f.size(), c, limits);
  CHECK(s.code == ptz::StatusCode::limit_exceeded);
  CHECK(s.message.find("limit") != std::string::npos);
  limits.max_points = 1 << 20;
  limits.max_memory = 100;
  CHECK(ptz::decode(f.data(), f.size(), c, limits).code == ptz::StatusCode::limit_exceeded);
}

TEST_CASE("decoder: the memory limit holds the output up front and the walk's frames as it deepens", "[hostile]") {
  // A line of points makes a tree that is one path: its walk needs a frame a vertex.
  Points line;
  for (int i = 0; i < 3000; ++i) line.insert(line.end(), {i * 1.0, i * 0.5, 0.0});
  // A sheet makes a shallow tree: its walk needs far fewer frames than vertices.
  const Points sheet = wavy_grid(120, 100);
  for (const Points* p : std::vector<const Points*>{&line, &sheet}) {
    const std::vector<uint8_t> f = encode_or_fail(*p, ptz::Coder::axial);
    ptz::Header h;
    REQUIRE(ptz::read_header(f.data(), f.size(), h).ok());
    // The points (12 bytes each), and the child symbols: a byte a vertex, in a vector
    // that may double (no duplicates here, so the output is reserved whole).
    const uint64_t output = h.points * 12 + 3 * h.unique_points;
    ptz::DecodeLimits limits;
    ptz::Cloud c;
    limits.max_memory = output - 1;  // not even the output
    ptz::Status s = ptz::decode(f.data(), f.size(), c, limits);
    CHECK_FALSE(s.ok());
    CHECK(s.message.find("for the memory limit") != std::string::npos);
    // The output and frames for 3/8 of the vertices: enough for the sheet (its stack,
    // grown by doubling, reaches 2,048 frames, and holds 1,024 + 2,048 while it
    // moves), not for the line (3,001 frames, 2,048 + 3,001 while they move).
    limits.max_memory = output + h.unique_points * 3 / 8 * 64;
    s = ptz::decode(f.data(), f.size(), c, limits);
    if (p == &line) {
      CHECK_FALSE(s.ok());
      CHECK(s.message.find("for the memory limit") != std::string::npos);
      CHECK(c.q.empty());
    } else {
      CHECK(s.ok());
      CHECK(decoded_grid(c) == expected_grid(*p, c.header));
    }
    // With room for two frames a vertex (the stack and its move) every tree decodes.
    limits.max_memory = output + 2 * h.unique_points * 64 + 4096;
    CHECK(ptz::decode(f.data(), f.size(), c, limits).ok());
  }
}

TEST_CASE("decoder: every input the fuzzer ever crashed on now fails cleanly", "[hostile][fuzz]") {
  DIR* dir = opendir(PTZ_FUZZ_REGRESSIONS);
  REQUIRE(dir != nullptr);
  int replayed = 0;
  while (dirent* e = readdir(dir)) {
    std::string name = e->d_name;
    if (name.size() < 4 || name.substr(name.size() - 4) != ".ptz") continue;
    std::ifstream f(std::string(PTZ_FUZZ_REGRESSIONS) + "/" + name, std::ios::binary);
    std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(f)), {});
    ptz::Cloud c;
    INFO(name);
    CHECK_FALSE(ptz::decode(bytes.data(), bytes.size(), c).ok());
    CHECK(c.q.empty());
    ++replayed;
  }
  closedir(dir);
  CHECK(replayed >= 2);
}
