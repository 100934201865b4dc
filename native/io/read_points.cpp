// Loading a point file: the whole file into memory, then the reader its format
// names (io/detect.h); every failure becomes a one-line reason naming the input.
#include <cstdio>
#include <cstring>
#include <new>
#include <string>
#include <vector>

#include "io/detect.h"
#include "io/io.h"
#include "io/parse_util.h"
#include "io/read_file.h"
#include "io/readers.h"

namespace ptz::io {
namespace {

using namespace detail;

constexpr const char* kUnknownFormat =
    "unknown format: content is not PLY, LAS, PCD or OFF and the name has no known extension "
    "(.ply .pcd .las .off .obj .xyz .pts .txt .csv .asc)";

void read_any(const std::string& name, const uint8_t* data, size_t size, const ReadOptions& options, PointSet& out) {
  if (size >= 3 && std::memcmp(data, "\xEF\xBB\xBF", 3) == 0) data += 3, size -= 3;  // UTF-8 BOM from Windows editors
  std::string_view text(reinterpret_cast<const char*>(data), size);
  switch (detect_format(name, text)) {
    case Format::Ply: return read_ply(data, size, options, out);
    case Format::Pcd: return read_pcd(data, size, options, out);
    case Format::Las: return read_las(data, size, options, out);
    case Format::Off: return read_off(text, options, out);
    case Format::Obj: return read_obj(text, options, out);
    case Format::Xyz: return read_xyz(text, "xyz", options, out);
    case Format::Pts: return read_xyz(text, "pts", options, out);
    case Format::Unknown: break;
  }
  fail(kUnknownFormat);
}

// The first bytes of a point file, before the rest is read: a format must be
// recognisable from them (detect_format looks no further), and a text format must
// not hold NUL bytes, so that /dev/zero or a binary file under a text name fails at
// once instead of after a long read.
bool check_start(const std::string& name, const uint8_t* data, size_t size, std::string& error) {
  if (size >= 4 && std::memcmp(data, "\x89PTZ", 4) == 0) {
    error = "a .ptz file, not a point file (ptz decode turns it into PLY)";
    return false;
  }
  const uint8_t* text = data;
  if (size >= 3 && std::memcmp(data, "\xEF\xBB\xBF", 3) == 0) text += 3, size -= 3;
  const Format f = detect_format(name, std::string_view(reinterpret_cast<const char*>(text), size));
  if (f == Format::Unknown) {
    error = kUnknownFormat;
    return false;
  }
  if ((f == Format::Xyz || f == Format::Pts || f == Format::Obj || f == Format::Off) &&
      std::memchr(text, 0, size) != nullptr) {
    error = "binary data (a NUL byte) in what should be a text file";
    return false;
  }
  return true;
}

}  // namespace

bool read_points_from_memory(const std::string& name, const uint8_t* data, size_t size, PointSet& out,
                             std::string& error, const ReadOptions& options) {
  out = PointSet();
  error.clear();
  try {
    static const uint8_t kNothing = 0;
    if (!data) {
      if (size) fail("null data pointer");
      data = &kNothing;
    }
    read_any(name, data, size, options, out);
    std::string broken = check_attributes(out);
    if (!broken.empty()) fail("internal error: " + broken);  // a reader's bug, caught before it reaches a file
    return true;
  } catch (const ParseError& e) { error = name + ": " + e.what(); } catch (const std::bad_alloc&) {
    error = name + ": out of memory";
  } catch (const std::exception& e) { error = name + ": internal error: " + e.what(); } catch (...) {
    error = name + ": internal error";
  }
  out = PointSet();
  return false;
}

ReadFailure read_points(const std::string& path, size_t max_bytes, PointSet& out, std::string& error,
                        const ReadOptions& options) {
  out = PointSet();
  std::vector<uint8_t> bytes;
  const std::string name = path == "-" ? "stdin" : path;
  const ReadFailure r = read_whole_file(path, max_bytes, bytes, error, [&](const uint8_t* d, size_t n, std::string& e) {
    return check_start(name, d, n, e);
  });
  if (r != ReadFailure::none) return r;
  return read_points_from_memory(name, bytes.data(), bytes.size(), out, error, options) ? ReadFailure::none
                                                                                        : ReadFailure::refused;
}

bool read_points(const std::string& path, PointSet& out, std::string& error, const ReadOptions& options) {
  return read_points(path, SIZE_MAX, out, error, options) == ReadFailure::none;
}

namespace {

std::string check_attribute(const char* name, const std::vector<uint16_t>& values, int bits, size_t components,
                            size_t points) {
  if (bits == 0) return values.empty() ? "" : std::string(name) + " has values but 0 bits";
  if (bits != 8 && bits != 16) return std::string(name) + " has " + std::to_string(bits) + " bits (8 or 16)";
  if (values.size() != points * components)
    return std::string(name) + " has " + std::to_string(values.size()) + " values for " + std::to_string(points) +
           " points (" + std::to_string(components) + " per point)";
  for (size_t i = 0; i < values.size(); ++i)
    if (values[i] >> bits)
      return std::string(name) + " value " + std::to_string(values[i]) + " of point " + std::to_string(i / components) +
             " does not fit " + std::to_string(bits) + " bits";
  return "";
}

}  // namespace

std::string check_attributes(const PointSet& points) {
  if (points.xyz.size() % 3) return "xyz has " + std::to_string(points.xyz.size()) + " values, not whole points";
  std::string e = check_attribute("colour", points.colour, points.colour_bits, 3, points.size());
  return e.empty() ? check_attribute("intensity", points.intensity, points.intensity_bits, 1, points.size()) : e;
}

}  // namespace ptz::io
