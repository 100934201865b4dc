// Exact round trips: the decoded multiset of grid points equals the quantised input.
#include <catch2/catch.hpp>

#include <dirent.h>

#include <chrono>
#include <set>
#include <string>

#include "encode_limits.h"  // the codec's internal tuning: kChunkBytesPerPoint
#include "io/io.h"
#include "knn.h"  // kGraphNeighbours
#include "skip.h"
#include "test_util.h"
#include "tree_search.h"  // kTreeCosts, tree_cost_name

using namespace ptz_test;

namespace {

void check_round_trip(const Points& p, ptz::Coder coder, int bits = 12) {
  std::vector<uint8_t> file = encode_or_fail(p, coder, bits);
  ptz::Cloud cloud;
  ptz::Status s = ptz::decode(file.data(), file.size(), cloud);
  REQUIRE(s.ok());
  REQUIRE(cloud.header.points == p.size() / 3);
  REQUIRE(cloud.header.coder == coder);
  REQUIRE(decoded_grid(cloud) == expected_grid(p, cloud.header));
}

struct Case {
  const char* name;
  Points points;
};

std::vector<Case> synthetic_cases() {
  return {
      {"plane grid", plane_grid(60, 50)},
      {"curved sheet grid", wavy_grid(80, 70)},
      {"sphere lat-long grid", sphere_latlong(40, 80)},
      {"random sphere", random_sphere(3000)},
      {"random noise", random_noise(2000)},
      {"one point", {1.5, -2.0, 3.0}},
      {"two points", {0, 0, 0, 1, 2, 3}},
      {"all points equal", Points(3 * 500, 7.25)},
      {"collinear points",
       [] {
         Points p;
         for (int i = 0; i < 700; ++i) p.insert(p.end(), {i * 0.5, i * 0.25, -i * 1.0});
         return p;
       }()},
      {"two far-apart parts", concat(wavy_grid(40, 40), translated(wavy_grid(40, 40), 100.0))},
      {"duplicated grid", concat(plane_grid(30, 30), plane_grid(30, 30))},
      {"large curved sheet (context sets settled on a prefix)", wavy_grid(300, 240)},
  };
}

}  // namespace

TEST_CASE("round trip: synthetic clouds decode to exactly the quantised points", "[roundtrip]") {
  for (const Case& c : synthetic_cases())
    for (ptz::Coder coder : {ptz::Coder::axial, ptz::Coder::radial}) {
      INFO(c.name << " with the " << ptz::coder_name(coder) << " coder");
      check_round_trip(c.points, coder);
    }
}

TEST_CASE("round trip: every bit depth from 4 to 21", "[roundtrip]") {
  Points p = concat(sphere_latlong(20, 40), random_noise(300));
  for (int bits = ptz::kMinBits; bits <= ptz::kMaxBits; ++bits) {
    INFO("bits " << bits);
    check_round_trip(p, ptz::Coder::axial, bits);
    check_round_trip(p, ptz::Coder::radial, bits);
  }
}

TEST_CASE("round trip: more points than a coarse grid has cells become counted duplicates", "[roundtrip]") {
  Points p = random_noise(30000);
  ptz::EncodeStats st;
  std::vector<uint8_t> f = encode_or_fail(p, ptz::CoderChoice::automatic, 4, &st);
  CHECK(st.unique_points <= 16 * 16 * 16);
  CHECK(st.points == 30000);
  ptz::Cloud c;
  REQUIRE(ptz::decode(f.data(), f.size(), c).ok());
  CHECK(decoded_grid(c) == expected_grid(p, c.header));
}

TEST_CASE("round trip: automatic coder keeps the smaller of axial and radial", "[roundtrip]") {
  for (const Points& p : {random_sphere(4000), wavy_grid(300, 240)}) {
    ptz::EncodeStats st;
    std::vector<uint8_t> best = encode_or_fail(p, ptz::CoderChoice::automatic, 12, &st);
    size_t axial = encode_or_fail(p, ptz::Coder::axial).size(), radial = encode_or_fail(p, ptz::Coder::radial).size();
    CHECK(best.size() == std::min(axial, radial));
    CHECK(st.axial_bytes == axial);
    CHECK(st.radial_bytes == radial);
  }
}

