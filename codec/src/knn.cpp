#include "knn.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <utility>

#include <nanoflann.hpp>

#include "parallel.h"
#include "radix_sort.h"

namespace ptz {
namespace {

struct CellSearchLimit {
  static constexpr size_t kMaxWant = 64;
};  // k + 1 the cell search handles

struct PointAdaptor {
  const std::vector<Vec3i>& pts;
  size_t kdtree_get_point_count() const { return pts.size(); }
  float kdtree_get_pt(size_t i, size_t d) const {
    const Vec3i& p = pts[i];
    return float(d == 0 ? p.x : d == 1 ? p.y : p.z);
  }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};
using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointAdaptor>, PointAdaptor, 3, uint32_t>;

// The k-d tree search (nanoflann), for the few points the cell search below cannot
// settle: those whose nearest lie beyond the 17x17x17 block of cells around them (an
// outlier far from the rest).  Queries may come from several threads: the tree is
// built once, by the first, and nanoflann's searches only read it.
class KdSearch {
 public:
  KdSearch(const std::vector<Vec3i>& pts, int k) : adaptor_{pts}, want_(std::min<size_t>(size_t(k) + 1, pts.size())) {}
  // The k nearest others of point i, in nanoflann's order; returns their count.
  uint8_t query(uint32_t i, int k, uint32_t* out) {
    std::call_once(built_, [this] {
      tree_ = std::make_unique<KdTree>(3, adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(16));
    });
    const Vec3i& p = adaptor_.pts[i];
    float q[3] = {float(p.x), float(p.y), float(p.z)};
    uint32_t idx[CellSearchLimit::kMaxWant];
    float dist[CellSearchLimit::kMaxWant];
    std::vector<uint32_t> idx_big;  // only for a k beyond the cell search's
    std::vector<float> dist_big;
    uint32_t* ip = idx;
    float* dp = dist;
    if (want_ > CellSearchLimit::kMaxWant) {
      idx_big.resize(want_);
      dist_big.resize(want_);
      ip = idx_big.data();
      dp = dist_big.data();
    }
    size_t got = tree_->knnSearch(q, want_, ip, dp);
    uint8_t c = 0;
    for (size_t j = 0; j < got && c < k; ++j)
      if (ip[j] != i) out[c++] = ip[j];
    return c;
  }

 private:
  PointAdaptor adaptor_;
  size_t want_;
  std::once_flag built_;
  std::unique_ptr<KdTree> tree_;  // built on the first query
};

// The points bucketed into cubic cells of side 2^shift, sorted by cell so that a
// cell's points, and a run of cells along z, are contiguous.
struct CellGrid {
  int shift = 0, field = 0;          // cell side 2^shift; key bits per axis
  std::vector<uint64_t> cell_key;    // occupied cells in increasing key order
  std::vector<uint32_t> cell_start;  // their first point in `sorted`; one extra at the end
  std::vector<uint32_t> sorted;      // point indices by cell
  std::vector<int32_t> x, y, z;      // coordinates in the same order

