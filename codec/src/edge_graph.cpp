#include "edge_graph.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <nanoflann.hpp>

namespace ptz {
namespace {

struct PointAdaptor {
  const std::vector<Vec3i>& pts;
  size_t kdtree_get_point_count() const { return pts.size(); }
  float kdtree_get_pt(size_t i, size_t d) const {
    const Vec3i& p = pts[i];
    return float(d == 0 ? p.x : d == 1 ? p.y : p.z);
  }
  template <class BBox> bool kdtree_get_bbox(BBox&) const { return false; }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointAdaptor>,
                                                   PointAdaptor, 3, uint32_t>;

struct DisjointSets {
  std::vector<uint32_t> up;
  explicit DisjointSets(size_t n) : up(n) { std::iota(up.begin(), up.end(), 0u); }
  uint32_t find(uint32_t v) {
    while (up[v] != v) { up[v] = up[up[v]]; v = up[v]; }
    return v;
  }
  bool unite(uint32_t a, uint32_t b) {
    a = find(a); b = find(b);
    if (a == b) return false;
    if (a < b) std::swap(a, b);
    up[a] = b;  // the smaller index stays the representative
    return true;
  }
};

struct Edge { int64_t len2; uint32_t a, b; };

// The k nearest other points of every point, as undirected edges a < b.
std::vector<Edge> nearest_neighbour_edges(const std::vector<Vec3i>& pts, int k) {
  std::vector<Edge> edges;
  const size_t n = pts.size();
  if (n < 2) return edges;
  PointAdaptor adaptor{pts};
  KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  const size_t want = std::min<size_t>(size_t(k) + 1, n);
  std::vector<uint32_t> idx(want);
  std::vector<float> dist(want);
  edges.reserve(n * size_t(k));
  for (uint32_t i = 0; i < n; ++i) {
    float q[3] = {float(pts[i].x), float(pts[i].y), float(pts[i].z)};
    size_t got = tree.knnSearch(q, want, idx.data(), dist.data());
    for (size_t j = 0; j < got; ++j) {
      uint32_t o = idx[j];
      if (o == i) continue;
      // Each undirected edge once: a kNN edge found from both ends is merged later.
      edges.push_back({norm2(pts[o] - pts[i]), std::min(i, o), std::max(i, o)});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
    if (x.len2 != y.len2) return x.len2 < y.len2;
    if (x.a != y.a) return x.a < y.a;
    return x.b < y.b;
  });
  edges.erase(std::unique(edges.begin(), edges.end(),
                          [](const Edge& x, const Edge& y) { return x.a == y.a && x.b == y.b; }),
              edges.end());
  return edges;
}

}  // namespace

EdgeGraph build_edge_graph(const std::vector<Vec3i>& pts, int k) {
  const uint32_t n = uint32_t(pts.size());
  EdgeGraph g;
  std::vector<Edge> edges = nearest_neighbour_edges(pts, k);

  // Kruskal: edges arrive shortest first, so the last edge that joins two trees of
  // a part is that part's longest MST edge.
  DisjointSets sets(n);
  std::vector<int64_t> longest(n, 0);  // indexed by representative
  for (const Edge& e : edges) {
    uint32_t ra = sets.find(e.a), rb = sets.find(e.b);
    if (ra == rb) continue;
    int64_t m = std::max({longest[ra], longest[rb], e.len2});
    sets.unite(ra, rb);
    longest[sets.find(ra)] = m;
  }

  g.part.resize(n);
  std::vector<uint32_t> part_of_rep(n, UINT32_MAX);
  std::vector<int64_t> part_L2;
  for (uint32_t v = 0; v < n; ++v) {
    uint32_t r = sets.find(v);
    if (part_of_rep[r] == UINT32_MAX) {
      part_of_rep[r] = uint32_t(g.part_root.size());
      g.part_root.push_back(v);  // v is the smallest index of its part
      part_L2.push_back(longest[r]);
    }
    g.part[v] = part_of_rep[r];
  }
  for (int64_t l2 : part_L2) g.part_L.push_back(std::sqrt(double(l2)));

  // The graph: kNN edges no longer than their part's L, both directions.
  std::vector<uint32_t> degree(n + 1, 0);
  for (const Edge& e : edges)
    if (e.len2 <= part_L2[g.part[e.a]]) { ++degree[e.a]; ++degree[e.b]; }
  g.offsets.assign(n + 1, 0);
  for (uint32_t v = 0; v < n; ++v) g.offsets[v + 1] = g.offsets[v] + degree[v];
  g.adjacency.resize(g.offsets[n]);
  std::vector<uint32_t> fill(g.offsets.begin(), g.offsets.end() - 1);
  for (const Edge& e : edges)
    if (e.len2 <= part_L2[g.part[e.a]]) {
      g.adjacency[fill[e.a]++] = e.b;
      g.adjacency[fill[e.b]++] = e.a;
    }
  return g;
}

}  // namespace ptz
