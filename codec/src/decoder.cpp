// The decoder: the inverse of encoder.cpp, one depth-first walk per tree.
//
// For each vertex, in depth-first order: its position (a root: coded directly or
// from the previous root; any other vertex: parent + predicted edge + correction),
// its extra copies, then the predictor symbols of its children up to T.
#include <algorithm>
#include <cmath>
#include <memory>
#include <new>
#include <stdexcept>
#include <system_error>

#include "chunk_models.h"
#include "container.h"
#include "normals.h"
#include "occupancy_decoder.h"
#include "parallel.h"
#include "predictors.h"
#include "ptz/ptz.h"

namespace ptz {
namespace {

// "35 MiB", rounded up, so that a need never reads as the limit.
std::string mebibytes(uint64_t bytes) {
  return std::to_string(bytes / (uint64_t(1) << 20) + (bytes % (uint64_t(1) << 20) != 0)) + " MiB";
}

struct Frame {
  Vec3i pos, edge;
  Vec3d normal;
  uint32_t begin, next, end;  // its child symbols are symbols[begin .. end); next is the next to visit
  uint8_t correction_class;   // magnitude_class of its own correction
};

class ChunkDecoder {
 public:
  ChunkDecoder(const ChunkEntry& c, const uint8_t* payload, Coder coder, ContextSet contexts, int bits,
               std::vector<uint32_t>& out, size_t out_limit, uint64_t stack_bytes, DecodeStats* stats)
      : chunk_(c),
        coder_(coder),
        maxq_((int64_t(1) << bits) - 1),
        bits_(bits),
        out_(out),
        out_limit_(out_limit),
        stack_frames_(stack_bytes / sizeof(Frame)),
        stats_(stats),
        tree_(payload, c.tree_bytes),
        geom_(payload + c.tree_bytes, c.geometry_bytes),
        has_dups_(c.points != c.unique_points),
        m_(contexts) {
    // The duplicate stream is empty, and never read, when the chunk has no duplicates.
    if (has_dups_) dup_ = RangeDecoder(payload + c.tree_bytes + c.geometry_bytes, c.duplicate_bytes);
    room_ = out_.capacity() - out_.size();
  }

  Status run() {
    Vec3i root{};
    for (uint32_t part = 0; part < chunk_.parts; ++part) {
      if (unique_ == chunk_.unique_points)
        return Status::error(StatusCode::corrupt, "corrupt stream: more trees than points");
      root = part == 0 ? absolute_root() : relative_root(root);
      if (Status s = walk(root); !s.ok()) return s;
    }
    if (unique_ != chunk_.unique_points || emitted_ != chunk_.points)
      return Status::error(StatusCode::corrupt, "corrupt stream: point count does not match the header");
    if (tree_.failed() || geom_.failed() || dup_.failed())
      return Status::error(StatusCode::corrupt, "corrupt or truncated stream");
    return Status::success();
  }

 private:
  // One coordinate of `bits` direct bits (fields over 16 bits: high part, then 16).
  int32_t direct_coordinate() {
    if (bits_ <= 16) return int32_t(geom_.decode_direct(bits_));
    const uint32_t high = geom_.decode_direct(bits_ - 16);
    return int32_t(high << 16 | geom_.decode_direct(16));
  }
  Vec3i absolute_root() {
    Vec3i p;
    p.x = direct_coordinate();
    p.y = direct_coordinate();
    p.z = direct_coordinate();
    return p;
  }
  Vec3i relative_root(Vec3i prev) {
    Vec3i d{m_.root_delta[0].decode(geom_), m_.root_delta[1].decode(geom_), m_.root_delta[2].decode(geom_)};
    return Vec3i{int32_t(int64_t(prev.x) + d.x), int32_t(int64_t(prev.y) + d.y), int32_t(int64_t(prev.z) + d.z)};
  }

  bool inside(int64_t x, int64_t y, int64_t z) const {
    return x >= 0 && y >= 0 && z >= 0 && x <= maxq_ && y <= maxq_ && z <= maxq_;
  }