  // Cell coordinates are offset by kReach so that the cells before the first exist.
  static constexpr int kReach = 2;
  uint64_t key_of(const Vec3i& p) const {
    return (uint64_t((p.x >> shift) + kReach) << (2 * field)) | (uint64_t((p.y >> shift) + kReach) << field) |
           uint64_t((p.z >> shift) + kReach);
  }
  uint64_t step_x() const { return uint64_t(1) << (2 * field); }
  uint64_t step_y() const { return uint64_t(1) << field; }
};

// The points sorted by cell key, each cell's points in rank order.  The keys go in
// in the order the points are stored, which reads them straight through (the
// encoder's Morton order holds each cell's points together, so the rank look-ups
// below stay near each other too), and radix_sort is stable: each cell's points
// are then put in rank order on their own.  `hi` is the largest coordinate.
void bucket(const std::vector<Vec3i>& pts, const std::vector<uint32_t>& rank, int32_t hi, int shift, CellGrid& g) {
  const uint32_t n = uint32_t(pts.size());
  g.shift = shift;
  g.field = bit_length(uint64_t(hi >> shift) + 2 * CellGrid::kReach);
  std::vector<uint64_t> key(n);
  std::vector<uint32_t> idx(n);
  for (uint32_t i = 0; i < n; ++i) {
    idx[i] = i;
    key[i] = g.key_of(pts[i]);
  }
  radix_sort(key, 3 * g.field, &idx);
  g.cell_key.clear();
  g.cell_start.clear();
  for (uint32_t i = 0; i < n; ++i)
    if (i == 0 || key[i] != key[i - 1]) {
      g.cell_key.push_back(key[i]);
      g.cell_start.push_back(i);
    }
  g.cell_start.push_back(n);
  if (!rank.empty()) {
    auto by_rank = [&](uint32_t a, uint32_t b) { return rank[a] < rank[b]; };
    for (size_t c = 0; c + 1 < g.cell_start.size(); ++c) {
      uint32_t* first = idx.data() + g.cell_start[c];
      uint32_t* last = idx.data() + g.cell_start[c + 1];
      if (last - first > 16) {
        std::sort(first, last, by_rank);
        continue;
      }
      for (uint32_t* i = first + 1; i < last; ++i)  // cells are small: insertion
        for (uint32_t* j = i; j > first && by_rank(j[0], j[-1]); --j) std::swap(j[0], j[-1]);
    }
  }
  g.sorted.swap(idx);
  g.x.resize(n);
  g.y.resize(n);
  g.z.resize(n);
  for (uint32_t i = 0; i < n; ++i) {
    const Vec3i& p = pts[g.sorted[i]];
    g.x[i] = p.x;
    g.y[i] = p.y;
    g.z[i] = p.z;
  }
}

// The occupied cells of side 2^shift, counted as runs of consecutive points in one
// cell: exactly for points in Morton order (the encoder's), whose cells are runs,
// and more otherwise (which only makes bucket_points choose larger cells).  One
// pass, far cheaper than sorting the points into cells to count them.
size_t cell_runs(const std::vector<Vec3i>& pts, int shift) {
  size_t runs = 0;
  Vec3i prev{-1, -1, -1};  // no cell: coordinates are >= 0
  for (const Vec3i& p : pts) {
    const Vec3i c{p.x >> shift, p.y >> shift, p.z >> shift};
    if (c.x != prev.x || c.y != prev.y || c.z != prev.z) {
      ++runs;
      prev = c;
    }
  }
  return runs;
}

// A cell side for which the occupied cells hold a few points each: large enough
// that a point's k nearest usually lie in its 3x3x3 block of cells, small enough
// that the block holds few others.  Starts from a surface's density and adjusts.
void bucket_points(const std::vector<Vec3i>& pts, const std::vector<uint32_t>& rank, int k, CellGrid& g) {
  int32_t lo = INT32_MAX, hi = 0;
  for (const Vec3i& p : pts) {
    lo = std::min({lo, p.x, p.y, p.z});
    hi = std::max({hi, p.x, p.y, p.z});
  }
  const double extent = double(hi - lo) + 1.0;
  // A surface of side `extent` holding n points has spacing extent / sqrt(n).
  const double side = extent * std::sqrt(double(k) / 2.0 / double(pts.size()));
  // Keys must fit in 64 bits: 3 fields of bit_length(hi >> shift) + kReach bits.
  int min_shift = 0;
  while (3 * bit_length(uint64_t(hi >> min_shift) + 2 * CellGrid::kReach) > 63) ++min_shift;
  int shift = std::max(min_shift, int(std::lround(std::log2(std::max(side, 1.0)))));
  const double low = double(k) / 4.0, high = double(k) * 1.5;
  int moved = 0;  // the direction adjusted in, so that it cannot oscillate
  for (;;) {
    const double per_cell = double(pts.size()) / double(cell_runs(pts, shift));
    if (per_cell < low && moved >= 0 && shift < 30) {
      ++shift;
      moved = 1;
      continue;
    }
    if (per_cell > high && moved <= 0 && shift > min_shift) {
      --shift;
      moved = -1;
      continue;
    }
    break;
  }
  bucket(pts, rank, hi, shift, g);
}

// The k nearest others of each point from the 3x3x3 block of cells around it (or
// a wider block where that may miss one), by exact integer distance, equal
// distances in cell order (cells in key order, each cell's points in rank order):
// a point's neighbour set is the same whichever thread finds it.  Ties are settled
// here, not by the k-d tree, whose order only the tree knows: on grid data
// neighbours often tie, and building the tree for them is costly.  Points whose
// nearest may lie beyond the widest block ask KdSearch, built only then.
class CellSearch {
 public:
  CellSearch(const std::vector<Vec3i>& pts, const std::vector<uint32_t>& rank, int k, NearestNeighbours& nn)
      : pts_(pts), k_(k), nn_(nn), kd_(pts, k) {
    bucket_points(pts, rank, k, g_);
  }

