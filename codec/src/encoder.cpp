// The encoder: the paper's pipeline, step by step.
//   quantise -> merge duplicates -> L and the short-edge graph (edge_graph)
//   -> spanning forest (spanning_tree) -> predictors, normals, corrections
//   -> B/L/R/F/T, geometry and duplicate streams -> container.
#include <algorithm>
#include <atomic>
#include <future>
#include <cmath>
#include <memory>
#include <new>

#include "chunk_models.h"
#include "container.h"
#include "edge_graph.h"
#include "normals.h"
#include "predictors.h"
#include "ptz/ptz.h"
#include "quantize.h"
#include "spanning_tree.h"

namespace ptz {
namespace {

// The unique grid points and how many extra copies of each the input held.
struct UniquePoints {
  std::vector<Vec3i> points;   // sorted by (x, y, z)
  std::vector<uint32_t> extra;
};

UniquePoints merge_duplicates(const std::vector<uint32_t>& q) {
  const size_t n = q.size() / 3;
  std::vector<uint64_t> keys(n);
  for (size_t i = 0; i < n; ++i)
    keys[i] = uint64_t(q[3 * i]) << 42 | uint64_t(q[3 * i + 1]) << 21 | uint64_t(q[3 * i + 2]);
  std::sort(keys.begin(), keys.end());
  UniquePoints u;
  const uint64_t mask = (uint64_t(1) << 21) - 1;
  for (size_t i = 0; i < n; ++i) {
    if (i > 0 && keys[i] == keys[i - 1]) { ++u.extra.back(); continue; }
    u.points.push_back({int32_t(keys[i] >> 42), int32_t((keys[i] >> 21) & mask), int32_t(keys[i] & mask)});
    u.extra.push_back(0);
  }
  return u;
}

// Everything the streams need, independent of the correction coder.
struct Plan {
  std::vector<uint32_t> dfs;          // vertices in depth-first order, tree after tree
  std::vector<uint32_t> parent;
  std::vector<Vec3i> edge;            // vertex - parent (0 at a root)
  std::vector<Vec3d> normal;          // the propagated normal estimate
  std::vector<uint8_t> is_root;
  std::vector<uint8_t> predictor;     // how each non-root vertex is predicted
  std::vector<Vec3i> correction;
  std::vector<uint32_t> child_offsets, children;  // children in canonical order B, L, R, F
};

// Bits a non-forward symbol costs beyond forward in the choice of predictor
// (measured: 0.5 helps the irregular models and is neutral on the regular ones).
constexpr double kSymbolBias = 0.5;

// Step 4: predictor and correction of every vertex, walking the forest in the order
// it was built (parents first), with the normal propagation the decoder repeats.
void assign_predictors(const std::vector<Vec3i>& pts, const SpanningForest& f, Plan& plan, EncodeStats& st) {
  const size_t n = pts.size();
  std::vector<Vec3i>& edge = plan.edge;
  std::vector<Vec3d>& normal = plan.normal;
  edge.assign(n, Vec3i{});
  normal.assign(n, kRootNormal);
  plan.parent = f.parent;
  plan.predictor.assign(n, kBase);
  plan.correction.assign(n, Vec3i{});
  plan.is_root.assign(n, 0);
  double length_sum = 0;
  for (uint32_t v : f.order) {
    uint32_t u = f.parent[v];
    if (u == kNoParent) { plan.is_root[v] = 1; continue; }
    Vec3i d = pts[v] - pts[u];
    Predictions pr = predict(edge[u], normal[u]);
    // The cheapest prediction: about 3 log2 |c| bits of correction plus the
    // symbol, where forward, the common symbol, costs less than the others.
    static const Predictor kTryOrder[4] = {kForward, kLeft, kRight, kBase};
    Predictor best = kForward;
    double best_cost = INFINITY;
    int64_t best_len = 0;
    for (Predictor p : kTryOrder) {
      int64_t l = norm2(d - pr.p[p]);
      double cost = 1.5 * std::log2(double(l) + 1.0) + (p == kForward ? 0.0 : kSymbolBias);
      if (cost < best_cost) { best_cost = cost; best = p; best_len = l; }
    }
    plan.predictor[v] = best;
    plan.correction[v] = d - pr.p[best];
    edge[v] = d;
    normal[v] = propagate_normal(normal[u], edge[u], d);
    ++st.predictors[best];
    length_sum += std::sqrt(double(best_len));
  }
  uint64_t non_roots = n - st.parts;
  st.mean_correction = non_roots ? length_sum / double(non_roots) : 0;
}

// Children lists in canonical order (section 3.3) and the depth-first order.
void order_children(const SpanningForest& f, const std::vector<uint32_t>& roots, Plan& plan) {
  const size_t n = f.parent.size();
  std::vector<uint32_t> rank(n);
  for (uint32_t i = 0; i < f.order.size(); ++i) rank[f.order[i]] = i;
  plan.child_offsets.assign(n + 1, 0);
  for (uint32_t v = 0; v < n; ++v)
    if (f.parent[v] != kNoParent) ++plan.child_offsets[f.parent[v] + 1];
  for (size_t v = 0; v < n; ++v) plan.child_offsets[v + 1] += plan.child_offsets[v];
  plan.children.resize(plan.child_offsets[n]);
  std::vector<uint32_t> fill(plan.child_offsets.begin(), plan.child_offsets.end() - 1);
  for (uint32_t v : f.order)
    if (f.parent[v] != kNoParent) plan.children[fill[f.parent[v]]++] = v;
  for (size_t v = 0; v < n; ++v)
    std::stable_sort(plan.children.begin() + plan.child_offsets[v], plan.children.begin() + plan.child_offsets[v + 1],
                     [&](uint32_t a, uint32_t b) { return plan.predictor[a] < plan.predictor[b]; });
  plan.dfs.clear();
  plan.dfs.reserve(n);
  std::vector<uint32_t> stack;
  for (uint32_t r : roots) {
    stack.push_back(r);
    while (!stack.empty()) {
      uint32_t v = stack.back();
      stack.pop_back();
      plan.dfs.push_back(v);
      for (uint32_t i = plan.child_offsets[v + 1]; i > plan.child_offsets[v]; --i) stack.push_back(plan.children[i - 1]);
    }
  }
}

void encode_root(RangeEncoder& rc, Vec3i p, int bits) {
  for (int32_t c : {p.x, p.y, p.z}) {
    if (bits > 16) { rc.encode_direct(uint32_t(c) >> 16, bits - 16); rc.encode_direct(uint32_t(c) & 0xFFFF, 16); }
    else rc.encode_direct(uint32_t(c), bits);
  }
}

// Step 5: the tree and duplicate streams.  Neither depends on the correction
// coder or the context set, so they are written once for all candidates.
void write_tree_and_duplicates(const UniquePoints& u, const Plan& plan, std::vector<uint8_t>& tree_bytes,
                               std::vector<uint8_t>& dup_bytes) {
  RangeEncoder tree(tree_bytes), dup(dup_bytes);
  SymbolCoder symbols;
  UIntModel duplicates[3];
  const bool has_dups = std::any_of(u.extra.begin(), u.extra.end(), [](uint32_t e) { return e != 0; });
  uint32_t prev_extra = 0;
  for (uint32_t v : plan.dfs) {
    const uint8_t own = plan.is_root[v] ? kRootContext : plan.predictor[v];
    if (has_dups) {
      duplicates[ChunkModels::duplicate_context(prev_extra)].encode(dup, u.extra[v]);
      prev_extra = u.extra[v];
    }
    uint8_t prev = kListStart;
    for (uint32_t i = plan.child_offsets[v]; i < plan.child_offsets[v + 1]; ++i) {
      uint8_t sym = plan.predictor[plan.children[i]];
      symbols.encode(tree, own, prev, sym);
      prev = sym;
    }
    symbols.encode(tree, own, prev, kTerminator);
  }
  tree.finish();
  if (has_dups) dup.finish();
}

// Step 6: the geometry stream with the given correction coder and context set.
void write_geometry(const UniquePoints& u, const Plan& plan, Coder coder, ContextSet contexts, int bits,
                    std::vector<uint8_t>& bytes) {
  RangeEncoder geom(bytes);
  auto models = std::make_unique<ChunkModels>(contexts);  // large: not on the stack
  ChunkModels& m = *models;
  Vec3i prev_root{};
  bool first_root = true;
  for (uint32_t v : plan.dfs) {
    if (plan.is_root[v]) {
      const Vec3i p = u.points[v];
      if (first_root) encode_root(geom, p, bits);
      else for (int a = 0; a < 3; ++a) m.root_delta[a].encode(geom, (&p.x)[a] - (&prev_root.x)[a]);
      first_root = false;
      prev_root = p;
      continue;
    }
    const uint32_t up = plan.parent[v];
    const CorrectionContext ctx{Predictor(plan.predictor[v]), plan.normal[up], plan.edge[up],
                                plan.is_root[up] ? uint8_t(0) : magnitude_class(plan.correction[up])};
    if (coder == Coder::radial) m.radial.encode(geom, ctx, plan.correction[v]);
    else m.axial.encode(geom, ctx, plan.correction[v]);
  }
  geom.finish();
}

// One candidate encoding of the geometry stream.
struct Candidate {
  Coder coder;
  ContextSet contexts;
  std::vector<uint8_t> geometry;
};

// Every candidate the options allow, written on up to `threads` threads (they
// share only read-only data and the thread-safe shell table).
std::vector<Candidate> write_candidates(const UniquePoints& u, const Plan& plan, const EncodeOptions& opt, int bits) {
  std::vector<Candidate> all;
  for (Coder c : {Coder::axial, Coder::radial})
    for (ContextSet cs : {ContextSet::simple, ContextSet::rich})
      if (opt.coder == Coder::automatic || opt.coder == c) all.push_back({c, cs, {}});
  const size_t workers = std::min<size_t>(all.size(), size_t(std::max(1, opt.threads)));
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t i; (i = next++) < all.size();) write_geometry(u, plan, all[i].coder, all[i].contexts, bits, all[i].geometry);
  };
  std::vector<std::future<void>> helpers;
  for (size_t t = 1; t < workers; ++t) helpers.push_back(std::async(std::launch::async, work));
  work();
  for (auto& h : helpers) h.get();  // rethrows a helper's bad_alloc
  return all;
}

}  // namespace

