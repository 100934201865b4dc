// PLY reader: ascii, binary_little_endian and binary_big_endian.  Only the
// first 'vertex' element is decoded (x y z, colour, intensity); elements before it are skipped (their
// sizes must still be walked, since list properties make them variable-length)
// and elements after it are never looked at.
#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <string>
#include <vector>

#include "io/attributes.h"
#include "io/parse_util.h"
#include "io/readers.h"

namespace ptz::io::detail {
namespace {

enum class PlyEncoding { Ascii, LittleEndian, BigEndian };

struct PlyProperty {
  std::string name;
  Scalar type = Scalar::F32;  // value type; item type for lists
  bool is_list = false;
  Scalar count_type = Scalar::U8;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  size_t line = 0;  // header line that declares it, for messages
  std::vector<PlyProperty> props;
};

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::Ascii;
  std::vector<PlyElement> elements;
  size_t body_offset = 0;
  size_t body_line = 0;  // line number of the first body line (ascii)
};

// ---------------------------------------------------------------- header

bool scalar_from_name(std::string_view name, Scalar& type) {
  static const struct {
    const char* name;
    Scalar type;
  } kTypes[] = {
      {"char", Scalar::I8},   {"int8", Scalar::I8},     {"uchar", Scalar::U8},   {"uint8", Scalar::U8},
      {"short", Scalar::I16}, {"int16", Scalar::I16},   {"ushort", Scalar::U16}, {"uint16", Scalar::U16},
      {"int", Scalar::I32},   {"int32", Scalar::I32},   {"uint", Scalar::U32},   {"uint32", Scalar::U32},
      {"float", Scalar::F32}, {"float32", Scalar::F32}, {"double", Scalar::F64}, {"float64", Scalar::F64},
  };
  for (const auto& t : kTypes) {
    if (name == t.name) {
      type = t.type;
      return true;
    }
  }
  return false;
}

std::string_view require_token(Tokens& tokens, size_t line, const char* what) {
  std::string_view tok;
  if (!tokens.next(tok)) fail_at(line, std::string("missing ") + what);
  return tok;
}

Scalar require_type(Tokens& tokens, size_t line) {
  std::string_view name = require_token(tokens, line, "property type");
  Scalar type;
  if (!scalar_from_name(name, type)) fail_at(line, "unknown property type " + quote(name));
  return type;
}

void parse_format(Tokens& tokens, size_t line, PlyHeader& h) {
  std::string_view enc = require_token(tokens, line, "format name");
  if (enc == "ascii")
    h.encoding = PlyEncoding::Ascii;
  else if (enc == "binary_little_endian")
    h.encoding = PlyEncoding::LittleEndian;
  else if (enc == "binary_big_endian")
    h.encoding = PlyEncoding::BigEndian;
  else
    fail_at(line, "unknown PLY format " + quote(enc));
}

void parse_element(Tokens& tokens, size_t line, PlyHeader& h) {
  PlyElement e;
  e.name = std::string(require_token(tokens, line, "element name"));
  std::string_view count = require_token(tokens, line, "element count");
  if (!parse_u64(count, e.count)) fail_at(line, "element count " + quote(count) + " is not a non-negative integer");
  e.line = line;
  h.elements.push_back(std::move(e));
}

void parse_property(Tokens& tokens, size_t line, PlyHeader& h) {
  if (h.elements.empty()) fail_at(line, "property declared before any element");
  PlyProperty p;
  std::string_view first;
  if (!tokens.next(first)) fail_at(line, "missing property type");
  if (first == "list") {
    p.is_list = true;
    p.count_type = require_type(tokens, line);
    if (!scalar_is_integer(p.count_type)) fail_at(line, "list count type must be an integer type");
    p.type = require_type(tokens, line);
  } else if (!scalar_from_name(first, p.type)) {
    fail_at(line, "unknown property type " + quote(first));
  }
  p.name = std::string(require_token(tokens, line, "property name"));
  h.elements.back().props.push_back(std::move(p));
}

PlyHeader parse_header(const uint8_t* data, size_t size) {
  const char* begin = reinterpret_cast<const char*>(data);
  LineReader lines(begin, begin + size);
  std::string_view line;
  if (!lines.next(line) || trim(line) != "ply") fail("first line is not 'ply'");
  PlyHeader h;
  bool have_format = false;
  while (lines.next(line)) {
    size_t n = lines.line_number();
    Tokens tokens(line);
    std::string_view kw;
    if (!tokens.next(kw) || kw == "comment" || kw == "obj_info") continue;
    if (kw == "format") {
      parse_format(tokens, n, h);
      have_format = true;
    } else if (kw == "element") {
      parse_element(tokens, n, h);
    } else if (kw == "property") {
      parse_property(tokens, n, h);
    } else if (kw == "end_header") {
      if (!have_format) fail_at(n, "end_header before any 'format' line");
      h.body_offset = static_cast<size_t>(lines.position() - begin);
      h.body_line = n + 1;
      return h;
    } else {
      fail_at(n, "unknown header keyword " + quote(kw));
    }
  }
  fail("header ends without 'end_header' (truncated file?)");
}

// ---------------------------------------------------------------- vertex layout

std::string property_list(const PlyElement& e) {
  std::string s;
  for (const auto& p : e.props) s += (s.empty() ? "" : " ") + p.name;
  return s;
}

// What a vertex property holds.  Colour is red green blue (or diffuse_*), alpha
// is read only to say whether dropping it loses anything.
enum Role : int { kX, kY, kZ, kRed, kGreen, kBlue, kIntensity, kAlpha, kRoles };

struct VertexLayout {
  std::vector<int> role;  // per property: its Role, or -1
  int prop[kRoles];       // per role: its property index, or -1
  Scalar type[kRoles];
  bool has(Role r) const { return prop[r] >= 0; }
};

int find_property(const PlyElement& v, std::initializer_list<const char*> names) {
  for (const char* name : names)
    for (size_t i = 0; i < v.props.size(); ++i)
      if (lower(v.props[i].name) == name) return static_cast<int>(i);
  return -1;
}

void assign(VertexLayout& l, const PlyElement& v, Role r, int i) {
  l.prop[r] = i;
  if (i < 0) return;
  l.role[static_cast<size_t>(i)] = r;
  l.type[r] = v.props[static_cast<size_t>(i)].type;
}

const char* type_name(Scalar t) {
  static const char* kNames[] = {"char", "uchar", "short",  "ushort", "int",
                                 "uint", "int64", "uint64", "float",  "double"};
  return kNames[static_cast<int>(t)];
}

// The three colour channels, all present and of one 8- or 16-bit unsigned type.
void find_colour(const PlyElement& v, VertexLayout& l) {
  static const char* kSets[2][3] = {{"red", "green", "blue"}, {"diffuse_red", "diffuse_green", "diffuse_blue"}};
  for (const auto& set : kSets) {
    int idx[3] = {find_property(v, {set[0]}), find_property(v, {set[1]}), find_property(v, {set[2]})};
    if (idx[0] < 0 && idx[1] < 0 && idx[2] < 0) continue;
    for (int c = 0; c < 3; ++c) {
      if (idx[c] < 0)
        fail_at(v.line, std::string("vertex element has colour but no '") + set[c] +
                            "' property (properties: " + property_list(v) + ")");
      const PlyProperty& p = v.props[static_cast<size_t>(idx[c])];
      if (p.is_list || (p.type != Scalar::U8 && p.type != Scalar::U16))
        fail_at(v.line, "vertex property " + quote(p.name) + " is " + (p.is_list ? "a list" : type_name(p.type)) +
                            ": colour must be uchar (8-bit) or ushort (16-bit)");
      if (p.type != v.props[static_cast<size_t>(idx[0])].type)
        fail_at(v.line, "vertex properties " + quote(set[0]) + " and " + quote(p.name) +
                            " differ in type: colour channels must share one");
      assign(l, v, static_cast<Role>(kRed + c), idx[c]);
    }
    return;
  }
}

void find_scalar(const PlyElement& v, VertexLayout& l, Role r, std::initializer_list<const char*> names) {
  int i = find_property(v, names);
  if (i >= 0 && v.props[static_cast<size_t>(i)].is_list)
    fail_at(v.line, "vertex property " + quote(v.props[static_cast<size_t>(i)].name) + " is a list");
  assign(l, v, r, i);
}

VertexLayout find_layout(const PlyElement& v, bool attributes) {
  VertexLayout l;
  l.role.assign(v.props.size(), -1);
  static const char* kNames[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    size_t i = 0;
    while (i < v.props.size() && v.props[i].name != kNames[a]) ++i;
    if (i == v.props.size()) fail_at(v.line, std::string("vertex element has no '") + kNames[a] + "' property");
    if (v.props[i].is_list) fail_at(v.line, std::string("vertex property '") + kNames[a] + "' is a list");
    assign(l, v, static_cast<Role>(a), static_cast<int>(i));
  }
  for (int r = kRed; r < kRoles; ++r) l.prop[r] = -1;
  if (!attributes) return l;
  find_colour(v, l);
  find_scalar(v, l, kIntensity, {"intensity", "scalar_intensity"});
  find_scalar(v, l, kAlpha, {"alpha", "diffuse_alpha"});
  return l;
}

// Alpha that means "opaque" for each type: the unsigned maximum, or 1 for floats.
double opaque_for(Scalar t) {
  switch (t) {
    case Scalar::U16: return 65535;
    case Scalar::F32:
    case Scalar::F64: return 1;
    default: return 255;
  }
}

// Gathers the values of the kept vertices into `out`.
class VertexSink {
 public:
  VertexSink(const VertexLayout& l, PointSet& out, uint64_t reserve)
      : l_(l), out_(out), alpha_(l.has(kAlpha) ? opaque_for(l.type[kAlpha]) : 255) {
    out.xyz.reserve(static_cast<size_t>(reserve) * 3);
    if (l.has(kRed)) out.colour.reserve(static_cast<size_t>(reserve) * 3);
    if (l.has(kIntensity)) intensity_.reserve(static_cast<size_t>(reserve));
  }
  void add(const double v[kRoles]) {
    if (!add_point(out_, v[kX], v[kY], v[kZ])) return;
    if (l_.has(kRed))
      for (int c = kRed; c <= kBlue; ++c) out_.colour.push_back(static_cast<uint16_t>(v[c]));
    if (l_.has(kIntensity)) intensity_.push_back(v[kIntensity]);
    if (l_.has(kAlpha)) alpha_.see(v[kAlpha]);
  }
  void finish() {
    if (l_.has(kRed)) out_.colour_bits = l_.type[kRed] == Scalar::U8 ? 8 : 16;
    if (l_.has(kIntensity)) {
      std::string why = intensity_from_numbers(intensity_, out_);
      if (!why.empty()) fail("vertex property 'intensity': " + why);
    }
    if (l_.has(kAlpha)) alpha_.finish(out_);
  }

