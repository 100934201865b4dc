#include "spanning_tree.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

#include "normals.h"
#include "predictors.h"

namespace ptz {
namespace {

// A queued offer: vertex v at a cost, ordered by cost, ties by the vertex's rank.
// A vertex's entries have distinct costs (a new one is queued only when cheaper),
// so the order is strict and any correct priority queue pops the same sequence.
// Costs are finite and >= +0, whose IEEE bits order as the values do, so (cost,
// rank, vertex) is one 128-bit integer key: a comparison is two instructions, with
// no branch on a double.  The offering parent is kept per vertex
// (TreeBuilder::parent_of_), as only the latest, cheapest offer of a vertex is
// ever taken.
using QueueKey = unsigned __int128;

inline uint64_t cost_bits(double cost) {
  uint64_t bits;
  std::memcpy(&bits, &cost, sizeof bits);
  return bits;
}
inline QueueKey queue_key(double cost, uint32_t rank, uint32_t vertex) {
  return QueueKey(cost_bits(cost)) << 64 | QueueKey(rank) << 32 | vertex;
}
inline uint32_t key_vertex(QueueKey k) { return uint32_t(k); }
inline uint64_t key_cost_bits(QueueKey k) { return uint64_t(k >> 64); }

// A 4-ary min-heap: half the depth of a binary heap, and the four children of a
// node share a cache line or two.
class CandidateHeap {
 public:
  bool empty() const { return items_.empty(); }
  void push(QueueKey c) {
    size_t i = items_.size();
    items_.push_back(c);
    while (i > 0) {
      size_t up = (i - 1) / 4;
      if (!(c < items_[up])) break;
      items_[i] = items_[up];
      i = up;
    }
    items_[i] = c;
  }
  QueueKey pop() {
    const QueueKey top = items_[0];
    items_[0] = items_.back();
    items_.pop_back();
    if (!items_.empty()) sift_down(0);
    return top;
  }
  size_t size() const { return items_.size(); }
  // Keeps only the entries `keep` accepts and rebuilds the heap in linear time.
  template <class Keep>
  void filter(Keep keep) {
    items_.erase(std::remove_if(items_.begin(), items_.end(), [&](QueueKey k) { return !keep(k); }), items_.end());
    if (items_.empty()) return;
    for (size_t i = (items_.size() - 1) / 4 + 1; i-- > 0;) sift_down(i);  // every parent, last first
  }

 private:
  void sift_down(size_t i) {
    const size_t n = items_.size();
    const QueueKey item = items_[i];
    for (;;) {
      size_t first = 4 * i + 1;
      if (first >= n) break;
      size_t best = first, end = std::min(first + 4, n);
      for (size_t j = first + 1; j < end; ++j)
        if (items_[j] < items_[best]) best = j;
      if (!(items_[best] < item)) break;
      items_[i] = items_[best];
      i = best;
    }
    items_[i] = item;
  }
  std::vector<QueueKey> items_;
};

// Equation 3 of the paper with one change: the first factor measures how well the
// edge is predicted by forward *or* by the lateral predictors, a lateral prediction
// counting `lateral_penalty` grid steps worse (its symbol costs more, and a walk that
// keeps going forward makes a cheaper tree).  The format is unaffected.
//
// All edges leaving one vertex u share d_u and its left turn, so those are taken
// once per u; and the logarithm of a miss of sqrt(m) (or penalty + sqrt(m)) grid
// steps is looked up for small m, and so are the square roots.  The tables hold
// exactly what the formula computes, so the costs, and the tree, are bit for bit
// the same.
//
// The rate cost (TreeCost::rate) prices the same three predictions by an estimate of
// the bits of their correction m instead: each component v as the length of its
// Exp-Golomb code with its sign, 2 bit_length(|v|) + 1 bits (1 for a zero), which is
// what the axial coder spends before its models learn; a lateral prediction counts
// kRateLateralBits more and a base one kRateBaseBits more, for their rarer symbols.
// The cheapest is multiplied by |d_v|^2, so that short steps are preferred: without
// that factor the trees' files came out larger.  It wins on depth images, rough
// scans and terrain, and loses on smooth meshes and CAD models: effort 2 tries it
// beside the others.  Its constants were chosen by a search on the shared and demo
// models (the power of |d_v| from 0 to 3, penalties of 1 to 8 bits, a zero
// component at 0.3 to 1.5 bits).
constexpr double kRateLateralBits = 2.0, kRateBaseBits = 2.5;

class EdgeCost {
 public:
  explicit EdgeCost(const TreeCost& c) : rate_(c.rate), penalty_(c.lateral_penalty), base_factor_(c.base_factor) {
    for (int m = 0; m < kTable; ++m) {
      root_[m] = std::sqrt(double(m));
      forward_log_[m] = std::log(root_[m] + 1.0);
      lateral_log_[m] = std::log(penalty_ + root_[m] + 1.0);
    }
  }

