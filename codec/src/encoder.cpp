// The encoder: the paper's pipeline, step by step.
//   quantise -> merge duplicates -> L and the short-edge graph (edge_graph)
//   -> spanning forest (spanning_tree) -> predictors, normals, corrections
//   -> B/L/R/F/T, geometry and duplicate streams -> container.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <new>
#include <system_error>

#include "chunk_models.h"
#include "container.h"
#include "edge_graph.h"
#include "normals.h"
#include "parallel.h"
#include "predictors.h"
#include "ptz/ptz.h"
#include "quantize.h"
#include "radix_sort.h"
#include "spanning_tree.h"
#include "stage_clock.h"

namespace ptz {
namespace {

// The unique grid points and how many extra copies of each the input held.
struct UniquePoints {
  std::vector<Vec3i> points;  // sorted by (x, y, z)
  std::vector<uint32_t> extra;
  bool has_duplicates = false;  // some extra is non-zero
};

UniquePoints merge_duplicates(const std::vector<uint32_t>& q, int bits) {
  const size_t n = q.size() / 3;
  std::vector<uint64_t> keys(n);
  // (x, y, z) packed `bits` apart: sorting the keys sorts the points by x, y, then z.
  for (size_t i = 0; i < n; ++i)
    keys[i] = uint64_t(q[3 * i]) << (2 * bits) | uint64_t(q[3 * i + 1]) << bits | uint64_t(q[3 * i + 2]);
  radix_sort(keys, 3 * bits);
  UniquePoints u;
  u.points.reserve(n);
  u.extra.reserve(n);
  const uint64_t mask = (uint64_t(1) << bits) - 1;
  for (size_t i = 0; i < n; ++i) {
    if (i > 0 && keys[i] == keys[i - 1]) {
      ++u.extra.back();
      continue;
    }
    u.points.push_back({int32_t(keys[i] >> (2 * bits)), int32_t((keys[i] >> bits) & mask), int32_t(keys[i] & mask)});
    u.extra.push_back(0);
  }
  u.has_duplicates = u.points.size() < n;
  return u;
}

// Bits 0..20 of v spread out to every third bit (bit i to bit 3 i).
inline uint64_t spread3(uint32_t v) {
  uint64_t x = v & 0x1FFFFF;
  x = (x | x << 32) & 0x1F00000000FFFFull;
  x = (x | x << 16) & 0x1F0000FF0000FFull;
  x = (x | x << 8) & 0x100F00F00F00F00Full;
  x = (x | x << 4) & 0x10C30C30C30C30C3ull;
  x = (x | x << 2) & 0x1249249249249249ull;
  return x;
}

inline uint32_t compact3(uint64_t x) {  // the inverse of spread3
  x &= 0x1249249249249249ull;
  x = (x | x >> 2) & 0x10C30C30C30C30C3ull;
  x = (x | x >> 4) & 0x100F00F00F00F00Full;
  x = (x | x >> 8) & 0x1F0000FF0000FFull;
  x = (x | x >> 16) & 0x1F00000000FFFFull;
  x = (x | x >> 32) & 0x1FFFFF;
  return uint32_t(x);
}
inline uint64_t morton_key(const Vec3i& p) {
  return spread3(uint32_t(p.x)) << 2 | spread3(uint32_t(p.y)) << 1 | spread3(uint32_t(p.z));
}
inline Vec3i morton_point(uint64_t k) {
  return {int32_t(compact3(k >> 2)), int32_t(compact3(k >> 1)), int32_t(compact3(k))};
}

// A chunk's points in Morton (Z-order) order, with each point's rank in the (x,
// y, z) order of `u`.  Every later stage reads its points' neighbours, and in
// (x, y, z) order a neighbour one step along x lies a whole slab of the cloud
// away in memory; in Morton order most of a point's neighbours lie near it, and
// stay in the caches.  Ties are still broken by the (x, y, z) rank
// (build_edge_graph, build_spanning_forest), so the file is the same bytes.
// (igea: spanning forest 40 -> 25 ms, streams 93 -> 60 ms.)
UniquePoints in_morton_order(UniquePoints u, int bits, std::vector<uint32_t>& rank) {
  const size_t n = u.points.size();
  std::vector<uint64_t> keys(n);
  rank.resize(n);
  for (size_t i = 0; i < n; ++i) {
    keys[i] = morton_key(u.points[i]);
    rank[i] = uint32_t(i);
  }
  radix_sort(keys, 3 * bits, &rank);
  // The points come back from their keys in order, rather than from `u` by rank,
  // which would read it all over (a large cloud's points do not stay in the caches).
  for (size_t v = 0; v < n; ++v) u.points[v] = morton_point(keys[v]);
  keys = {};
  if (u.has_duplicates) {  // else every count is 0, in any order
    std::vector<uint32_t> extra(n);
    for (size_t v = 0; v < n; ++v) extra[v] = u.extra[rank[v]];
    u.extra.swap(extra);
  }
  return u;
}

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

// Step 4a: edges and normals, as the tree computed them (parents first, with the
// normal propagation the decoder repeats).
void edges_and_normals(SpanningForest& f, Plan& plan) {
  plan.edge = std::move(f.edge);
  plan.normal = std::move(f.normal);
  plan.parent = f.parent;
  plan.is_root.assign(f.parent.size(), 0);
  for (uint32_t v : f.order) plan.is_root[v] = f.parent[v] == kNoParent;
}

// Step 4b: each vertex's children, in compressed rows.
void child_lists(const SpanningForest& f, const std::vector<uint32_t>& roots, Plan& plan) {
  const size_t n = f.parent.size();
  plan.child_offsets.assign(n + 1, 0);
  for (uint32_t v = 0; v < n; ++v)
    if (f.parent[v] != kNoParent) ++plan.child_offsets[f.parent[v] + 1];
  for (size_t v = 0; v < n; ++v) plan.child_offsets[v + 1] += plan.child_offsets[v];
  plan.children.resize(plan.child_offsets[n]);
  std::vector<uint32_t> fill(plan.child_offsets.begin(), plan.child_offsets.end() - 1);
  for (uint32_t v : f.order)
    if (f.parent[v] != kNoParent) plan.children[fill[f.parent[v]]++] = v;
  plan.roots = roots;
}

void encode_root(RangeEncoder& rc, Vec3i p, int bits) {
  for (int32_t c : {p.x, p.y, p.z}) {
    if (bits > 16) {
      rc.encode_direct(uint32_t(c) >> 16, bits - 16);
      rc.encode_direct(uint32_t(c) & 0xFFFF, 16);
    } else
      rc.encode_direct(uint32_t(c), bits);
  }
}

// One candidate file: its correction coder and context set, its three streams,
// and the predictors it chose.
struct Candidate {
  Coder coder;
  ContextSet contexts;
  std::vector<std::vector<uint8_t>> streams;
  std::array<uint64_t, 4> predictors{};
  double length_sum = 0;
  size_t bytes() const { return streams[0].size() + streams[1].size() + streams[2].size(); }
};

// Steps 5 and 6, with a rate-based choice of predictors: the three streams in
// one depth-first walk, where each vertex's children get the predictor that the
// adaptive models, as they are at that moment, would code in the fewest bits: the
// correction plus the child's symbol and the list's end, priced as if it were
// the only child.  (This replaced a fixed estimate, 3 log2 |c| bits plus half a
// bit for a symbol other than F: 0.01-0.08 bpp smaller on the scanned meshes,
// 1.3 on the Kinect frame and 2.0 on the LiDAR terrain, whose many lateral and
// base predictions the models price far better.)  The decoder is unaffected: it
// reads whatever was chosen.
constexpr size_t kMaxListPriced = 16;  // longer lists (rare) keep their per-child choice beyond this

// One candidate's three streams, written in a single depth-first walk.
class StreamWriter {
 public:
  StreamWriter(const UniquePoints& u, const Plan& plan, int bits, Candidate& cand)
      : u_(u),
        plan_(plan),
        bits_(bits),
        cand_(with_streams(cand, u.points.size())),
        m_(std::make_unique<ChunkModels>(cand.contexts)),
        radial_(cand.coder == Coder::radial),
        has_dups_(u.has_duplicates),
        predictor_(u.points.size(), kBase),
        cls_(u.points.size(), 0),
        correction_(u.points.size()) {}
  StreamWriter(const StreamWriter&) = delete;
  StreamWriter& operator=(const StreamWriter&) = delete;

