// PCD reader (Point Cloud Library format, v0.7 and the older headers without
// VERSION/TYPE/COUNT): DATA ascii, binary and binary_compressed.  Binary data
// is little-endian, as every PCL build in practice writes it.  Attributes: the
// packed colour `rgb` or `rgba` and `intensity`.
#include <lzf.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "io/attributes.h"
#include "io/parse_util.h"
#include "io/readers.h"

namespace ptz::io::detail {
namespace {

enum class PcdData { Ascii, Binary, Compressed };

struct PcdField {
  std::string name;
  Scalar type = Scalar::F32;
  uint64_t size = 4;
  uint64_t count = 1;
  uint64_t offset = 0;  // byte offset inside one point (array-of-structs layout)
  uint64_t column = 0;  // value index inside one ascii line
};

struct PcdHeader {
  std::vector<PcdField> fields;
  uint64_t points = 0;
  uint64_t point_size = 0;        // bytes per point
  uint64_t values_per_point = 0;  // ascii columns per point
  PcdData data = PcdData::Ascii;
  size_t count_line = 0;  // header line that fixes the point count, for messages
  size_t body_offset = 0;
  size_t body_line = 0;
  // Fields holding x, y, z, then the packed colour and the intensity (-1: none).
  int role_field[5] = {-1, -1, -1, -1, -1};
  bool rgba = false;  // the colour word's top byte is alpha
  bool has(int role) const { return role_field[role] >= 0; }
  const PcdField& role(int r) const { return fields[static_cast<size_t>(role_field[r])]; }
  const PcdField& axis(int a) const { return role(a); }
};

enum PcdRole { kX, kY, kZ, kColour, kIntensity, kRoles };

// Header values as written, before they are checked against each other.
struct RawHeader {
  std::vector<std::string> names;
  std::vector<uint64_t> sizes, counts;
  std::vector<std::string> types;
  bool has_width = false, has_height = false, has_points = false;
  uint64_t width = 0, height = 1, points = 0;
  size_t fields_line = 0, width_line = 0, points_line = 0, data_line = 0;
};

// ---------------------------------------------------------------- header lines

std::vector<uint64_t> parse_integers(Tokens& tokens, size_t line, std::string_view keyword) {
  std::vector<uint64_t> values;
  std::string_view t;
  while (tokens.next(t)) {
    uint64_t v;
    if (!parse_u64(t, v)) fail_at(line, std::string(keyword) + " value " + quote(t) + " is not a non-negative integer");
    values.push_back(v);
  }
  return values;
}

uint64_t parse_single(Tokens& tokens, size_t line, std::string_view keyword) {
  std::vector<uint64_t> v = parse_integers(tokens, line, keyword);
  if (v.size() != 1) fail_at(line, std::string(keyword) + " needs exactly one value");
  return v[0];
}

std::vector<std::string> parse_words(Tokens& tokens) {
  std::vector<std::string> words;
  std::string_view t;
  while (tokens.next(t)) words.emplace_back(t);
  return words;
}

PcdData parse_data_kind(Tokens& tokens, size_t line) {
  std::string_view t;
  if (!tokens.next(t)) fail_at(line, "DATA needs a value (ascii, binary or binary_compressed)");
  std::string kind = lower(t);
  if (kind == "ascii") return PcdData::Ascii;
  if (kind == "binary") return PcdData::Binary;
  if (kind == "binary_compressed") return PcdData::Compressed;
  fail_at(line, "unknown DATA kind " + quote(t));
}

// Handles one header keyword; returns true on DATA, the last header line.
bool parse_header_line(std::string_view kw, Tokens& tokens, size_t n, RawHeader& raw, PcdData& data) {
  if (kw == "VERSION" || kw == "VIEWPOINT") return false;  // no effect on the stored coordinates
  if (kw == "FIELDS" || kw == "COLUMNS") {                 // COLUMNS: pre-0.7 spelling
    raw.names = parse_words(tokens);
    raw.fields_line = n;
  } else if (kw == "SIZE") {
    raw.sizes = parse_integers(tokens, n, kw);
  } else if (kw == "TYPE") {
    raw.types = parse_words(tokens);
  } else if (kw == "COUNT") {
    raw.counts = parse_integers(tokens, n, kw);
  } else if (kw == "WIDTH") {
    raw.width = parse_single(tokens, n, kw), raw.has_width = true, raw.width_line = n;
  } else if (kw == "HEIGHT") {
    raw.height = parse_single(tokens, n, kw), raw.has_height = true;
  } else if (kw == "POINTS") {
    raw.points = parse_single(tokens, n, kw), raw.has_points = true, raw.points_line = n;
  } else if (kw == "DATA") {
    data = parse_data_kind(tokens, n);
    raw.data_line = n;
    return true;
  } else {
    fail_at(n, "unknown PCD header keyword " + quote(kw));
  }
  return false;
}

// ---------------------------------------------------------------- header checks

Scalar field_type(const std::string& type, uint64_t size, const std::string& name, size_t line) {
  if (type == "F" && size == 4) return Scalar::F32;
  if (type == "F" && size == 8) return Scalar::F64;
  static const Scalar kSigned[] = {Scalar::I8, Scalar::I16, Scalar::I32, Scalar::I64};
  static const Scalar kUnsigned[] = {Scalar::U8, Scalar::U16, Scalar::U32, Scalar::U64};
  for (int i = 0; i < 4; ++i) {
    if (size != (1u << i)) continue;
    if (type == "I") return kSigned[i];
    if (type == "U") return kUnsigned[i];
  }
  fail_at(line, "field " + quote(name) + ": TYPE " + quote(type) + " with SIZE " + std::to_string(size) +
                    " is not supported");
}

// Older headers may omit SIZE/TYPE/COUNT; PCL then assumes 4-byte floats, one value each.
template <typename T>
std::vector<T> per_field(const std::vector<T>& values, const T& fallback, size_t fields, const char* keyword,
                         size_t line) {
  if (values.empty()) return std::vector<T>(fields, fallback);
  if (values.size() != fields)
    fail_at(line, std::string(keyword) + " has " + std::to_string(values.size()) + " values but FIELDS has " +
                      std::to_string(fields));
  return values;
}

void build_fields(const RawHeader& raw, PcdHeader& h) {
  size_t n = raw.names.size(), line = raw.data_line;
  if (n == 0) fail_at(line, "header has no FIELDS line");
  std::vector<uint64_t> sizes = per_field<uint64_t>(raw.sizes, 4, n, "SIZE", line);
  std::vector<std::string> types = per_field<std::string>(raw.types, "F", n, "TYPE", line);
  std::vector<uint64_t> counts = per_field<uint64_t>(raw.counts, 1, n, "COUNT", line);
  constexpr uint64_t kMaxPointSize = uint64_t(1) << 24;  // keeps the sums below far from overflow
  for (size_t i = 0; i < n; ++i) {
    PcdField f;
    f.name = raw.names[i];
    f.size = sizes[i];
    f.type = field_type(types[i], f.size, f.name, line);
    f.count = counts[i];
    if (f.count == 0 || f.count > kMaxPointSize)
      fail_at(line, "field " + quote(f.name) + " has COUNT " + std::to_string(f.count));
    f.offset = h.point_size;
    f.column = h.values_per_point;
    h.point_size += f.size * f.count;
    h.values_per_point += f.count;
    if (h.point_size > kMaxPointSize) fail_at(line, "point size over " + std::to_string(kMaxPointSize) + " bytes");
    h.fields.push_back(std::move(f));
  }
}

void find_axes(PcdHeader& h, size_t line) {
  static const char* kNames[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    size_t i = 0;
    while (i < h.fields.size() && h.fields[i].name != kNames[a]) ++i;
    if (i == h.fields.size()) fail_at(line, std::string("no '") + kNames[a] + "' field");
    if (h.fields[i].count != 1) fail_at(line, std::string("field '") + kNames[a] + "' has COUNT > 1");
    h.role_field[a] = static_cast<int>(i);
  }
}

int find_field(const PcdHeader& h, const char* name) {
  for (size_t i = 0; i < h.fields.size(); ++i)
    if (h.fields[i].name == name) return static_cast<int>(i);
  return -1;
}

// PCL packs colour into one 4-byte field, `rgb` (alpha unused) or `rgba`, typed F or U.
void find_attributes(PcdHeader& h, size_t line) {
  int colour = find_field(h, "rgb");
  if (colour < 0 && (colour = find_field(h, "rgba")) >= 0) h.rgba = true;
  if (colour >= 0) {
    const PcdField& f = h.fields[static_cast<size_t>(colour)];
    if (f.size != 4 || f.count != 1)
      fail_at(line, "field " + quote(f.name) + " has SIZE " + std::to_string(f.size) + " and COUNT " +
                        std::to_string(f.count) + ": packed colour must be one 4-byte value");
    h.role_field[kColour] = colour;
  }
  int intensity = find_field(h, "intensity");
  if (intensity >= 0 && h.fields[static_cast<size_t>(intensity)].count != 1)
    fail_at(line, "field 'intensity' has COUNT > 1");
  h.role_field[kIntensity] = intensity;
}

// POINTS must agree with WIDTH x HEIGHT; either may be missing in old headers.
void resolve_point_count(const RawHeader& raw, PcdHeader& h) {
  if (!raw.has_points && !raw.has_width) fail_at(raw.data_line, "header has neither POINTS nor WIDTH");
  h.count_line = raw.has_points ? raw.points_line : raw.width_line;
  if (!raw.has_width) {
    h.points = raw.points;
    return;
  }
  bool overflow = raw.height != 0 && raw.width > UINT64_MAX / raw.height;
  uint64_t grid = raw.width * raw.height;
  if (!raw.has_points) {
    if (overflow) fail_at(raw.width_line, "WIDTH x HEIGHT overflows");
    h.points = grid;
    return;
  }
  if (overflow || grid != raw.points)
    fail_at(raw.points_line, "POINTS " + std::to_string(raw.points) + " but WIDTH x HEIGHT = " +
                                 std::to_string(raw.width) + " x " + std::to_string(raw.height));
  h.points = raw.points;
}

PcdHeader parse_header(const uint8_t* data, size_t size, const ReadOptions& options) {
  const char* begin = reinterpret_cast<const char*>(data);
  LineReader lines(begin, begin + size);
  RawHeader raw;
  PcdHeader h;
  std::string_view line;
  while (lines.next(line)) {
    Tokens tokens(line);
    std::string_view kw;
    if (!tokens.next(kw) || kw.front() == '#') continue;
    if (!parse_header_line(kw, tokens, lines.line_number(), raw, h.data)) continue;
    build_fields(raw, h);
    find_axes(h, raw.fields_line ? raw.fields_line : raw.data_line);
    if (options.attributes) find_attributes(h, raw.fields_line ? raw.fields_line : raw.data_line);
    resolve_point_count(raw, h);
    h.body_offset = static_cast<size_t>(lines.position() - begin);
    h.body_line = lines.line_number() + 1;
    return h;
  }
  fail("header ends without a DATA line (truncated file?)");
}

// ---------------------------------------------------------------- bodies

[[noreturn]] void fail_truncated(const PcdHeader& h, uint64_t points_read) {
  fail_at(h.count_line,
          "POINTS " + std::to_string(h.points) + " but file ends after " + std::to_string(points_read) + " points");
}

// Gathers the values of the kept points into `out`.
class PcdSink {
 public:
  PcdSink(const PcdHeader& h, PointSet& out, uint64_t reserve) : h_(h), out_(out), alpha_(255, true) {
    out.xyz.reserve(static_cast<size_t>(reserve) * 3);
    if (h.has(kColour)) out.colour.reserve(static_cast<size_t>(reserve) * 3);
    if (h.has(kIntensity)) intensity_.reserve(static_cast<size_t>(reserve));
  }
  // `word` is the packed colour: R, G, B in bytes 2, 1, 0, alpha in byte 3.
  void add(const double xyz[3], uint32_t word, double intensity) {
    if (!add_point(out_, xyz[0], xyz[1], xyz[2])) return;
    if (h_.has(kColour)) {
      for (int shift : {16, 8, 0}) out_.colour.push_back(static_cast<uint16_t>((word >> shift) & 0xFF));
      if (h_.rgba) alpha_.see(word >> 24);
    }
    if (h_.has(kIntensity)) intensity_.push_back(intensity);
  }
  void finish() {
    if (h_.has(kColour)) out_.colour_bits = 8;
    if (h_.has(kIntensity)) {
      std::string why = intensity_from_numbers(intensity_, out_);
      if (!why.empty()) fail("field 'intensity': " + why);
    }
    alpha_.finish(out_);
  }

