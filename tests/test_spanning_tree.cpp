// The priority-first spanning forest (step 3) under every edge cost the encoder
// tries: each must span every part of the graph with the graph's own edges, and
// carry the edges and normals the decoder will compute again.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "edge_graph.h"
#include "grid_points.h"
#include "normals.h"
#include "spanning_tree.h"

using namespace ptz;
using ptz_test::grid_sheet;
using ptz_test::Shuffled;
using ptz_test::shuffled;
using ptz_test::sorted_unique;

namespace {

// Two layers of a depth image (points on whole depth steps) and a patch far away: a
// forest of two parts.
std::vector<Vec3i> layers_and_patch() {
  std::vector<Vec3i> p;
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 50; ++j) p.push_back({2 * i, 2 * j, i < 30 ? 100 : 106});
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) p.push_back({5000 + i, 5000 + j, 9000});
  return sorted_unique(std::move(p));
}

bool adjacent(const EdgeGraph& g, uint32_t u, uint32_t v) {
  const auto begin = g.adjacency.begin() + g.offsets[u], end = g.adjacency.begin() + g.offsets[u + 1];
  return std::find(begin, end, v) != end;
}

}  // namespace

TEST_CASE("spanning tree: every edge cost spans each part with the graph's edges, parents first", "[tree]") {
  const std::vector<TreeCost> costs{{5.0, 0.0}, {5.0, 0.5}, {2.0, 0.0}, {0.0, 0.0, true}};
  for (const std::vector<Vec3i>& pts : {grid_sheet(70, 60), layers_and_patch()}) {
    const EdgeGraph g = build_edge_graph(pts, 8, 1);
    for (size_t c = 0; c < costs.size(); ++c) {
      INFO("cost " << c << ", " << pts.size() << " points, " << g.part_root.size() << " parts");
      const SpanningForest f = build_spanning_forest(pts, g, costs[c]);
      REQUIRE(f.order.size() == pts.size());
      std::vector<size_t> place(pts.size(), SIZE_MAX);
      for (size_t i = 0; i < f.order.size(); ++i) {
        REQUIRE(place[f.order[i]] == SIZE_MAX);  // each vertex joins once
        place[f.order[i]] = i;
      }
      size_t roots = 0;
      for (uint32_t v = 0; v < pts.size(); ++v) {
        const uint32_t u = f.parent[v];
        if (u == kNoParent) {
          ++roots;
          CHECK(std::count(g.part_root.begin(), g.part_root.end(), v) == 1);
          CHECK(is_zero(f.edge[v]));
          continue;
        }
        CHECK(g.part[u] == g.part[v]);
        CHECK(adjacent(g, u, v));
        CHECK(place[u] < place[v]);
        CHECK(f.edge[v] == pts[v] - pts[u]);
        // Bit for bit what the decoder will compute from the parent.
        const Vec3d n = propagate_normal(f.normal[u], f.edge[u], f.edge[v]);
        CHECK((n.x == f.normal[v].x && n.y == f.normal[v].y && n.z == f.normal[v].z));
      }
      CHECK(roots == g.part_root.size());
    }
  }
}

TEST_CASE("spanning tree: the estimated-rate cost takes shorter steps than the paper's", "[tree]") {
  // Its cost grows with the square of the edge's length, the paper's with the length:
  // on a curved sheet sampled on a grid, the rate tree's edges are shorter.
  const std::vector<Vec3i> pts = grid_sheet(70, 60);
  const EdgeGraph g = build_edge_graph(pts, 8, 1);
  auto squared_lengths = [&](const TreeCost& cost) {
    const SpanningForest f = build_spanning_forest(pts, g, cost);
    int64_t sum = 0;
    for (const Vec3i& e : f.edge) sum += norm2(e);
    return sum;
  };
  const int64_t paper = squared_lengths({5.0, 0.0}), rate = squared_lengths({0.0, 0.0, true});
  INFO("sum of squared edge lengths: paper " << paper << ", rate " << rate);
  CHECK(rate < paper);
}

TEST_CASE("spanning tree: points stored in another order and ranked grow the same forest, renumbered", "[tree]") {
  // The encoder stores a chunk's points in Morton order and ranks them in (x, y, z)
  // order: every tie must go by rank, so that the forest is the one of the points in
  // (x, y, z) order.  A grid sheet ties at almost every step.
  const std::vector<TreeCost> costs{{5.0, 0.0}, {5.0, 0.5}, {0.0, 0.0, true}};
  for (const std::vector<Vec3i>& pts : {grid_sheet(70, 60), layers_and_patch()}) {
    const Shuffled s = shuffled(pts, 3);
    const std::vector<Vec3i>& stored = s.pts;
    const std::vector<uint32_t>& order = s.rank;  // stored point v is pts[order[v]], ranked order[v]
    const EdgeGraph ga = build_edge_graph(pts, 8, 1), gb = build_edge_graph(stored, 8, 1, order);
    for (size_t c = 0; c < costs.size(); ++c) {
      const SpanningForest a = build_spanning_forest(pts, ga, costs[c]);
      const SpanningForest b = build_spanning_forest(stored, gb, costs[c], order);
      INFO("cost " << c << ", " << pts.size() << " points");
      REQUIRE(b.order.size() == a.order.size());
      bool same_order = true, same_parents = true;
      for (size_t i = 0; i < a.order.size(); ++i) same_order &= order[b.order[i]] == a.order[i];
      for (uint32_t v = 0; v < stored.size(); ++v)
        same_parents &=
            b.parent[v] == kNoParent ? a.parent[order[v]] == kNoParent : order[b.parent[v]] == a.parent[order[v]];
      CHECK(same_order);
      CHECK(same_parents);
    }
  }
}