TEST_CASE("encoder: each stage's wall time is reported, and together they fit in the call", "[roundtrip]") {
  Points p = wavy_grid(80, 70);
  ptz::EncodeProfile st;
  std::vector<uint8_t> out;
  const auto t0 = std::chrono::steady_clock::now();
  REQUIRE(ptz::encode(p.data(), p.size() / 3, {}, out, nullptr, &st).ok());
  const double call = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK(st.quantize_seconds > 0);
  CHECK(st.graph_seconds > 0);
  CHECK(st.forest_seconds > 0);
  CHECK(st.streams_seconds > 0);
  CHECK(st.quantize_seconds + st.graph_seconds + st.forest_seconds + st.streams_seconds <= call);
  // The graph's parts, each timed within it.
  CHECK(st.neighbours_seconds > 0);
  CHECK(st.rows_seconds > 0);
  CHECK(st.bounds_seconds > 0);
  CHECK(st.neighbours_seconds + st.rows_seconds + st.bounds_seconds <= st.graph_seconds);
}

TEST_CASE("encoder: the stats give the grid, as the header does, and a profile changes no byte", "[roundtrip]") {
  for (const Points& p : {wavy_grid(60, 50), translated(random_noise(500), 1e6)}) {
    for (int bits : {7, 12, 18}) {
      INFO(bits << " bits");
      ptz::EncodeOptions o;
      o.bits = bits;
      std::vector<uint8_t> plain, profiled;
      ptz::EncodeStats st;
      ptz::EncodeProfile profile;
      REQUIRE(ptz::encode(p.data(), p.size() / 3, o, plain).ok());
      REQUIRE(ptz::encode(p.data(), p.size() / 3, o, profiled, &st, &profile).ok());
      CHECK(plain == profiled);
      ptz::Header h;
      REQUIRE(ptz::read_header(plain.data(), plain.size(), h).ok());
      CHECK(st.bits == h.bits);
      CHECK(st.bits == bits);
      CHECK(st.step == h.step);
      CHECK(st.origin == h.origin);
      CHECK(st.total_bytes == plain.size());
      CHECK(profile.trees.size() == ptz::kTreeCosts);
      CHECK(profile.graphs.size() == ptz::kGraphSizes);
    }
  }
}

TEST_CASE("determinism: the same input gives the same bytes", "[roundtrip]") {
  Points p = wavy_grid(70, 60);
  CHECK(encode_or_fail(p, ptz::CoderChoice::automatic) == encode_or_fail(p, ptz::CoderChoice::automatic));
}

TEST_CASE("determinism: candidate encodings on threads give the same bytes as on one", "[roundtrip]") {
  // The last cloud is large enough (over 65536 points) for each coder to settle its
  // context set on a prefix of the walk and write only that one in full.
  for (const Points& p : {wavy_grid(70, 60), concat(random_sphere(2000), plane_grid(30, 30)), wavy_grid(300, 240)}) {
    std::vector<double> xyz(p.begin(), p.end());
    std::vector<uint8_t> one, many;
    ptz::EncodeOptions opt;
    ptz::EncodeStats st1, st4;
    REQUIRE(ptz::encode(xyz.data(), xyz.size() / 3, opt, one, &st1).ok());
    opt.threads = 4;
    REQUIRE(ptz::encode(xyz.data(), xyz.size() / 3, opt, many, &st4).ok());
    CHECK(one == many);
    CHECK(st1.axial_bytes == st4.axial_bytes);
    CHECK(st1.radial_bytes == st4.radial_bytes);
    CHECK(st1.coder == st4.coder);
  }
}

TEST_CASE("effort 2: tries more spanning trees, never a larger file, same points", "[roundtrip]") {
  for (const Points& p : {wavy_grid(60, 50), concat(random_sphere(1500), plane_grid(25, 25)), random_noise(800)}) {
    std::vector<double> xyz(p.begin(), p.end());
    ptz::EncodeOptions opt;
    std::vector<uint8_t> one, two;
    REQUIRE(ptz::encode(xyz.data(), xyz.size() / 3, opt, one).ok());
    opt.effort = 2;
    REQUIRE(ptz::encode(xyz.data(), xyz.size() / 3, opt, two).ok());
    CHECK(two.size() <= one.size());
    ptz::Cloud a, b;
    REQUIRE(ptz::decode(one.data(), one.size(), a).ok());
    REQUIRE(ptz::decode(two.data(), two.size(), b).ok());
    CHECK(decoded_grid(a) == decoded_grid(b));
  }
  std::vector<uint8_t> out;
  ptz::EncodeOptions bad;
  bad.effort = 3;
  const double xyz[3] = {0, 0, 0};
  ptz::Status s = ptz::encode(xyz, 1, bad, out);
  CHECK(s.code == ptz::StatusCode::invalid_argument);
  CHECK(s.message.find("effort") != std::string::npos);
  CHECK(out.empty());
}

