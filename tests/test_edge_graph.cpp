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
using ptz_test::Shuffled;
using ptz_test::shuffled;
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

// A dense sheet of spacing 1 beside a sparse one of spacing 4, far apart, the sparse
// one across each of the three planes: the dense sheet sets the cells' size, and the
// sparse sheet's nearest lie two cells away, where the search widens to the 5x5x5
// block's shell (cells two away along z, or beside the point's column).
std::vector<Vec3i> dense_and_sparse_sheet(int plane) {
  std::vector<Vec3i> p;
  for (int a = 0; a < 60; ++a)
    for (int b = 0; b < 60; ++b) p.push_back({a, b, 0});
  for (int a = 0; a < 20; ++a)
    for (int b = 0; b < 20; ++b) {
      if (plane == 0) p.push_back({1000 + 4 * a, 500 + 4 * b, 7});
      if (plane == 1) p.push_back({1000 + 4 * a, 500, 7 + 4 * b});
      if (plane == 2) p.push_back({1000, 500 + 4 * a, 7 + 4 * b});
    }
  return sorted_unique(std::move(p));
}

// The same with the axes turned, so that the wider searches run along each axis
// (a block's cells lie in columns along z: each axis meets them differently).
std::vector<Vec3i> turned(std::vector<Vec3i> p, int times) {
  for (Vec3i& v : p)
    for (int t = 0; t < times; ++t) v = {v.z, v.x, v.y};
  return sorted_unique(std::move(p));
}

std::vector<uint32_t> row(const EdgeGraph& g, uint32_t v) {
  return {g.adjacency.begin() + g.offsets[v], g.adjacency.begin() + g.offsets[v + 1]};
}

}  // namespace

