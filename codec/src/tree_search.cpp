#include "tree_search.h"

#include <algorithm>
#include <cmath>

#include "edge_graph.h"
#include "knn.h"
#include "spanning_tree.h"

namespace ptz {
namespace {

// The tree costs tried at each effort level, each with its name (at 12 bits; the
// lateral penalty scales with the grid).  Effort 1 is the paper's cost with the
// lateral credit; effort 2 adds the variants that won on some shared model (a
// search over lateral penalties 2, 3.5, 5 and base factors 0, 0.5, 1 kept the four
// whose per-model minimum was smallest in sum), and the estimated-rate cost, which
// wins on depth images and rough scans where those four lose.  This order is that
// of EncodeProfile::trees and tree_cost_name().
struct NamedTreeCost {
  const char* name;
  TreeCost cost;
};
const NamedTreeCost kTreeCostList[kTreeCosts] = {
    {"paper", {kLateralPenalty12, 0.0}}, {"paper+base", {kLateralPenalty12, 0.5}},
    {"lateral-2", {2.0, 0.0}},           {"lateral-3.5", {3.5, 0.0}},
    {"rate", {0.0, 0.0, true}},  // the estimated-rate cost (spanning_tree.cpp)
};

std::vector<TreeCost> tree_costs(int effort, int bits) {
  const double scale = std::ldexp(1.0, bits - 12);
  std::vector<TreeCost> costs;
  for (size_t i = 0; i < (effort >= 2 ? kTreeCosts : 1); ++i) {
    TreeCost c = kTreeCostList[i].cost;
    c.lateral_penalty *= scale;
    costs.push_back(c);
  }
  return costs;
}

// One chunk's search over neighbour graphs and tree costs: each tree tried gives a
// forest and its candidate encodings, and the smallest candidate of all is kept (the
// first of equals), with the parts and L of its graph.
class TreeSearch {
 public:
  TreeSearch(const UniquePoints& u, const std::vector<uint32_t>& rank, const EncodeOptions& opt, int bits,
             const ContextSet* contexts, TreeSearchResult& out, StageClock& lap, StageTimes& times)
      : u_(u),
        rank_(rank),
        opt_(opt),
        bits_(bits),
        contexts_(contexts),
        costs_(tree_costs(opt.effort, bits)),
        out_(out),
        lap_(lap),
        times_(times) {}

  // Effort 1: the paper's tree on the graph of kGraphNeighbours[0].  Effort 2: the
  // paper's tree on every graph size picks the graph, then every other cost is tried
  // on that graph: 8 trees instead of all 20 combinations, which on the shared and
  // demo models nearly always finds the smallest of the 20, and is never far from it.
  void run() {
    if (opt_.effort < 2) {
      Graph g = build(0);
      try_tree(g, 0, true);
      return;
    }
    for (size_t g = 0; g < kGraphSizes; ++g) {
      Graph graph = build(g);
      try_tree(graph, 0, true);
    }
    // The kept graph is built again rather than kept alive beside the others: one
    // graph in memory at a time (see try_tree), for one more search.
    Graph graph = build(out_.graph);
    for (size_t t = 1; t < costs_.size(); ++t) try_tree(graph, t, t + 1 == costs_.size());
  }

 private:
  struct Graph {
    size_t size;  // its place in kGraphNeighbours
    EdgeGraph edges;
    size_t parts;
    double max_L;
  };

  Graph build(size_t g) {
    GraphTimes times;
    Graph out{g, build_edge_graph(u_.points, kGraphNeighbours[g], std::max(1, opt_.threads), rank_, &times), 0, 0};
    lap_(times_.graph);
    times_.neighbours += times.neighbours;
    times_.rows += times.rows;
    times_.bounds += times.bounds;
    out.parts = out.edges.part_root.size();
    for (double l : out.edges.part_L) out.max_L = std::max(out.max_L, l);
    return out;
  }

  // The tree of cost t on `g`, its candidates, and the smallest kept if it is the
  // smallest so far.  `last`: the graph is not needed after this forest, and its
  // memory goes before the candidates' comes (the peak per point stays that of one
  // graph's forest and its candidates).
  void try_tree(Graph& g, size_t t, bool last) {
    const Plan plan = make_plan(build_spanning_forest(u_.points, g.edges, costs_[t], rank_), g.edges.part_root);
    lap_(times_.forest);
    if (last) g.edges = EdgeGraph{};
    std::vector<Candidate> candidates = write_candidates(u_, plan, opt_, bits_, contexts_);
    lap_(times_.streams);
    size_t b = 0, axial = 0, radial = 0;
    for (size_t i = 0; i < candidates.size(); ++i) {
      const size_t size = candidates[i].bytes();
      if (size < candidates[b].bytes()) b = i;
      size_t& per_coder = candidates[i].coder == Coder::axial ? axial : radial;
      if (!per_coder || size < per_coder) per_coder = size;
    }
    Candidate& kept = out_.kept;
    if (!kept.streams.empty() && candidates[b].bytes() >= kept.bytes()) return;
    kept = std::move(candidates[b]);
    out_.axial = axial;
    out_.radial = radial;
    out_.tree = t;
    out_.graph = g.size;
    out_.parts = g.parts;
    out_.max_L = g.max_L;
  }

  const UniquePoints& u_;
  const std::vector<uint32_t>& rank_;
  const EncodeOptions& opt_;
  const int bits_;
  const ContextSet* contexts_;
  const std::vector<TreeCost> costs_;
  TreeSearchResult& out_;
  StageClock& lap_;  // started before the chunk's points were put in Morton order
  StageTimes& times_;
};

}  // namespace

const char* tree_cost_name(size_t i) { return i < kTreeCosts ? kTreeCostList[i].name : nullptr; }

TreeSearchResult search_trees(const UniquePoints& u, const std::vector<uint32_t>& rank, const EncodeOptions& opt,
                              int bits, const ContextSet* contexts, StageClock& lap, StageTimes& times) {
  TreeSearchResult out;
  TreeSearch(u, rank, opt, bits, contexts, out, lap, times).run();
  return out;
}

}  // namespace ptz