TEST_CASE("tree cost names: one per cost, distinct, none past the last", "[roundtrip]") {
  std::set<std::string> names;
  for (size_t i = 0; i < ptz::kTreeCosts; ++i) {
    REQUIRE(ptz::tree_cost_name(i) != nullptr);
    names.insert(ptz::tree_cost_name(i));
  }
  CHECK(names.size() == ptz::kTreeCosts);
  CHECK(std::string(ptz::tree_cost_name(0)) == "paper");  // effort 1's only cost
  CHECK(ptz::tree_cost_name(ptz::kTreeCosts) == nullptr);
}

// One cloud encoded at effort 1 and at effort 2, with the stats and the profile of
// each.
struct TwoEfforts {
  std::vector<uint8_t> one, two;
  ptz::EncodeStats s1, s2;
  ptz::EncodeProfile p1, p2;
};
TwoEfforts encode_at_both_efforts(const Points& points) {
  std::vector<double> xyz(points.begin(), points.end());
  ptz::EncodeOptions opt;
  opt.geometry = ptz::GeometryChoice::tree;
  TwoEfforts r;
  REQUIRE(ptz::encode(xyz.data(), xyz.size() / 3, opt, r.one, &r.s1, &r.p1).ok());
  opt.effort = 2;
  REQUIRE(ptz::encode(xyz.data(), xyz.size() / 3, opt, r.two, &r.s2, &r.p2).ok());
  return r;
}

// How many chunks kept each tree cost, and each graph size, in the profile's order.
std::vector<uint32_t> trees_kept(const ptz::EncodeProfile& p) {
  std::vector<uint32_t> chunks;
  for (const ptz::EncodeProfile::TreeChoice& c : p.trees) chunks.push_back(c.chunks);
  return chunks;
}
std::vector<uint32_t> graphs_kept(const ptz::EncodeProfile& p) {
  std::vector<uint32_t> chunks;
  for (const ptz::EncodeProfile::GraphChoice& c : p.graphs) chunks.push_back(c.chunks);
  return chunks;
}

// The rate tree wins by about 13% on the depth image and loses by about 4% on the
// sheet (where the paper's cost and two of its variants tie).
TEST_CASE("effort 2: the estimated-rate tree is kept for a depth image, not for a smooth sheet", "[roundtrip]") {
  struct Expect {
    const char* name;
    Points points;
    bool rate;
  };
  for (const Expect& e :
       {Expect{"depth image", depth_image(160, 120), true}, Expect{"curved sheet", wavy_grid(160, 140), false}}) {
    INFO(e.name);
    const auto [one, two, s1, s2, p1, p2] = encode_at_both_efforts(e.points);
    INFO("effort 1 " << one.size() << " B, effort 2 " << two.size() << " B");
    CHECK(trees_kept(p1) == std::vector<uint32_t>{1, 0, 0, 0, 0});  // effort 1: the paper's tree only
    const std::vector<uint32_t> t2 = trees_kept(p2);
    CHECK(t2[0] + t2[1] + t2[2] + t2[3] + t2[4] == 1);
    CHECK(t2[4] == (e.rate ? 1u : 0u));
    CHECK(std::string(p2.trees[4].cost) == "rate");
    CHECK(std::string(ptz::tree_cost_name(4)) == "rate");
    if (e.rate)
      CHECK(two.size() < one.size());
    else
      CHECK(two.size() <= one.size());
    ptz::Cloud a, b;
    REQUIRE(ptz::decode(one.data(), one.size(), a).ok());
    REQUIRE(ptz::decode(two.data(), two.size(), b).ok());
    CHECK(decoded_grid(b) == expected_grid(e.points, b.header));
    CHECK(decoded_grid(a) == decoded_grid(b));
  }
}

