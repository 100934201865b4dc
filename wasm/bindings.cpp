// The JavaScript surface of the ptz decoder; the only file that includes embind.
//
//   decode(bytes)          -> {count, positions: Float32Array view, origin, step, bits, bounds, ...}
//   decodeQuantized(bytes) -> {count, grid: Uint32Array view of x,y,z grid coordinates, ...}
//   decodeChunks(bytes, first, n), decodeQuantizedChunks(bytes, first, n)
//                          -> the same for chunks [first, first + n) only (count and bounds
//                             are theirs, the other fields the file's): a page's workers
//                             can each take some of a file's chunks
//   readHeader(bytes)      -> header fields only
//   release()              frees the buffers the views alias
//   warmUp()               decodes the built-in warm-up scan (see below); returns the points decoded
//   version()              the library's version ("1.0.0"), ptz::version()
//   heapBytes()            the wasm memory's size now; maxHeapBytes() the most it may grow to
//
// `bytes` is a Uint8Array (or another typed array, a DataView, an ArrayBuffer),
// copied once into wasm memory and freed before the call returns.  Failures come
// back as {error: message, code}, code a ptz::StatusCode's name ("corrupt",
// "unsupported", "limit_exceeded", "invalid_argument", ...); nothing here throws or
// aborts, and the module stays usable after any of them: a file too large for the
// memory the module may grow to (MAXIMUM_MEMORY, wasm/CMakeLists.txt) is refused
// as limit_exceeded before it is copied, and the decoder's limits are what that
// memory has left.  The returned typed arrays are views of wasm memory: valid until
// the next call into this module; copy them (slice) first.
#include <emscripten/bind.h>
#include <emscripten/heap.h>
#include <emscripten/val.h>

#include <ptz/ptz.h>

#include "warmup_streams.h"  // kWarmupAxial, kWarmupRadial, kWarmupPoints (wasm/warmup-streams.mjs)

#include <malloc.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

using emscripten::val;

