// Line-oriented text formats: XYZ/PTS/TXT (columns of numbers), OBJ (only its
// 'v' lines) and OFF (vertex block; faces are not needed for points).
#include <string>
#include <utility>

#include "io/parse_util.h"
#include "io/readers.h"

namespace ptz::io::detail {
namespace {

bool is_comment(std::string_view s) { return s.empty() || s.front() == '#' || starts_with(s, "//"); }

// A line holding only a non-negative integer: the point count PTS files (and
// some XYZ exports) put before their points.
bool is_count_line(std::string_view s, uint64_t& count) {
  Tokens tokens(s, true);
  std::string_view t;
  return tokens.next(t) && parse_u64(t, count) && tokens.empty();
}

// A first line without any number, such as "X,Y,Z,Intensity" from a CSV export.
bool is_column_header(std::string_view s) {
  Tokens tokens(s, true);
  std::string_view t;
  double v;
  while (tokens.next(t))
    if (parse_double(t, v)) return false;
  return true;
}

// Points under one count line; the count is checked so a truncated file is
// not silently accepted.  Leica PTS may hold several such sections.
struct Section {
  bool active = false;
  uint64_t declared = 0, seen = 0;
  size_t line = 0;
};

void close_section(const Section& s) {
  if (s.active && s.seen != s.declared)
    fail_at(s.line, "point count " + std::to_string(s.declared) + " but " + std::to_string(s.seen) + " points follow");
}

// Next line with content after removing an OFF '#' comment.
bool next_off_line(LineReader& lines, std::string_view& content) {
  std::string_view line;
  while (lines.next(line)) {
    size_t hash = line.find('#');
    line = trim(line.substr(0, hash));
    if (!line.empty()) {
      content = line;
      return true;
    }
  }
  return false;
}

void check_off_magic(std::string_view magic, size_t line) {
  if (!is_off_magic(magic)) fail_at(line, "first token " + quote(magic) + " is not OFF, COFF, NOFF or CNOFF");
  if (magic.find('4') != std::string_view::npos || magic.find('n') != std::string_view::npos)
    fail_at(line, quote(magic) + " (4D or n-dimensional OFF) is not supported");
}

}  // namespace

bool is_off_magic(std::string_view t) {
  if (starts_with(t, "ST")) t.remove_prefix(2);
  for (char optional : {'C', 'N', '4', 'n'})
    if (!t.empty() && t.front() == optional) t.remove_prefix(1);
  return t == "OFF";
}

void read_xyz(std::string_view text, const char* format, PointSet& out) {
  out.format = format;
  LineReader lines(text.data(), text.data() + text.size());
  std::string_view line;
  bool first = true, counted = false;
  uint64_t point_lines = 0;
  Section section;
  while (lines.next(line)) {
    std::string_view s = trim(line);
    if (is_comment(s)) continue;
    size_t n = lines.line_number();
    if (std::exchange(first, false) && is_column_header(s)) continue;
    uint64_t count;
    if ((counted || point_lines == 0) && is_count_line(s, count)) {
      close_section(section);
      section = Section{true, count, 0, n};
      if (!counted) reserve_points(out, count, lines.remaining(), 6);
      counted = true;
      continue;
    }
    Tokens tokens(s, true);
    double v[3];
    parse_xyz_columns(tokens, n, v);
    add_point(out, v[0], v[1], v[2]);
    ++section.seen;
    ++point_lines;
  }
  close_section(section);
}

void read_obj(std::string_view text, PointSet& out) {
  out.format = "obj";
  LineReader lines(text.data(), text.data() + text.size());
  std::string_view line;
  while (lines.next(line)) {
    std::string_view s = trim(line);
    if (s.empty() || s.front() != 'v' || (s.size() > 1 && !is_space(s[1]))) continue;  // vn, vt, f, ...
    Tokens tokens(s.substr(1));
    double v[3];
    parse_xyz_columns(tokens, lines.line_number(), v);  // an optional w and colours follow: ignored
    add_point(out, v[0], v[1], v[2]);
  }
}

void read_off(std::string_view text, PointSet& out) {
  out.format = "off";
  LineReader lines(text.data(), text.data() + text.size());
  std::string_view line;
  if (!next_off_line(lines, line)) fail("empty OFF file");
  Tokens counts(line);
  std::string_view magic;
  counts.next(magic);
  check_off_magic(magic, lines.line_number());
  size_t counts_line = lines.line_number();
  if (counts.empty()) {  // counts usually sit on their own line, possibly after comments
    if (!next_off_line(lines, line)) fail_at(counts_line, "missing the vertex/face counts line");
    counts = Tokens(line);
    counts_line = lines.line_number();
  }
  std::string_view t;
  counts.next(t);
  if (t == "BINARY") fail_at(counts_line, "binary OFF is not supported");
  uint64_t vertices;
  if (!parse_u64(t, vertices)) fail_at(counts_line, "vertex count " + quote(t) + " is not a non-negative integer");
  reserve_points(out, vertices, lines.remaining(), 6);
  for (uint64_t i = 0; i < vertices; ++i) {
    if (!next_off_line(lines, line))
      fail_at(counts_line,
              "vertex count " + std::to_string(vertices) + " but file ends after " + std::to_string(i) + " vertices");
    Tokens tokens(line);
    double v[3];
    parse_xyz_columns(tokens, lines.line_number(), v);  // colour or normal columns follow: ignored
    add_point(out, v[0], v[1], v[2]);
  }
}

}  // namespace ptz::io::detail