TEST_CASE("edge graph: each row holds exactly the points nearer than the k-th nearest, by brute force", "[graph]") {
  // Ties aside, a point's k nearest are exact: every point strictly nearer than its
  // k-th nearest is among them (and in its row, if no longer than L), and no other
  // point that near is in the row (a mirrored edge that short would be a k nearest).
  // Every other entry of the row is within the k-th nearest of one of its ends (a
  // wrong neighbour list shows up there: its missing point may still come back to
  // the row as a mirrored edge, but the farther point that took its place does not).
  for (const std::vector<Vec3i>& pts :
       {scattered(1500), patch_and_outliers(), line_and_cluster(), turned(line_and_cluster(), 1),
        turned(line_and_cluster(), 2), grid_sheet(40, 30), dense_and_sparse_sheet(0), dense_and_sparse_sheet(1),
        dense_and_sparse_sheet(2)}) {
    const EdgeGraph g = build_edge_graph(pts, kNeighbours, 2);
    const size_t n = pts.size();
    std::vector<int64_t> kth(n);
    for (uint32_t v = 0; v < n; ++v) {
      std::vector<int64_t> d;
      for (uint32_t w = 0; w < n; ++w)
        if (w != v) d.push_back(norm2(pts[w] - pts[v]));
      std::nth_element(d.begin(), d.begin() + (kNeighbours - 1), d.end());
      kth[v] = d[kNeighbours - 1];
    }
    size_t checked = 0, mismatched = 0, unjustified = 0;
    for (uint32_t v = 0; v < n; ++v) {
      const int64_t L2 = int64_t(std::floor(g.part_L[g.part[v]] * g.part_L[g.part[v]] + 0.5));
      std::vector<uint32_t> expected;
      for (uint32_t w = 0; w < n; ++w)
        if (w != v && norm2(pts[w] - pts[v]) < kth[v] && norm2(pts[w] - pts[v]) <= L2) expected.push_back(w);
      std::vector<uint32_t> got;
      for (uint32_t w : row(g, v)) {
        const int64_t d = norm2(pts[w] - pts[v]);
        if (d < kth[v]) got.push_back(w);
        unjustified += d > kth[v] && d > kth[w];
      }
      std::sort(got.begin(), got.end());
      ++checked;
      mismatched += got != expected;
    }
    INFO(n << " points");
    CHECK(checked == n);
    CHECK(mismatched == 0);
    CHECK(unjustified == 0);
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

namespace {

// Two flat sheets far apart, one of spacing 1 and one of spacing 3: two parts whose
// points' nearest neighbours are 1 and 3 away, and whose L are exactly that.
std::vector<Vec3i> two_spacings() {
  std::vector<Vec3i> p;
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 20; ++j) {
      p.push_back({i, j, 7});
      p.push_back({5000 + 3 * i, 3 * j, 7});
    }
  return sorted_unique(std::move(p));
}

// Three clusters of five points, spacing 1, in a row 4 and then 5 apart: each point's
// eight nearest reach into the next cluster, so this is one part, joined by edges
// longer than any point's nearest neighbour; its L is 5.
std::vector<Vec3i> three_clusters() {
  std::vector<Vec3i> p;
  for (int x0 : {0, 6, 13})
    for (Vec3i d : {Vec3i{0, 0, 0}, Vec3i{1, 0, 0}, Vec3i{2, 0, 0}, Vec3i{0, 1, 0}, Vec3i{1, 1, 0}})
      p.push_back({x0 + d.x, 9 + d.y, 9 + d.z});
  return sorted_unique(std::move(p));
}

// Whether the graph's edges of squared length at most `max_l2` connect all of `part`.
bool connects(const std::vector<Vec3i>& pts, const EdgeGraph& g, const std::vector<uint32_t>& part, int64_t max_l2) {
  std::vector<char> seen(pts.size(), 0);
  std::vector<uint32_t> stack{part[0]};
  seen[part[0]] = 1;
  size_t reached = 1;
  while (!stack.empty()) {
    const uint32_t v = stack.back();
    stack.pop_back();
    for (uint32_t w : row(g, v))
      if (!seen[w] && norm2(pts[w] - pts[v]) <= max_l2) {
        seen[w] = 1;
        ++reached;
        stack.push_back(w);
      }
  }
  return reached == part.size();
}

}  // namespace

TEST_CASE("edge graph: each part's L is the least length whose edges connect it", "[graph]") {
  // That is the longest edge of the part's minimum spanning tree.  The graph keeps
  // every k-nearest edge no longer than L, so the part must be connected by its
  // edges up to L and not by those shorter than L; and no edge leaves a part.
  for (const std::vector<Vec3i>& pts : {scattered(1500), patch_and_outliers(), line_and_cluster(), grid_sheet(40, 30),
                                        two_spacings(), three_clusters()}) {
    const EdgeGraph g = build_edge_graph(pts, kNeighbours, 2);
    std::vector<std::vector<uint32_t>> parts(g.part_root.size());
    bool inside = true;
    for (uint32_t v = 0; v < pts.size(); ++v) {
      parts[g.part[v]].push_back(v);
      for (uint32_t w : row(g, v)) inside &= g.part[w] == g.part[v];
    }
    INFO(pts.size() << " points, " << parts.size() << " parts");
    CHECK(inside);
    size_t connected = 0, minimal = 0;
    for (size_t p = 0; p < parts.size(); ++p) {
      const int64_t L2 = int64_t(std::floor(g.part_L[p] * g.part_L[p] + 0.5));
      connected += connects(pts, g, parts[p], L2);
      minimal += parts[p].size() == 1 ? L2 == 0 : !connects(pts, g, parts[p], L2 - 1);
    }
    CHECK(connected == parts.size());
    CHECK(minimal == parts.size());
  }
  CHECK((build_edge_graph(two_spacings(), kNeighbours, 1).part_L == std::vector<double>{1.0, 3.0}));
  CHECK((build_edge_graph(three_clusters(), kNeighbours, 1).part_L == std::vector<double>{5.0}));
}