  // Edges leaving u: its edge d_u and normal n_u.
  void from(Vec3i parent_edge, const Vec3d& n) {
    parent_edge_ = parent_edge;
    left_ = left_of(parent_edge, n);
  }

  // The cost of the edge d = v - u.
  double operator()(Vec3i d) const { return rate_ ? rate_cost(d) : paper_cost(d); }

 private:
  // E_v of equation 3 with the lateral credit (and the base credit, if any).
  double paper_cost(Vec3i d) const {
    const int64_t forward = norm2(d - parent_edge_);
    const int64_t lateral = std::min(norm2(d - left_), norm2(d + left_));
    const double length = root(norm2(d));
    const double miss_forward = root(forward);
    const double miss_lateral = penalty_ + root(lateral);
    double log_miss;
    if (miss_forward <= miss_lateral)  // std::min keeps the first of equals
      log_miss = forward < kTable ? forward_log_[forward] : std::log(miss_forward + 1.0);
    else
      log_miss = lateral < kTable ? lateral_log_[lateral] : std::log(miss_lateral + 1.0);
    if (base_factor_ > 0) {
      const double miss_base = base_factor_ * length;
      if (miss_base < std::min(miss_forward, miss_lateral)) log_miss = std::log(miss_base + 1.0);
    }
    return log_miss * length;
  }

  static double component_bits(int32_t v) {
    return v == 0 ? 1.0 : 2.0 * bit_length(v < 0 ? uint32_t(-int64_t(v)) : uint32_t(v)) + 1.0;
  }
  static double correction_bits(Vec3i m) { return component_bits(m.x) + component_bits(m.y) + component_bits(m.z); }
  double rate_cost(Vec3i d) const {
    const double forward = correction_bits(d - parent_edge_);
    const double lateral = kRateLateralBits + std::min(correction_bits(d - left_), correction_bits(d + left_));
    const double base = kRateBaseBits + correction_bits(d);
    return std::min({forward, lateral, base}) * double(norm2(d));
  }

  static constexpr int kTable = 1024;
  // sqrt(m), from the table for small m (std::sqrt is correctly rounded, so the
  // table holds the very same values).
  double root(int64_t m) const { return m < kTable ? root_[m] : std::sqrt(double(m)); }
  bool rate_;
  double penalty_, base_factor_;
  Vec3i parent_edge_, left_;
  double root_[kTable], forward_log_[kTable], lateral_log_[kTable];
};

class TreeBuilder {
 public:
  TreeBuilder(const std::vector<Vec3i>& pts, const EdgeGraph& g, const TreeCost& cost,
              const std::vector<uint32_t>& rank, SpanningForest& f)
      : cost_(cost),
        pts_(pts),
        g_(g),
        rank_(rank),
        f_(f),
        edge_(f.edge),
        normal_(f.normal),
        best_(pts.size(), INFINITY),
        parent_of_(pts.size(), kNoParent) {
    edge_.assign(pts.size(), Vec3i{});
    normal_.assign(pts.size(), kRootNormal);
  }

  void grow(uint32_t root) {
    uint32_t last = root;
    uint32_t next = add(root, kNoParent);
    for (;;) {
      if (next != kNoParent) {  // the run goes on along the newest vertex's best edge
        const uint32_t v = next;
        next = add(v, last);
        last = v;
        continue;
      }
      uint32_t v;
      if (!pop(v)) return;  // the part is spanned
      next = add(v, parent_of_[v]);
      last = v;
    }
  }

 private:
  static constexpr double kInTree = -1.0;  // best_ of a vertex in the tree (costs are >= 0)