// Effort 1 builds the graph of the 6 nearest only; effort 2 each size of
// kGraphNeighbours, and keeps one.
TEST_CASE("effort 2: tries every neighbour graph size and keeps one, effort 1 the 6 nearest only", "[roundtrip]") {
  REQUIRE(ptz::kGraphNeighbours[0] == 6);
  bool other = false;  // some cloud keeps a graph that effort 1 does not build
  struct Expect {
    const char* name;
    Points points;
  };
  for (const Expect& e : {Expect{"depth image", depth_image(160, 120)}, Expect{"curved sheet", wavy_grid(160, 140)},
                          Expect{"sphere and plane", concat(random_sphere(1500), plane_grid(25, 25))}}) {
    INFO(e.name);
    const auto [one, two, s1, s2, p1, p2] = encode_at_both_efforts(e.points);
    CHECK(graphs_kept(p1) == std::vector<uint32_t>{1, 0, 0, 0});
    for (size_t g = 0; g < ptz::kGraphSizes; ++g) CHECK(p2.graphs[g].neighbours == ptz::kGraphNeighbours[g]);
    uint32_t kept = 0;
    for (uint32_t c : graphs_kept(p2)) kept += c;
    CHECK(kept == 1);
    other = other || !graphs_kept(p2)[0];
    CHECK(two.size() <= one.size());
    // The header's parts are those of the graph that was kept.
    ptz::Cloud b;
    REQUIRE(ptz::decode(two.data(), two.size(), b).ok());
    CHECK(b.header.parts == s2.parts);
    CHECK(decoded_grid(b) == expected_grid(e.points, b.header));
  }
  CHECK(other);  // measured: the depth image keeps 5 neighbours, the sphere and plane 4
}

TEST_CASE("lossless re-encoding: decode, encode again and decode give the same points", "[roundtrip]") {
  Points p = concat(wavy_grid(50, 50), random_noise(200));
  std::vector<uint8_t> first = encode_or_fail(p, ptz::CoderChoice::automatic);
  ptz::Cloud a;
  REQUIRE(ptz::decode(first.data(), first.size(), a).ok());
  Points world(a.q.size());
  ptz::dequantize(a, world.data());
  std::vector<uint8_t> second = encode_or_fail(world, ptz::CoderChoice::automatic);
  ptz::Cloud b;
  REQUIRE(ptz::decode(second.data(), second.size(), b).ok());
  CHECK(decoded_grid(a) == decoded_grid(b));
  CHECK(b.header.step == Approx(a.header.step).epsilon(1e-12));
}

TEST_CASE("spanning forest: two far-apart copies cost about twice one copy", "[roundtrip]") {
  Points one = wavy_grid(60, 60);  // x extent 0.59
  // The copy sits 15 extents away, so that 16 bits give the pair the grid step that
  // 12 bits give one copy (16 * 0.59 / 65535 = 0.59 / 4095 to 0.02%).
  Points two = concat(one, translated(one, 15 * 0.59));
  ptz::EncodeStats s1, s2;
  size_t a = encode_or_fail(one, ptz::CoderChoice::automatic, 12, &s1).size();
  size_t b = encode_or_fail(two, ptz::CoderChoice::automatic, 16, &s2).size();
  CHECK(s2.parts == 2 * s1.parts);
  CHECK(double(b) <= 2.05 * double(a));
  CHECK(s2.max_L == Approx(s1.max_L).epsilon(0.2));  // no bridge edge between the copies
}

TEST_CASE("duplicates: every copy is kept and costs little", "[roundtrip]") {
  Points grid = wavy_grid(50, 50);
  Points four = concat(concat(grid, grid), concat(grid, grid));
  ptz::EncodeStats st;
  std::vector<uint8_t> f = encode_or_fail(four, ptz::CoderChoice::automatic, 12, &st);
  CHECK(st.unique_points == grid.size() / 3);
  size_t single = encode_or_fail(grid, ptz::CoderChoice::automatic).size();
  CHECK(f.size() < single + single / 8);
  check_round_trip(four, ptz::Coder::radial);
}

