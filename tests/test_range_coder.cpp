// Unit tests of the binary adaptive range coder and its integer models.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "range_coder.h"

using namespace ptz;

TEST_CASE("range coder: adaptive bits round-trip and approach the entropy", "[range_coder]") {
  std::mt19937 rng(1);
  std::bernoulli_distribution one(0.05);
  std::vector<int> bits(200000);
  for (int& b : bits) b = one(rng);
  std::vector<uint8_t> buf;
  {
    RangeEncoder enc(buf);
    BitModel m;
    for (int b : bits) enc.encode_bit(m, b);
    enc.finish();
  }
  const double entropy = -(0.05 * std::log2(0.05) + 0.95 * std::log2(0.95)) * bits.size() / 8;
  CHECK(buf.size() < entropy * 1.05);
  RangeDecoder dec(buf.data(), buf.size());
  BitModel m;
  for (int b : bits) REQUIRE(dec.decode_bit(m) == b);
  CHECK_FALSE(dec.failed());
}

TEST_CASE("range coder: direct and uniform symbols round-trip", "[range_coder]") {
  std::mt19937 rng(2);
  std::vector<std::pair<uint32_t, uint32_t>> uni;  // value, total
  std::vector<std::pair<uint32_t, int>> direct;    // value, bits
  for (int i = 0; i < 5000; ++i) {
    uint32_t total = 1 + rng() % kMaxUniform;
    uni.push_back({uint32_t(rng() % total), total});
    int n = 1 + int(rng() % 16);
    direct.push_back({uint32_t(rng() & ((1u << n) - 1)), n});
  }
  std::vector<uint8_t> buf;
  RangeEncoder enc(buf);
  for (size_t i = 0; i < uni.size(); ++i) {
    enc.encode_uniform(uni[i].first, uni[i].second);
    enc.encode_direct(direct[i].first, direct[i].second);
  }
  enc.finish();
  RangeDecoder dec(buf.data(), buf.size());
  for (size_t i = 0; i < uni.size(); ++i) {
    REQUIRE(dec.decode_uniform(uni[i].second) == uni[i].first);
    REQUIRE(dec.decode_direct(direct[i].second) == direct[i].first);
  }
  CHECK_FALSE(dec.failed());
}

TEST_CASE("range coder: integer models cover their whole range", "[range_coder]") {
  const std::vector<int32_t> values = {0, 1, -1, 2, -2, 3, 7, -8, 1000, -65536, 65537, INT32_MAX, -INT32_MAX, 12345678};
  std::vector<uint8_t> buf;
  {
    RangeEncoder enc(buf);
    IntModel s;
    UIntModel u;
    for (int32_t v : values) {
      s.encode(enc, v);
      u.encode(enc, uint32_t(v));
    }
    u.encode(enc, UINT32_MAX);
    enc.finish();
  }
  RangeDecoder dec(buf.data(), buf.size());
  IntModel s;
  UIntModel u;
  for (int32_t v : values) {
    REQUIRE(s.decode(dec) == v);
    REQUIRE(u.decode(dec) == uint32_t(v));
  }
  REQUIRE(u.decode(dec) == UINT32_MAX);
  CHECK_FALSE(dec.failed());
}

TEST_CASE("range coder: reading past the end of a stream is reported, not performed", "[range_coder]") {
  std::vector<uint8_t> buf;
  {
    RangeEncoder enc(buf);
    BitModel m;
    for (int i = 0; i < 1000; ++i) enc.encode_bit(m, i % 3 == 0);
    enc.finish();
  }
  buf.resize(buf.size() / 2);
  RangeDecoder dec(buf.data(), buf.size());
  BitModel m;
  for (int i = 0; i < 1000; ++i) dec.decode_bit(m);
  CHECK(dec.overrun);
  RangeDecoder empty(nullptr, 0);
  BitModel e;
  empty.decode_bit(e);
  CHECK(empty.overrun);
}