Status encode_cloud(const double* xyz, size_t count, const EncodeOptions& opt, std::vector<uint8_t>& out,
                    EncodeStats* stats_out) {
  out.clear();
  if (opt.coder != Coder::axial && opt.coder != Coder::radial && opt.coder != Coder::automatic)
    return Status::error("unknown correction coder");
  if (count == 0) return Status::error("no points to encode");
  if (count >= UINT32_MAX) return Status::error("too many points for one file (at most 4294967294)");
  if (!xyz) return Status::error("null point buffer");
  if (opt.max_memory && uint64_t(count) * kEncoderBytesPerPoint > opt.max_memory)
    return Status::error("too many points for the memory limit: encoding " + std::to_string(count) +
                         " points needs about " + std::to_string(uint64_t(count) * kEncoderBytesPerPoint >> 20) +
                         " MiB, the limit is " + std::to_string(opt.max_memory >> 20) + " MiB");
  Grid grid;
  if (std::string e = make_grid(xyz, count, opt.bits, grid); !e.empty()) return Status::error(e);
  UniquePoints u;
  {
    std::vector<uint32_t> q;
    quantize(xyz, count, grid, q);
    u = merge_duplicates(q);
  }
  EncodeStats st;
  st.points = count;
  st.unique_points = u.points.size();

  SpanningForest forest;
  Plan plan;
  {
    EdgeGraph graph = build_edge_graph(u.points);
    st.parts = graph.part_root.size();
    for (double l : graph.part_L) st.max_L = std::max(st.max_L, l);
    forest = build_spanning_forest(u.points, graph, std::ldexp(kLateralPenalty12, grid.bits - 12));
    assign_predictors(u.points, forest, plan, st);
    order_children(forest, graph.part_root, plan);
  }

  Header h;
  h.points = count;
  h.bits = grid.bits;
  for (int a = 0; a < 3; ++a) h.origin[a] = grid.origin[a];
  h.step = grid.step;
  ChunkEntry chunk;
  chunk.points = count;
  chunk.unique_points = u.points.size();
  chunk.parts = uint32_t(st.parts);
  chunk.max_L = float(st.max_L);
  const uint16_t flags = chunk.points != chunk.unique_points ? kFlagDuplicates : 0;

  // Both context sets with each requested coder; the smallest file is kept (and
  // reported per coder).  The candidates differ only in the geometry stream.
  std::vector<std::vector<uint8_t>> streams(3);
  write_tree_and_duplicates(u, plan, streams[0], streams[2]);
  std::vector<Candidate> candidates = write_candidates(u, plan, opt, grid.bits);
  Candidate* best = nullptr;
  for (Candidate& c : candidates) {
    size_t& per_coder = c.coder == Coder::axial ? st.axial_bytes : st.radial_bytes;
    if (!per_coder || c.geometry.size() < per_coder) per_coder = c.geometry.size();
    if (!best || c.geometry.size() < best->geometry.size()) best = &c;
  }
  ChunkEntry e = chunk;
  e.tree_bytes = uint32_t(streams[0].size());
  e.geometry_bytes = uint32_t(best->geometry.size());
  e.duplicate_bytes = uint32_t(streams[2].size());
  h.coder = best->coder;
  h.contexts = best->contexts;
  streams[1] = std::move(best->geometry);
  write_container(h, flags, {e}, streams, out);
  // Per-coder sizes are whole files: the container and the shared streams are the
  // same for every candidate.
  const size_t shared = out.size() - e.geometry_bytes;
  if (st.axial_bytes) st.axial_bytes += shared;
  if (st.radial_bytes) st.radial_bytes += shared;
  st.coder = h.coder;
  st.contexts = h.contexts;
  st.tree_bytes = e.tree_bytes;
  st.geometry_bytes = e.geometry_bytes;
  st.duplicate_bytes = e.duplicate_bytes;
  st.total_bytes = out.size();
  if (stats_out) *stats_out = st;
  return Status::success();
}

// The encoder is native only, so it may use exceptions inside; none crosses the API.
Status encode(const double* xyz, size_t count, const EncodeOptions& opt, std::vector<uint8_t>& out,
              EncodeStats* stats) {
  try {
    return encode_cloud(xyz, count, opt, out, stats);
  } catch (const std::bad_alloc&) {
    out.clear();
    return Status::error("out of memory while encoding " + std::to_string(count) + " points");
  }
}

}  // namespace ptz