  // Writes the vertex and its copies; false when the stream claims too many points.
  PTZ_ALWAYS_INLINE bool emit(Vec3i p, RangeDecoder& dup) {
    uint32_t extra = 0;
    if (has_dups_) {
      extra = m_.duplicates[ChunkModels::duplicate_context(prev_extra_)].decode(dup);
      prev_extra_ = extra;
    }
    ++unique_;
    if (uint64_t(extra) + 1 > chunk_.points - emitted_) return false;
    emitted_ += uint64_t(extra) + 1;
    // Grown here, never past what the range decodes to (out_limit_), rather than by
    // push_back's doubling, which could take twice that and more (decode_range
    // allows for one such growth where it could not reserve the whole output).
    const size_t values = 3 * (size_t(extra) + 1);
    if (values > room_) grow_output(out_.size() + values);
    room_ -= values;
    for (uint32_t i = 0; i <= extra; ++i) {
      out_.push_back(uint32_t(p.x));
      out_.push_back(uint32_t(p.y));
      out_.push_back(uint32_t(p.z));
    }
    return true;
  }

  PTZ_INLINE void grow_output(size_t need) {
    out_.reserve(std::min(std::max(need, 2 * out_.capacity()), std::max(need, out_limit_)));
    room_ = out_.capacity() - out_.size();
  }

  // Reads one child list; every symbol promises a vertex, so the list is bounded
  // by the vertices still to come.
  PTZ_ALWAYS_INLINE bool read_children(uint8_t own, RangeDecoder& tree) {
    uint8_t prev = kListStart;
    for (;;) {
      uint8_t s = m_.symbols.decode(tree, own, prev);
      if (s == kTerminator) return true;
      if (pending_ + unique_ >= chunk_.unique_points) return false;
      symbols_.push_back(s);
      ++pending_;
      if (stats_) ++stats_->predictors[s];
      prev = s;
    }
  }

  // One tree.  The walk works on copies of the three decoders, held in locals that
  // every per-decision function is inlined into, so that their state stays in
  // registers: as members, each store of a decoded point (a uint32_t, which may
  // alias theirs) forced them back to memory.  The coder is a template parameter,
  // so that its choice is made once per tree rather than once per point.
  Status walk(Vec3i root) {
    return coder_ == Coder::radial ? walk_tree<Coder::radial>(root) : walk_tree<Coder::axial>(root);
  }
  template <Coder kCoder>
  Status walk_tree(Vec3i root) {
    RangeDecoder tree = tree_, geom = geom_, dup = dup_;
    Status s = walk_body<kCoder>(root, tree, geom, dup);
    tree_ = tree;
    geom_ = geom;
    dup_ = dup;
    return s;
  }

  template <Coder kCoder>
  PTZ_INLINE Vec3i correction(const CorrectionContext& ctx, RangeDecoder& geom) {
    return kCoder == Coder::radial ? m_.radial.decode(geom, ctx) : m_.axial.decode(geom, ctx);
  }

  template <Coder kCoder>
  PTZ_INLINE Status walk_body(Vec3i root, RangeDecoder& tree, RangeDecoder& geom, RangeDecoder& dup) {
    if (!inside(root.x, root.y, root.z))
      return Status::error(StatusCode::corrupt, "corrupt stream: root outside the grid");
    if (!emit(root, dup)) return Status::error(StatusCode::corrupt, "corrupt stream: too many duplicate points");
    symbols_.clear();
    if (!read_children(kRootContext, tree))
      return Status::error(StatusCode::corrupt, "corrupt stream: more children than points");
    // The stack is an array grown by doubling (never past one frame per vertex) and
    // written in place: a vector's push_back of the 64-byte frame stayed a call.
    if (stack_.empty()) stack_.resize(64);
    Frame* frames = stack_.data();
    size_t depth = 0;
    frames[depth++] = {root, Vec3i{}, kRootNormal, 0, 0, uint32_t(symbols_.size()), 0};
    while (depth != 0) {
      Frame& f = frames[depth - 1];
      if (f.next == f.end) {
        symbols_.resize(f.begin);
        --depth;
        continue;
      }
      // Room for one more frame first, so that the reference to the parent stays
      // valid across the write below (no per-point copy of the frame).
      if (depth == stack_.size()) {
        const size_t grown = std::max(depth + 1, std::min(depth * 2, size_t(chunk_.unique_points) + 1));
        // A tree as deep as this needs more memory than the caller allows (checked here,
        // as the walk gets there, rather than up front for the worst case, a tree that
        // is a single path: real trees are far shallower).
        // While the frames move, the old and the new array are both there.
        if (stack_.size() + grown > stack_frames_)
          return Status::error(StatusCode::limit_exceeded,
                               "too deep a tree for the memory limit: its walk needs more than " +
                                   std::to_string(stack_frames_ * sizeof(Frame) >> 20) + " MiB");
        stack_.reserve(grown);  // exactly that many (resize alone may take twice the old size)
        stack_.resize(grown);
        frames = stack_.data();
        continue;  // f was invalidated; take it again
      }
      const Predictor p = Predictor(symbols_[f.next++]);
      --pending_;
      const Frame& parent = f;
      const Vec3i pred = predict_one(p, parent.edge, parent.normal);
      const Vec3i c = correction<kCoder>({p, parent.normal, parent.edge, parent.correction_class}, geom);
      int64_t ex = int64_t(pred.x) + c.x, ey = int64_t(pred.y) + c.y, ez = int64_t(pred.z) + c.z;
      int64_t x = parent.pos.x + ex, y = parent.pos.y + ey, z = parent.pos.z + ez;
      if (!inside(x, y, z)) return Status::error(StatusCode::corrupt, "corrupt stream: point outside the grid");
      Vec3i pos{int32_t(x), int32_t(y), int32_t(z)};
      Vec3i edge{int32_t(ex), int32_t(ey), int32_t(ez)};
      if (!emit(pos, dup)) return Status::error(StatusCode::corrupt, "corrupt stream: too many duplicate points");
      uint32_t b = uint32_t(symbols_.size());
      if (!read_children(p, tree))
        return Status::error(StatusCode::corrupt, "corrupt stream: more children than points");
      frames[depth++] = {pos,
                         edge,
                         propagate_normal(parent.normal, parent.edge, edge),
                         b,
                         b,
                         uint32_t(symbols_.size()),
                         magnitude_class(c)};
      if (tree.overrun || geom.overrun || dup.overrun) return Status::error(StatusCode::corrupt, "truncated stream");
    }
    return Status::success();
  }

