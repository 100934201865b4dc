// Line-oriented text formats: XYZ/PTS/TXT (columns of numbers, with intensity
// and colour where the layout says so), OBJ (only its 'v' lines, with the
// common r g b extension) and OFF (vertex block with COFF colour; faces are not
// needed for points).
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "io/attributes.h"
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

// Parses up to `max` more numbers of a line into `values`; returns how many
// there were (a line with more is an error, as is a token that is not a number).
size_t parse_rest(Tokens& tokens, size_t line, double* values, size_t max) {
  std::string_view t;
  size_t k = 0;
  while (tokens.next(t)) {
    if (k == max) fail_at(line, "more values than expected (" + std::to_string(3 + max) + " at most)");
    if (!parse_double(t, values[k++])) fail_at(line, quote(t) + " is not a number");
  }
  return k;
}

// Keeps colour read as numbers, or says why not: a guessed column that holds no
// colour must not stop the points from being read.
void keep_colour(const std::vector<double>& colour, const std::string& what, PointSet& out) {
  std::string why = colour_from_numbers(colour, out);
  if (!why.empty()) warn(out, what + " ignored: " + why);
}

// Where x, y, z, intensity and colour are in the lines of a text file: named by
// a header line (CSV exports, CloudCompare's "//X,Y,Z,R,G,B"), else guessed from
// the number of values on the first point line.
enum TextRole { kX, kY, kZ, kI, kR, kG, kB, kRoles };

struct TextColumns {
  int col[kRoles] = {0, 1, 2, -1, -1, -1, -1};
  bool attributes = true;  // false: x y z only, whatever else the header names
  bool named = false;
  size_t names = 0;   // columns the header names
  size_t needed = 3;  // values a line must have: 1 + the highest column read
  size_t first_count = 0, first_line = 0;

  bool has(int r) const { return col[r] >= 0; }
  bool reads_attributes() const { return has(kI) || has(kR); }

  // True when `s` (possibly a '#' or '//' comment) names the columns, x y z among them.
  bool name(std::string_view s, size_t line, PointSet& out) {
    if (starts_with(s, "//"))
      s.remove_prefix(2);
    else if (starts_with(s, "#"))
      s.remove_prefix(1);
    if (!is_column_header(s)) return false;
    static const struct {
      const char* name;
      TextRole role;
    } kNames[] = {{"x", kX}, {"y", kY},   {"z", kZ}, {"i", kI},     {"intensity", kI}, {"scalar_intensity", kI},
                  {"r", kR}, {"red", kR}, {"g", kG}, {"green", kG}, {"b", kB},         {"blue", kB}};
    int found[kRoles] = {-1, -1, -1, -1, -1, -1, -1};
    std::string ignored;
    Tokens tokens(s, true);
    std::string_view t;
    int index = 0;
    for (; tokens.next(t); ++index) {
      if (t.size() >= 2 && t.front() == '"' && t.back() == '"') t = t.substr(1, t.size() - 2);
      std::string lc = lower(t);
      bool known = false;
      for (const auto& k : kNames)
        if (lc == k.name && found[k.role] < 0) found[k.role] = index, known = true;
      if (!known) ignored += (ignored.empty() ? "" : " ") + std::string(t);
    }
    if (found[kX] < 0 || found[kY] < 0 || found[kZ] < 0) return false;
    int channels = (found[kR] >= 0) + (found[kG] >= 0) + (found[kB] >= 0);
    if (!attributes) std::fill(found + kI, found + kRoles, -1);
    if (channels != 0 && channels != 3 && attributes)
      fail_at(line, "the header names some colour columns but not all of r g b");
    std::copy(found, found + kRoles, col);
    named = true;
    names = static_cast<size_t>(index);
    settle_needed();
    if (!ignored.empty() && attributes) warn(out, "columns ignored: " + quote(ignored));
    return true;
  }

  void settle_needed() {
    needed = 0;
    for (int c : col) needed = std::max(needed, static_cast<size_t>(c + 1));
  }

