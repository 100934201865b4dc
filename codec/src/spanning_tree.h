// Step 3 of the paper (section 3.2): a priority-first spanning tree over the graph
// of short edges, one tree per part (a spanning forest).
//
// Prim-like, but the cost of attaching v to u is
//     E_v = log(|d_v - d_u| + 1) * |d_v|       (equation 3; d_v = v - u, d_u = u - parent(u))
// which favours edges that repeat their parent edge (ptz also lets a lateral
// prediction count, at a penalty: see spanning_tree.cpp), and with the run rule: the
// edges of the most recently added vertex come before any other, so a walk goes on
// along its best edge until it reaches a vertex with no unvisited neighbour.
#pragma once
#include <cstdint>
#include <vector>

#include "edge_graph.h"
#include "geometry.h"

namespace ptz {

constexpr uint32_t kNoParent = UINT32_MAX;

struct SpanningForest {
  std::vector<uint32_t> parent;  // kNoParent for roots
  std::vector<uint32_t> order;   // vertices in the order they joined, part by part
  // What the tree's costs were computed from, and the decoder computes again: each
  // vertex's edge from its parent (0 at a root) and its propagated normal.
  std::vector<Vec3i> edge;
  std::vector<Vec3d> normal;
};

// How the tree prices an edge (encoder only; the format is unaffected).
//  lateral_penalty: grid steps a lateral prediction counts worse than a forward one
//                   (the encoder uses kLateralPenalty12 * 2^(bits - 12));
//  base_factor:     0, or also credit the base predictor, whose miss is the edge
//                   itself, at base_factor * |d_v| (a walk along a depth image often
//                   steps back to its parent's neighbourhood).
//  rate:            price an edge instead by the bits its cheapest predictor's
//                   correction would take, estimated, times |d_v|^2 (the other two
//                   fields are then unused; see EdgeCost in spanning_tree.cpp).  It
//                   makes trees of short steps that depth images and rough surfaces
//                   code in fewer bits (effort 2 tries it).
constexpr double kLateralPenalty12 = 5.0;
struct TreeCost {
  double lateral_penalty = kLateralPenalty12;
  double base_factor = 0.0;
  bool rate = false;
};
// Equal costs go to the point of smaller `rank` (a permutation of the indices, as
// in build_edge_graph), or of smaller index where it is empty.
SpanningForest build_spanning_forest(const std::vector<Vec3i>& points, const EdgeGraph& graph, const TreeCost& cost,
                                     const std::vector<uint32_t>& rank = {});

}  // namespace ptz