  const ChunkEntry& chunk_;
  Coder coder_;
  int64_t maxq_;
  int bits_;
  std::vector<uint32_t>& out_;
  size_t out_limit_;       // out_'s size once the whole range is decoded
  size_t room_ = 0;        // out_'s capacity not yet used (a counter: cheaper per point than asking out_)
  uint64_t stack_frames_;  // most frames the walk may hold
  DecodeStats* stats_;
  RangeDecoder tree_, geom_;
  bool has_dups_;
  RangeDecoder dup_;  // stays default (never failed) when unused
  ChunkModels m_;
  std::vector<Frame> stack_;
  std::vector<uint8_t> symbols_;
  uint64_t unique_ = 0, emitted_ = 0, pending_ = 0;
  uint32_t prev_extra_ = 0;
};

// One chunk's points, appended to `q`, its walk's frames (or an occupancy chunk's
// levels) in at most `stack_bytes`.  The models are large (about 140 KB): they are
// kept off the stack, which is small in WebAssembly builds.
Status decode_chunk(const ChunkEntry& c, const uint8_t* payload, const Header& h, std::vector<uint32_t>& q,
                    size_t q_limit, uint64_t stack_bytes, DecodeStats* stats) {
  if (c.coder() == GeometryCoder::occupancy) return decode_occupancy_chunk(c, payload, h.bits, q, stack_bytes);
  auto dec = std::make_unique<ChunkDecoder>(c, payload, h.coder, h.contexts, h.bits, q, q_limit, stack_bytes, stats);
  return dec->run();
}

#ifndef __EMSCRIPTEN__  // no threads in the WebAssembly build
// Chunks [first, first + n) each into a buffer of its own, on up to `threads`
// threads, then all of them into `q` in chunk order; the first failing chunk's error
// is the result.
// `no_threads` is set, with nothing decoded, when the threads could not be started:
// the caller then decodes the chunks one at a time, which needs none.
Status decode_chunks_in_parallel(const FileLayout& layout, const std::vector<const uint8_t*>& start, size_t first,
                                 size_t n, int threads, std::vector<uint32_t>& q, DecodeStats* stats,
                                 bool& no_threads) {
  no_threads = false;
  std::vector<std::vector<uint32_t>> parts(n);
  std::vector<Status> status(n, Status::success());
  std::vector<DecodeStats> part_stats(n);
  std::vector<size_t> all(n);
  for (size_t i = 0; i < n; ++i) all[i] = i;
  try {  // no exception leaves the library: a thread that cannot start, or memory
    parallel_for_each(all, threads, [&](size_t i) {
      const ChunkEntry& c = layout.chunks[first + i];
      // As decode() does for the whole file: room for what the chunk's bytes make plausible.
      parts[i].reserve(size_t(std::min<uint64_t>(c.points, c.geometry_stream_bytes() * 64)) * 3);
      // Unbounded frames: this path is taken only when every chunk's deepest possible
      // walk fits beside the output twice (decode_chunks), so no limit can be reached.
      status[i] = decode_chunk(c, start[first + i], layout.header, parts[i], size_t(c.points) * 3, UINT64_MAX,
                               stats ? &part_stats[i] : nullptr);
    });
  } catch (const std::bad_alloc&) {
    return Status::error(StatusCode::out_of_memory, "out of memory while decoding");
  } catch (const std::system_error&) {  // a thread that could not start (std::async)
    no_threads = true;
    return Status::success();
  } catch (const std::exception& e) {
    return Status::error(StatusCode::internal, std::string("could not decode on threads: ") + e.what());
  }
  for (size_t i = 0; i < n; ++i) {
    if (!status[i].ok()) return status[i];
    q.insert(q.end(), parts[i].begin(), parts[i].end());
    std::vector<uint32_t>().swap(parts[i]);
    if (stats)
      for (int p = 0; p < 4; ++p) stats->predictors[p] += part_stats[i].predictors[p];
  }
  return Status::success();
}
#endif

// Chunks [first, first + n), in table order, which decode to `points` points of
// `unique` vertices.  Natively on threads when the limits allow their output twice
// (held apart and then copied) beside the deepest walks they could need, one frame a
// vertex, so that threads never fail where one thread would not; otherwise one at a
// time, each walk's frames in what the limit leaves beside the output.
Status decode_chunks(const FileLayout& layout, const uint8_t* data, size_t first, size_t n, uint64_t points,
                     [[maybe_unused]] uint64_t unique, uint64_t output, const DecodeLimits& limits,
                     std::vector<uint32_t>& q, DecodeStats* stats) {
  std::vector<const uint8_t*> start;  // each chunk's payload
  for (uint64_t offset : layout.chunk_offset) start.push_back(data + offset);
#ifndef __EMSCRIPTEN__
  if (n > 1 && limits.threads > 1 && limits.max_memory / 2 >= output &&
      (limits.max_memory - 2 * output) / sizeof(Frame) >= unique) {
    bool no_threads = false;
    Status s = decode_chunks_in_parallel(layout, start, first, n, limits.threads, q, stats, no_threads);
    if (!no_threads) return s;
  }
#endif
  for (size_t i = first; i < first + n; ++i)
    if (Status s = decode_chunk(layout.chunks[i], start[i], layout.header, q, size_t(points) * 3,
                                limits.max_memory - output, stats);
        !s.ok())
      return s;
  return Status::success();
}

}  // namespace

Status read_header(const uint8_t* data, size_t size, Header& out) {
  out = Header{};
  FileLayout layout;
  Status s = read_container(data, size, layout);
  if (s.ok()) out = layout.header;
  return s;
}

namespace {

// What this decoder cannot decode yet, refused before any work.
Status check_supported(const FileLayout& layout) {
  if (!layout.header.attributes.empty())
    return Status::error(StatusCode::unsupported, "this decoder does not decode attributes (the file has " +
                                                      std::to_string(layout.header.attributes.size()) + ")");
  return Status::success();
}

// Chunks [first, first + count) of a file whose container `read_container` has
// checked, into `out` (see decode()).
Status decode_range(const uint8_t* data, size_t size, const FileLayout& layout, uint32_t first, uint32_t count,
                    std::vector<uint32_t>& q, Cloud& out, const DecodeLimits& limits, DecodeStats* stats) {
  const uint64_t chunks = layout.chunks.size();
  if (count == 0 || first >= chunks || count > chunks - first)
    return Status::error(StatusCode::invalid_argument, "chunks " + std::to_string(first) + " to " +
                                                           std::to_string(uint64_t(first) + count) +
                                                           " asked for, but the file holds " + std::to_string(chunks));
  if (Status s = check_supported(layout); !s.ok()) return s;
  // A chunk's fixed set-up (fresh models and range decoders) takes about the time
  // of decoding 150 points: each counts as at least kChunkCostPoints against
  // max_points, so that a file of many tiny chunks (2^20 of one point took 17 s)
  // takes no longer than one of max_points points.  No chunk the encoder cuts by
  // default is that small.
  constexpr uint64_t kChunkCostPoints = 256;
  uint64_t points = 0, unique = 0, cost = 0;
  for (uint32_t i = first; i < first + count; ++i) {
    points += layout.chunks[i].points;
    unique += layout.chunks[i].unique_points;
    cost += std::max(layout.chunks[i].points, kChunkCostPoints);
  }
  if (points > limits.max_points)
    return Status::error(StatusCode::limit_exceeded, "file holds " + std::to_string(points) +
                                                         " points, more than the limit of " +
                                                         std::to_string(limits.max_points));
  if (cost > limits.max_points)
    return Status::error(StatusCode::limit_exceeded,
                         "file holds " + std::to_string(points) + " points in " + std::to_string(count) +
                             " chunks, which count as " + std::to_string(cost) + " against the limit of " +
                             std::to_string(limits.max_points) + " points (a chunk as at least " +
                             std::to_string(kChunkCostPoints) + ")");
  // The header's count is not trusted with memory: reserve only what the file's
  // size makes plausible (a point costs well over 1/64 of a byte unless it is a
  // duplicate) and let the vector grow with the points actually decoded, so a
  // short file that claims many points fails before it allocates much.  Where that
  // is less than the whole output (many duplicates), growing it holds the old and
  // the new array for a moment: up to twice the output.
  const uint64_t plausible = std::min<uint64_t>(points, uint64_t(size) * 64);
  // The output up front, then the child symbols (a byte a vertex, at most, in a
  // vector that may double); the walk's frames are checked as it grows (ChunkDecoder).
  const uint64_t copies = plausible < points ? 2 : 1;
  if (points > limits.max_memory / 12 / copies ||
      points * 12 * copies + 3 * unique > limits.max_memory)  // unique <= points
    return Status::error(StatusCode::limit_exceeded,
                         "too many points for the memory limit: decoding " + std::to_string(points) +
                             " points needs about " +
                             mebibytes(points > UINT64_MAX / 36 ? UINT64_MAX : points * 12 * copies + 3 * unique) +
                             ", the limit is " + mebibytes(limits.max_memory));
  const uint64_t output = points * 12 * copies + 3 * unique;
  q.reserve(size_t(plausible) * 3);
  if (Status s = decode_chunks(layout, data, first, count, points, unique, output, limits, q, stats); !s.ok()) return s;
  out.header = layout.header;
  out.q = std::move(q);
  return Status::success();
}

// What decode() (`whole`: every chunk) and decode_chunks() share.
Status decode_file(const uint8_t* data, size_t size, uint32_t first, uint32_t count, bool whole, Cloud& out,
                   const DecodeLimits& limits, DecodeStats* stats) {
  // A caller decoding file after file into one Cloud keeps its buffer (no new pages
  // to fault in); whatever happens, `out` is empty unless the decode succeeds.
  std::vector<uint32_t> q;
  q.swap(out.q);
  q.clear();
  out = Cloud{};
  if (stats) *stats = DecodeStats{};
  auto run = [&]() -> Status {
    FileLayout layout;
    if (Status s = read_container(data, size, layout); !s.ok()) return s;
    if (whole) count = uint32_t(layout.chunks.size());
    return decode_range(data, size, layout, first, count, q, out, limits, stats);
  };
  Status s = Status::success();
#if defined(__cpp_exceptions)
  // No exception leaves the library: memory running out inside the limits (a
  // process's own cap) is an error like any other.  (Built without exceptions, as
  // for WebAssembly, an allocation that fails aborts.)
  try {
    s = run();
  } catch (const std::bad_alloc&) {
    out = Cloud{};
    s = Status::error(StatusCode::out_of_memory, "out of memory");  // short enough to need no allocation
  }
#else
  s = run();
#endif
  if (!s.ok() && stats) *stats = DecodeStats{};  // no partial counts on failure
  return s;
}

}  // namespace

Status decode(const uint8_t* data, size_t size, Cloud& out, const DecodeLimits& limits, DecodeStats* stats) {
  return decode_file(data, size, 0, 0, true, out, limits, stats);
}

Status decode_chunks(const uint8_t* data, size_t size, uint32_t first, uint32_t count, Cloud& out,
                     const DecodeLimits& limits, DecodeStats* stats) {
  return decode_file(data, size, first, count, false, out, limits, stats);
}

void dequantize(const Cloud& cloud, float* xyz, bool relative) {
  const Header& h = cloud.header;
  const size_t n = cloud.q.size();
  if (relative) {
    for (size_t i = 0; i < n; ++i) xyz[i] = float(double(cloud.q[i]) * h.step);
  } else {
    for (size_t i = 0; i < n; i += 3)
      for (int a = 0; a < 3; ++a) xyz[i + a] = float(h.origin[a] + double(cloud.q[i + a]) * h.step);
  }
}

void dequantize(const Cloud& cloud, double* xyz) {
  const Header& h = cloud.header;
  for (size_t i = 0; i < cloud.q.size(); i += 3)
    for (int a = 0; a < 3; ++a) xyz[i + a] = h.origin[a] + double(cloud.q[i + a]) * h.step;
}

}  // namespace ptz