  // Writes the walk's next vertices until `limit` have been written in all, or the
  // walk has ended (so that a candidate can be written in parts).
  void write_until(size_t limit) {
    while (written_ < limit) {
      if (stack_.empty()) {
        if (next_root_ == plan_.roots.size()) return;
        stack_.push_back(plan_.roots[next_root_++]);
      }
      const uint32_t v = stack_.back();
      stack_.pop_back();
      const uint8_t own = plan_.is_root[v] ? kRootContext : predictor_[v];
      write_position(v);
      if (has_dups_) write_duplicates(v);
      choose_predictors(v, own);
      write_list(own);
      for (size_t i = kids_.size(); i-- > 0;) stack_.push_back(kids_[i]);
      ++written_;
    }
  }
  // The whole walk, then the streams' last bytes.
  void finish() {
    write_until(SIZE_MAX);
    tree_.finish();
    geom_.finish();
    if (has_dups_) dup_.finish();
  }
  size_t bytes_so_far() const { return cand_.bytes(); }

 private:
  // The candidate's three streams, before the coders below bind to them, with room
  // up front (address space only; pages are touched as the bytes come), so that
  // they are never copied while they grow.
  static Candidate& with_streams(Candidate& cand, size_t n) {
    cand.streams.assign(3, {});
    cand.streams[0].reserve(n / 2 + 64);
    cand.streams[1].reserve(4 * n + 64);
    return cand;
  }