namespace {

ptz::Cloud g_cloud;              // quantised points of the last decode
std::vector<float> g_positions;  // float positions of the last decode(), relative to the origin

// Kept free beside what the limits count: the decoder's per-chunk coder state, the
// radial coder's tables (about 3.6 MB), the stack, embind's objects.
constexpr uint64_t kReserve = uint64_t(16) << 20;

// "35 MiB", rounded up.
std::string mib(uint64_t bytes) { return std::to_string((bytes + (uint64_t(1) << 20) - 1) >> 20) + " MiB"; }

// Bytes that can still be allocated: the most the memory may grow to, less what
// the allocator holds now, less the reserve.
uint64_t memory_left() {
  const uint64_t in_use = uint64_t(mallinfo().uordblks) + uint64_t(uintptr_t(sbrk(0)) - uint64_t(mallinfo().arena));
  const uint64_t max = emscripten_get_heap_max();
  return max > in_use + kReserve ? max - in_use - kReserve : 0;
}

// The file's bytes, copied once from JavaScript into wasm memory (embind's
// std::string would copy them twice), freed when it goes.
struct Input {
  uint8_t* data = nullptr;
  size_t size = 0;
  Input() = default;
  Input(const Input&) = delete;
  Input& operator=(const Input&) = delete;
  ~Input() { std::free(data); }
};

template <class T>
void free_vector(std::vector<T>& v) {
  v.clear();
  v.shrink_to_fit();
}

void release() {
  free_vector(g_cloud.q);
  free_vector(g_positions);
  g_cloud.header = {};
}

val error_object(const ptz::Status& status) {
  val o = val::object();
  o.set("error", status.message.empty() ? std::string("unknown error") : status.message);
  o.set("code", std::string(ptz::status_code_name(status.code)));
  return o;
}

val error_object(ptz::StatusCode code, const std::string& message) {
  return error_object(ptz::Status::error(code, message));
}

// Copies `bytes` into `in`; false with an {error} object in `out` when they are not
// bytes or do not fit.
bool take_input(const val& bytes, Input& in, val& out) {
  const val array_buffer = val::global("ArrayBuffer"), u8 = val::global("Uint8Array");
  val view = val::undefined();
  if (bytes.instanceof (array_buffer))
    view = u8.new_(bytes);  // a view of it, no copy
  else if (array_buffer.call<bool>("isView", bytes))
    view = u8.new_(bytes["buffer"], bytes["byteOffset"], bytes["byteLength"]);
  else {
    release();
    out = error_object(ptz::StatusCode::invalid_argument, "expects the file's bytes as a Uint8Array or an ArrayBuffer");
    return false;
  }
  release();  // the last decode's buffers first: their memory can take this file
  const double n = view["length"].as<double>();
  const uint64_t left = memory_left();
  if (n > double(left) || !(in.data = static_cast<uint8_t*>(std::malloc(n > 0 ? size_t(n) : 1)))) {
    out = error_object(ptz::StatusCode::limit_exceeded,
                       "a file of " + mib(uint64_t(n)) + " does not fit in the decoder's memory: it may grow to " +
                           mib(emscripten_get_heap_max()) + ", of which " + mib(left) + " are free");
    return false;
  }
  in.size = size_t(n);
  val(emscripten::typed_memory_view(in.size, in.data)).call<void>("set", view);
  return true;
}

val triple(double x, double y, double z) {
  val a = val::array();
  a.call<void>("push", x, y, z);
  return a;
}

val header_object(const ptz::Header& h) {
  val o = val::object();
  o.set("version", h.version);
  o.set("count", double(h.points));
  o.set("uniquePoints", double(h.unique_points));
  o.set("parts", double(h.parts));
  o.set("bits", h.bits);
  o.set("coder", std::string(ptz::coder_name(h.coder)));
  o.set("origin", triple(h.origin[0], h.origin[1], h.origin[2]));
  o.set("step", h.step);
  o.set("maxL", h.max_L);
  o.set("fileBytes", double(h.file_bytes));
  o.set("treeBytes", double(h.tree_bytes));
  o.set("geometryBytes", double(h.geometry_bytes));
  o.set("duplicateBytes", double(h.duplicate_bytes));
  o.set("chunks", double(h.chunks));
  return o;
}

// Decodes into g_cloud (every chunk, or chunks [first, first + count) when `range`)
// and describes the result; on failure returns an {error} object.
bool decode_into_cloud(const val& bytes, val& out, bool for_float, bool range = false, uint32_t first = 0,
                       uint32_t count = 0) {
  Input in;
  if (!take_input(bytes, in, out)) return false;
  ptz::DecodeLimits limits;
  // What the memory has left beside the file: decode() keeps q (12 bytes a point),
  // and decode() for floats adds 12 more a point.
  const uint64_t left = memory_left();
  limits.max_memory = for_float ? left / 2 : left;
  limits.max_points = limits.max_memory / 12;
  ptz::DecodeStats stats;
  const ptz::Status status = range ? ptz::decode_chunks(in.data, in.size, first, count, g_cloud, limits, &stats)
                                   : ptz::decode(in.data, in.size, g_cloud, limits, &stats);
  if (!status.ok()) {
    release();
    out = error_object(status);
    return false;
  }
  const ptz::Header& h = g_cloud.header;
  const size_t n = g_cloud.size();
  out = header_object(h);
  out.set("count", double(n));

  // Tight bounds in grid units: one pass over integers, cheaper than three.js's float pass.
  uint32_t lo[3] = {UINT32_MAX, UINT32_MAX, UINT32_MAX}, hi[3] = {0, 0, 0};
  const uint32_t* q = g_cloud.q.data();
  for (size_t i = 0; i < n; ++i, q += 3) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = q[k] < lo[k] ? q[k] : lo[k];
      hi[k] = q[k] > hi[k] ? q[k] : hi[k];
    }
  }
  if (n == 0) lo[0] = lo[1] = lo[2] = 0;
  val grid_bounds = val::object();
  grid_bounds.set("min", triple(lo[0], lo[1], lo[2]));
  grid_bounds.set("max", triple(hi[0], hi[1], hi[2]));
  out.set("gridBounds", grid_bounds);
  // Relative world bounds (what the float positions span), origin-relative.
  val bounds = val::object();
  const double s = h.step;
  bounds.set("min", triple(lo[0] * s, lo[1] * s, lo[2] * s));
  bounds.set("max", triple(hi[0] * s, hi[1] * s, hi[2] * s));
  out.set("bounds", bounds);

  val predictors = val::array();
  for (uint64_t c : stats.predictors) predictors.call<void>("push", double(c));
  out.set("predictors", predictors);  // B, L, R, F
  return true;
}