  // Without a header, the first point line's count of values picks the layout.
  void guess(size_t count, PointSet& out) {
    static const int kLayouts[8][4] = {{}, {}, {}, {-1, -1, -1, -1}, {3, -1, -1, -1}, {}, {-1, 3, 4, 5}, {3, 4, 5, 6}};
    if (count == 3 || count == 4 || count == 6 || count == 7) {
      col[kI] = kLayouts[count][0], col[kR] = kLayouts[count][1], col[kG] = kLayouts[count][2],
      col[kB] = kLayouts[count][3];
    } else {
      warn(out, std::to_string(count) +
                    " values per line: only x y z read (recognised: x y z, x y z i, x y z r g b, x y z i r g b, "
                    "or a header line naming the columns)");
    }
    settle_needed();
  }
};

// The values of the kept points, until the file is read and the layout's
// guesses can be checked against all of them.
class TextValues {
 public:
  void add(TextColumns& c, Tokens& tokens, size_t line, PointSet& out) {
    tokens_.clear();
    std::string_view t;
    while (tokens.next(t)) tokens_.push_back(t);
    const size_t k = tokens_.size();
    if (k < 3) fail_at(line, "expected 3 numbers (x y z) but found " + std::to_string(k));
    if (c.first_line == 0) {
      c.first_count = k, c.first_line = line;
      if (!c.named && c.attributes) c.guess(k, out);
    }
    if (c.named && c.attributes && k > c.names)
      warn(out, "lines have more values than the header names (" + std::to_string(c.names) + "): the rest ignored");
    if (k < c.needed)
      fail_at(line, std::to_string(k) + " values, but the columns read need " + std::to_string(c.needed));
    if (!c.named && c.reads_attributes() && k != c.first_count)
      fail_at(line, std::to_string(k) + " values but the first point (line " + std::to_string(c.first_line) + ") has " +
                        std::to_string(c.first_count) + ": every line needs the same columns");
    double v[kRoles] = {};
    for (int r = 0; r < kRoles; ++r) {
      if (!c.has(r)) continue;
      std::string_view value = tokens_[static_cast<size_t>(c.col[r])];
      if (!parse_double(value, v[r])) fail_at(line, quote(value) + " is not a number");
    }
    if (!add_point(out, v[kX], v[kY], v[kZ])) return;
    if (c.has(kI)) intensity_.push_back(v[kI]);
    if (c.has(kR)) colour_.insert(colour_.end(), v + kR, v + kB + 1);
  }

  void finish(const TextColumns& c, PointSet& out) {
    if (c.has(kR)) keep_colour(colour_, "colour columns", out);
    if (c.has(kI)) {
      shift_leica(out);
      std::string why = intensity_from_numbers(intensity_, out);
      if (!why.empty()) warn(out, "intensity column ignored: " + why);
    }
  }

 private:
  // Leica PTS stores intensity as -2048..2047; shifted to 0..4095.
  void shift_leica(PointSet& out) {
    double lo = 0, hi = 0;
    for (double v : intensity_) {
      if (v != std::floor(v)) return;
      lo = std::min(lo, v), hi = std::max(hi, v);
    }
    if (!(lo < 0 && lo >= -2048 && hi <= 2047)) return;
    for (double& v : intensity_) v += 2048;
    warn(out, "intensity: Leica PTS range -2048..2047 shifted to 0..4095");
  }

  std::vector<double> intensity_, colour_;
  std::vector<std::string_view> tokens_;  // of the current line
};

}  // namespace

bool is_off_magic(std::string_view t) {
  if (starts_with(t, "ST")) t.remove_prefix(2);
  for (char optional : {'C', 'N', '4', 'n'})
    if (!t.empty() && t.front() == optional) t.remove_prefix(1);
  return t == "OFF";
}

void read_xyz(std::string_view text, const char* format, const ReadOptions& options, PointSet& out) {
  out.format = format;
  LineReader lines(text.data(), text.data() + text.size());
  std::string_view line;
  bool first = true, counted = false;
  uint64_t point_lines = 0;
  Section section;
  TextColumns columns;
  columns.attributes = options.attributes;
  TextValues values;
  while (lines.next(line)) {
    std::string_view s = trim(line);
    size_t n = lines.line_number();
    // A header line names the columns ("X,Y,Z,Intensity", CloudCompare's
    // "//X,Y,Z,R,G,B"); one without numbers that names no x y z is skipped.
    bool may_name = point_lines == 0 && !columns.named;
    if (is_comment(s)) {
      if (may_name && !s.empty()) columns.name(s, n, out);
      continue;
    }
    if (std::exchange(first, false) && is_column_header(s)) {
      if (may_name) columns.name(s, n, out);
      continue;
    }
    uint64_t count;
    if ((counted || point_lines == 0) && is_count_line(s, count)) {
      close_section(section);
      section = Section{true, count, 0, n};
      if (!counted) reserve_points(out, count, lines.remaining(), 6);
      counted = true;
      continue;
    }
    Tokens tokens(s, true);
    values.add(columns, tokens, n, out);
    ++section.seen;
    ++point_lines;
  }
  close_section(section);
  if (options.attributes) values.finish(columns, out);
}

