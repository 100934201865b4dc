#include "edge_graph.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>
#include <utility>

#include "knn.h"
#include "parallel.h"
#include "stage_clock.h"

namespace ptz {
namespace {

struct DisjointSets {
  std::vector<uint32_t> up;
  explicit DisjointSets(size_t n) : up(n) { std::iota(up.begin(), up.end(), 0u); }
  uint32_t find(uint32_t v) {
    while (up[v] != v) {
      up[v] = up[up[v]];
      v = up[v];
    }
    return v;
  }
  bool unite(uint32_t a, uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    if (a < b) std::swap(a, b);
    up[a] = b;  // the smaller index stays the representative
    return true;
  }
};

// Squared edge lengths are kept as the rows' sort computes them, in 32 bits: exact
// below kLengthUnknown, and computed again from the points from there up (edges
// 65536 grid steps long, which only outliers of a 21-bit grid have).  The later
// steps read an edge's length beside it instead of both its ends' coordinates from
// all over the cloud.
constexpr uint32_t kLengthUnknown = UINT32_MAX - 1;
inline uint32_t stored_length(int64_t l2) { return uint32_t(std::min<int64_t>(l2, kLengthUnknown)); }
inline int64_t exact_length(uint32_t stored, const Vec3i& a, const Vec3i& b) {
  return stored < kLengthUnknown ? int64_t(stored) : norm2(a - b);
}

void sort_rows(const std::vector<Vec3i>& pts, EdgeGraph& g, std::vector<uint32_t>& length, uint32_t first,
               uint32_t last);

// The undirected kNN graph in compressed rows, each edge once per end, each row
// sorted by length (then index) so that a row's first entries are its shortest;
// `length` receives each entry's squared length (stored_length).  The neighbour
// lists are freed before the lengths are allocated: at a million points the two
// together would be the encoder's peak.
void symmetric_rows(const std::vector<Vec3i>& pts, NearestNeighbours&& nn, EdgeGraph& g, std::vector<uint32_t>& length,
                    int threads) {
  const uint32_t n = uint32_t(pts.size());
  const size_t k = size_t(nn.k);
  // i -> j is kept at i always, and mirrored at j unless j lists i itself.  Row i
  // holds its own list first, then the edges mirrored into it in whatever order the
  // threads put them there (each takes a run of points, and claims a mirrored edge's
  // slot with an atomic cursor): the rows are sorted by (length, index) after, a
  // strict order, so the graph does not depend on that order nor on the threads.
  std::vector<uint8_t> mirror(n * k, 0);
  std::vector<std::atomic<uint32_t>> in(n);  // edges mirrored into each point (zero-initialised), then cursors
  parallel_runs(n, threads, 65536, [&](size_t first, size_t last) {
    for (size_t i = first; i < last; ++i)
      for (uint32_t s = 0; s < nn.count[i]; ++s) {
        const uint32_t j = nn.of(uint32_t(i))[s];
        if (nn.contains(j, uint32_t(i))) continue;
        mirror[i * k + s] = 1;
        in[j].fetch_add(1, std::memory_order_relaxed);
      }
  });
  g.offsets.assign(n + 1, 0);
  for (uint32_t v = 0; v < n; ++v) {
    g.offsets[v + 1] = g.offsets[v] + nn.count[v] + in[v].load(std::memory_order_relaxed);
    in[v].store(g.offsets[v] + nn.count[v], std::memory_order_relaxed);  // the first mirrored slot
  }
  g.adjacency.resize(g.offsets[n]);
  parallel_runs(n, threads, 65536, [&](size_t first, size_t last) {
    for (size_t i = first; i < last; ++i) {
      uint32_t at = g.offsets[i];
      for (uint32_t s = 0; s < nn.count[i]; ++s, ++at) {
        const uint32_t j = nn.of(uint32_t(i))[s];
        g.adjacency[at] = j;
        if (!mirror[i * k + s]) continue;
        g.adjacency[in[j].fetch_add(1, std::memory_order_relaxed)] = uint32_t(i);
      }
    }
  });
  nn = NearestNeighbours{};
  mirror = {};
  std::vector<std::atomic<uint32_t>>().swap(in);
  length.resize(g.offsets[n]);
  // Each row by (length, index); rows are independent, so the threads take a run of
  // them each.
  parallel_runs(n, threads, 65536,
                [&](size_t first, size_t last) { sort_rows(pts, g, length, uint32_t(first), uint32_t(last)); });
}

void sort_rows(const std::vector<Vec3i>& pts, EdgeGraph& g, std::vector<uint32_t>& length, uint32_t first,
               uint32_t last) {
  struct Entry {
    int64_t length;
    uint32_t w;
  };
  std::vector<Entry> row;
  for (uint32_t v = first; v < last; ++v) {
    const uint32_t begin = g.offsets[v], end = g.offsets[v + 1];
    row.clear();
    for (uint32_t i = begin; i < end; ++i) row.push_back({norm2(pts[g.adjacency[i]] - pts[v]), g.adjacency[i]});
    for (size_t a = 1; a < row.size(); ++a) {  // insertion sort: rows are short
      const Entry e = row[a];
      size_t b = a;
      for (; b > 0 && (row[b - 1].length > e.length || (row[b - 1].length == e.length && row[b - 1].w > e.w)); --b)
        row[b] = row[b - 1];
      row[b] = e;
    }
    for (uint32_t i = begin; i < end; ++i) {
      g.adjacency[i] = row[i - begin].w;
      length[i] = stored_length(row[i - begin].length);
    }
  }
}

// The bound L of every part without building its minimum spanning tree: the
// longest edge of that tree is the least length whose edges connect the part (its
// bottleneck), and no part's can be less than the longest of its points' nearest
// neighbour edges, t (each point needs an edge).  So each row's prefix no longer
// than t is joined at once, in one pass, and only the few edges longer than t that
// still join two sets are sorted and joined in length order (Kruskal's algorithm
// over the sets).  A part whose sets the prefix joined into one has L = t; any
// other, the longest edge that joined it.  `limit` gives each point's t (that of
// its part); `longest`, indexed by representative, receives each set's L.  Returns
// the number of sets.  On a dense scan the prefix alone joins every point, so this
// reads each row once, where Boruvka's rounds read them all each round and computed
// each length from the points.
template <class Limit>
size_t bottlenecks(const std::vector<Vec3i>& pts, const EdgeGraph& g, const std::vector<uint32_t>& length, Limit limit,
                   DisjointSets& sets, std::vector<int64_t>& longest) {
  const uint32_t n = uint32_t(pts.size());
  size_t count = n;
  for (uint32_t v = 0; v < n; ++v) {  // each edge from its smaller end
    const int64_t t = limit(v);
    for (uint32_t i = g.offsets[v]; i < g.offsets[v + 1]; ++i) {
      const uint32_t w = g.adjacency[i];
      if (exact_length(length[i], pts[w], pts[v]) > t) break;
      if (w > v && sets.unite(v, w)) --count;
    }
  }
  if (count == 1) {  // no edge longer than t is needed
    longest[sets.find(0)] = limit(0);
    return count;
  }
  struct Crossing {
    int64_t length;
    uint32_t a, b;
  };
  std::vector<Crossing> crossing;
  for (uint32_t v = 0; v < n; ++v) {
    const int64_t t = limit(v);
    longest[sets.find(v)] = t;
    for (uint32_t i = g.offsets[v + 1]; i-- > g.offsets[v];) {  // the longest first: those past t
      const uint32_t w = g.adjacency[i];
      const int64_t l = exact_length(length[i], pts[w], pts[v]);
      if (l <= t) break;
      if (w > v && sets.find(v) != sets.find(w)) crossing.push_back({l, v, w});
    }
  }
  std::sort(crossing.begin(), crossing.end(), [](const Crossing& x, const Crossing& y) { return x.length < y.length; });
  for (const Crossing& e : crossing) {
    const uint32_t ra = sets.find(e.a), rb = sets.find(e.b);
    if (ra == rb) continue;
    sets.unite(ra, rb);
    --count;
    longest[sets.find(ra)] = e.length;  // the longest yet: edges come shortest first
  }
  return count;
}

// Every part's bound L (see bottlenecks): first with one t for the whole cloud, the
// longest nearest-neighbour edge of all, which gives the parts, and each part whose
// own longest is that t its L; then, if some part's points all have nearer
// neighbours than t, again with each part's own.
void part_bounds(const std::vector<Vec3i>& pts, const EdgeGraph& g, const std::vector<uint32_t>& length,
                 DisjointSets& sets, std::vector<int64_t>& longest) {
  const uint32_t n = uint32_t(pts.size());
  std::vector<int64_t> nearest(n, 0);  // each point's nearest-neighbour edge (rows are sorted)
  int64_t t = 0;
  for (uint32_t v = 0; v < n; ++v)
    if (g.offsets[v + 1] > g.offsets[v]) {
      const uint32_t i = g.offsets[v];
      nearest[v] = exact_length(length[i], pts[g.adjacency[i]], pts[v]);
      t = std::max(t, nearest[v]);
    }
  if (bottlenecks(
          pts, g, length, [t](uint32_t) { return t; }, sets, longest) == 1)
    return;                        // one part: its t is t
  std::vector<int64_t> own(n, 0);  // each part's longest nearest-neighbour edge, by representative
  for (uint32_t v = 0; v < n; ++v) own[sets.find(v)] = std::max(own[sets.find(v)], nearest[v]);
  bool all_t = true;
  for (uint32_t v = 0; v < n; ++v) all_t &= own[sets.find(v)] == t;
  if (all_t) return;
  for (uint32_t v = 0; v < n; ++v) nearest[v] = own[sets.find(v)];  // reused: each point's part's t
  sets = DisjointSets(n);
  std::fill(longest.begin(), longest.end(), 0);
  bottlenecks(
      pts, g, length, [&](uint32_t v) { return nearest[v]; }, sets, longest);
}

// The parts in the order of their smallest rank, each rooted there, from the sets
// of `sets` and each set's squared bound in `longest` (by representative): every
// set's point of smallest rank first, in one pass in storage order, then the sets
// by it.  Returns each part's squared bound.
std::vector<int64_t> number_parts(const std::vector<uint32_t>& rank, DisjointSets& sets,
                                  const std::vector<int64_t>& longest, EdgeGraph& g) {
  const uint32_t n = uint32_t(sets.up.size());
  g.part.resize(n);
  auto rank_of = [&](uint32_t v) { return rank.empty() ? v : rank[v]; };
  std::vector<uint32_t> root_of_rep(n, UINT32_MAX), reps;
  for (uint32_t v = 0; v < n; ++v) {
    const uint32_t r = sets.find(v);
    if (root_of_rep[r] == UINT32_MAX) reps.push_back(r);
    if (root_of_rep[r] == UINT32_MAX || rank_of(v) < rank_of(root_of_rep[r])) root_of_rep[r] = v;
  }
  std::sort(reps.begin(), reps.end(),
            [&](uint32_t a, uint32_t b) { return rank_of(root_of_rep[a]) < rank_of(root_of_rep[b]); });
  std::vector<uint32_t>& part_of_rep = root_of_rep;  // reused: each set's root is read before its part is written
  std::vector<int64_t> part_L2;
  for (const uint32_t r : reps) {
    g.part_root.push_back(root_of_rep[r]);
    part_L2.push_back(longest[r]);
    part_of_rep[r] = uint32_t(g.part_root.size() - 1);
  }
  for (uint32_t v = 0; v < n; ++v) g.part[v] = part_of_rep[sets.find(v)];
  for (int64_t l2 : part_L2) g.part_L.push_back(std::sqrt(double(l2)));
  return part_L2;
}

// Keeps the edges no longer than their part's L: a prefix of each sorted row.
void keep_edges_within_bounds(const std::vector<Vec3i>& pts, const std::vector<uint32_t>& length,
                              const std::vector<int64_t>& part_L2, EdgeGraph& g) {
  const uint32_t n = uint32_t(pts.size());
  uint32_t out = 0;
  for (uint32_t v = 0; v < n; ++v) {
    const int64_t limit = part_L2[g.part[v]];
    const uint32_t begin = g.offsets[v], end = g.offsets[v + 1];
    g.offsets[v] = out;
    for (uint32_t i = begin; i < end && exact_length(length[i], pts[g.adjacency[i]], pts[v]) <= limit; ++i)
      g.adjacency[out++] = g.adjacency[i];
  }
  g.offsets[n] = out;
  // Not shrunk to fit: the dropped edges are a few percent, and copying the rest to
  // give them back would touch far more fresh memory than it frees.
  g.adjacency.resize(out);
}

}  // namespace

EdgeGraph build_edge_graph(const std::vector<Vec3i>& pts, int k, int threads, const std::vector<uint32_t>& rank,
                           GraphTimes* times) {
  const uint32_t n = uint32_t(pts.size());
  GraphTimes unused;
  GraphTimes& t = times ? *times : unused;
  StageClock lap;
  EdgeGraph g;
  std::vector<uint32_t> length;  // of each adjacency entry
  NearestNeighbours nn = nearest_neighbours(pts, rank, k, threads);
  lap(t.neighbours);
  symmetric_rows(pts, std::move(nn), g, length, threads);
  lap(t.rows);
  DisjointSets sets(n);
  std::vector<int64_t> longest(n, 0);  // indexed by representative
  part_bounds(pts, g, length, sets, longest);
  const std::vector<int64_t> part_L2 = number_parts(rank, sets, longest, g);
  keep_edges_within_bounds(pts, length, part_L2, g);
  lap(t.bounds);
  return g;
}

}  // namespace ptz