  // A root's position (the first directly, the others from the previous root), or
  // the vertex's correction in its parent's context.
  void write_position(uint32_t v) {
    if (plan_.is_root[v]) {
      const Vec3i p = u_.points[v];
      if (first_root_)
        encode_root(geom_, p, bits_);
      else
        for (int a = 0; a < 3; ++a) m_->root_delta[a].encode(geom_, (&p.x)[a] - (&prev_root_.x)[a]);
      first_root_ = false;
      prev_root_ = p;
      return;
    }
    const uint32_t up = plan_.parent[v];
    const CorrectionContext ctx{Predictor(predictor_[v]), plan_.normal[up], plan_.edge[up], cls_[up]};
    if (radial_)
      m_->radial.encode(geom_, ctx, correction_[v]);
    else
      m_->axial.encode(geom_, ctx, correction_[v]);
    cls_[v] = magnitude_class(correction_[v]);
  }

  void write_duplicates(uint32_t v) {
    m_->duplicates[ChunkModels::duplicate_context(prev_extra_)].encode(dup_, u_.extra[v]);
    prev_extra_ = u_.extra[v];
  }

  // The children's predictors, priced with the models as they are now: first each
  // child alone (its correction, its symbol and a T after it), then, for a list of
  // several, one pass that re-prices each child with the whole list's symbols as
  // they will be coded.
  void choose_predictors(uint32_t v, uint8_t own) {
    kids_.assign(plan_.children.begin() + plan_.child_offsets[v], plan_.children.begin() + plan_.child_offsets[v + 1]);
    const Predictions pr = predict(plan_.edge[v], plan_.normal[v]);
    corr_bits_.resize(kids_.size());
    // What is the same for every child: the axial frame and a lone child's symbols.
    const CorrectionContext base{kBase, plan_.normal[v], plan_.edge[v], cls_[v]};
    const frame::AxisFrame f = radial_ ? m_->radial.escape().frame_of(base) : m_->axial.frame_of(base);
    float first[kPredictors], then_end[kPredictors];  // added to the correction in this order
    for (Predictor p : {kForward, kLeft, kRight, kBase}) {
      first[p] = m_->symbols.cost(own, kListStart, p);
      then_end[p] = m_->symbols.cost(own, p, kTerminator);
    }
    // A lone child's prices are not needed again, so each may stop once it cannot
    // win (CostCutoff: the same choice, in about half the pricing).  A list of
    // several re-prices its children below and needs every price in full.
    const bool lone = kids_.size() == 1;
    for (size_t i = 0; i < kids_.size(); ++i) {
      Predictor best = kForward;
      float best_bits = INFINITY;
      for (Predictor p : {kForward, kLeft, kRight, kBase}) {
        CorrectionContext ctx = base;
        ctx.predictor = p;
        const Vec3i c = plan_.edge[kids_[i]] - pr.p[p];
        const CostCutoff cut = lone ? CostCutoff{first[p], then_end[p], best_bits} : CostCutoff{};
        corr_bits_[i][p] = radial_ ? m_->radial.cost(f, ctx, c, cut) : m_->axial.cost(f, ctx, c, cut);
        const float b = corr_bits_[i][p] + first[p] + then_end[p];
        if (b < best_bits) {
          best_bits = b;
          best = p;
        }
      }
      predictor_[kids_[i]] = best;
    }
    if (kids_.size() > 1) reprice_list(own);
    for (uint32_t w : kids_) {
      correction_[w] = plan_.edge[w] - pr.p[predictor_[w]];
      ++cand_.predictors[predictor_[w]];
      cand_.length_sum += std::sqrt(double(norm2(correction_[w])));
    }
  }

