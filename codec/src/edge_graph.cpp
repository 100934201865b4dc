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

// The k nearest other points of every point: knn[i * k .. i * k + count[i]).
struct NearestNeighbours {
  int k = 0;
  std::vector<uint32_t> index;
  std::vector<uint8_t> count;
  const uint32_t* of(uint32_t i) const { return index.data() + size_t(i) * size_t(k); }
  bool contains(uint32_t i, uint32_t j) const {
    const uint32_t* p = of(i);
    return std::find(p, p + count[i], j) != p + count[i];
  }
};

NearestNeighbours nearest_neighbours(const std::vector<Vec3i>& pts, int k) {
  NearestNeighbours nn;
  const size_t n = pts.size();
  nn.k = k;
  nn.index.assign(n * size_t(k), 0);
  nn.count.assign(n, 0);
  if (n < 2) return nn;
  PointAdaptor adaptor{pts};
  KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  const size_t want = std::min<size_t>(size_t(k) + 1, n);
  std::vector<uint32_t> idx(want);
  std::vector<float> dist(want);
  for (uint32_t i = 0; i < n; ++i) {
    float q[3] = {float(pts[i].x), float(pts[i].y), float(pts[i].z)};
    size_t got = tree.knnSearch(q, want, idx.data(), dist.data());
    uint32_t* out = nn.index.data() + size_t(i) * size_t(k);
    uint8_t c = 0;
    for (size_t j = 0; j < got && c < k; ++j)
      if (idx[j] != i) out[c++] = idx[j];
    nn.count[i] = c;
  }
  return nn;
}

// The undirected kNN graph in compressed rows, each edge once per end, each row
// sorted by length (then index) so that a row's first entries are its shortest.
void symmetric_rows(const std::vector<Vec3i>& pts, const NearestNeighbours& nn, EdgeGraph& g) {
  const uint32_t n = uint32_t(pts.size());
  // i -> j is kept at i always, and mirrored at j unless j lists i itself.
  std::vector<uint32_t> degree(n, 0);
  for (uint32_t i = 0; i < n; ++i)
    for (const uint32_t* p = nn.of(i); p != nn.of(i) + nn.count[i]; ++p) {
      ++degree[i];
      if (!nn.contains(*p, i)) ++degree[*p];
    }
  g.offsets.assign(n + 1, 0);
  for (uint32_t v = 0; v < n; ++v) g.offsets[v + 1] = g.offsets[v] + degree[v];
  g.adjacency.resize(g.offsets[n]);
  for (uint32_t v = 0; v < n; ++v) degree[v] = g.offsets[v];  // reused as fill cursors
  for (uint32_t i = 0; i < n; ++i)
    for (const uint32_t* p = nn.of(i); p != nn.of(i) + nn.count[i]; ++p) {
      g.adjacency[degree[i]++] = *p;
      if (!nn.contains(*p, i)) g.adjacency[degree[*p]++] = i;
    }
  for (uint32_t v = 0; v < n; ++v)
    std::sort(g.adjacency.begin() + g.offsets[v], g.adjacency.begin() + g.offsets[v + 1],
              [&](uint32_t a, uint32_t b) {
                int64_t la = norm2(pts[a] - pts[v]), lb = norm2(pts[b] - pts[v]);
                return la != lb ? la < lb : a < b;
              });
}

// Boruvka over the sorted rows: in every round each tree of the forest takes its
// shortest edge to another tree.  A vertex's cursor only ever moves past edges
// inside its own tree, so the rounds cost O(N) each plus O(E) in all, and no
// global sort of the edges (nor their memory) is needed.  Ties are broken by
// (length, smaller end, larger end), a strict order, so the result is a minimum
// spanning forest; each tree's longest edge is recorded as it grows.
void minimum_spanning_forest(const std::vector<Vec3i>& pts, const EdgeGraph& g, DisjointSets& sets,
                             std::vector<int64_t>& longest) {
  const uint32_t n = uint32_t(pts.size());
  std::vector<uint32_t> cursor(g.offsets.begin(), g.offsets.end() - 1);
  std::vector<int64_t> best_len(n);
  std::vector<uint32_t> best_a(n), best_b(n);
  auto better = [](int64_t l, uint32_t a, uint32_t b, int64_t l2, uint32_t a2, uint32_t b2) {
    if (l != l2) return l < l2;
    uint32_t lo = std::min(a, b), hi = std::max(a, b), lo2 = std::min(a2, b2), hi2 = std::max(a2, b2);
    return lo != lo2 ? lo < lo2 : hi < hi2;
  };
  for (bool merged = true; merged;) {
    merged = false;
    std::fill(best_len.begin(), best_len.end(), INT64_MAX);
    for (uint32_t v = 0; v < n; ++v) {
      const uint32_t rv = sets.find(v);
      uint32_t& c = cursor[v];
      while (c < g.offsets[v + 1] && sets.find(g.adjacency[c]) == rv) ++c;
      if (c == g.offsets[v + 1]) continue;
      const uint32_t w = g.adjacency[c];
      const int64_t l = norm2(pts[w] - pts[v]);
      if (best_len[rv] == INT64_MAX || better(l, v, w, best_len[rv], best_a[rv], best_b[rv])) {
        best_len[rv] = l; best_a[rv] = v; best_b[rv] = w;
      }
    }
    for (uint32_t r = 0; r < n; ++r) {
      if (best_len[r] == INT64_MAX) continue;
      uint32_t ra = sets.find(best_a[r]), rb = sets.find(best_b[r]);
      if (ra == rb) continue;  // joined earlier in this round
      int64_t m = std::max({longest[ra], longest[rb], best_len[r]});
      sets.unite(ra, rb);
      longest[sets.find(ra)] = m;
      merged = true;
    }
  }
}

}  // namespace

EdgeGraph build_edge_graph(const std::vector<Vec3i>& pts, int k) {
  const uint32_t n = uint32_t(pts.size());
  EdgeGraph g;
  {
    NearestNeighbours nn = nearest_neighbours(pts, k);
    symmetric_rows(pts, nn, g);
  }
  DisjointSets sets(n);
  std::vector<int64_t> longest(n, 0);  // indexed by representative
  minimum_spanning_forest(pts, g, sets, longest);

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

  // Keep the edges no longer than their part's L: a prefix of each sorted row.
  uint32_t out = 0;
  for (uint32_t v = 0; v < n; ++v) {
    const int64_t limit = part_L2[g.part[v]];
    const uint32_t begin = g.offsets[v], end = g.offsets[v + 1];
    g.offsets[v] = out;
    for (uint32_t i = begin; i < end && norm2(pts[g.adjacency[i]] - pts[v]) <= limit; ++i)
      g.adjacency[out++] = g.adjacency[i];
  }
  g.offsets[n] = out;
  g.adjacency.resize(out);
  g.adjacency.shrink_to_fit();
  return g;
}

}  // namespace ptz