 private:
  const VertexLayout& l_;
  PointSet& out_;
  std::vector<double> intensity_;
  AlphaCheck alpha_;
};

[[noreturn]] void fail_truncated(const PlyElement& e, uint64_t items_read) {
  if (e.name == "vertex")
    fail_at(e.line, "vertex count " + std::to_string(e.count) + " but file ends after " + std::to_string(items_read) +
                        " vertices");
  fail_at(e.line, "element " + quote(e.name) + " count " + std::to_string(e.count) + " but file ends after " +
                      std::to_string(items_read) + " items");
}

// ---------------------------------------------------------------- binary body

struct BinaryBody {
  const uint8_t* p;
  const uint8_t* end;
  bool big_endian;
  uint64_t remaining() const { return static_cast<uint64_t>(end - p); }
};

bool has_list(const PlyElement& e) {
  for (const auto& p : e.props)
    if (p.is_list) return true;
  return false;
}

// Smallest possible size of one item (lists counted as empty).
uint64_t min_item_size(const PlyElement& e) {
  uint64_t s = 0;
  for (const auto& p : e.props) s += scalar_size(p.is_list ? p.count_type : p.type);
  return s;
}

// Rejects a count the remaining bytes cannot possibly hold, before any
// allocation or per-item loop (a header may claim 10^12 vertices).
void check_binary_fits(const PlyElement& e, const BinaryBody& body) {
  uint64_t min_size = min_item_size(e);
  if (min_size == 0 || e.count <= body.remaining() / min_size) return;
  if (!has_list(e)) fail_truncated(e, body.remaining() / min_size);
  fail_at(e.line, "element " + quote(e.name) + " count " + std::to_string(e.count) + " cannot fit in the remaining " +
                      std::to_string(body.remaining()) + " bytes");
}

[[noreturn]] void fail_list(const PlyElement& e, uint64_t item, const PlyProperty& prop, const std::string& what) {
  fail_at(e.line,
          "element " + quote(e.name) + " item " + std::to_string(item) + ": list " + quote(prop.name) + " " + what);
}

// Walks one variable-size item; records where the values of each role start
// when `layout` is given.  Fails on data ending inside the item or an absurd
// list count.
const uint8_t* walk_binary_item(const BinaryBody& body, const uint8_t* p, const PlyElement& e, uint64_t item,
                                const VertexLayout* layout, const uint8_t* at[kRoles]) {
  for (size_t i = 0; i < e.props.size(); ++i) {
    const PlyProperty& prop = e.props[i];
    size_t head = scalar_size(prop.is_list ? prop.count_type : prop.type);
    if (static_cast<uint64_t>(body.end - p) < head) fail_truncated(e, item);
    if (!prop.is_list) {
      if (layout && layout->role[i] >= 0) at[layout->role[i]] = p;
      p += head;
      continue;
    }
    uint64_t n;
    if (!load_count(p, prop.count_type, body.big_endian, n)) fail_list(e, item, prop, "has a negative count");
    p += head;
    uint64_t left = static_cast<uint64_t>(body.end - p);
    if (n > left / scalar_size(prop.type))
      fail_list(e, item, prop,
                "count " + std::to_string(n) + " exceeds the remaining " + std::to_string(left) + " bytes");
    p += n * scalar_size(prop.type);
  }
  return p;
}

void skip_binary_element(BinaryBody& body, const PlyElement& e) {
  check_binary_fits(e, body);
  if (!has_list(e)) {
    body.p += e.count * min_item_size(e);  // fits: checked above
    return;
  }
  for (uint64_t i = 0; i < e.count; ++i) body.p = walk_binary_item(body, body.p, e, i, nullptr, nullptr);
}

void load_roles(const VertexLayout& l, const uint8_t* const at[kRoles], bool big, double v[kRoles]) {
  for (int r = 0; r < kRoles; ++r) v[r] = l.has(static_cast<Role>(r)) ? load_scalar(at[r], l.type[r], big) : 0;
}

// Fast path: every vertex has the same size, so each role sits at a fixed offset.
void read_fixed_vertices(BinaryBody& body, const PlyElement& v, const VertexLayout& l, VertexSink& sink) {
  size_t offset[kRoles] = {}, stride = 0;
  for (size_t i = 0; i < v.props.size(); ++i) {
    if (l.role[i] >= 0) offset[l.role[i]] = stride;
    stride += scalar_size(v.props[i].type);
  }
  for (uint64_t i = 0; i < v.count; ++i, body.p += stride) {
    const uint8_t* at[kRoles];
    for (int r = 0; r < kRoles; ++r) at[r] = body.p + offset[r];
    double values[kRoles];
    load_roles(l, at, body.big_endian, values);
    sink.add(values);
  }
}

void read_binary_vertices(BinaryBody& body, const PlyElement& v, const VertexLayout& l, PointSet& out) {
  check_binary_fits(v, body);
  VertexSink sink(l, out, v.count);  // bounded by the file size: checked above
  if (!has_list(v)) {
    read_fixed_vertices(body, v, l, sink);
  } else {
    for (uint64_t i = 0; i < v.count; ++i) {
      const uint8_t* at[kRoles] = {};
      body.p = walk_binary_item(body, body.p, v, i, &l, at);
      double values[kRoles];
      load_roles(l, at, body.big_endian, values);
      sink.add(values);
    }
  }
  sink.finish();
}

// ---------------------------------------------------------------- ascii body

bool next_content_line(LineReader& lines, std::string_view& line) {
  while (lines.next(line))
    if (!trim(line).empty()) return true;
  return false;
}

// Walks the values of one item, which ascii PLY writers put on one line;
// insisting on that catches a missing or extra value at its own line instead
// of silently shifting every following vertex.
void walk_ascii_item(std::string_view line, size_t n, const PlyElement& e, const VertexLayout* layout,
                     double values[kRoles]) {
  Tokens tokens(line);
  std::string_view t;
  for (size_t i = 0; i < e.props.size(); ++i) {
    const PlyProperty& prop = e.props[i];
    if (!tokens.next(t))
      fail_at(n, "too few values for element " + quote(e.name) + " (properties: " + property_list(e) + ")");
    if (prop.is_list) {
      uint64_t count;
      if (!parse_u64(t, count)) fail_at(n, "list count " + quote(t) + " is not a non-negative integer");
      for (uint64_t k = 0; k < count; ++k)
        if (!tokens.next(t))
          fail_at(n, "list " + quote(prop.name) + " declares " + std::to_string(count) + " values but the line has " +
                         std::to_string(k));
    } else if (layout && layout->role[i] >= 0 && !parse_double(t, values[layout->role[i]])) {
      fail_at(n, quote(t) + " is not a number");
    }
  }
  if (!tokens.empty())
    fail_at(n, "more values than the properties of element " + quote(e.name) + " (" + property_list(e) + ")");
}

void skip_ascii_element(LineReader& lines, const PlyElement& e) {
  if (e.props.empty()) return;  // such items occupy no text at all
  std::string_view line;
  for (uint64_t i = 0; i < e.count; ++i) {
    if (!next_content_line(lines, line)) fail_truncated(e, i);
    walk_ascii_item(line, lines.line_number(), e, nullptr, nullptr);
  }
}

// Ascii colour must be what its declared type can hold, as binary colour is by construction.
void check_ascii_colour(const PlyElement& v, const VertexLayout& l, const double values[kRoles], size_t n) {
  if (!l.has(kRed)) return;
  double max = l.type[kRed] == Scalar::U8 ? 255 : 65535;
  for (int c = kRed; c <= kBlue; ++c) {
    double x = values[c];
    if (!(x >= 0 && x <= max && x == std::floor(x)))
      fail_at(n, quote(v.props[static_cast<size_t>(l.prop[c])].name) + " value " + format_number(x) + " is not a " +
                     type_name(l.type[kRed]));
  }
}

void read_ascii_vertices(LineReader& lines, const PlyElement& v, const VertexLayout& l, PointSet& out) {
  uint64_t fit = lines.remaining() / (2 * v.props.size()) + 1;
  VertexSink sink(l, out, std::min(v.count, fit));
  std::string_view line;
  for (uint64_t i = 0; i < v.count; ++i) {
    if (!next_content_line(lines, line)) fail_truncated(v, i);
    double values[kRoles] = {};
    walk_ascii_item(line, lines.line_number(), v, &l, values);
    check_ascii_colour(v, l, values, lines.line_number());
    sink.add(values);
  }
  sink.finish();
}

size_t find_vertex_element(const PlyHeader& h) {
  for (size_t i = 0; i < h.elements.size(); ++i)
    if (h.elements[i].name == "vertex") return i;
  fail("PLY header has no 'vertex' element");
}

}  // namespace