  // Every point, on up to `threads` threads.  Each takes a contiguous run of cells
  // and writes only its own points' rows, so the result does not depend on the
  // split.
  void run(int threads) {
    parallel_runs(g_.cell_key.size(), threads, 4096,
                  [this](size_t first, size_t last) { Worker(*this).run(first, last); });
  }

  static constexpr size_t kMaxWant = CellSearchLimit::kMaxWant;
  static constexpr int kMaxReach = 8;
  static constexpr size_t kMaxScanned = 4096;

 private:
  // A run of `sorted`: a column of cells along z, dx and dy cells from the point's
  // own (0 and 0 where the block may wrap round the key's fields: no bound).
  struct Range {
    uint32_t begin, end;
    int8_t dx = 0, dy = 0;
  };
  // A wider block's runs, kept for the next point of the same cell.
  struct WideBlock {
    uint64_t key = UINT64_MAX;  // the cell it was gathered around
    std::vector<Range> runs;
    size_t points = 0;
  };
  struct BlockCell {
    uint32_t begin, end;
    int8_t dx, dy, dz;
  };  // points of a cell of a block, and where
  // The cells of the 5x5x5 block's outer shell, kept for the next point of the same cell.
  struct Shell {
    uint64_t key = UINT64_MAX;  // the cell it was gathered around
    std::vector<BlockCell> cells;
  };

  // One thread's walk over its cells: the block cursors and runs are its own.
  class Worker {
   public:
    explicit Worker(CellSearch& s) : s_(s) {}
    void run(size_t first, size_t last) {
      const CellGrid& g = s_.g_;
      for (size_t& c : cursor_) c = 0;
      for (size_t c = first; c < last; ++c) {
        gather_block(c);
        for (uint32_t p = g.cell_start[c]; p < g.cell_start[c + 1]; ++p)
          s_.search_point(p, cells_, cell_count_, near_count_, shell_, wide_);
      }
    }

   private:
    // The block's occupied cells, each with its offset from the point's cell, nearest
    // first: the point's own, then those across a face, an edge and a corner of it
    // (the list then fills with close points early, and more of the far cells can be
    // skipped).  The columns of three cells along z are found with cursors that only
    // move forward, as cells are visited in key order (the first by binary search).
    void gather_block(size_t c) {
      const CellGrid& g = s_.g_;
      const uint64_t key = g.cell_key[c];
      // By how many axes a cell is away (0 to 3): 1, 6, 12 and 8 cells.
      static constexpr size_t kStart[4] = {0, 1, 7, 19};
      BlockCell by_class[27];
      size_t filled[4] = {0, 0, 0, 0};
      for (int dx = 0; dx < 3; ++dx)
        for (int dy = 0; dy < 3; ++dy) {
          const uint64_t first = key + dx * g.step_x() + dy * g.step_y() - g.step_x() - g.step_y() - 1;
          size_t& at = cursor_[3 * dx + dy];
          if (at == 0) at = size_t(std::lower_bound(g.cell_key.begin(), g.cell_key.end(), first) - g.cell_key.begin());
          while (at < g.cell_key.size() && g.cell_key[at] < first) ++at;
          for (size_t q = at; q < g.cell_key.size() && g.cell_key[q] <= first + 2; ++q) {
            const int dz = int(g.cell_key[q] - first);  // 0 to 2, as dx and dy
            const int away = (dx != 1) + (dy != 1) + (dz != 1);
            by_class[kStart[away] + filled[away]++] = {g.cell_start[q], g.cell_start[q + 1], int8_t(dx - 1),
                                                       int8_t(dy - 1), int8_t(dz - 1)};
          }
        }
      cell_count_ = 0;
      for (int away = 0; away <= 3; ++away)
        for (size_t i = 0; i < filled[away]; ++i) cells_[cell_count_++] = by_class[kStart[away] + i];
      near_count_ = filled[0] + filled[1];
    }
    CellSearch& s_;
    size_t cursor_[9];
    BlockCell cells_[27];
    size_t cell_count_ = 0, near_count_ = 0;  // near: the point's own cell and those across its faces
    Shell shell_;                             // reach 2
    WideBlock wide_[2];                       // reach 4 and 8
  };

  // The distance along one axis from coordinate v to the nearest face of the slab
  // of cells d cells away from v's own (0 for its own slab).
  int64_t gap(int32_t v, int d) const {
    const int64_t side = int64_t(1) << g_.shift, low = side - 1;
    return d < 0 ? (v & low) + 1 + (-d - 1) * side : d > 0 ? side - (v & low) + (d - 1) * side : 0;
  }

