// libFuzzer target for the point-file readers of the ptz tool (native/io), the
// other input a user hands us besides .ptz files.  Build and run: scripts/fuzz.sh.
//
// The first byte of an input picks the file name the reader sees (its extension
// is the fallback when sniffing finds no format), the rest is the file.  What the
// readers promise in native/io/io.h is checked, and a broken promise is a crash
// (__builtin_trap), so that libFuzzer keeps the input:
//   * a read that succeeds gives whole x,y,z triples, all finite (NaN and infinite
//     points are dropped and counted), and names the format it read;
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

#include "io/io.h"

namespace {

[[noreturn]] void fail() { __builtin_trap(); }

// Every extension the readers know, and names without one (content sniffing only).
// make_corpus.cpp's ReaderName numbers its seeds in this order.
const char* const kNames[] = {"in.ply", "in.pcd", "in.xyz", "in.pts", "in.txt", "in.csv",
                              "in.asc", "in.obj", "in.off", "in",     "in.bin", "-"};
constexpr size_t kNameCount = sizeof(kNames) / sizeof(kNames[0]);

bool starts_with(const std::string& s, const std::string& prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string name = kNames[data[0] % kNameCount];
  ptz::io::PointSet points;
  std::string error;
  const bool ok = ptz::io::read_points_from_memory(name, data + 1, size - 1, points, error);
  if (ok) {
    if (points.xyz.size() % 3 != 0 || points.format.empty()) fail();
    for (double v : points.xyz)
      if (!std::isfinite(v)) fail();
  } else {
    if (!points.xyz.empty() || points.dropped != 0) fail();
    if (!starts_with(error, name + ": ") || error.size() == name.size() + 2) fail();
    if (error.find('\n') != std::string::npos) fail();
    if (error.find("internal error") != std::string::npos || error.find("out of memory") != std::string::npos) fail();
  }
  return 0;
}
