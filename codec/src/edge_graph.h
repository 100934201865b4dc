// Steps 1 and 2 of the paper: the minimum spanning tree bound L and the graph of
// edges no longer than L, over the unique quantised points.
//
// Each point keeps at most k nearest others (knn).  This bounds the graph at k N
// edges, so dense patches of a sparse scan cannot blow it up, and it defines the
// parts of the spanning forest: the connected components of this
// k-nearest-neighbour graph.  Points whose nearest k all lie in their own cluster
// are a part far from the rest and get a tree of their own instead of one long
// edge.  Within a part, L is the longest edge of the part's minimum spanning tree
// over the kNN edges: the least length whose edges connect the part, found without
// the tree (see bottlenecks in edge_graph.cpp).  The part's graph keeps its kNN
// edges no longer than L.
#pragma once
#include <cstdint>
#include <vector>

#include "geometry.h"
#include "knn.h"

namespace ptz {

// Effort 1's graph: each point's 6 nearest, the mean valence of a triangulated
// surface.  The fewer the neighbours, the more the tree keeps to the nearest
// points, whose corrections are small, and the quicker the graph and the forest;
// 6 is the fewest that loses on no model by more than a trace.  Fewer still (4, 5)
// gain more on dense scans but lose on CAD models and split sparse scans into more
// parts, so effort 2 tries them, and 8, beside it (kGraphNeighbours).
constexpr int kNeighbours = kGraphNeighbours[0];

struct EdgeGraph {
  // Symmetric adjacency in compressed rows: neighbours of v are
  // adjacency[offsets[v] .. offsets[v + 1]).
  std::vector<uint32_t> offsets, adjacency;
  std::vector<uint32_t> part;       // part index of each point
  std::vector<double> part_L;       // bound L of each part, grid steps
  std::vector<uint32_t> part_root;  // the point of smallest rank of each part
};

// `points` must be distinct.  Every tie (equally near neighbours, the parts'
// numbering and roots) is broken by `rank`, a permutation of the point indices, or
// by index where it is empty, except among the neighbours of the few outliers the
// k-d tree answers for, which come in its own order: the graph of points stored in
// one order and ranked in another is that of the points stored in rank order,
// renumbered.  (The encoder stores them in Morton order, for locality, and ranks
// them in (x, y, z) order.)  Parts are numbered by their smallest rank, and that
// point is the part's root.  The neighbour search runs on up to `threads` threads;
// the graph is the same for any number.  `times`, if given, receives the wall time
// of each part.
struct GraphTimes {
  double neighbours = 0, rows = 0, bounds = 0;  // seconds
};
EdgeGraph build_edge_graph(const std::vector<Vec3i>& points, int neighbours = kNeighbours, int threads = 1,
                           const std::vector<uint32_t>& rank = {}, GraphTimes* times = nullptr);

}  // namespace ptz