  // Squared distance below which every point outside the block lies: to the
  // block's nearest face, the slabs just beyond it on either side.
  int64_t outside_bound(int32_t px, int32_t py, int32_t pz, int reach = 1) const {
    auto axis = [&](int32_t v) { return std::min(gap(v, -reach - 1), gap(v, reach + 1)); };
    int64_t b = std::min({axis(px), axis(py), axis(pz)});
    return b * b;
  }

  // The `want` nearest others of (px, py, pz) in the block, sorted, as (squared
  // distance << 32 | position); missing ones are UINT64_MAX.  A branch-free
  // insertion: with W fixed the list lives in registers.  The point itself
  // (distance 0) wraps round to UINT64_MAX.
  template <size_t W>
  void nearest(const Range* runs, size_t count, size_t /*near: every run is tested*/, int32_t px, int32_t py,
               int32_t pz, uint64_t* out, bool /*seeded: never*/) const {
    const size_t want = W ? W : size_t(k_) + 1;
    uint64_t top[W ? W : kMaxWant];
    for (size_t j = 0; j < want; ++j) top[j] = UINT64_MAX;
    // A run dx cells away along x is at least gap(px, dx) from the point, and
    // likewise along y.
    for (const Range* r = runs; r != runs + count; ++r) {
      const int64_t gx = gap(px, r->dx), gy = gap(py, r->dy);
      if ((std::min<uint64_t>(uint64_t(gx * gx + gy * gy), UINT32_MAX - 1) << 32) >= top[want - 1]) continue;
      for (uint32_t t = r->begin; t < r->end; ++t) {
        const int64_t ddx = g_.x[t] - px, ddy = g_.y[t] - py, ddz = g_.z[t] - pz;
        const uint64_t d = uint64_t(ddx * ddx + ddy * ddy + ddz * ddz);
        const uint64_t key = (std::min<uint64_t>(d, UINT32_MAX - 1) << 32 | t) | -uint64_t(d == 0);
        if (key >= top[want - 1]) continue;  // most of the block, once the list has filled
        for (size_t j = want - 1; j > 0; --j) top[j] = std::min(top[j], std::max(top[j - 1], key));
        top[0] = std::min(top[0], key);
      }
    }
    for (size_t j = 0; j < want; ++j) out[j] = top[j];
  }

  // The same over cells up to two away (the 3x3x3 block, or the 5x5x5 block's outer
  // shell), skipping a cell once the list is full of points nearer than any the cell
  // can hold: its squared distance from the point is at least the sum over the axes
  // of the gap to the cell's side.  A skipped cell's points would all have failed the
  // list's test, so the list is the same.  `seeded`: the list starts as `out` holds
  // it (the 3x3x3 block's, before its shell), else empty.
  template <size_t W>
  void nearest(const BlockCell* cells, size_t count, size_t near, int32_t px, int32_t py, int32_t pz, uint64_t* out,
               bool seeded) const {
    const size_t want = W ? W : size_t(k_) + 1;
    uint64_t top[W ? W : kMaxWant];
    for (size_t j = 0; j < want; ++j) top[j] = seeded ? out[j] : UINT64_MAX;
    // gap2[axis][offset + 2]: gap^2 to the slab `offset` cells away.
    int64_t gap2[3][5];
    const int32_t p[3] = {px, py, pz};
    for (int a = 0; a < 3; ++a)
      for (int d = -2; d <= 2; ++d) gap2[a][d + 2] = gap(p[a], d) * gap(p[a], d);
    for (const BlockCell* c = cells; c != cells + count; ++c) {
      // The near cells are scanned whole: the list is seldom full before them.
      const uint64_t bound = uint64_t(gap2[0][c->dx + 2] + gap2[1][c->dy + 2] + gap2[2][c->dz + 2]);
      if (c >= cells + near && (std::min<uint64_t>(bound, UINT32_MAX - 1) << 32) >= top[want - 1]) continue;
      for (uint32_t t = c->begin; t < c->end; ++t) {
        const int64_t ddx = g_.x[t] - px, ddy = g_.y[t] - py, ddz = g_.z[t] - pz;
        const uint64_t d = uint64_t(ddx * ddx + ddy * ddy + ddz * ddz);
        const uint64_t key = (std::min<uint64_t>(d, UINT32_MAX - 1) << 32 | t) | -uint64_t(d == 0);
        if (key >= top[want - 1]) continue;
        for (size_t j = want - 1; j > 0; --j) top[j] = std::min(top[j], std::max(top[j - 1], key));
        top[0] = std::min(top[0], key);
      }
    }
    for (size_t j = 0; j < want; ++j) out[j] = top[j];
  }