  void reprice_list(uint8_t own) {
    for (size_t i = 0; i < kids_.size() && i < kMaxListPriced; ++i) {
      const uint32_t w = kids_[i];
      Predictor best = Predictor(predictor_[w]);
      float best_bits = corr_bits_[i][best] + list_bits(own);
      for (Predictor p : {kForward, kLeft, kRight, kBase}) {
        if (p == best) continue;
        const uint8_t keep = predictor_[w];
        predictor_[w] = p;
        const float b = corr_bits_[i][p] + list_bits(own);
        predictor_[w] = keep;
        if (b < best_bits) {
          best_bits = b;
          best = p;
        }
      }
      predictor_[w] = best;
    }
  }

  // The tree-stream bits of the current list (its first kMaxListPriced children).
  float list_bits(uint8_t own) const {
    uint8_t sorted[kMaxListPriced];
    const size_t k = std::min(kids_.size(), kMaxListPriced);
    for (size_t i = 0; i < k; ++i) sorted[i] = predictor_[kids_[i]];
    std::sort(sorted, sorted + k);
    float bits = 0;
    uint8_t prev = kListStart;
    for (size_t i = 0; i < k; ++i) {
      bits += m_->symbols.cost(own, prev, sorted[i]);
      prev = sorted[i];
    }
    return bits + m_->symbols.cost(own, prev, kTerminator);
  }

  // The list in canonical order B, L, R, F (stable), then T.
  void write_list(uint8_t own) {
    // A stable insertion sort: lists are short, and std::stable_sort takes and frees
    // a buffer for each (5% of the encoder's instructions on igea went to that).
    for (size_t i = 1; i < kids_.size(); ++i) {
      const uint32_t w = kids_[i];
      size_t j = i;
      for (; j > 0 && predictor_[kids_[j - 1]] > predictor_[w]; --j) kids_[j] = kids_[j - 1];
      kids_[j] = w;
    }
    uint8_t prev = kListStart;
    for (uint32_t w : kids_) {
      m_->symbols.encode(tree_, own, prev, predictor_[w]);
      prev = predictor_[w];
    }
    m_->symbols.encode(tree_, own, prev, kTerminator);
  }

