// ptz — spanning-tree point-cloud codec (Merry, Marais & Gain 2006).
//
// This is the one public header of the codec library.  The library does no file
// I/O, starts threads only where asked to (EncodeOptions::threads,
// DecodeLimits::threads; a value below 1 means 1) and throws no exceptions across
// this API: every call that can fail returns a Status with a StatusCode (memory
// running out included; a thread that cannot start is no failure: the work then
// goes on one thread), and a failed call leaves its outputs empty: the file or
// cloud cleared, the header, the stats and the profile reset.  The same sources
// build natively and with Emscripten (built without exceptions there, so an
// allocation that fails aborts instead).
//
// Contract on untrusted input: decode(), decode_chunks() and read_header() accept
// any bytes (`data` may be null only with a size of 0).  They never read outside
// [data, data + size), never allocate more than the limits allow (DecodeLimits says
// what is counted), and stop with an error on a wrong checksum, a truncated stream
// or a stream that describes impossible points: its code is corrupt, unsupported
// or limit_exceeded, whatever the bytes.
//
// Point order is not preserved: decoded points come out in spanning-tree order (in
// Morton order from an occupancy chunk).
// The multiset of quantised points is preserved exactly, duplicates included.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace ptz {

// The library's version (the ptz tool's and the WebAssembly decoder's too), and
// the .ptz format version it writes (FORMAT.md).  It reads every file of format
// major version kFormatMajor, whatever its minor version; Header::version is a
// file's major version.
constexpr int kVersionMajor = 1, kVersionMinor = 0, kVersionPatch = 0;
constexpr int kFormatMajor = 1, kFormatMinor = 1;
// The library's version as text: "1.0.0".
const char* version();

// What went wrong, for a caller to branch on; the message says it to a person.
enum class StatusCode : uint8_t {
  ok = 0,
  // The call's arguments: options out of range, a null buffer, a chunk range
  // outside the file, points the grid cannot hold (non-finite coordinates, a
  // bounding box too large or too small).
  invalid_argument,
  // Bytes that are not a valid .ptz file: no .ptz magic, cut short, a wrong
  // checksum, impossible sizes or streams.
  corrupt,
  // A well-formed .ptz file that this library cannot read: another major format
  // version, or attributes.
  unsupported,
  // Within the format but beyond a limit: DecodeLimits, EncodeOptions::max_memory,
  // or the format's most points in one file.
  limit_exceeded,
  // An allocation failed inside the limits (natively; WebAssembly builds abort).
  out_of_memory,
  // A failure the library did not expect (a bug; the message says what failed).
  internal,
};
// The code's name as written above ("ok", "invalid_argument", ...).
const char* status_code_name(StatusCode code);

// Result of every call that can fail: ok(), or a code and a one-line message.
struct Status {
  StatusCode code = StatusCode::ok;
  std::string message;  // empty when the call succeeded
  bool ok() const { return code == StatusCode::ok; }
  static Status success() { return {}; }
  // An error never has the code ok, nor an empty message.
  static Status error(StatusCode c, std::string m) {
    return Status{c == StatusCode::ok ? StatusCode::internal : c, m.empty() ? std::string("error") : std::move(m)};
  }
};

// Which correction coder a file's geometry streams use (section 3.1 of the paper),
// as its header stores it.
enum class Coder : uint8_t { axial = 0, radial = 1 };
const char* coder_name(Coder c);  // "axial", "radial"

// Which coder the encoder writes: `automatic` encodes with both and keeps the
// smaller file.
enum class CoderChoice : uint8_t { automatic = 0, axial = 1, radial = 2 };
const char* coder_choice_name(CoderChoice c);  // "auto", "axial", "radial"

// Which context models the correction coders use (FORMAT.md): `simple` conditions
// on predictor and axis only and learns fastest, which suits small and irregular
// clouds; `rich` codes in a frame aligned with the estimated normal and also
// conditions on the size of the parent's correction.  The encoder tries both.
enum class ContextSet : uint8_t { simple = 0, rich = 1 };

constexpr int kMinBits = 4;
constexpr int kMaxBits = 21;