  // The block of cells `reach` around point s as (2 reach + 1)^2 runs along z, found
  // by binary search: for the few points whose k + 1 nearest are not all in the
  // 3x3x3 block.  (Where a neighbour cell's coordinate would leave its key field,
  // the run takes in other cells too: extra candidates, measured exactly, that
  // change nothing.)
  // The columns go ring by ring, the point's own first, so that the list fills with
  // near points early and far columns can be skipped (Range).
  void gather(uint32_t s, int reach, WideBlock& out) const {
    out.runs.clear();
    out.points = 0;
    const uint64_t key = g_.key_of({g_.x[s], g_.y[s], g_.z[s]});
    const int64_t width = 2 * reach + 1;
    // Whether the block stays inside every field of the key (else no run gets a bound).
    const int64_t cells = int64_t(1) << g_.field;
    auto inside = [&](int32_t v) {
      const int64_t c = (v >> g_.shift) + CellGrid::kReach;
      return c - reach >= 0 && c + reach < cells;
    };
    const bool bounded = inside(g_.x[s]) && inside(g_.y[s]) && inside(g_.z[s]);
    for (int ring = 0; ring <= reach; ++ring)
      for (int dx = -ring; dx <= ring; ++dx)
        for (int dy = -ring; dy <= ring; ++dy) {
          if (std::max(std::abs(dx), std::abs(dy)) != ring) continue;
          const uint64_t first = key + dx * int64_t(g_.step_x()) + dy * int64_t(g_.step_y()) - reach;
          auto at = std::lower_bound(g_.cell_key.begin(), g_.cell_key.end(), first);
          auto end = std::upper_bound(at, at + std::min<int64_t>(width, g_.cell_key.end() - at), first + width - 1);
          if (at == end) continue;
          Range r{g_.cell_start[at - g_.cell_key.begin()], g_.cell_start[end - g_.cell_key.begin()]};
          if (bounded) {
            r.dx = int8_t(dx);
            r.dy = int8_t(dy);
          }
          out.runs.push_back(r);
          out.points += r.end - r.begin;
        }
    out.key = key;
  }

  // The cells of the 5x5x5 block around point s that are not in its 3x3x3 block,
  // found by binary search: for the few points whose k + 1 nearest are not all in
  // the 3x3x3 block, which then only add these cells' points to the list they have
  // (scanning the whole 5x5x5 block afresh is costly on a depth image, where many
  // points need it).  The block never wraps round a key's
  // field: every cell coordinate is offset by kReach = 2, and each field has room
  // for two cells beyond the last.
  void gather_shell(uint32_t s, Shell& out) const {
    static_assert(CellGrid::kReach >= 2, "the 5x5x5 block must stay inside the key's fields");
    out.cells.clear();
    const uint64_t key = g_.key_of({g_.x[s], g_.y[s], g_.z[s]});
    for (int dx = -2; dx <= 2; ++dx)
      for (int dy = -2; dy <= 2; ++dy) {
        const uint64_t first = key + dx * int64_t(g_.step_x()) + dy * int64_t(g_.step_y()) - 2;
        const bool side_column = std::max(std::abs(dx), std::abs(dy)) == 2;  // all five cells are in the shell
        size_t q = size_t(std::lower_bound(g_.cell_key.begin(), g_.cell_key.end(), first) - g_.cell_key.begin());
        for (; q < g_.cell_key.size() && g_.cell_key[q] <= first + 4; ++q) {
          const int dz = int(g_.cell_key[q] - first) - 2;
          if (side_column || std::abs(dz) == 2)
            out.cells.push_back({g_.cell_start[q], g_.cell_start[q + 1], int8_t(dx), int8_t(dy), int8_t(dz)});
        }
      }
    out.key = key;
  }

  enum class Outcome { found, beyond };  // beyond: the block may miss one of the nearest

