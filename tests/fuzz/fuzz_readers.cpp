// libFuzzer target for the point-file readers of the ptz tool (native/io), the
// other input a user hands us besides .ptz files.  Build and run: scripts/fuzz.sh.
//
// The first byte of an input picks the file name the reader sees (its extension
// is the fallback when sniffing finds no format), the rest is the file.  What the
// readers promise in native/io/io.h is checked, and a broken promise is a crash
// (__builtin_trap), so that libFuzzer keeps the input:
//   * a read that succeeds gives whole x,y,z triples, all finite (NaN and infinite
//     points are dropped and counted), and names the format it read;
//   * its attributes are aligned with the points (3 colour values and 1 intensity
//     per point, or none), of 8 or 16 bits (0 with an empty array), every value
//     below 2^bits, and its warnings are single lines, none twice;
//   * the same bytes read for geometry only give the same points, and no
//     attributes (when attributes make the full read fail, the geometry-only read
//     may still succeed);
//   * a read that fails gives one line that starts with the file name, and leaves
//     no points behind;
//   * nothing escapes as an "internal error" (an exception the parsers did not
//     mean to throw, say from a standard library call) or runs out of memory: a
//     file of at most -max_len bytes never justifies a large allocation, whatever
//     counts its header claims (libFuzzer's -malloc_limit_mb catches those).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "io/io.h"

namespace {

[[noreturn]] void fail() { __builtin_trap(); }

// Every extension the readers know, and names without one (content sniffing only).
// make_corpus.cpp's ReaderName numbers its seeds in this order.
const char* const kNames[] = {"in.ply", "in.pcd", "in.xyz", "in.pts", "in.txt", "in.csv", "in.asc",
                              "in.obj", "in.off", "in",     "in.bin", "-",      "in.las", "in.laz"};
constexpr size_t kNameCount = sizeof(kNames) / sizeof(kNames[0]);

bool starts_with(const std::string& s, const std::string& prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

void check_attribute(const std::vector<uint16_t>& values, int bits, size_t per_point, size_t points) {
  if (bits == 0) {
    if (!values.empty()) fail();
    return;
  }
  if ((bits != 8 && bits != 16) || values.size() != per_point * points) fail();
  for (uint16_t v : values)
    if (v >> bits) fail();
}

void check_success(const ptz::io::PointSet& points) {
  if (points.xyz.size() % 3 != 0 || points.format.empty()) fail();
  for (double v : points.xyz)
    if (!std::isfinite(v)) fail();
  check_attribute(points.colour, points.colour_bits, 3, points.size());
  check_attribute(points.intensity, points.intensity_bits, 1, points.size());
  for (size_t i = 0; i < points.warnings.size(); ++i) {
    const std::string& w = points.warnings[i];
    if (w.empty() || w.find('\n') != std::string::npos) fail();
    for (size_t j = 0; j < i; ++j)
      if (points.warnings[j] == w) fail();
  }
}

void check_failure(const ptz::io::PointSet& points, const std::string& name, const std::string& error) {
  if (!points.xyz.empty() || points.dropped != 0 || !points.colour.empty() || !points.intensity.empty()) fail();
  if (!starts_with(error, name + ": ") || error.size() == name.size() + 2) fail();
  if (error.find('\n') != std::string::npos) fail();
  if (error.find("internal error") != std::string::npos || error.find("out of memory") != std::string::npos) fail();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string name = kNames[data[0] % kNameCount];
  ptz::io::PointSet points;
  std::string error;
  const bool ok = ptz::io::read_points_from_memory(name, data + 1, size - 1, points, error);
  if (ok)
    check_success(points);
  else
    check_failure(points, name, error);
  ptz::io::PointSet geometry;
  ptz::io::ReadOptions options;
  options.attributes = false;
  const bool geometry_ok = ptz::io::read_points_from_memory(name, data + 1, size - 1, geometry, error, options);
  if (geometry_ok) {
    check_success(geometry);
    if (geometry.colour_bits || geometry.intensity_bits) fail();
  } else {
    check_failure(geometry, name, error);
  }
  if (ok && (!geometry_ok || geometry.xyz != points.xyz || geometry.dropped != points.dropped)) fail();
  return 0;
}