void read_ply(const uint8_t* data, size_t size, const ReadOptions& options, PointSet& out) {
  PlyHeader h = parse_header(data, size);
  size_t vi = find_vertex_element(h);
  VertexLayout layout = find_layout(h.elements[vi], options.attributes);  // header errors before body errors
  if (h.encoding == PlyEncoding::Ascii) {
    out.format = "ply-ascii";
    const char* text = reinterpret_cast<const char*>(data);
    LineReader lines(text + h.body_offset, text + size, h.body_line);
    for (size_t i = 0; i < vi; ++i) skip_ascii_element(lines, h.elements[i]);
    read_ascii_vertices(lines, h.elements[vi], layout, out);
    // More lines than the header's counts: the counts are wrong, and points would
    // be lost without a word.
    for (size_t i = vi + 1; i < h.elements.size(); ++i) skip_ascii_element(lines, h.elements[i]);
    std::string_view extra;
    if (next_content_line(lines, extra))
      fail_at(lines.line_number(), "more lines than the header's element counts say (vertex count " +
                                       std::to_string(h.elements[vi].count) + "): is the count wrong?");
    return;
  }
  bool big = h.encoding == PlyEncoding::BigEndian;
  out.format = big ? "ply-binary_big_endian" : "ply-binary_little_endian";
  BinaryBody body{data + h.body_offset, data + size, big};
  for (size_t i = 0; i < vi; ++i) skip_binary_element(body, h.elements[i]);
  read_binary_vertices(body, h.elements[vi], layout, out);
}

}  // namespace ptz::io::detail
