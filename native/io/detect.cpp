// Format detection: content first, since a scan's extension is often wrong or
// missing (".txt" for XYZ, ".ply" renamed from ".pcd"), then the extension.
#include "io/detect.h"

#include "io/parse_util.h"
#include "io/readers.h"

namespace ptz::io::detail {
namespace {

// Headers are small: a binary body need not be scanned.
constexpr size_t kHeadBytes = 4096;

// First line that is neither blank nor a '#' comment.
std::string_view first_content_line(std::string_view text) {
  LineReader lines(text.data(), text.data() + text.size());
  std::string_view line;
  while (lines.next(line)) {
    line = trim(line);
    if (!line.empty() && line.front() != '#') return line;
  }
  return {};
}

std::string_view first_token(std::string_view line, bool commas = false) {
  Tokens tokens(line, commas);
  std::string_view t;
  return tokens.next(t) ? t : std::string_view();
}

bool looks_like_pcd(std::string_view head) {
  LineReader lines(head.data(), head.data() + head.size());
  std::string_view line;
  while (lines.next(line)) {
    line = trim(line);
    if (starts_with(line, "# .PCD")) return true;
    if (line.empty() || line.front() == '#') continue;
    std::string_view kw = first_token(line);
    return kw == "VERSION" || kw == "FIELDS";
  }
  return false;
}

Format from_content(std::string_view text) {
  std::string_view head = text.substr(0, kHeadBytes);
  LineReader lines(head.data(), head.data() + head.size());
  std::string_view line;
  if (lines.next(line) && trim(line) == "ply") return Format::Ply;
  if (starts_with(text, "LASF")) return Format::Las;
  if (looks_like_pcd(head)) return Format::Pcd;
  if (is_off_magic(first_token(first_content_line(head)))) return Format::Off;
  return Format::Unknown;
}

Format from_extension(const std::string& name) {
  size_t slash = name.find_last_of("/\\");
  std::string base = name.substr(slash == std::string::npos ? 0 : slash + 1);
  size_t dot = base.rfind('.');
  if (dot == std::string::npos) return Format::Unknown;
  std::string ext = lower(std::string_view(base).substr(dot + 1));
  if (ext == "ply") return Format::Ply;
  if (ext == "pcd") return Format::Pcd;
  if (ext == "las" || ext == "laz") return Format::Las;
  if (ext == "off") return Format::Off;
  if (ext == "obj") return Format::Obj;
  if (ext == "pts") return Format::Pts;
  if (ext == "xyz" || ext == "txt" || ext == "csv" || ext == "asc") return Format::Xyz;
  return Format::Unknown;
}

// Last resort for stdin and extension-less names: OBJ keywords, or a first
// line that starts with a number.
Format from_first_line(std::string_view text) {
  std::string_view line = first_content_line(text.substr(0, kHeadBytes));
  std::string_view kw = first_token(line);
  for (const char* obj : {"v", "vn", "vt", "vp", "f", "o", "g", "s", "l", "mtllib", "usemtl"})
    if (kw == obj) return Format::Obj;
  double v;
  if (parse_double(first_token(line, true), v)) return Format::Xyz;
  return Format::Unknown;
}

}  // namespace

Format detect_format(const std::string& name, std::string_view text) {
  Format f = from_content(text);
  if (f == Format::Unknown) f = from_extension(name);
  if (f == Format::Unknown) f = from_first_line(text);
  return f;
}

}  // namespace ptz::io::detail