TEST_CASE("encoder: refuses empty, non-finite and out-of-range input with a message", "[roundtrip]") {
  constexpr ptz::StatusCode invalid = ptz::StatusCode::invalid_argument, limit = ptz::StatusCode::limit_exceeded;
  std::vector<uint8_t> out;
  ptz::EncodeOptions o;
  CHECK(ptz::encode(nullptr, 0, o, out).code == invalid);
  Points nan = {0, 0, 0, std::nan(""), 1, 1};
  ptz::Status s = ptz::encode(nan.data(), 2, o, out);
  CHECK(s.code == invalid);
  CHECK(s.message.find("non-finite") != std::string::npos);
  Points huge = {-1e308, 0, 0, 1e308, 0, 0};
  CHECK(ptz::encode(huge.data(), 2, o, out).code == invalid);
  Points fine = {0, 0, 0};
  CHECK(ptz::encode(nullptr, 1, o, out).code == invalid);
  o.bits = 3;
  CHECK(ptz::encode(fine.data(), 1, o, out).code == invalid);
  o.bits = 22;
  CHECK(ptz::encode(fine.data(), 1, o, out).code == invalid);
  o.bits = 12;
  o.coder = ptz::CoderChoice(9);  // no such choice
  CHECK(ptz::encode(fine.data(), 1, o, out).code == invalid);
  o.coder = ptz::CoderChoice::automatic;
  // Too many points: refused from the count alone, before the buffer is read.
  CHECK(ptz::encode(fine.data(), size_t(UINT32_MAX), o, out).code == limit);
  // Too many to quantise within the memory limit: refused from the count alone too.
  o.max_memory = 1000 * (ptz::kQuantizeBytesPerPoint + ptz::kUniqueBytesPerPoint);
  ptz::Status big = ptz::encode(fine.data(), 1001, o, out);
  CHECK(big.code == limit);
  CHECK(big.message.find("memory limit") != std::string::npos);
  CHECK(out.empty());
}

TEST_CASE("encoder: the memory limit counts distinct points and the caller's share, and says the figures",
          "[roundtrip]") {
  const Points grid = ptz_test::plane_grid(100, 100);  // 10,000 distinct points
  Points copies;
  for (int i = 0; i < 10000; ++i) copies.insert(copies.end(), {double(i % 10), 0.0, 0.0});  // 10 distinct
  ptz::EncodeOptions o;
  std::vector<uint8_t> out;
  const uint64_t distinct = ptz::encoder_memory(10000, 10000, o), few = ptz::encoder_memory(10000, 10, o);
  CHECK(few < distinct);
  CHECK(ptz::encoder_memory(10000, 0, o) <= few);  // quantising is checked first, and is the least
  o.max_memory = distinct - 1;
  ptz::Status s = ptz::encode(grid.data(), 10000, o, out);
  CHECK(s.code == ptz::StatusCode::limit_exceeded);
  CHECK(s.message.find("needs about " + std::to_string((distinct + (1 << 20) - 1) >> 20) + " MiB") !=
        std::string::npos);
  CHECK(out.empty());
  // The same count with duplicates fits: the graph and tree are of the distinct points.
  CHECK(ptz::encode(copies.data(), 10000, o, out).ok());
  o.max_memory = distinct;
  CHECK(ptz::encode(grid.data(), 10000, o, out).ok());
  // What the caller holds is counted beside the encoder's own need.
  o.memory_in_use = 1;
  CHECK(ptz::encode(grid.data(), 10000, o, out).code == ptz::StatusCode::limit_exceeded);
}

TEST_CASE("round trip: every model in ../shared/models, both coders", "[roundtrip][models]") {
  PTZ_SKIP_WITHOUT_SHARED("models");
  const std::string models = ptz_test::shared_dir("models");
  DIR* dir = opendir(models.c_str());
  REQUIRE(dir);
  std::vector<std::string> files;
  while (dirent* e = readdir(dir)) {
    std::string n = e->d_name;
    if (n != "README.md" && n[0] != '.') files.push_back(models + "/" + n);
  }
  closedir(dir);
  REQUIRE(!files.empty());
  for (const std::string& f : files) {
    ptz::io::PointSet pts;
    std::string err;
    INFO(f);
    REQUIRE(ptz::io::read_points(f, pts, err));
    for (ptz::Coder coder : {ptz::Coder::axial, ptz::Coder::radial}) check_round_trip(pts.xyz, coder);
  }
}