// Per-point attributes (FORMAT.md 1.5 and section 7).  Every point of a file
// carries every attribute of the file; copies of one grid point (duplicates) keep
// their own values.
enum class AttributeKind : uint8_t { colour = 1, intensity = 2 };
const char* attribute_kind_name(AttributeKind kind);  // "colour", "intensity"
int attribute_components(AttributeKind kind);         // 3 (red, green, blue), 1
constexpr int kMaxAttributeBits = 16;
constexpr int kMaxAttributes = 8;  // a file's most attributes (one of each kind)

// An attribute as a file describes it (FORMAT.md 1.5).
struct AttributeInfo {
  AttributeKind kind = AttributeKind::colour;
  int components = 3;
  int bits = 8;            // significant bits of each value, 1..kMaxAttributeBits
  uint8_t coding = 0;      // how its streams are coded (FORMAT.md section 7)
  uint16_t parameter = 0;  // the coding's parameter
  uint8_t space = 0;       // colour: 0 = sRGB
};

// An attribute's values for the encoder: count x components values, point after
// point, aligned with the xyz points, each below 2^bits.
struct AttributeInput {
  AttributeKind kind = AttributeKind::colour;
  int bits = 8;  // 1..kMaxAttributeBits
  const uint16_t* values = nullptr;
};

// How a chunk's positions are coded (FORMAT.md 1.2): the paper's spanning tree, or
// the occupancy coder for sparse scans.
enum class GeometryCoder : uint8_t { tree = 0, occupancy = 1 };
const char* geometry_coder_name(GeometryCoder c);  // "tree", "occupancy"

// Which geometry coder the encoder writes for each chunk: `automatic` the smaller,
// as a trial on a sample of the chunk predicts it (effort 1) or as writing both
// shows (effort 2; FORMAT.md section 8 says how).
enum class GeometryChoice : uint8_t { automatic = 0, tree = 1, occupancy = 2 };
const char* geometry_choice_name(GeometryChoice c);  // "auto", "tree", "occupancy"

struct EncodeOptions {
  int bits = 12;  // bits per coordinate, kMinBits..kMaxBits
  CoderChoice coder = CoderChoice::automatic;
  GeometryChoice geometry = GeometryChoice::automatic;
  // Refuse clouds whose encoding would need more than this many bytes (0: no
  // limit), checked before quantising (28 bytes a point) and again, before the
  // graph is built, once the distinct points are known: about 176 bytes a distinct
  // point (236 at effort 2) for a cloud of one chunk; for more, 32 bytes a distinct
  // point beside 160 (220) a point of each chunk encoded at once, one per thread,
  // and 8 x 2^bits bytes for the table that places the cuts.  A fixed part of
  // about 0.6 MB (models, tables) is not counted.
  uint64_t max_memory = 0;
  // Bytes the caller already holds within max_memory (its copy of the points, its
  // own fixed part), added to the estimate; the error message names the sum.
  uint64_t memory_in_use = 0;
  // Threads the encoder may use for its candidate encodings (1: none started).
  int threads = 1;
  // 1: the paper's spanning tree on one neighbour graph.  2: four neighbour graphs
  // and five tree edge costs, the smallest file kept (several times the encoding
  // time for a file a few percent smaller; the decoder is unaffected).
  int effort = 1;
  // About this many unique points per chunk (0: 2^20).  A larger cloud is cut into
  // slabs across its longest axis, each an independent chunk, which the encoder and
  // the decoder can work on in parallel.  Points that share a grid coordinate on
  // that axis stay in one slab, so a chunk may hold more than this (a grid's whole
  // row), and there are never more than 2^20 chunks.
  uint64_t chunk_points = 0;
};

// What the encoder wrote; all sizes in bytes of the final file.
struct EncodeStats {
  uint64_t points = 0;                   // input points
  uint64_t unique_points = 0;            // after quantisation and merging duplicates
  uint64_t parts = 0;                    // trees in the spanning forest(s)
  uint32_t chunks = 1;                   // chunks of the file
  int bits = 0;                          // bits per coordinate of the grid
  std::array<double, 3> origin{};        // world position of grid cell (0,0,0), as in the Header
  double step = 0;                       // world size of one grid step, as in the Header
  double max_L = 0;                      // largest per-part MST bound L, in grid steps
  double mean_correction = 0;            // L2 mean length of the corrections, grid steps
  std::array<uint64_t, 4> predictors{};  // B, L, R, F counts
  Coder coder = Coder::axial;            // the coder that was kept
  ContextSet contexts = ContextSet::simple;
  size_t tree_bytes = 0, geometry_bytes = 0, duplicate_bytes = 0, total_bytes = 0;
  size_t occupancy_bytes = 0;  // the occupancy streams (stream 0) of occupancy chunks
  // File size with each coder: 0 for one not tried on the whole file (a file of
  // several chunks tries both on its first chunk only, and the kept one on all).
  // For a file of one occupancy chunk, the tree coder's sizes where it was tried.
  size_t axial_bytes = 0, radial_bytes = 0;
  // The bytes EncodeOptions::max_memory was checked against: the encoder's
  // estimate of its peak, EncodeOptions::memory_in_use included.
  uint64_t memory_estimate = 0;
  // The geometry coder of each chunk, in file order, and for a file of one chunk the
  // file's size with each geometry coder (0 for one not written in full).
  std::vector<GeometryCoder> chunk_coders;
  size_t tree_file_bytes = 0, occupancy_file_bytes = 0;
};

