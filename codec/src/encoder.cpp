// The encoder: the paper's pipeline, step by step.
//   quantise (quantize) -> merge duplicates (duplicates) -> cut into chunks
//   (chunking) -> per chunk: Morton order (morton_order), L and the short-edge graph
//   (edge_graph), the spanning forest (spanning_tree, tree_search), predictors,
//   normals and corrections into the B/L/R/F/T, geometry and duplicate streams
//   (stream_writer); or the octree of the occupancy coder (occupancy_encoder), as
//   geometry_choice plans -> container.
#include <algorithm>
#include <new>
#include <stdexcept>
#include <system_error>

#include "chunking.h"
#include "container.h"
#include "duplicates.h"
#include "encode_limits.h"
#include "geometry_choice.h"
#include "knn.h"
#include "morton_order.h"
#include "occupancy_encoder.h"
#include "parallel.h"
#include "ptz/ptz.h"
#include "quantize.h"
#include "stage_clock.h"
#include "tree_search.h"

namespace ptz {
namespace {

// One chunk's encoding: what its tree search kept (when the tree was written), its
// geometry coder and streams, its table entry, and its stage times.
struct ChunkCode {
  TreeSearchResult best;
  GeometryCoder coder = GeometryCoder::tree;
  std::vector<std::vector<uint8_t>> streams;   // streams 0, 1 and duplicates
  size_t tree_bytes = 0, occupancy_bytes = 0;  // each coder's streams, where written
  ChunkEntry entry;
  StageTimes times;
  size_t bytes() const { return streams[0].size() + streams[1].size() + streams[2].size(); }
};

// Steps 2 to 6 for one chunk's unique points, with the geometry coder(s) the plan
// asks for, the smaller kept (the tree of equals).  `contexts`, if given, is the one
// context set the tree may write.
ChunkCode encode_chunk(UniquePoints in_xyz_order, const EncodeOptions& opt, int bits, const ContextSet* contexts) {
  ChunkCode code;
  StageClock lap;
  std::vector<uint32_t> rank;
  const UniquePoints u = in_morton_order(std::move(in_xyz_order), bits, rank);
  const GeometryPlan plan = plan_geometry(u, opt, bits, contexts);
  if (plan != GeometryPlan::occupancy) {
    code.best = search_trees(u, rank, opt, bits, contexts, lap, code.times);
    code.streams = std::move(code.best.kept.streams);
    code.tree_bytes = code.bytes();
  }
  if (plan != GeometryPlan::tree) {
    std::vector<std::vector<uint8_t>> occupancy;
    if (Status s = write_occupancy_chunk(u, bits, occupancy); !s.ok()) throw std::runtime_error(s.message);
    code.occupancy_bytes = occupancy[0].size() + occupancy[2].size();
    lap(code.times.streams);
    if (code.streams.empty() || code.occupancy_bytes < code.bytes()) {
      code.coder = GeometryCoder::occupancy;
      code.streams = std::move(occupancy);
    }
  }
  ChunkEntry& e = code.entry;
  e.unique_points = u.points.size();
  e.points = e.unique_points;
  for (uint32_t x : u.extra) e.points += x;
  const bool tree = code.coder == GeometryCoder::tree;
  e.parts = tree ? uint32_t(code.best.parts) : 0;
  e.max_L = tree ? float(code.best.max_L) : 0.0f;
  e.tree_bytes = uint32_t(code.streams[0].size());
  e.geometry_bytes = uint32_t(code.streams[1].size());
  e.duplicate_bytes = uint32_t(code.streams[2].size());
  return code;
}

// The chunks of a cloud's unique points: one, or slabs across the longest axis,
// each a chunk of its own.  The first tree chunk chooses the correction coder and
// context set (the header holds one for the file's tree chunks); the chunks before
// it are encoded one after the other, those after it follow its choice, on the
// free cores, one thread each.
std::vector<ChunkCode> encode_chunks(UniquePoints u, const EncodeOptions& opt, int bits) {
  const uint64_t per_chunk = opt.chunk_points ? opt.chunk_points : kDefaultChunkPoints;
  std::vector<ChunkCode> codes;
  if (u.points.size() <= per_chunk) {
    codes.push_back(encode_chunk(std::move(u), opt, bits, nullptr));
    return codes;
  }
  std::vector<UniquePoints> slabs = split_into_slabs(u, slab_count(u.points.size(), per_chunk), bits);
  u = UniquePoints{};
  codes.resize(slabs.size());
  size_t lead = 0;
  do {
    codes[lead] = encode_chunk(std::move(slabs[lead]), opt, bits, nullptr);
  } while (codes[lead].coder != GeometryCoder::tree && ++lead < slabs.size());
  if (lead + 1 >= slabs.size()) return codes;
  EncodeOptions rest = opt;
  rest.coder = codes[lead].best.kept.coder == Coder::axial ? CoderChoice::axial : CoderChoice::radial;
  rest.threads = 1;
  const ContextSet contexts = codes[lead].best.kept.contexts;
  std::vector<size_t> others;
  for (size_t i = lead + 1; i < slabs.size(); ++i) others.push_back(i);
  parallel_for_each(others, opt.threads,
                    [&](size_t i) { codes[i] = encode_chunk(std::move(slabs[i]), rest, bits, &contexts); });
  return codes;
}

// The first tree chunk, which chose the file's correction coder and context set
// (nullptr when every chunk is an occupancy chunk).
const ChunkCode* lead_tree_chunk(const std::vector<ChunkCode>& codes) {
  for (const ChunkCode& c : codes)
    if (c.coder == GeometryCoder::tree) return &c;
  return nullptr;
}

// The sums over the chunks that EncodeStats reports, and the corrections' length.
void add_chunks(const std::vector<ChunkCode>& codes, EncodeStats& st, double& length_sum, uint64_t& non_roots) {
  for (const ChunkCode& c : codes) {
    st.chunk_coders.push_back(c.coder);
    st.duplicate_bytes += c.entry.duplicate_bytes;
    if (c.coder == GeometryCoder::occupancy) {
      st.occupancy_bytes += c.entry.tree_bytes;
      continue;
    }
    st.parts += c.best.parts;
    st.max_L = std::max(st.max_L, c.best.max_L);
    st.tree_bytes += c.entry.tree_bytes;
    st.geometry_bytes += c.entry.geometry_bytes;
    for (int p = 0; p < 4; ++p) st.predictors[p] += c.best.kept.predictors[p];
    length_sum += c.best.kept.length_sum;
    non_roots += c.entry.unique_points - c.best.parts;
  }
}

// The profile of the chunks, after `quantize` seconds of quantising and merging.
void profile_chunks(const std::vector<ChunkCode>& codes, double quantize, EncodeProfile& profile) {
  StageTimes t;
  t.quantize = quantize;
  profile.trees.clear();
  profile.graphs.clear();
  for (size_t i = 0; i < kTreeCosts; ++i) profile.trees.push_back({tree_cost_name(i), 0});
  for (int k : kGraphNeighbours) profile.graphs.push_back({k, 0});
  for (const ChunkCode& c : codes) {
    t += c.times;
    if (c.coder != GeometryCoder::tree) continue;
    ++profile.trees[c.best.tree].chunks;
    ++profile.graphs[c.best.graph].chunks;
  }
  profile.quantize_seconds = t.quantize;
  profile.graph_seconds = t.graph;
  profile.forest_seconds = t.forest;
  profile.streams_seconds = t.streams;
  profile.neighbours_seconds = t.neighbours;
  profile.rows_seconds = t.rows;
  profile.bounds_seconds = t.bounds;
}

// The .ptz file of the chunks, whose streams are moved into it.
void write_file(const Grid& grid, size_t count, std::vector<ChunkCode>& codes, std::vector<uint8_t>& out) {
  Header h;
  h.points = count;
  h.bits = grid.bits;
  for (int a = 0; a < 3; ++a) h.origin[a] = grid.origin[a];
  h.step = grid.step;
  if (const ChunkCode* lead = lead_tree_chunk(codes)) {
    h.coder = lead->best.kept.coder;
    h.contexts = lead->best.kept.contexts;
  }
  std::vector<ChunkEntry> entries;
  std::vector<std::vector<uint8_t>> streams;
  bool duplicates = false;
  for (ChunkCode& c : codes) {
    entries.push_back(c.entry);
    duplicates = duplicates || c.entry.points > c.entry.unique_points;
    for (auto& stream : c.streams) streams.push_back(std::move(stream));
  }
  write_container(h, duplicates ? kFlagDuplicates : 0, std::move(entries), streams, out);
}

// File sizes with each coder.  One chunk: whole files of the kept tree and of the
// occupancy coder, as the container around the streams is the same for every
// candidate.  Several: the chunks after the first tree chunk wrote the chosen
// correction coder only.
void sizes_per_coder(const std::vector<ChunkCode>& codes, size_t file_bytes, EncodeStats& st) {
  if (codes.size() == 1) {
    const ChunkCode& c = codes[0];
    const size_t frame = file_bytes - size_t(c.entry.geometry_stream_bytes());
    st.axial_bytes = c.best.axial ? c.best.axial + frame : 0;
    st.radial_bytes = c.best.radial ? c.best.radial + frame : 0;
    st.tree_file_bytes = c.tree_bytes ? c.tree_bytes + frame : 0;
    st.occupancy_file_bytes = c.occupancy_bytes ? c.occupancy_bytes + frame : 0;
  } else if (lead_tree_chunk(codes)) {
    (st.coder == Coder::axial ? st.axial_bytes : st.radial_bytes) = file_bytes;
  }
}

// The unique grid points of the cloud, in (x, y, z) order.
UniquePoints unique_grid_points(const double* xyz, size_t count, const Grid& grid) {
  std::vector<uint32_t> q;
  quantize(xyz, count, grid, q);
  return merge_duplicates(q, grid.bits);
}

Status encode_cloud(const double* xyz, size_t count, const EncodeOptions& opt, std::vector<uint8_t>& out,
                    EncodeStats* stats_out, EncodeProfile* profile) {
  out.clear();
  if (Status s = check_encode_request(xyz, count, opt); !s.ok()) return s;
  StageClock lap;
  Grid grid;
  if (std::string e = make_grid(xyz, count, opt.bits, grid); !e.empty())
    return Status::error(StatusCode::invalid_argument, e);
  UniquePoints u = unique_grid_points(xyz, count, grid);
  if (Status s = check_encode_memory(count, u.points.size(), opt); !s.ok()) return s;
  double quantize_seconds = 0;
  lap(quantize_seconds);
  EncodeStats st;
  st.points = count;
  st.unique_points = u.points.size();
  st.memory_estimate = encoder_memory(count, u.points.size(), opt);
  st.bits = grid.bits;
  for (int a = 0; a < 3; ++a) st.origin[a] = grid.origin[a];
  st.step = grid.step;
  std::vector<ChunkCode> codes = encode_chunks(std::move(u), opt, grid.bits);
  double length_sum = 0;
  uint64_t non_roots = 0;
  add_chunks(codes, st, length_sum, non_roots);
  st.chunks = uint32_t(codes.size());
  if (const ChunkCode* lead = lead_tree_chunk(codes)) {
    st.coder = lead->best.kept.coder;
    st.contexts = lead->best.kept.contexts;
  }
  if (profile) profile_chunks(codes, quantize_seconds, *profile);
  write_file(grid, count, codes, out);
  sizes_per_coder(codes, out.size(), st);
  st.mean_correction = non_roots ? length_sum / double(non_roots) : 0;
  st.total_bytes = out.size();
  if (stats_out) *stats_out = st;
  return Status::success();
}

// What a failed call leaves.
void reset(std::vector<uint8_t>& out, EncodeStats* stats, EncodeProfile* profile) {
  out.clear();
  if (stats) *stats = EncodeStats{};
  if (profile) *profile = EncodeProfile{};
}

}  // namespace

// The encoder is native only, so it may use exceptions inside; none crosses the API.
Status encode(const double* xyz, size_t count, const EncodeOptions& opt, std::vector<uint8_t>& out, EncodeStats* stats,
              EncodeProfile* profile) {
  reset(out, stats, profile);
  try {
    try {
      return encode_cloud(xyz, count, opt, out, stats, profile);
    } catch (const std::system_error&) {
      // A helper thread that could not start (std::async): the same file on this
      // thread alone, as the bytes do not depend on the thread count.
      if (opt.threads <= 1) throw;
      EncodeOptions one = opt;
      one.threads = 1;
      reset(out, stats, profile);
      return encode_cloud(xyz, count, one, out, stats, profile);
    }
  } catch (const std::bad_alloc&) {
    reset(out, stats, profile);
    try {
      return Status::error(StatusCode::out_of_memory,
                           "out of memory while encoding " + std::to_string(count) + " points");
    } catch (const std::bad_alloc&) {
      return Status::error(StatusCode::out_of_memory, "out of memory");  // short enough to need no allocation
    }
  } catch (const std::exception& e) {
    reset(out, stats, profile);
    return Status::error(StatusCode::internal, std::string("encoding failed: ") + e.what());
  }
}

Status encode(const double* xyz, size_t count, const std::vector<AttributeInput>& attributes, const EncodeOptions& opt,
              std::vector<uint8_t>& out, EncodeStats* stats, EncodeProfile* profile) {
  if (attributes.empty()) return encode(xyz, count, opt, out, stats, profile);
  reset(out, stats, profile);
  return Status::error(StatusCode::unsupported, "this encoder does not encode attributes");
}

}  // namespace ptz