// The float positions of g_cloud, relative to the origin, as a view in `out`.
void hand_out_positions(val& out) {
  g_positions.resize(g_cloud.q.size());
  ptz::dequantize(g_cloud, g_positions.data(), /*relative=*/true);
  free_vector(g_cloud.q);  // only the floats are handed out
  out.set("positions", val(emscripten::typed_memory_view(g_positions.size(), g_positions.data())));
}

val decode(const val& bytes) {
  val out = val::undefined();
  if (decode_into_cloud(bytes, out, true)) hand_out_positions(out);
  return out;
}

val decodeQuantized(const val& bytes) {
  val out = val::undefined();
  if (decode_into_cloud(bytes, out, false))
    out.set("grid", val(emscripten::typed_memory_view(g_cloud.q.size(), g_cloud.q.data())));
  return out;
}

// JavaScript numbers in: a negative, fractional or too large chunk index is an
// error here rather than a wrapped-round uint32_t.
bool chunk_range(double first, double n, uint32_t& f, uint32_t& c, val& out) {
  if (!(first >= 0 && first <= 4294967295.0 && n >= 1 && n <= 4294967295.0 && first == double(uint32_t(first)) &&
        n == double(uint32_t(n)))) {
    release();  // as a failed decode does
    out = error_object(ptz::Status::error(ptz::StatusCode::invalid_argument,
                                          "chunk range must be whole numbers, first >= 0 and count >= 1"));
    return false;
  }
  f = uint32_t(first);
  c = uint32_t(n);
  return true;
}

val decodeChunks(const val& bytes, double first, double n) {
  val out = val::undefined();
  uint32_t f, c;
  if (chunk_range(first, n, f, c, out) && decode_into_cloud(bytes, out, true, true, f, c)) hand_out_positions(out);
  return out;
}

val decodeQuantizedChunks(const val& bytes, double first, double n) {
  val out = val::undefined();
  uint32_t f, c;
  if (chunk_range(first, n, f, c, out) && decode_into_cloud(bytes, out, false, true, f, c))
    out.set("grid", val(emscripten::typed_memory_view(g_cloud.q.size(), g_cloud.q.data())));
  return out;
}

val readHeader(const val& bytes) {
  Input in;
  val out = val::undefined();
  if (!take_input(bytes, in, out)) return out;
  ptz::Header h;
  const ptz::Status status = ptz::read_header(in.data, in.size, h);
  if (!status.ok()) return error_object(status);
  return header_object(h);
}

// Decodes the built-in scan (2,304 points, once per coder's stream) eight times
// axial and four radial, the way decode() does, and returns the points decoded (0
// if a stream failed).  Browsers first run WebAssembly through a baseline compiler
// and switch a function to optimised code only on a later call once it has run a
// while; a worker that calls this at start-up, while its first file downloads,
// decodes that file with optimised code (bench/first_decode.mjs measures it).  The
// repeat counts are the smallest found to have that effect.  It decodes into
// buffers of its own and leaves those of decode() as they were.
double warm_up() {
  double points = 0;
  ptz::Cloud cloud;
  std::vector<float> xyz;
  for (int i = 0; i < 12; ++i) {
    const bool radial = i >= 8;
    const uint8_t* data = radial ? kWarmupRadial : kWarmupAxial;
    const size_t size = radial ? sizeof(kWarmupRadial) : sizeof(kWarmupAxial);
    if (!ptz::decode(data, size, cloud).ok() || cloud.size() != kWarmupPoints) return 0;
    xyz.resize(cloud.q.size());
    ptz::dequantize(cloud, xyz.data(), /*relative=*/true);
    points += double(cloud.size());
  }
  return points;
}

std::string version() { return ptz::version(); }

double heapBytes() { return double(emscripten_get_heap_size()); }
double maxHeapBytes() { return double(emscripten_get_heap_max()); }

}  // namespace

EMSCRIPTEN_BINDINGS(ptz) {
  emscripten::function("decode", &decode);
  emscripten::function("decodeQuantized", &decodeQuantized);
  emscripten::function("decodeChunks", &decodeChunks);
  emscripten::function("decodeQuantizedChunks", &decodeQuantizedChunks);
  emscripten::function("readHeader", &readHeader);
  emscripten::function("release", &release);
  emscripten::function("warmUp", &warm_up);
  emscripten::function("version", &version);
  emscripten::function("heapBytes", &heapBytes);
  emscripten::function("maxHeapBytes", &maxHeapBytes);
}
