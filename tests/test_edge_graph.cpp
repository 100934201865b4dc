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
