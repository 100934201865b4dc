// The PLY writer: binary little-endian, vertex x, y, z, as float where that loses
// nothing the caller cares about, else as double; then, when given, red green
// blue and intensity as uchar (8 bits) or ushort (16 bits).  Into memory only: files are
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

const char* uint_type(int bits) { return bits == 8 ? "uchar" : "ushort"; }

std::string ply_header(size_t count, bool as_float, const PlyAttributes& a) {
  std::string type = as_float ? "float" : "double";
  std::string h = "ply\nformat binary_little_endian 1.0\ncomment written by ptz\nelement vertex " +
                  std::to_string(count) + "\nproperty " + type + " x\nproperty " + type + " y\nproperty " + type +
                  " z\n";
  if (a.colour_bits)
    for (const char* c : {"red", "green", "blue"})
      h += std::string("property ") + uint_type(a.colour_bits) + " " + c + "\n";
  if (a.intensity_bits) h += std::string("property ") + uint_type(a.intensity_bits) + " intensity\n";
  return h + "end_header\n";
}

// Appends `n` values of `bits` bits each at `p`; returns the end.
uint8_t* put_values(uint8_t* p, const uint16_t* v, size_t n, int bits) {
  for (size_t i = 0; i < n; ++i, p += bits / 8) store_le(p, v[i], bits / 8);
  return p;
}

void encode_points(const double* xyz, size_t count, bool as_float, const PlyAttributes& a, uint8_t* out) {
  for (size_t i = 0; i < count; ++i) {
    for (int k = 0; k < 3; ++k) {
      double v = xyz[3 * i + k];
      if (as_float) {
        float f = static_cast<float>(v);  // in range: ply_fits_float checked
        uint32_t bits;
        std::memcpy(&bits, &f, 4);
        store_le(out, bits, 4);
        out += 4;
      } else {
        uint64_t bits;
        std::memcpy(&bits, &v, 8);
        store_le(out, bits, 8);
        out += 8;
      }
    }
    if (a.colour_bits) out = put_values(out, a.colour + 3 * i, 3, a.colour_bits);
    if (a.intensity_bits) out = put_values(out, a.intensity + i, 1, a.intensity_bits);
  }
}

std::string check(const char* name, const uint16_t* v, int bits, size_t n) {
  if (bits == 0) return "";
  if (bits != 8 && bits != 16) return std::string(name) + " bits " + std::to_string(bits) + " (0, 8 or 16)";
  if (!v && n) return std::string(name) + " values missing";
  for (size_t i = 0; i < n; ++i)
    if (v[i] >> bits)
      return std::string(name) + " value " + std::to_string(v[i]) + " does not fit " + std::to_string(bits) + " bits";
  return "";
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
  std::string unused;
  write_ply_to_memory(xyz, count, tolerance, PlyAttributes(), out, unused);
}

bool write_ply_to_memory(const double* xyz, size_t count, double tolerance, const PlyAttributes& attributes,
                         std::vector<uint8_t>& out, std::string& error) {
  out.clear();
  error = check("colour", attributes.colour, attributes.colour_bits, 3 * count);
  if (error.empty()) error = check("intensity", attributes.intensity, attributes.intensity_bits, count);
  if (!error.empty()) return false;
  bool as_float = ply_fits_float(xyz, count, tolerance);
  std::string header = ply_header(count, as_float, attributes);
  size_t per_point =
      (as_float ? 12 : 24) + 3 * size_t(attributes.colour_bits / 8) + size_t(attributes.intensity_bits / 8);
  out.assign(header.begin(), header.end());
  out.resize(header.size() + count * per_point);
  encode_points(xyz, count, as_float, attributes, out.data() + header.size());
  return true;
}

}  // namespace ptz::io
