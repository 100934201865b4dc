// Loading a point file: the whole file into memory, then the reader its format
// names (io/detect.h); every failure becomes a one-line reason naming the input.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "io/detect.h"
#include "io/io.h"
#include "io/parse_util.h"
#include "io/readers.h"

namespace ptz::io {
namespace {

using namespace detail;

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
  fail(
      "unknown format: content is not PLY, LAS, PCD or OFF and the name has no known extension "
      "(.ply .pcd .las .off .obj .xyz .pts .txt .csv .asc)");
}

using File = std::unique_ptr<FILE, int (*)(FILE*)>;

// One fread for a regular file (its size is known); a loop for pipes and
// devices, and for a file that grew since it was measured.
bool load_file(const std::string& path, std::vector<uint8_t>& bytes, std::string& error) {
  std::error_code ec;
  auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    error = path + ": " + (ec ? ec.message() : std::string("no such file"));
    return false;
  }
  if (std::filesystem::is_directory(status)) {
    error = path + ": is a directory";
    return false;
  }
  File f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) {
    error = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  size_t expected = 0;
  if (std::filesystem::is_regular_file(status)) {
    uintmax_t s = std::filesystem::file_size(path, ec);
    if (!ec) expected = static_cast<size_t>(s);
  }
  bytes.resize(expected);
  size_t got = expected ? std::fread(bytes.data(), 1, expected, f.get()) : 0;
  bytes.resize(got);
  constexpr size_t kChunk = size_t(1) << 20;
  for (bool more = got == expected; more;) {
    size_t old = bytes.size();
    bytes.resize(old + kChunk);
    size_t n = std::fread(bytes.data() + old, 1, kChunk, f.get());
    bytes.resize(old + n);
    more = n == kChunk;
  }
  if (std::ferror(f.get())) {
    error = path + ": read error: " + std::strerror(errno);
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

bool read_points(const std::string& path, PointSet& out, std::string& error, const ReadOptions& options) {
  out = PointSet();
  error.clear();
  std::vector<uint8_t> bytes;
  try {
    if (!load_file(path, bytes, error)) return false;
  } catch (const std::exception& e) {  // bad_alloc on a file larger than memory, filesystem errors
    error = path + ": cannot read: " + e.what();
    return false;
  }
  return read_points_from_memory(path, bytes.data(), bytes.size(), out, error, options);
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