  // nearest() with a list of fixed length, which keeps the list in registers, for
  // each graph size the encoder builds (kGraphNeighbours[I] + 1 each), and with the
  // general loop for any other k.
  template <class Cells, size_t... I>
  void nearest_any(std::index_sequence<I...>, size_t want, const Cells* cells, size_t count, size_t near, int32_t px,
                   int32_t py, int32_t pz, uint64_t* top, bool seeded) const {
    constexpr size_t kFixed[] = {size_t(kGraphNeighbours[I]) + 1 ...};
    const bool fixed =
        ((want == kFixed[I] && (nearest<kFixed[I]>(cells, count, near, px, py, pz, top, seeded), true)) || ...);
    if (!fixed) nearest<0>(cells, count, near, px, py, pz, top, seeded);
  }

  // The k + 1 nearest in the given cells (BlockCell) or runs of cells (Range)
  // `reach` around point s.
  // `seeded`: `top` holds the list of the block one smaller, and `cells` are the rest.
  template <class Cells>
  Outcome search(uint32_t s, const Cells* cells, size_t count, size_t near, int reach, uint64_t* top, size_t& got,
                 bool seeded = false) const {
    const int32_t px = g_.x[s], py = g_.y[s], pz = g_.z[s];
    const size_t want = size_t(k_) + 1;  // one more than kept: all of the k nearest are then provably in the block
    nearest_any(std::make_index_sequence<kGraphSizes>{}, want, cells, count, near, px, py, pz, top, seeded);
    got = 0;
    while (got < want && top[got] != UINT64_MAX) ++got;
    const size_t others = pts_.size() - 1;
    if (got == others && others <= size_t(k_)) return Outcome::found;  // all points
    auto dist = [&](size_t j) { return int64_t(top[j] >> 32); };
    if (got < want || dist(want - 1) >= std::min<int64_t>(outside_bound(px, py, pz, reach), UINT32_MAX - 1))
      return Outcome::beyond;
    return Outcome::found;
  }

  // The 3x3x3 block, then wider ones (5, 9 and 17 cells a side) while the nearest
  // may lie beyond (the 5x5x5 block's shell added to the list of the 3x3x3, the
  // others searched afresh); a point that far from the rest asks the k-d tree, and
  // so does one whose 9- or 17-cell block is crowded (a lone point beside a dense
  // cluster), so that no point scans more than kMaxScanned others there.
  void search_point(uint32_t s, const BlockCell* cells, size_t cell_count, size_t near, Shell& shell, WideBlock* wide) {
    uint64_t top[kMaxWant];
    size_t got = 0;
    Outcome o = search(s, cells, cell_count, near, 1, top, got);
    if (o == Outcome::beyond) {
      if (shell.key != g_.key_of({g_.x[s], g_.y[s], g_.z[s]})) gather_shell(s, shell);
      o = search(s, shell.cells.data(), shell.cells.size(), 0, 2, top, got, true);
    }
    for (int reach = 4, level = 0; o == Outcome::beyond && reach <= kMaxReach; reach *= 2, ++level) {
      WideBlock& w = wide[level];
      if (w.key != g_.key_of({g_.x[s], g_.y[s], g_.z[s]})) gather(s, reach, w);
      if (w.points > kMaxScanned) break;
      o = search(s, w.runs.data(), w.runs.size(), 0, reach, top, got);
    }
    const uint32_t i = g_.sorted[s];
    uint32_t* out = nn_.index.data() + size_t(i) * size_t(k_);
    if (o != Outcome::found) {
      nn_.count[i] = kd_.query(i, k_, out);
      return;
    }
    const size_t keep = std::min(got, size_t(k_));
    for (size_t j = 0; j < keep; ++j) out[j] = g_.sorted[uint32_t(top[j])];
    nn_.count[i] = uint8_t(keep);
  }

  const std::vector<Vec3i>& pts_;
  const int k_;
  NearestNeighbours& nn_;
  KdSearch kd_;
  CellGrid g_;
};

}  // namespace

NearestNeighbours nearest_neighbours(const std::vector<Vec3i>& pts, const std::vector<uint32_t>& rank, int k,
                                     int threads) {
  NearestNeighbours nn;
  const size_t n = pts.size();
  nn.k = k;
  nn.index.assign(n * size_t(k), 0);
  nn.count.assign(n, 0);
  if (n < 2) return nn;
  if (k < 1 || size_t(k) + 1 > CellSearch::kMaxWant) {
    KdSearch kd(pts, k);
    for (uint32_t i = 0; i < n; ++i) nn.count[i] = kd.query(i, k, nn.index.data() + size_t(i) * size_t(k));
    return nn;
  }
  CellSearch search(pts, rank, k, nn);
  search.run(threads);
  return nn;
}

}  // namespace ptz