// Where an encoding's time went and which of effort 2's choices it kept: for
// tuning and the tool's -v, filled only when asked for.  Informational; its
// fields may change between versions, and the file never depends on them.
struct EncodeProfile {
  // Wall time of each stage, seconds: quantising and merging duplicates, the
  // neighbour graph, the spanning forest(s) with their edges, normals and child
  // lists, and the candidate encodings (all trees, for effort 2).  With several
  // chunks, the last three are summed over the chunks (thread time).
  double quantize_seconds = 0, graph_seconds = 0, forest_seconds = 0, streams_seconds = 0;
  // The neighbour graph's three parts, which graph_seconds includes: the k nearest
  // neighbours, the symmetric rows, and the bounds L with the parts and the pruning.
  double neighbours_seconds = 0, rows_seconds = 0, bounds_seconds = 0;
  // How many chunks kept each spanning-tree edge cost, one entry per cost in the
  // order effort 2 tries them: "paper" (the paper's cost with a lateral credit,
  // effort 1's only cost), "paper+base" (with a base credit too), "lateral-2" and
  // "lateral-3.5" (other lateral penalties, in grid steps), "rate" (the estimated
  // bits of the edge's correction).
  struct TreeChoice {
    const char* cost;
    uint32_t chunks;
  };
  std::vector<TreeChoice> trees;
  // How many chunks kept each neighbour graph, by the nearest each point keeps, in
  // the order effort 2 builds them (effort 1 builds the first only).
  struct GraphChoice {
    int neighbours;
    uint32_t chunks;
  };
  std::vector<GraphChoice> graphs;
};

// Encodes `count` points given as interleaved x,y,z doubles.  All coordinates must
// be finite and their bounding box no smaller than about 1e-300 x (2^bits - 1) on
// its longest side, unless all points are equal (a smaller step could not be
// multiplied back exactly).  `out` receives the complete .ptz file; `stats` and
// `profile`, where given, what was written and where the time went.
Status encode(const double* xyz, size_t count, const EncodeOptions& options, std::vector<uint8_t>& out,
              EncodeStats* stats = nullptr, EncodeProfile* profile = nullptr);
// The same with per-point attributes, at most one of each kind (none: as above).
Status encode(const double* xyz, size_t count, const std::vector<AttributeInput>& attributes,
              const EncodeOptions& options, std::vector<uint8_t>& out, EncodeStats* stats = nullptr,
              EncodeProfile* profile = nullptr);

// One entry of a file's chunk table (FORMAT.md 1.2), where a caller that spreads
// chunks over workers, or decodes a download as it arrives, finds their bytes.
struct ChunkInfo {
  uint64_t points = 0, unique_points = 0;
  uint32_t parts = 0;  // trees of a tree chunk; 0 for an occupancy chunk
  GeometryCoder coder = GeometryCoder::tree;
  uint64_t offset = 0;          // first byte of the chunk's payload in the file
  uint64_t bytes = 0;           // its payload: every stream, attributes included
  uint64_t geometry_bytes = 0;  // of which position and duplicate streams
};