void read_obj(std::string_view text, const ReadOptions& options, PointSet& out) {
  out.format = "obj";
  LineReader lines(text.data(), text.data() + text.size());
  std::string_view line;
  std::vector<double> colour;
  size_t first_values = 0, first_line = 0;
  while (lines.next(line)) {
    std::string_view s = trim(line);
    if (s.empty() || s.front() != 'v' || (s.size() > 1 && !is_space(s[1]))) continue;  // vn, vt, f, ...
    size_t n = lines.line_number();
    Tokens tokens(s.substr(1));
    double v[3];
    parse_xyz_columns(tokens, n, v);
    if (!options.attributes) {
      add_point(out, v[0], v[1], v[2]);  // an optional w and colours follow: ignored
      continue;
    }
    // After x y z: nothing, w, or r g b (the common extension); every v line alike.
    double rest[4];
    size_t k = parse_rest(tokens, n, rest, 4);
    if (first_line == 0) first_values = k, first_line = n;
    if (k != first_values && (k == 3 || first_values == 3))
      fail_at(n, "vertex has " + std::to_string(3 + k) + " values but the first (line " + std::to_string(first_line) +
                     ") has " + std::to_string(3 + first_values) + ": colour must be on every v line or none");
    if (k == 4) warn(out, "v lines with 4 values after x y z: ignored (colour is r g b)");
    if (add_point(out, v[0], v[1], v[2]) && k == 3) colour.insert(colour.end(), rest, rest + 3);
  }
  if (first_values == 3) keep_colour(colour, "v line colour", out);
}

void read_off(std::string_view text, const ReadOptions& options, PointSet& out) {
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
  // COFF and CNOFF: r g b [a] per vertex after x y z (and the normal), before
  // STOFF's texture coordinates.
  bool coloured = options.attributes && magic.find('C') != std::string_view::npos;
  size_t normal = magic.find('N') != std::string_view::npos ? 3 : 0;
  size_t texture = starts_with(magic, "ST") ? 2 : 0;
  std::vector<double> colour;
  AlphaCheck alpha(1);
  for (uint64_t i = 0; i < vertices; ++i) {
    if (!next_off_line(lines, line))
      fail_at(counts_line,
              "vertex count " + std::to_string(vertices) + " but file ends after " + std::to_string(i) + " vertices");
    Tokens tokens(line);
    double v[3];
    size_t n = lines.line_number();
    parse_xyz_columns(tokens, n, v);  // without colour, what follows (a normal) is ignored
    if (!coloured) {
      add_point(out, v[0], v[1], v[2]);
      continue;
    }
    double rest[9];
    size_t k = parse_rest(tokens, n, rest, normal + 4 + texture);
    size_t channels = k - std::min(k, normal + texture);
    if (channels != 3 && channels != 4)
      fail_at(n, quote(magic) + " vertex needs x y z" + (normal ? " nx ny nz" : "") + " r g b [a]" +
                     (texture ? " s t" : "") + ", found " + std::to_string(3 + k) + " values");
    if (!add_point(out, v[0], v[1], v[2])) continue;
    colour.insert(colour.end(), rest + normal, rest + normal + 3);
    if (channels == 4) alpha.see(rest[normal + 3] > 1 ? rest[normal + 3] / 255 : rest[normal + 3]);
  }
  // The faces follow; more lines than those are vertices the count leaves out.
  uint64_t faces;
  if (counts.next(t) && parse_u64(t, faces))
    for (uint64_t i = 0; next_off_line(lines, line); ++i)
      if (i == faces)
        fail_at(lines.line_number(), "more lines than the " + std::to_string(vertices) + " vertices and " +
                                         std::to_string(faces) + " faces the counts line says: is a count wrong?");
  if (!coloured) return;
  keep_colour(colour, "vertex colour", out);
  if (out.colour_bits) alpha.finish(out);
}

}  // namespace ptz::io::detail
