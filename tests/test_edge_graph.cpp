// The kNN graph and its bound L (steps 1 and 2) built on several threads: each
// thread takes a run of cells, and the graph must not depend on the split.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "edge_graph.h"
#include "grid_points.h"

using namespace ptz;
using ptz_test::grid_sheet;
using ptz_test::sorted_unique;

namespace {

std::vector<Vec3i> scattered(int n) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> d(0, 4000);
  std::vector<Vec3i> p;
  for (int i = 0; i < n; ++i) p.push_back({d(rng), d(rng), d(rng) / 8});
  return sorted_unique(std::move(p));
}

// A dense patch with a few points far from it and from each other: their nearest
// lie beyond every block of cells the search widens to, so the k-d tree answers.
std::vector<Vec3i> patch_and_outliers() {
  std::vector<Vec3i> p = grid_sheet(120, 110);
  for (int i = 0; i < 12; ++i) p.push_back({100000 + 40000 * i, 300000 - 17000 * i, 5 + 90000 * (i % 3)});
  return p;
}

}  // namespace

TEST_CASE("edge graph: the same on one thread and on several", "[graph]") {
  // The sheet is big enough to be split between threads (the cell search splits above
  // 4096 cells per thread, the row sort above 65536 points).
  for (const std::vector<Vec3i>& pts : {grid_sheet(300, 240), scattered(80000), patch_and_outliers()}) {
    const EdgeGraph one = build_edge_graph(pts, kNeighbours, 1);
    REQUIRE(one.adjacency.size() > pts.size());  // a real graph, not an empty one
    bool every_point_has_an_edge = true;
    for (uint32_t v = 0; v < pts.size(); ++v) every_point_has_an_edge &= one.offsets[v + 1] > one.offsets[v];
    CHECK(every_point_has_an_edge);
    for (int threads : {2, 3, 8}) {
      // Compared as booleans: Catch would print a mismatch of these vectors for minutes.
      const EdgeGraph many = build_edge_graph(pts, kNeighbours, threads);
      CHECK((many.offsets == one.offsets));
      CHECK((many.adjacency == one.adjacency));
      CHECK((many.part == one.part));
      CHECK((many.part_L == one.part_L));
      CHECK((many.part_root == one.part_root));
    }
  }
}

namespace {

// Points on a line with growing gaps, beside a tight cluster near the grid's
// origin: many points' nearest lie beyond the 3x3x3 block (wider searches, cells
// at the low edge of the key), and some beyond every block (the k-d tree).
std::vector<Vec3i> line_and_cluster() {
  std::vector<Vec3i> p;
  for (int i = 0; i < 300; ++i) p.push_back({i * i / 3, 7 * i, 2 * i});
  for (int i = 0; i < 400; ++i) p.push_back({i % 9, (i / 9) % 7, i / 63});
  return sorted_unique(std::move(p));
}

// The points a random permutation apart: stored in shuffled order, ranked by
// their place in `pts`.
struct Shuffled {
  std::vector<Vec3i> pts;
  std::vector<uint32_t> rank;  // of each stored point: its index in the original
};
Shuffled shuffled(const std::vector<Vec3i>& pts, unsigned seed) {
  std::vector<uint32_t> order(pts.size());
  for (uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), std::mt19937(seed));
  Shuffled s;
  for (uint32_t o : order) s.pts.push_back(pts[o]);
  s.rank = order;
  return s;
}

std::vector<uint32_t> row(const EdgeGraph& g, uint32_t v) {
  return {g.adjacency.begin() + g.offsets[v], g.adjacency.begin() + g.offsets[v + 1]};
}

}  // namespace

TEST_CASE("edge graph: each row holds exactly the points nearer than the k-th nearest, by brute force", "[graph]") {
  // Ties aside, a point's k nearest are exact: every point strictly nearer than its
  // k-th nearest is among them (and in its row, if no longer than L), and no other
  // point that near is in the row (a mirrored edge that short would be a k nearest).
  for (const std::vector<Vec3i>& pts :
       {scattered(1500), patch_and_outliers(), line_and_cluster(), grid_sheet(40, 30)}) {
    const EdgeGraph g = build_edge_graph(pts, kNeighbours, 2);
    const size_t n = pts.size();
    size_t checked = 0, mismatched = 0;
    for (uint32_t v = 0; v < n; ++v) {
      std::vector<int64_t> d;
      for (uint32_t w = 0; w < n; ++w)
        if (w != v) d.push_back(norm2(pts[w] - pts[v]));
      std::nth_element(d.begin(), d.begin() + (kNeighbours - 1), d.end());
      const int64_t kth = d[kNeighbours - 1];
      const int64_t L2 = int64_t(std::floor(g.part_L[g.part[v]] * g.part_L[g.part[v]] + 0.5));
      std::vector<uint32_t> expected;
      for (uint32_t w = 0; w < n; ++w)
        if (w != v && norm2(pts[w] - pts[v]) < kth && norm2(pts[w] - pts[v]) <= L2) expected.push_back(w);
      std::vector<uint32_t> got;
      for (uint32_t w : row(g, v))
        if (norm2(pts[w] - pts[v]) < kth) got.push_back(w);
      std::sort(got.begin(), got.end());
      ++checked;
      mismatched += got != expected;
    }
    INFO(n << " points");
    CHECK(checked == n);
    CHECK(mismatched == 0);
  }
}

TEST_CASE("edge graph: points stored in another order and ranked give the same graph, renumbered", "[graph]") {
  for (const std::vector<Vec3i>& pts : {grid_sheet(120, 90), patch_and_outliers(), line_and_cluster()}) {
    const EdgeGraph a = build_edge_graph(pts, kNeighbours, 1);
    const Shuffled s = shuffled(pts, 5);
    const EdgeGraph b = build_edge_graph(s.pts, kNeighbours, 2, s.rank);
    INFO(pts.size() << " points");
    REQUIRE(b.part_root.size() == a.part_root.size());
    bool roots = true, parts = true, rows = true;
    for (size_t p = 0; p < a.part_root.size(); ++p) roots &= s.rank[b.part_root[p]] == a.part_root[p];
    for (uint32_t v = 0; v < s.pts.size(); ++v) {
      const uint32_t o = s.rank[v];
      parts &= b.part[v] == a.part[o];
      std::vector<uint32_t> rb;
      for (uint32_t w : row(b, v)) rb.push_back(s.rank[w]);
      std::vector<uint32_t> ra = row(a, o);
      std::sort(rb.begin(), rb.end());
      std::sort(ra.begin(), ra.end());
      rows &= rb == ra;
    }
    CHECK(roots);
    CHECK(parts);
    CHECK(rows);
    CHECK((b.part_L == a.part_L));
  }
}
