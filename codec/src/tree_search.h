// Effort 2's search: one chunk encoded with several neighbour graphs and spanning
// tree edge costs, the smallest candidate of all kept.  Effort 1 is the search's
// first step alone: the paper's tree on effort 1's graph.  The format does not
// depend on the choice: the decoder reads whichever tree the encoder kept.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "duplicates.h"
#include "ptz/ptz.h"
#include "stage_clock.h"
#include "stream_writer.h"

namespace ptz {

// The spanning-tree edge costs effort 2 tries, in the order of
// EncodeProfile::trees; tree_cost_name(i) is the i-th's short name ("paper", ...,
// "rate"), or nullptr past the last.
constexpr size_t kTreeCosts = 5;
const char* tree_cost_name(size_t i);

// What one chunk's search kept: the smallest candidate (the first of equals), the
// best stream bytes of each coder with its graph and tree (0: not tried), the
// indices of that tree's cost (tree_cost_name) and graph's size
// (kGraphNeighbours), and the graph's parts and largest bound L.
struct TreeSearchResult {
  Candidate kept;
  size_t axial = 0, radial = 0;
  size_t tree = 0, graph = 0;
  uint64_t parts = 0;
  double max_L = 0;
};

// The search over the chunk's unique points `u`, ranked in (x, y, z) order by
// `rank`.  `contexts`, if given, is the one context set to write; `times` receives
// the graph, forest and stream times, measured with `lap`.
TreeSearchResult search_trees(const UniquePoints& u, const std::vector<uint32_t>& rank, const EncodeOptions& opt,
                              int bits, const ContextSet* contexts, StageClock& lap, StageTimes& times);

}  // namespace ptz
