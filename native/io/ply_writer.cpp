// The PLY writer: binary little-endian, vertex x, y, z, as float where that loses
// nothing the caller cares about, else as double.  Into memory only: files are
// written whole through io/atomic_file.h.
#include <cfloat>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "io/io.h"

namespace ptz::io {
namespace {

void store_le(uint8_t* p, uint64_t bits, int bytes) {
  for (int i = 0; i < bytes; ++i) p[i] = static_cast<uint8_t>(bits >> (8 * i));
}

size_t bytes_per_point(bool as_float) { return as_float ? 12 : 24; }

void encode_points(const double* xyz, size_t count, bool as_float, uint8_t* out) {
  for (size_t i = 0; i < count * 3; ++i) {
    if (as_float) {
      float f = static_cast<float>(xyz[i]);  // in range: ply_fits_float checked
      uint32_t bits;
      std::memcpy(&bits, &f, 4);
      store_le(out + 4 * i, bits, 4);
    } else {
      uint64_t bits;
      std::memcpy(&bits, &xyz[i], 8);
      store_le(out + 8 * i, bits, 8);
    }
  }
}

std::string ply_header(size_t count, bool as_float) {
  std::string type = as_float ? "float" : "double";
  return "ply\nformat binary_little_endian 1.0\ncomment written by ptz\nelement vertex " + std::to_string(count) +
         "\nproperty " + type + " x\nproperty " + type + " y\nproperty " + type + " z\nend_header\n";
}

}  // namespace

bool ply_fits_float(const double* xyz, size_t count, double tolerance) {
  for (size_t i = 0; i < count * 3; ++i) {
    double v = xyz[i];
    if (!(std::fabs(v) <= FLT_MAX)) return false;  // also NaN/inf; out-of-range float casts are undefined
    if (!(std::fabs(static_cast<double>(static_cast<float>(v)) - v) <= tolerance)) return false;
  }
  return true;
}

void write_ply_to_memory(const double* xyz, size_t count, double tolerance, std::vector<uint8_t>& out) {
  bool as_float = ply_fits_float(xyz, count, tolerance);
  std::string header = ply_header(count, as_float);
  out.assign(header.begin(), header.end());
  out.resize(header.size() + count * bytes_per_point(as_float));
  encode_points(xyz, count, as_float, out.data() + header.size());
}

}  // namespace ptz::io