 private:
  const PcdHeader& h_;
  PointSet& out_;
  std::vector<double> intensity_;
  AlphaCheck alpha_;
};

// An ascii packed colour: PCL writes the 32-bit word as an integer; any other
// number in an F field is, as PCL reads it, the float whose bits are the word.
bool parse_colour_word(std::string_view t, const PcdField& f, uint32_t& word) {
  uint64_t u;
  if (parse_u64(t, u)) {
    if (u > UINT32_MAX) return false;
    word = static_cast<uint32_t>(u);
    return true;
  }
  if (f.type != Scalar::F32) {  // I: a negative word, as a signed writer prints it
    int64_t i;
    if (!parse_i64(t, i) || i < INT32_MIN) return false;
    word = static_cast<uint32_t>(i);
    return true;
  }
  double d;
  if (!parse_double(t, d)) return false;
  float fl = static_cast<float>(d);
  std::memcpy(&word, &fl, 4);
  return true;
}

void read_ascii(const PcdHeader& h, LineReader& lines, PointSet& out) {
  PcdSink sink(h, out, std::min(h.points, lines.remaining() / (2 * h.values_per_point) + 1));
  std::string_view line;
  for (uint64_t i = 0; i < h.points; ++i) {
    do {
      if (!lines.next(line)) fail_truncated(h, i);
    } while (trim(line).empty());
    size_t n = lines.line_number();
    Tokens tokens(line);
    std::string_view t;
    double values[kRoles] = {0, 0, 0, 0, 0};
    uint32_t word = 0;
    for (uint64_t c = 0; c < h.values_per_point; ++c) {
      if (!tokens.next(t))
        fail_at(n, "expected " + std::to_string(h.values_per_point) + " values per point, found " + std::to_string(c));
      for (int r = 0; r < kRoles; ++r) {
        if (!h.has(r) || h.role(r).column != c) continue;
        bool ok = r == kColour ? parse_colour_word(t, h.role(r), word) : parse_double(t, values[r]);
        if (!ok) fail_at(n, quote(t) + " is not a " + (r == kColour ? "packed colour" : "number"));
      }
    }
    if (!tokens.empty()) fail_at(n, "more than " + std::to_string(h.values_per_point) + " values per point");
    sink.add(values, word, values[kIntensity]);
  }
  sink.finish();
}

// Reads each role at base[r] + i * stride[r]: covers both the interleaved
// layout of DATA binary and the field-after-field layout of binary_compressed.
void read_strided(const PcdHeader& h, const uint8_t* const base[kRoles], const uint64_t stride[kRoles], PointSet& out) {
  PcdSink sink(h, out, h.points);  // callers checked the data holds them
  for (uint64_t i = 0; i < h.points; ++i) {
    double xyz[3];
    for (int a = 0; a < 3; ++a) xyz[a] = load_scalar(base[a] + i * stride[a], h.axis(a).type, false);
    uint32_t word = h.has(kColour) ? load_u32_le(base[kColour] + i * stride[kColour]) : 0;
    double intensity =
        h.has(kIntensity) ? load_scalar(base[kIntensity] + i * stride[kIntensity], h.role(kIntensity).type, false) : 0;
    sink.add(xyz, word, intensity);
  }
  sink.finish();
}

void read_binary(const PcdHeader& h, const uint8_t* body, uint64_t available, PointSet& out) {
  if (h.points > available / h.point_size) fail_truncated(h, available / h.point_size);
  const uint8_t* base[kRoles] = {};
  uint64_t stride[kRoles] = {};
  for (int r = 0; r < kRoles; ++r)
    if (h.has(r)) base[r] = body + h.role(r).offset, stride[r] = h.point_size;
  read_strided(h, base, stride, out);
}

// binary_compressed: u32 compressed size, u32 uncompressed size, LZF data that
// expands to all values of field 1, then all of field 2, and so on.
void read_compressed(const PcdHeader& h, const uint8_t* body, uint64_t available, PointSet& out) {
  if (available < 8 && h.points == 0) return;  // some writers store nothing at all for an empty cloud
  if (available < 8) fail("binary_compressed data is missing its 8-byte size header");
  uint64_t packed = load_u32_le(body), unpacked = load_u32_le(body + 4);
  if (packed > available - 8)
    fail("compressed size " + std::to_string(packed) + " exceeds the " + std::to_string(available - 8) +
         " bytes after the header");
  bool overflow = h.points > UINT64_MAX / h.point_size;
  if (overflow || unpacked != h.points * h.point_size)
    fail("uncompressed size " + std::to_string(unpacked) + " but POINTS " + std::to_string(h.points) +
         " x point size " + std::to_string(h.point_size) + " does not match");
  if (unpacked == 0) return;
  // An LZF back-reference expands 3 bytes into at most 264: a larger claim is
  // corrupt, and rejecting it bounds the allocation below by the file size.
  if (unpacked > packed * 88)
    fail("uncompressed size " + std::to_string(unpacked) + " is impossible for " + std::to_string(packed) +
         " bytes of LZF data");
  // Not a vector: zero-filling megabytes that LZF overwrites anyway costs as much as decompressing.
  std::unique_ptr<uint8_t[]> raw(new uint8_t[static_cast<size_t>(unpacked)]);
  unsigned got = lzf_decompress(body + 8, static_cast<unsigned>(packed), raw.get(), static_cast<unsigned>(unpacked));
  if (got != unpacked) fail("corrupt LZF data");
  const uint8_t* base[kRoles] = {};
  uint64_t stride[kRoles] = {};
  for (int r = 0; r < kRoles; ++r)
    if (h.has(r)) base[r] = raw.get() + h.points * h.role(r).offset, stride[r] = h.role(r).size;
  read_strided(h, base, stride, out);
}

}  // namespace

void read_pcd(const uint8_t* data, size_t size, const ReadOptions& options, PointSet& out) {
  PcdHeader h = parse_header(data, size, options);
  const uint8_t* body = data + h.body_offset;
  uint64_t available = size - h.body_offset;
  switch (h.data) {
    case PcdData::Ascii: {
      out.format = "pcd-ascii";
      const char* text = reinterpret_cast<const char*>(data);
      LineReader lines(text + h.body_offset, text + size, h.body_line);
      return read_ascii(h, lines, out);
    }
    case PcdData::Binary: out.format = "pcd-binary"; return read_binary(h, body, available, out);
    case PcdData::Compressed: out.format = "pcd-binary_compressed"; return read_compressed(h, body, available, out);
  }
}

}  // namespace ptz::io::detail
