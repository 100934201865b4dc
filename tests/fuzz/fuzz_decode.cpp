// libFuzzer target for the .ptz decoder (build and run: scripts/fuzz.sh).
//
// LLVMFuzzerTestOneInput feeds the bytes to ptz::decode with tight limits and
// checks what ptz.h promises for untrusted input:
//   * a failed decode leaves the cloud empty;
//   * a successful one holds exactly 3 * header.points coordinates, each on the
//     grid (<= 2^bits - 1), and agrees with read_header; tree chunks and occupancy
//     chunks (FORMAT.md section 6) alike;
//   * a file of several chunks decodes on threads (DecodeLimits::threads) to the
//     same points, or fails with the same message.
// A broken invariant is a crash (__builtin_trap), so libFuzzer saves the input.
//
// LLVMFuzzerCustomMutator is structure-aware: it mutates the bytes before the
// CRC-32 and then reseals the file (the prefix and chunk checksums of version 1.1
// too: seal_checksums), so most mutants pass the checksums and reach
// the chunk table and the range decoders.  It also (usually) repairs the two
// container sums a random mutation almost always breaks (stream sizes against
// the file length, chunk point counts against the header), so the mutants get
// past read_container().  Each repair is skipped with some probability, and 1 in
// 8 mutants keep a stale checksum, so the rejection paths stay covered too.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <random>

#include "checksum.h"
#include "container.h"
#include "ptz/ptz.h"

extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t max_size);

namespace {

constexpr size_t kHeader = 64, kAttribute = 8, kEntry = 40, kCrc = 4;
constexpr size_t kChunkCountAt = 20, kPointsAt = 8, kAttributesAt = 18;

uint32_t get32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
uint64_t get64(const uint8_t* p) { return uint64_t(get32(p)) | uint64_t(get32(p + 4)) << 32; }
void put32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = uint8_t(v >> (8 * i));
}
void put64(uint8_t* p, uint64_t v) {
  put32(p, uint32_t(v));
  put32(p + 4, uint32_t(v >> 32));
}

[[noreturn]] void fail() { __builtin_trap(); }

// Makes the chunk table of body[0, n) agree with n (n excludes the checksum): the
// difference between the payload the table claims and the payload present is
// added to one stream size, and the header point count is set to the chunk sum.
void repair_container(uint8_t* body, size_t n, std::minstd_rand& rng) {
  if (n < kHeader) return;
  const uint64_t attributes = body[kAttributesAt];
  const uint64_t chunks = get32(body + kChunkCountAt);
  const uint64_t entry = kEntry + 4 * attributes;
  const uint64_t tables = kHeader + kAttribute * attributes;
  if (attributes > 8 || chunks == 0 || chunks > 4096 || tables + chunks * entry > n) return;
  const uint64_t have = n - tables - chunks * entry;
  uint64_t claimed = 0, points = 0;
  const size_t streams = 3 + attributes;
  for (uint64_t c = 0; c < chunks; ++c) {
    const uint8_t* e = body + tables + c * entry;
    for (size_t k = 0; k < streams; ++k) claimed += get32(e + (k < 3 ? 24 + 4 * k : kEntry + 4 * (k - 3)));
    points += get64(e);
  }
  if (rng() % 8 != 0) put64(body + kPointsAt, points);
  if (claimed == have || rng() % 8 == 0) return;
  // One stream of one chunk absorbs the difference, if it can.
  for (int attempt = 0; attempt < 8; ++attempt) {
    const size_t k = rng() % streams;
    uint8_t* field = body + tables + (rng() % chunks) * entry + (k < 3 ? 24 + 4 * k : kEntry + 4 * (k - 3));
    const int64_t v = int64_t(get32(field)) + int64_t(have) - int64_t(claimed);
    if (v >= 0 && v <= int64_t(UINT32_MAX)) {
      put32(field, uint32_t(v));
      return;
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  ptz::DecodeLimits limits;
  limits.max_points = uint64_t(1) << 20;
  limits.max_memory = uint64_t(64) << 20;

  ptz::Cloud cloud;
  ptz::DecodeStats stats;
  const ptz::Status s = ptz::decode(data, size, cloud, limits, &stats);
  ptz::Header header;
  const ptz::Status hs = ptz::read_header(data, size, header);
  if (hs.ok() && header.chunks > 1) {  // the threaded decode must agree, point for point or word for word
    ptz::DecodeLimits threaded = limits;
    threaded.threads = 3;
    ptz::Cloud other;
    const ptz::Status ts = ptz::decode(data, size, other, threaded);
    if (ts.message != s.message || other.q != cloud.q) fail();
  }
  if (!s.ok()) {
    if (!cloud.q.empty()) fail();  // "a failed call leaves its output empty"
    return 0;
  }
  // The decoder accepted the file: the points must be what the header says.
  const ptz::Header& h = cloud.header;
  if (!hs.ok() || header.points != h.points) fail();
  if (h.bits < ptz::kMinBits || h.bits > ptz::kMaxBits) fail();
  if (h.points > limits.max_points) fail();
  if (cloud.q.size() != 3 * h.points) fail();
  const uint32_t maxq = (uint32_t(1) << h.bits) - 1;
  for (uint32_t v : cloud.q)
    if (v > maxq) fail();
  uint64_t predicted = 0, tree_vertices = 0;
  for (uint64_t n : stats.predictors) predicted += n;
  for (const ptz::ChunkInfo& c : h.chunk_table)
    if (c.coder == ptz::GeometryCoder::tree) tree_vertices += c.unique_points;
  if (predicted != tree_vertices - h.parts) fail();  // one symbol per non-root vertex of a tree chunk
  // Exercise the dequantisers too (sanitizers check them; any float is allowed).
  if (!cloud.q.empty()) {
    std::vector<float> f(cloud.q.size());
    ptz::dequantize(cloud, f.data(), true);
    ptz::dequantize(cloud, f.data(), false);
  }
  return 0;
}

extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t max_size, unsigned int seed) {
  std::minstd_rand rng(seed ? seed : 1);
  // Small or unstructured inputs, and 1 in 16 of the rest: plain byte mutation.
  if (size < kHeader + kCrc || max_size < kHeader + kCrc || rng() % 16 == 0)
    return LLVMFuzzerMutate(data, size, max_size);

  uint8_t stale[kCrc];
  std::memcpy(stale, data + size - kCrc, kCrc);
  size_t n = LLVMFuzzerMutate(data, size - kCrc, max_size - kCrc);
  const bool keep_stale = rng() % 8 == 0;
  if (!keep_stale && rng() % 4 != 0) repair_container(data, n, rng);
  if (keep_stale) {
    std::memcpy(data + n, stale, kCrc);
  } else if (rng() % 8 == 0) {
    put32(data + n, ptz::crc32(data, n));  // the file's checksum only: version 1.1's others stay stale
  } else {
    ptz::seal_checksums(data, n + kCrc);
  }
  return n + kCrc;
}