  // Adds v and offers its unvisited neighbours to the queue; returns the best of
  // them (the run rule's next vertex), or kNoParent.  The run's next vertex joins
  // at once, so it is not queued: its entry would only be popped as stale.
  uint32_t add(uint32_t v, uint32_t parent) {
    if (best_[v] != INFINITY) --frontier_;  // it had an offer (only a root has none)
    best_[v] = kInTree;
    f_.parent[v] = parent;
    f_.order.push_back(v);
    edge_[v] = parent == kNoParent ? Vec3i{} : pts_[v] - pts_[parent];
    normal_[v] = parent == kNoParent ? kRootNormal : propagate_normal(normal_[parent], edge_[parent], edge_[v]);
    cost_.from(edge_[v], normal_[v]);
    uint32_t best = kNoParent, best_rank = UINT32_MAX;
    double best_cost = INFINITY;
    size_t offered = 0;
    if (offer_.size() < g_.offsets[v + 1] - g_.offsets[v]) offer_.resize(g_.offsets[v + 1] - g_.offsets[v]);
    for (uint32_t i = g_.offsets[v]; i < g_.offsets[v + 1]; ++i) {
      uint32_t w = g_.adjacency[i];
      if (best_[w] == kInTree) continue;
      double c = cost_(pts_[w] - pts_[v]);
      if (c < best_[w]) {
        if (best_[w] == INFINITY) ++frontier_;
        best_[w] = c;
        parent_of_[w] = v;
        offer_[offered++] = w;
      }
      const uint32_t r = rank_[w];
      if (c < best_cost || (c == best_cost && r < best_rank)) {
        best_cost = c;
        best = w;
        best_rank = r;
      }
    }
    for (size_t j = 0; j < offered; ++j)
      if (offer_[j] != best) heap_.push(queue_key(best_[offer_[j]], rank_[offer_[j]], offer_[j]));
    // Most entries go stale before they come up (a vertex offered again more
    // cheaply, or taken by the run rule: nearly all of them on a scan), and popping each
    // one costs a sift.  Each vertex of the frontier has at most one live entry, so
    // a queue over twice the frontier is mostly stale: drop those in one pass.  The
    // live entries, and so the order they come out in, are unchanged.
    if (heap_.size() > 2 * frontier_ + 1024) heap_.filter([this](QueueKey k) { return live(k); });
    return best;
  }
  bool pop(uint32_t& out) {
    while (!heap_.empty()) {
      const QueueKey k = heap_.pop();
      if (live(k)) {
        out = key_vertex(k);
        return true;
      }  // else stale or in the tree
    }
    return false;
  }
  // An entry is live while its cost is still the vertex's cheapest offer (a vertex in
  // the tree has best_ kInTree, which no cost equals).
  bool live(QueueKey k) const { return key_cost_bits(k) == cost_bits(best_[key_vertex(k)]); }

  EdgeCost cost_;
  const std::vector<Vec3i>& pts_;
  const EdgeGraph& g_;
  const std::vector<uint32_t>& rank_;
  SpanningForest& f_;
  std::vector<Vec3i>& edge_;  // the forest's
  std::vector<Vec3d>& normal_;
  std::vector<double> best_;         // cheapest offer so far, or kInTree
  std::vector<uint32_t> parent_of_;  // the vertex that made that offer
  size_t frontier_ = 0;              // vertices with an offer, not yet in the tree
  CandidateHeap heap_;
  std::vector<uint32_t> offer_;  // the vertices offered by one add()
};

}  // namespace

SpanningForest build_spanning_forest(const std::vector<Vec3i>& pts, const EdgeGraph& g, const TreeCost& cost,
                                     const std::vector<uint32_t>& rank) {
  SpanningForest f;
  f.parent.assign(pts.size(), kNoParent);
  f.order.reserve(pts.size());
  std::vector<uint32_t> identity;
  if (rank.empty()) {
    identity.resize(pts.size());
    std::iota(identity.begin(), identity.end(), 0u);
  }
  TreeBuilder builder(pts, g, cost, rank.empty() ? identity : rank, f);
  for (uint32_t root : g.part_root) builder.grow(root);
  return f;
}

}  // namespace ptz
