#include "spanning_tree.h"

#include <algorithm>
#include <cmath>

#include "normals.h"
#include "predictors.h"
#include <queue>

namespace ptz {
namespace {

struct Candidate {
  double cost;
  uint32_t vertex, parent;
  bool operator>(const Candidate& o) const {
    if (cost != o.cost) return cost > o.cost;
    return vertex > o.vertex;  // deterministic ties
  }
};

// Equation 3 of the paper with one change: the first factor measures how well the
// edge is predicted by forward *or* by the lateral predictors, a lateral prediction
// counting `lateral_penalty` grid steps worse (its symbol costs more, and a walk that
// keeps going forward makes a cheaper tree).  The format is unaffected.
double edge_cost(Vec3i d, Vec3i parent_edge, const Vec3d& n, double lateral_penalty) {
  double miss = std::sqrt(double(norm2(d - parent_edge)));
  Vec3i l = left_of(parent_edge, n);
  double lateral = std::sqrt(double(std::min(norm2(d - l), norm2(d + l))));
  miss = std::min(miss, lateral_penalty + lateral);
  return std::log(miss + 1.0) * std::sqrt(double(norm2(d)));
}

class TreeBuilder {
 public:
  TreeBuilder(const std::vector<Vec3i>& pts, const EdgeGraph& g, double lateral_penalty, SpanningForest& f)
      : penalty_(lateral_penalty), pts_(pts), g_(g), f_(f), edge_(pts.size()), normal_(pts.size(), kRootNormal), in_tree_(pts.size(), 0),
        best_(pts.size(), INFINITY) {}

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
      Candidate c;
      if (!pop(c)) return;  // the part is spanned
      next = add(c.vertex, c.parent);
      last = c.vertex;
    }
  }

 private:
  // Adds v and offers its unvisited neighbours to the queue; returns the best of
  // them (the run rule's next vertex), or kNoParent.
  uint32_t add(uint32_t v, uint32_t parent) {
    in_tree_[v] = 1;
    f_.parent[v] = parent;
    f_.order.push_back(v);
    edge_[v] = parent == kNoParent ? Vec3i{} : pts_[v] - pts_[parent];
    normal_[v] = parent == kNoParent ? kRootNormal : propagate_normal(normal_[parent], edge_[parent], edge_[v]);
    uint32_t best = kNoParent;
    double best_cost = INFINITY;
    for (uint32_t i = g_.offsets[v]; i < g_.offsets[v + 1]; ++i) {
      uint32_t w = g_.adjacency[i];
      if (in_tree_[w]) continue;
      double c = edge_cost(pts_[w] - pts_[v], edge_[v], normal_[v], penalty_);
      if (c < best_[w]) { best_[w] = c; heap_.push({c, w, v}); }
      if (c < best_cost || (c == best_cost && w < best)) { best_cost = c; best = w; }
    }
    return best;
  }
  bool pop(Candidate& out) {
    while (!heap_.empty()) {
      Candidate c = heap_.top();
      heap_.pop();
      if (!in_tree_[c.vertex] && c.cost == best_[c.vertex]) { out = c; return true; }
    }
    return false;
  }

  double penalty_;
  const std::vector<Vec3i>& pts_;
  const EdgeGraph& g_;
  SpanningForest& f_;
  std::vector<Vec3i> edge_;
  std::vector<Vec3d> normal_;
  std::vector<uint8_t> in_tree_;
  std::vector<double> best_;
  std::priority_queue<Candidate, std::vector<Candidate>, std::greater<Candidate>> heap_;
};

}  // namespace

SpanningForest build_spanning_forest(const std::vector<Vec3i>& pts, const EdgeGraph& g, double lateral_penalty) {
  SpanningForest f;
  f.parent.assign(pts.size(), kNoParent);
  f.order.reserve(pts.size());
  TreeBuilder builder(pts, g, lateral_penalty, f);
  for (uint32_t root : g.part_root) builder.grow(root);
  return f;
}

}  // namespace ptz
