// PLY reader: ascii, binary_little_endian and binary_big_endian.  Only the
// first 'vertex' element is decoded; elements before it are skipped (their
// sizes must still be walked, since list properties make them variable-length)
// and elements after it are never looked at.
#include <string>
#include <vector>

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

// Per property of the vertex element: 0/1/2 for x/y/z, -1 for anything else.
std::vector<int> find_xyz(const PlyElement& v) {
  std::vector<int> axis(v.props.size(), -1);
  static const char* kNames[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    size_t i = 0;
    while (i < v.props.size() && v.props[i].name != kNames[a]) ++i;
    if (i == v.props.size()) fail_at(v.line, std::string("vertex element has no '") + kNames[a] + "' property");
    if (v.props[i].is_list) fail_at(v.line, std::string("vertex property '") + kNames[a] + "' is a list");
    axis[i] = a;
  }
  return axis;
}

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

// Walks one variable-size item; records where the x/y/z values start when
// `axis` is given.  Fails on data ending inside the item or an absurd list count.
const uint8_t* walk_binary_item(const BinaryBody& body, const uint8_t* p, const PlyElement& e, uint64_t item,
                                const std::vector<int>* axis, const uint8_t* xyz_at[3]) {
  for (size_t i = 0; i < e.props.size(); ++i) {
    const PlyProperty& prop = e.props[i];
    size_t head = scalar_size(prop.is_list ? prop.count_type : prop.type);
    if (static_cast<uint64_t>(body.end - p) < head) fail_truncated(e, item);
    if (!prop.is_list) {
      if (axis && (*axis)[i] >= 0) xyz_at[(*axis)[i]] = p;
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

// Fast path: every vertex has the same size, so x/y/z sit at fixed offsets.
void read_fixed_vertices(BinaryBody& body, const PlyElement& v, const std::vector<int>& axis, PointSet& out) {
  size_t offset[3] = {0, 0, 0}, stride = 0;
  Scalar type[3] = {Scalar::F32, Scalar::F32, Scalar::F32};
  for (size_t i = 0; i < v.props.size(); ++i) {
    if (axis[i] >= 0) {
      offset[axis[i]] = stride;
      type[axis[i]] = v.props[i].type;
    }
    stride += scalar_size(v.props[i].type);
  }
  const bool big = body.big_endian;
  for (uint64_t i = 0; i < v.count; ++i, body.p += stride) {
    add_point(out, load_scalar(body.p + offset[0], type[0], big), load_scalar(body.p + offset[1], type[1], big),
              load_scalar(body.p + offset[2], type[2], big));
  }
}

void read_binary_vertices(BinaryBody& body, const PlyElement& v, PointSet& out) {
  std::vector<int> axis = find_xyz(v);
  check_binary_fits(v, body);
  out.xyz.reserve(static_cast<size_t>(v.count) * 3);  // bounded by the file size: checked above
  if (!has_list(v)) return read_fixed_vertices(body, v, axis, out);
  Scalar type[3];
  for (size_t i = 0; i < v.props.size(); ++i)
    if (axis[i] >= 0) type[axis[i]] = v.props[i].type;
  for (uint64_t i = 0; i < v.count; ++i) {
    const uint8_t* at[3];
    body.p = walk_binary_item(body, body.p, v, i, &axis, at);
    add_point(out, load_scalar(at[0], type[0], body.big_endian), load_scalar(at[1], type[1], body.big_endian),
              load_scalar(at[2], type[2], body.big_endian));
  }
}

// ---------------------------------------------------------------- ascii body

bool next_content_line(LineReader& lines, std::string_view& line) {
  while (lines.next(line))
    if (!trim(line).empty()) return true;
  return false;
}

std::string property_list(const PlyElement& e) {
  std::string s;
  for (const auto& p : e.props) s += (s.empty() ? "" : " ") + p.name;
  return s;
}

// Walks the values of one item, which ascii PLY writers put on one line;
// insisting on that catches a missing or extra value at its own line instead
// of silently shifting every following vertex.
void walk_ascii_item(std::string_view line, size_t n, const PlyElement& e, const std::vector<int>* axis,
                     double xyz[3]) {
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
    } else if (axis && (*axis)[i] >= 0 && !parse_double(t, xyz[(*axis)[i]])) {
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

void read_ascii_vertices(LineReader& lines, const PlyElement& v, PointSet& out) {
  std::vector<int> axis = find_xyz(v);
  reserve_points(out, v.count, lines.remaining(), 2 * v.props.size());
  std::string_view line;
  for (uint64_t i = 0; i < v.count; ++i) {
    if (!next_content_line(lines, line)) fail_truncated(v, i);
    double xyz[3];
    walk_ascii_item(line, lines.line_number(), v, &axis, xyz);
    add_point(out, xyz[0], xyz[1], xyz[2]);
  }
}

size_t find_vertex_element(const PlyHeader& h) {
  for (size_t i = 0; i < h.elements.size(); ++i)
    if (h.elements[i].name == "vertex") return i;
  fail("PLY header has no 'vertex' element");
}

}  // namespace

void read_ply(const uint8_t* data, size_t size, PointSet& out) {
  PlyHeader h = parse_header(data, size);
  size_t vi = find_vertex_element(h);
  find_xyz(h.elements[vi]);  // report a missing x/y/z before any body error
  if (h.encoding == PlyEncoding::Ascii) {
    out.format = "ply-ascii";
    const char* text = reinterpret_cast<const char*>(data);
    LineReader lines(text + h.body_offset, text + size, h.body_line);
    for (size_t i = 0; i < vi; ++i) skip_ascii_element(lines, h.elements[i]);
    read_ascii_vertices(lines, h.elements[vi], out);
    return;
  }
  bool big = h.encoding == PlyEncoding::BigEndian;
  out.format = big ? "ply-binary_big_endian" : "ply-binary_little_endian";
  BinaryBody body{data + h.body_offset, data + size, big};
  for (size_t i = 0; i < vi; ++i) skip_binary_element(body, h.elements[i]);
  read_binary_vertices(body, h.elements[vi], out);
}

}  // namespace ptz::io::detail