// The fixed part of a .ptz file (see FORMAT.md).
struct Header {
  int version = 0;        // the format's major version: kFormatMajor
  int version_minor = 0;  // the file's minor version
  uint64_t points = 0;    // decoded point count, duplicates included
  uint64_t unique_points = 0;
  uint64_t parts = 0;
  int bits = 0;
  Coder coder = Coder::axial;
  ContextSet contexts = ContextSet::simple;
  std::array<double, 3> origin{};  // world position of grid cell (0,0,0)
  double step = 0;                 // world size of one grid step
  float max_L = 0;                 // informational: largest per-part bound L
  uint32_t chunks = 0;             // independently decodable parts of the file
  // Streams 0, 1 and the duplicate stream of the tree chunks and of the occupancy
  // chunks (whose stream 1 is empty), summed.
  size_t tree_bytes = 0, geometry_bytes = 0, duplicate_bytes = 0, file_bytes = 0;
  size_t occupancy_bytes = 0;
  std::vector<AttributeInfo> attributes;  // in the file's order
  std::vector<size_t> attribute_bytes;    // each attribute's streams, summed over the chunks
  std::vector<ChunkInfo> chunk_table;
};

struct DecodeLimits {
  // Most points, 268M by default.  A chunk counts as at least 256 of them, as its
  // set-up takes about that long: a file of many tiny chunks is bounded in time as
  // one of this many points is.
  uint64_t max_points = uint64_t(1) << 28;
  // Bytes the decoder may allocate.  Checked before decoding: the output, 12 bytes a
  // point (24 where the file's size does not make its point count plausible, e.g.
  // very many duplicates, as the output then grows while decoding), and 3 bytes a
  // vertex for the child symbols.  Checked as the walk deepens: its stack, 64 bytes
  // a level of the tree, and twice that while it grows; a scan's tree needs far
  // fewer levels than vertices, a single path one for each.  An occupancy chunk's
  // octree: two levels of at most 31 bytes a node, grown as they fill, then 4 bytes a
  // vertex for its duplicate counts.  Not counted: about 150 KB
  // of coder state per chunk being decoded, and the radial coder's tables of grid
  // vectors, built once per process as files need them (at most about 3.6 MB) and
  // kept for later decodes.
  uint64_t max_memory = uint64_t(4) << 30;
  // Chunks decoded at once, on threads of their own (1: none started).  The points
  // come out in the same order whatever the number.  On threads the output needs
  // twice its memory for a moment, beside the deepest walks the chunks could need;
  // where max_memory does not allow that, and in WebAssembly builds, chunks are
  // decoded one at a time (so threads never fail where one thread would not).
  int threads = 1;
};

// Quantised grid coordinates, interleaved x,y,z; world = origin + q * step.
// A decoded attribute: size() x info.components values, point after point, in the
// order of Cloud::q.
struct Attribute {
  AttributeInfo info;
  std::vector<uint16_t> values;
};

struct Cloud {
  Header header;
  std::vector<uint32_t> q;
  std::vector<Attribute> attributes;  // as header.attributes lists them
  size_t size() const { return q.size() / 3; }
};

struct DecodeStats {
  std::array<uint64_t, 4> predictors{};  // B, L, R, F counts
};

// The header of a file whose container (magic, version, checksum, chunk table,
// sizes) is valid; the streams are not decoded.
Status read_header(const uint8_t* data, size_t size, Header& out);
// Decodes a whole file into `out`, reusing the capacity of out.q; on failure `out`
// is left empty.
Status decode(const uint8_t* data, size_t size, Cloud& out, const DecodeLimits& limits = {},
              DecodeStats* stats = nullptr);

// Decodes chunks [first, first + count) only, for a caller that spreads a file's
// chunks over workers of its own (the page's Web Workers, which share no memory).
// The container (header, chunk table, sizes, checksum) is checked as decode()
// checks it; the other chunks' streams are not decoded, so damage there behind a
// valid checksum is found only by the call that decodes them.  `out.header` is the file's
// header, `out.q` the points of those chunks in the order decode() gives them, so
// the ranges of a partition of the chunks, concatenated in order, are decode()'s
// output.  The limits apply to those chunks' points.  A range outside the file's
// chunks (or count 0) is an invalid_argument error.
Status decode_chunks(const uint8_t* data, size_t size, uint32_t first, uint32_t count, Cloud& out,
                     const DecodeLimits& limits = {}, DecodeStats* stats = nullptr);

// World coordinates, 3 x cloud.size() values into `xyz_out`.  `relative` gives
// positions relative to header.origin, which keeps float32 precise for
// georeferenced scans; otherwise absolute.
void dequantize(const Cloud& cloud, float* xyz_out, bool relative);
void dequantize(const Cloud& cloud, double* xyz_out);

}  // namespace ptz