  const UniquePoints& u_;
  const Plan& plan_;
  const int bits_;
  Candidate& cand_;
  std::unique_ptr<ChunkModels> m_;  // large: not on the stack
  const bool radial_, has_dups_;
  std::vector<uint8_t> predictor_, cls_;
  std::vector<Vec3i> correction_;
  std::vector<uint32_t> kids_;                             // the current vertex's children
  std::vector<std::array<float, kPredictors>> corr_bits_;  // per child and predictor
  uint32_t prev_extra_ = 0;
  Vec3i prev_root_{};
  bool first_root_ = true;
  RangeEncoder tree_{cand_.streams[0]}, geom_{cand_.streams[1]}, dup_{cand_.streams[2]};
  std::vector<uint32_t> stack_;  // the walk: vertices still to write
  size_t next_root_ = 0, written_ = 0;
};

// A large cloud settles its context set early: each coder writes both sets for the
// first eighth of the walk, keeps the one whose size, extrapolated from the second
// sixteenth, is smaller, and only that one goes on to the end.  This roughly halves
// the candidates' time; smaller clouds, where the richer set's slower learning
// weighs more, still write every candidate in full.
constexpr size_t kSettleContextsAbove = 65536;  // unique points

size_t extrapolated_bytes(size_t at_half, size_t at_prefix, size_t half, size_t prefix, size_t n) {
  const double slope = double(at_prefix - at_half) / double(prefix - half);
  return at_prefix + size_t(slope * double(n - prefix));
}

// Every candidate the options allow (of a large cloud, the better context set of
// each coder), written on up to `threads` threads.  The choice does not depend on
// the thread count.
// `only`, if given, is the one context set to write (a chunk after the first
// follows the first chunk's choice: the header holds one for the whole file).
std::vector<Candidate> write_candidates(const UniquePoints& u, const Plan& plan, const EncodeOptions& opt, int bits,
                                        const ContextSet* only) {
  std::vector<Candidate> all;
  for (Coder c : {Coder::axial, Coder::radial})
    for (ContextSet cs : {ContextSet::simple, ContextSet::rich})
      if ((opt.coder == Coder::automatic || opt.coder == c) && (!only || *only == cs))
        all.push_back({c, cs, {}, {}, 0});
  const size_t n = u.points.size();
  std::vector<std::unique_ptr<StreamWriter>> writers(all.size());
  std::vector<size_t> kept;
  if (n <= kSettleContextsAbove || only) {
    for (size_t i = 0; i < all.size(); ++i) kept.push_back(i);
  } else {
    const size_t half = n / 16, prefix = n / 8;
    // One coder's pair at a time, so that at most three writers are alive.
    for (size_t first = 0; first < all.size(); first += 2) {
      std::vector<size_t> estimate(all.size());
      for (size_t i : {first, first + 1}) writers[i] = std::make_unique<StreamWriter>(u, plan, bits, all[i]);
      parallel_for_each({first, first + 1}, opt.threads, [&](size_t i) {
        writers[i]->write_until(half);
        const size_t at_half = writers[i]->bytes_so_far();
        writers[i]->write_until(prefix);
        estimate[i] = extrapolated_bytes(at_half, writers[i]->bytes_so_far(), half, prefix, n);
      });
      const size_t keep = estimate[first + 1] < estimate[first] ? first + 1 : first;
      writers[keep == first ? first + 1 : first].reset();
      kept.push_back(keep);
    }
  }
  // Writers are made here, on the calling thread, so that their large arrays come
  // from its heap: freed on a helper thread's heap they would not be reused, and the
  // peak would grow (measured: 34 bytes per point on the Kinect frame).
  for (size_t i : kept)
    if (!writers[i]) writers[i] = std::make_unique<StreamWriter>(u, plan, bits, all[i]);
  parallel_for_each(kept, opt.threads, [&](size_t i) { writers[i]->finish(); });
  writers.clear();
  std::vector<Candidate> out;
  for (size_t i : kept) out.push_back(std::move(all[i]));
  return out;
}

// The tree costs tried at each effort level, each with its name (at 12 bits; the
// lateral penalty scales with the grid).  Effort 1 is the paper's cost with the
// lateral credit; effort 2 adds the variants that won on some shared model (a
// search over lateral penalties 2, 3.5, 5 and base factors 0, 0.5, 1 kept the four
// whose per-model minimum was smallest in sum), and the estimated-rate cost, which
// wins on depth images and rough scans where those four lose.  This order is that
// of EncodeStats::trees and tree_cost_name().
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

// One chunk's encoding: the smallest candidate over the graphs and tree costs the
// effort level allows, its table entry, and the best stream bytes of each coder
// (0: not tried) with the kept graph and tree.
struct ChunkCode {
  Candidate kept;
  ChunkEntry entry;
  size_t axial = 0, radial = 0;
  size_t tree = 0;   // the index of the kept tree's cost in tree_costs()
  size_t graph = 0;  // the index of the kept graph's size in kGraphNeighbours
};

// One chunk's search over neighbour graphs and tree costs: each tree tried gives a
// forest and its candidate encodings, and the smallest candidate of all is kept (the
// first of equals), with the parts and L of its graph.
class TreeSearch {
 public:
  TreeSearch(const UniquePoints& u, const std::vector<uint32_t>& rank, const EncodeOptions& opt, int bits,
             const ContextSet* contexts, ChunkCode& out, EncodeStats& st, StageClock& lap)
      : u_(u),
        rank_(rank),
        opt_(opt),
        bits_(bits),
        contexts_(contexts),
        costs_(tree_costs(opt.effort, bits)),
        out_(out),
        st_(st),
        lap_(lap) {}

