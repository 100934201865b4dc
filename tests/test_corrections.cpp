// Unit tests of the axial and radial correction coders.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <set>
#include <tuple>

#include "corrections.h"
#include "symbol_stream.h"

using namespace ptz;

TEST_CASE("radial: rounded length is exact", "[corrections]") {
  for (int x = -20; x <= 20; ++x)
    for (int y = -20; y <= 20; ++y)
      for (int z = -3; z <= 3; ++z) {
        double l = std::sqrt(double(x * x + y * y + z * z));
        REQUIRE(rounded_length({x, y, z}) == uint32_t(std::floor(l + 0.5)));
      }
  CHECK(rounded_length({1000000, 0, 0}) == 1000000u);
}

TEST_CASE("radial: each shell lists exactly the vectors of its rounded length, sorted", "[corrections]") {
  size_t total = 0;
  for (uint32_t r = 0; r <= 12; ++r) {
    const auto& s = shells::shell(r);
    std::set<std::tuple<int, int, int>> seen;
    for (size_t i = 0; i < s.size(); ++i) {
      Vec3i v{s[i].x, s[i].y, s[i].z};
      REQUIRE(rounded_length(v) == r);
      REQUIRE(shells::index_of(v, r) == i);
      seen.insert({v.x, v.y, v.z});
      if (i) REQUIRE(std::make_tuple(s[i - 1].x, s[i - 1].y, s[i - 1].z) < std::make_tuple(v.x, v.y, v.z));
    }
    REQUIRE(seen.size() == s.size());
    total += s.size();
  }
  size_t brute = 0;
  for (int x = -13; x <= 13; ++x)
    for (int y = -13; y <= 13; ++y)
      for (int z = -13; z <= 13; ++z) brute += rounded_length({x, y, z}) <= 12;
  CHECK(total == brute);
  CHECK(shells::shell(kRadialMaxShell).size() < kMaxUniform);
}

TEST_CASE("radial: the encoder's sizes and places, from the shells' directories, are the table's", "[corrections]") {
  // Every vector of every shell: the encoder never builds the table, so its index
  // must be the vector's place there exactly, or the decoder reads another vector.
  size_t mismatched = 0, vectors = 0;
  for (uint32_t r = 0; r <= kRadialMaxShell; ++r) {
    const auto& s = shells::shell(r);
    mismatched += shells::size(r) != s.size();
    for (size_t i = 0; i < s.size(); ++i) mismatched += shells::index_of({s[i].x, s[i].y, s[i].z}, r) != i;
    vectors += s.size();
  }
  CHECK(vectors > 1000000);  // all 65 shells, 1.1 million vectors
  CHECK(mismatched == 0);
}

TEST_CASE("corrections: axial and radial round-trip short and long corrections", "[corrections]") {
  std::mt19937 rng(4);
  std::vector<std::pair<CorrectionContext, Vec3i>> cs;
  std::uniform_real_distribution<double> unit(-1, 1);
  for (int i = 0; i < 20000; ++i) {
    int range = i % 10 == 0 ? 5000 : (i % 3 == 0 ? 70 : 6);  // beyond the radial table too
    std::uniform_int_distribution<int> c(-range, range);
    CorrectionContext ctx{Predictor(i % 4), Vec3d{unit(rng), unit(rng), unit(rng)}, Vec3i{c(rng), c(rng), c(rng)},
                          uint8_t(i % kMagnitudeClasses)};
    cs.push_back({ctx, Vec3i{c(rng), c(rng), c(rng)}});
  }
  cs.push_back({CorrectionContext{}, Vec3i{(1 << 22), -(1 << 22), 0}});
  for (int mode = 0; mode < 4; ++mode) {
    const bool radial = mode & 1;
    const ContextSet set = mode & 2 ? ContextSet::rich : ContextSet::simple;
    std::vector<uint8_t> buf;
    {
      RangeEncoder enc(buf);
      AxialCoder ax(set);
      RadialCoder rad(set);
      for (auto& [p, c] : cs) radial ? rad.encode(enc, p, c) : ax.encode(enc, p, c);
      enc.finish();
    }
    RangeDecoder dec(buf.data(), buf.size());
    AxialCoder ax(set);
    RadialCoder rad(set);
    for (auto& [p, c] : cs) REQUIRE((radial ? rad.decode(dec, p) : ax.decode(dec, p)) == c);
    CHECK_FALSE(dec.failed());
  }
}

// The encoder picks predictors by the bits the coders would spend (rate.cpp): those
// prices must be what the coders then actually spend.
TEST_CASE("rate: cost() predicts the coded size of corrections and symbols", "[corrections][rate]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1, 1);
  std::geometric_distribution<int> small(0.35);
  for (int mode = 0; mode < 4; ++mode) {
    const bool radial = mode & 1;
    const ContextSet set = mode & 2 ? ContextSet::rich : ContextSet::simple;
    std::vector<uint8_t> buf;
    RangeEncoder enc(buf);
    AxialCoder ax(set);
    RadialCoder rad(set);
    SymbolCoder sym;
    double predicted = 0;
    for (int i = 0; i < 30000; ++i) {
      auto comp = [&] {
        int v = i % 50 == 0 ? int(unit(rng) * 3000) : small(rng);
        return rng() & 1 ? -v : v;
      };
      CorrectionContext ctx{Predictor(i % 4), Vec3d{unit(rng), unit(rng), unit(rng)}, Vec3i{comp(), comp(), comp()},
                            uint8_t(i % kMagnitudeClasses)};
      const Vec3i c{comp(), comp(), comp()};
      predicted += radial ? rad.cost(ctx, c) : ax.cost(ctx, c);
      radial ? rad.encode(enc, ctx, c) : ax.encode(enc, ctx, c);
      const uint8_t own = uint8_t(i % 5), prev = uint8_t((i / 5) % 5), s = uint8_t(i % 7 < 4 ? 3 : i % 5);
      predicted += sym.cost(own, prev, s);
      sym.encode(enc, own, prev, s);
    }
    enc.finish();
    const double actual = 8.0 * double(buf.size());
    INFO("mode " << mode << ": predicted " << predicted << " bits, coded " << actual);
    CHECK(std::fabs(predicted - actual) < 0.01 * actual);
  }
}
