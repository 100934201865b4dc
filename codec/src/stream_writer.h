// Steps 5 and 6 of the paper: the tree, geometry and duplicate streams of one
// chunk, written in one depth-first walk of its spanning forest, with each child's
// predictor chosen by rate: the one the adaptive models, as they are at that
// moment, would code in the fewest bits.  The decoder reads whatever was chosen.
//
// A candidate is one such encoding, for one correction coder and context set; the
// encoder writes the candidates its options allow and keeps the smallest.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "duplicates.h"
#include "geometry.h"
#include "ptz/ptz.h"
#include "spanning_tree.h"

namespace ptz {

// What every candidate encoding shares: the forest with each vertex's edge and
// normal.  Neither depends on the predictors (a normal is propagated from edges
// only), so they are computed once; the predictors are chosen per candidate.
struct Plan {
  std::vector<uint32_t> parent;
  std::vector<Vec3i> edge;    // vertex - parent (0 at a root)
  std::vector<Vec3d> normal;  // the propagated normal estimate
  std::vector<uint8_t> is_root;
  std::vector<uint32_t> child_offsets, children;  // children in the order the forest took them
  std::vector<uint32_t> roots;                    // one per part, in coding order
};

// The plan of a forest whose parts have the given roots (in coding order).
Plan make_plan(SpanningForest&& forest, const std::vector<uint32_t>& roots);

// One candidate file: its correction coder and context set, its three streams,
// and the predictors it chose.
struct Candidate {
  Coder coder;
  ContextSet contexts;
  std::vector<std::vector<uint8_t>> streams;  // tree, geometry, duplicates
  std::array<uint64_t, 4> predictors{};       // B, L, R, F counts
  double length_sum = 0;                      // of the corrections, grid steps
  size_t bytes() const { return streams[0].size() + streams[1].size() + streams[2].size(); }
};

// Every candidate the options allow (opt.coder), of a large cloud only the better
// context set of each coder, written on up to opt.threads threads; the choice does
// not depend on the thread count.  `only`, if given, is the one context set to
// write (a chunk after the first follows the first chunk's choice: the header holds
// one for the whole file).
std::vector<Candidate> write_candidates(const UniquePoints& u, const Plan& plan, const EncodeOptions& opt, int bits,
                                        const ContextSet* only);

}  // namespace ptz