  // Effort 1: the paper's tree on the graph of kGraphNeighbours[0].  Effort 2: the
  // paper's tree on every graph size picks the graph, then every other cost is tried
  // on that graph.  Measured on the shared and demo models (2026-12-17), this finds
  // the smallest of all 20 combinations on 14 of 16, and is 0.17% and 0.26% larger
  // on the other two (bunny, the building), in 8 trees instead of 20.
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
    lap_(st_.graph_seconds);
    st_.neighbours_seconds += times.neighbours;
    st_.rows_seconds += times.rows;
    st_.bounds_seconds += times.bounds;
    out.parts = out.edges.part_root.size();
    for (double l : out.edges.part_L) out.max_L = std::max(out.max_L, l);
    return out;
  }

  // The tree of cost t on `g`, its candidates, and the smallest kept if it is the
  // smallest so far.  `last`: the graph is not needed after this forest, and its
  // memory goes before the candidates' comes (the peak per point stays that of one
  // graph's forest and its candidates).
  void try_tree(Graph& g, size_t t, bool last) {
    Plan plan;
    {
      SpanningForest forest = build_spanning_forest(u_.points, g.edges, costs_[t], rank_);
      edges_and_normals(forest, plan);
      child_lists(forest, g.edges.part_root, plan);
    }
    lap_(st_.forest_seconds);
    if (last) g.edges = EdgeGraph{};
    std::vector<Candidate> candidates = write_candidates(u_, plan, opt_, bits_, contexts_);
    lap_(st_.streams_seconds);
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
    st_.parts = g.parts;
    st_.max_L = g.max_L;
  }

  const UniquePoints& u_;
  const std::vector<uint32_t>& rank_;
  const EncodeOptions& opt_;
  const int bits_;
  const ContextSet* contexts_;
  const std::vector<TreeCost> costs_;
  ChunkCode& out_;
  EncodeStats& st_;
  StageClock& lap_;  // started before the chunk's points were put in Morton order
};

// Steps 2 to 6 for one chunk's unique points.  `st` receives the kept graph's parts
// and L, and the stage times.
void encode_chunk(UniquePoints in_xyz_order, const EncodeOptions& opt, int bits, const ContextSet* contexts,
                  ChunkCode& out, EncodeStats& st) {
  StageClock lap;
  std::vector<uint32_t> rank;
  const UniquePoints u = in_morton_order(std::move(in_xyz_order), bits, rank);
  TreeSearch(u, rank, opt, bits, contexts, out, st, lap).run();
  const Candidate& kept = out.kept;
  ChunkEntry& e = out.entry;
  e.unique_points = u.points.size();
  e.points = e.unique_points;
  for (uint32_t x : u.extra) e.points += x;
  e.parts = uint32_t(st.parts);
  e.max_L = float(st.max_L);
  e.tree_bytes = uint32_t(kept.streams[0].size());
  e.geometry_bytes = uint32_t(kept.streams[1].size());
  e.duplicate_bytes = uint32_t(kept.streams[2].size());
}

// The unique points cut across their longest axis into `count` slabs of about
// equal size (points of one coordinate stay together, so a slab may come out
// empty, and is dropped), each in the (x, y, z) order of `u`.
std::vector<UniquePoints> split_into_slabs(const UniquePoints& u, size_t count, int bits) {
  Vec3i lo = u.points[0], hi = u.points[0];
  for (const Vec3i& p : u.points)
    for (int a = 0; a < 3; ++a) {
      (&lo.x)[a] = std::min((&lo.x)[a], (&p.x)[a]);
      (&hi.x)[a] = std::max((&hi.x)[a], (&p.x)[a]);
    }
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if ((&hi.x)[a] - (&lo.x)[a] > (&hi.x)[axis] - (&lo.x)[axis]) axis = a;
  // Cut k starts at the smallest coordinate with at least k n / count points below it.
  std::vector<uint64_t> below(size_t(1) << bits, 0);  // points with each coordinate, then below it
  for (const Vec3i& p : u.points) ++below[size_t((&p.x)[axis])];
  uint64_t sum = 0;
  for (uint64_t& b : below) {
    const uint64_t here = b;
    b = sum;
    sum += here;
  }
  const uint64_t n = u.points.size();
  std::vector<int32_t> cut;  // first coordinate of slabs 1 .. count - 1
  for (size_t k = 1, v = 0; k < count; ++k) {
    while (v < below.size() && below[v] * count < k * n) ++v;
    cut.push_back(int32_t(v));
  }
  std::vector<UniquePoints> slabs(count);
  for (size_t i = 0; i < n; ++i) {
    const int32_t c = (&u.points[i].x)[axis];
    UniquePoints& s = slabs[size_t(std::upper_bound(cut.begin(), cut.end(), c) - cut.begin())];
    s.points.push_back(u.points[i]);
    s.extra.push_back(u.extra[i]);
    s.has_duplicates = s.has_duplicates || u.extra[i] != 0;
  }
  slabs.erase(std::remove_if(slabs.begin(), slabs.end(), [](const UniquePoints& s) { return s.points.empty(); }),
              slabs.end());
  return slabs;
}

// "640 bytes", "12 KiB", "35 MiB": rounded up, so a need never reads as the limit.
std::string memory_text(uint64_t bytes) {
  if (bytes < 1024) return std::to_string(bytes) + " bytes";
  if (bytes < (uint64_t(1) << 20)) return std::to_string((bytes + 1023) >> 10) + " KiB";
  return std::to_string((bytes + (uint64_t(1) << 20) - 1) >> 20) + " MiB";
}

}  // namespace

const char* tree_cost_name(size_t i) { return i < kTreeCosts ? kTreeCostList[i].name : nullptr; }

Status encode_cloud(const double* xyz, size_t count, const EncodeOptions& opt, std::vector<uint8_t>& out,
                    EncodeStats* stats_out) {
  out.clear();
  if (opt.coder != Coder::axial && opt.coder != Coder::radial && opt.coder != Coder::automatic)
    return Status::error("unknown correction coder");
  if (opt.effort < 1 || opt.effort > 2) return Status::error("effort must be 1 or 2");
  if (count == 0) return Status::error("no points to encode");
  if (count >= UINT32_MAX) return Status::error("too many points for one file (at most 4294967294)");
  if (!xyz) return Status::error("null point buffer");
  // Effort 2 keeps the neighbour graph and one finished candidate while it tries
  // the other trees (measured: about 65 bytes per point more).
  const uint64_t per_point = kEncoderBytesPerPoint + (opt.effort >= 2 ? 100 : 0);
  const uint64_t per_chunk = opt.chunk_points ? opt.chunk_points : kDefaultChunkPoints;
  const int bits_asked = opt.bits >= kMinBits && opt.bits <= kMaxBits ? opt.bits : kMinBits;  // make_grid checks it
  const uint64_t need = uint64_t(count) * per_point + (count > per_chunk ? uint64_t(8) << bits_asked : 0);
  if (opt.max_memory && need > opt.max_memory)
    return Status::error("too many points for the memory limit: encoding " + std::to_string(count) +
                         " points needs about " + memory_text(need) + ", the limit is " + memory_text(opt.max_memory));
  StageClock lap;
  EncodeStats st;
  Grid grid;
  if (std::string e = make_grid(xyz, count, opt.bits, grid); !e.empty()) return Status::error(e);
  UniquePoints u;
  {
    std::vector<uint32_t> q;
    quantize(xyz, count, grid, q);
    u = merge_duplicates(q, grid.bits);
  }
  lap(st.quantize_seconds);
  st.points = count;
  st.unique_points = u.points.size();

  const size_t n = u.points.size();
  std::vector<ChunkCode> codes;
  std::vector<EncodeStats> chunk_stats;
  if (n <= per_chunk) {
    codes.resize(1);
    chunk_stats.resize(1);
    encode_chunk(std::move(u), opt, grid.bits, nullptr, codes[0], chunk_stats[0]);
  } else {
    // Slabs across the longest axis, each a chunk of its own.  The first chooses
    // the coder and context set (the header holds one for the file); the others
    // follow it, on the free cores, one thread each.
    // At most kMaxChunks, the most a decoder accepts (a tiny chunk_points would ask for more).
    const size_t slab_count = size_t(std::min<uint64_t>((n + per_chunk - 1) / per_chunk, kMaxChunks));
    std::vector<UniquePoints> slabs = split_into_slabs(u, slab_count, grid.bits);
    u = UniquePoints{};
    codes.resize(slabs.size());
    chunk_stats.resize(slabs.size());
    encode_chunk(std::move(slabs[0]), opt, grid.bits, nullptr, codes[0], chunk_stats[0]);
    EncodeOptions rest = opt;
    rest.coder = codes[0].kept.coder;
    rest.threads = 1;
    const ContextSet contexts = codes[0].kept.contexts;
    std::vector<size_t> others;
    for (size_t i = 1; i < slabs.size(); ++i) others.push_back(i);
    parallel_for_each(others, opt.threads, [&](size_t i) {
      encode_chunk(std::move(slabs[i]), rest, grid.bits, &contexts, codes[i], chunk_stats[i]);
    });
  }

  Header h;
  h.points = count;
  h.bits = grid.bits;
  for (int a = 0; a < 3; ++a) h.origin[a] = grid.origin[a];
  h.step = grid.step;
  h.coder = codes[0].kept.coder;
  h.contexts = codes[0].kept.contexts;
  std::vector<ChunkEntry> entries;
  std::vector<std::vector<uint8_t>> streams;
  bool duplicates = false;
  double length_sum = 0;
  for (size_t i = 0; i < codes.size(); ++i) {
    ChunkCode& c = codes[i];
    const EncodeStats& cs = chunk_stats[i];
    entries.push_back(c.entry);
    duplicates = duplicates || c.entry.points > c.entry.unique_points;
    st.parts += cs.parts;
    st.max_L = std::max(st.max_L, cs.max_L);
    st.graph_seconds += cs.graph_seconds;
    st.neighbours_seconds += cs.neighbours_seconds;
    st.rows_seconds += cs.rows_seconds;
    st.bounds_seconds += cs.bounds_seconds;
    st.forest_seconds += cs.forest_seconds;
    st.streams_seconds += cs.streams_seconds;
    st.tree_bytes += c.entry.tree_bytes;
    st.geometry_bytes += c.entry.geometry_bytes;
    st.duplicate_bytes += c.entry.duplicate_bytes;
    for (int p = 0; p < 4; ++p) st.predictors[p] += c.kept.predictors[p];
    ++st.trees[c.tree];
    ++st.graphs[c.graph];
    length_sum += c.kept.length_sum;
    for (auto& stream : c.kept.streams) streams.push_back(std::move(stream));
  }
  const uint16_t flags = duplicates ? kFlagDuplicates : 0;
  write_container(h, flags, entries, streams, out);
  st.chunks = uint32_t(codes.size());
  st.coder = h.coder;
  st.contexts = h.contexts;
  if (codes.size() == 1) {
    // Sizes per coder are whole files of the kept tree: the container around the
    // streams is the same for every candidate.
    const size_t frame = out.size() - (st.tree_bytes + st.geometry_bytes + st.duplicate_bytes);
    st.axial_bytes = codes[0].axial ? codes[0].axial + frame : 0;
    st.radial_bytes = codes[0].radial ? codes[0].radial + frame : 0;
  } else {
    // The chunks after the first wrote the chosen coder only.
    (h.coder == Coder::axial ? st.axial_bytes : st.radial_bytes) = out.size();
  }
  const uint64_t non_roots = st.unique_points - st.parts;
  st.mean_correction = non_roots ? length_sum / double(non_roots) : 0;
  st.total_bytes = out.size();
  if (stats_out) *stats_out = st;
  return Status::success();
}

// The encoder is native only, so it may use exceptions inside; none crosses the API.
Status encode(const double* xyz, size_t count, const EncodeOptions& opt, std::vector<uint8_t>& out,
              EncodeStats* stats) {
  if (stats) *stats = EncodeStats{};  // what a failed call leaves
  try {
    try {
      return encode_cloud(xyz, count, opt, out, stats);
    } catch (const std::system_error&) {
      // A helper thread that could not start (std::async): the same file on this
      // thread alone, as the bytes do not depend on the thread count.
      if (opt.threads <= 1) throw;
      EncodeOptions one = opt;
      one.threads = 1;
      out.clear();
      if (stats) *stats = EncodeStats{};
      return encode_cloud(xyz, count, one, out, stats);
    }
  } catch (const std::bad_alloc&) {
    out.clear();
    if (stats) *stats = EncodeStats{};
    try {
      return Status::error("out of memory while encoding " + std::to_string(count) + " points");
    } catch (const std::bad_alloc&) {
      return Status::error("out of memory");  // short enough to need no allocation
    }
  } catch (const std::exception& e) {
    out.clear();
    if (stats) *stats = EncodeStats{};
    return Status::error(std::string("encoding failed: ") + e.what());
  }
}

}  // namespace ptz
