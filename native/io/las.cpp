// LAS reader: ASPRS LAS 1.0 to 1.4, point data formats 0 to 10, uncompressed.
// Coordinates are the records' int32 X, Y, Z times the header's scale plus its
// offset; intensity and (formats 2, 3, 5, 7, 8, 10) RGB are kept.  Variable
// length records, extra bytes, waveform packets and extended VLRs are skipped:
// the header's offset and record length say where each point is.  Written by
// hand: bookworm packages neither PDAL (heavy in any case) nor the deprecated
// liblas, and what is read here is one fixed header and fixed-size records.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "io/attributes.h"
#include "io/parse_util.h"
#include "io/readers.h"

namespace ptz::io::detail {
namespace {

constexpr size_t kHeader10 = 227;  // LAS 1.0-1.2 header size; 1.3 adds 8 bytes, 1.4 another 140

// Bytes each point format needs, and where its RGB starts (0: the format has none).
struct PointFormat {
  uint16_t size, rgb;
};
constexpr PointFormat kFormats[] = {{20, 0}, {28, 0},  {26, 20}, {34, 28}, {57, 0}, {63, 28},
                                    {30, 0}, {36, 30}, {38, 30}, {59, 0},  {67, 30}};
constexpr int kFormatCount = sizeof(kFormats) / sizeof(kFormats[0]);

uint64_t le(const uint8_t* p, int bytes) {
  uint64_t v = 0;
  for (int i = bytes; i-- > 0;) v = (v << 8) | p[i];
  return v;
}

double f64(const uint8_t* p) {
  uint64_t bits = le(p, 8);
  double d;
  std::memcpy(&d, &bits, 8);
  return d;
}

int32_t i32(const uint8_t* p) { return static_cast<int32_t>(static_cast<uint32_t>(le(p, 4))); }

struct LasHeader {
  int major = 0, minor = 0;
  uint64_t header_size = 0, offset = 0, record_length = 0, points = 0;
  int format = 0;
  double scale[3] = {}, origin[3] = {};
};

[[noreturn]] void fail_compressed(int format_byte) {
  char hex[8];
  std::snprintf(hex, sizeof hex, "0x%02x", format_byte);
  fail(std::string("compressed LAS (LAZ: point format byte ") + hex +
       "); ptz reads uncompressed LAS: decompress it first, e.g. `laszip -i in.laz -o out.las` or "
       "`pdal translate in.laz out.las`");
}

uint64_t point_count(const uint8_t* data, const LasHeader& h) {
  uint64_t legacy = le(data + 107, 4);
  if (h.minor < 4) return legacy;
  uint64_t wide = le(data + 247, 8);
  if (legacy != 0 && wide != legacy)
    fail("header point counts disagree: " + std::to_string(legacy) + " (legacy) and " + std::to_string(wide) +
         " (64-bit)");
  return wide ? wide : legacy;
}

void check_scale(const LasHeader& h) {
  static const char kAxis[] = "XYZ";
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(h.scale[a]) || h.scale[a] == 0)
      fail(std::string("header's ") + kAxis[a] + " scale " + format_number(h.scale[a]) +
           " is not a finite non-zero number");
    if (!std::isfinite(h.origin[a]))
      fail(std::string("header's ") + kAxis[a] + " offset " + format_number(h.origin[a]) + " is not finite");
  }
}

LasHeader parse_header(const uint8_t* data, size_t size) {
  if (size < 4 || std::memcmp(data, "LASF", 4) != 0) fail("not a LAS file: no 'LASF' signature");
  if (size < kHeader10) fail("truncated LAS header: " + std::to_string(size) + " bytes, at least 227 needed");
  LasHeader h;
  h.major = data[24], h.minor = data[25];
  if (h.major != 1 || h.minor > 4)
    fail("LAS version " + std::to_string(h.major) + "." + std::to_string(h.minor) + " is not supported (1.0 to 1.4)");
  int format_byte = data[104];
  if (format_byte & 0xC0) fail_compressed(format_byte);  // LASzip sets bit 7 (and once bit 6)
  h.header_size = le(data + 94, 2);
  uint64_t needed = h.minor >= 4 ? 375 : h.minor == 3 ? 235 : kHeader10;
  if (h.header_size < needed)
    fail("header size " + std::to_string(h.header_size) + " is smaller than the " + std::to_string(needed) +
         " bytes of a LAS 1." + std::to_string(h.minor) + " header");
  if (h.header_size > size || size < needed)
    fail("truncated LAS header: " + std::to_string(size) + " bytes, header size " + std::to_string(h.header_size));
  h.offset = le(data + 96, 4);
  if (h.offset < h.header_size)
    fail("offset to point data " + std::to_string(h.offset) + " is inside the " + std::to_string(h.header_size) +
         "-byte header");
  if (h.offset > size)
    fail("offset to point data " + std::to_string(h.offset) + " is past the end of the file (" + std::to_string(size) +
         " bytes)");
  h.format = format_byte;
  if (h.format >= kFormatCount) fail("point data format " + std::to_string(h.format) + " is not defined (0 to 10)");
  h.record_length = le(data + 105, 2);
  if (h.record_length < kFormats[h.format].size)
    fail("point record length " + std::to_string(h.record_length) + " is shorter than the " +
         std::to_string(kFormats[h.format].size) + " bytes of point format " + std::to_string(h.format));
  h.points = point_count(data, h);
  for (int a = 0; a < 3; ++a) h.scale[a] = f64(data + 131 + 8 * a), h.origin[a] = f64(data + 155 + 8 * a);
  check_scale(h);
  uint64_t available = size - h.offset;
  if (h.points > available / h.record_length)
    fail("header claims " + std::to_string(h.points) + " points of " + std::to_string(h.record_length) + " bytes but " +
         std::to_string(available) + " bytes follow the offset to point data (room for " +
         std::to_string(available / h.record_length) + ")");
  return h;
}

bool all_zero(const std::vector<uint16_t>& v) {
  for (uint16_t x : v)
    if (x) return false;
  return true;
}

bool all_multiples(const std::vector<uint16_t>& v, unsigned m) {
  for (uint16_t x : v)
    if (x % m) return false;
  return true;
}

// LAS colour is 16-bit by the specification, but most writers store 8-bit
// colour: as it is (all values below 256), or scaled by 256 or 257.  Those are
// kept as the 8-bit values they are; anything else stays 16-bit.
void settle_colour(PointSet& out) {
  if (out.colour.empty()) return;
  if (all_zero(out.colour)) {
    out.colour.clear();
    warn(out, "colour is 0 for every point: not kept");
    return;
  }
  out.colour_bits = bits_for(out.colour);
  if (out.colour_bits == 8) return;
  for (unsigned m : {256u, 257u}) {
    if (!all_multiples(out.colour, m)) continue;
    for (uint16_t& c : out.colour) c = static_cast<uint16_t>(c / m);
    out.colour_bits = 8;
    warn(out, "colour: 16-bit values are 8-bit values times " + std::to_string(m) + ": stored as 8-bit");
    return;
  }
}

// Every format has an intensity field, whether or not the scanner measured it.
void settle_intensity(PointSet& out) {
  if (out.intensity.empty()) return;
  if (all_zero(out.intensity)) {
    out.intensity.clear();
    warn(out, "intensity is 0 for every point: not kept");
    return;
  }
  out.intensity_bits = bits_for(out.intensity);
}

}  // namespace

void read_las(const uint8_t* data, size_t size, const ReadOptions& options, PointSet& out) {
  LasHeader h = parse_header(data, size);
  out.format = "las-1." + std::to_string(h.minor);
  const size_t n = static_cast<size_t>(h.points);  // fits the file: checked
  const uint16_t rgb = options.attributes ? kFormats[h.format].rgb : 0;
  out.xyz.reserve(n * 3);
  if (options.attributes) out.intensity.reserve(n);
  if (rgb) out.colour.reserve(n * 3);
  const uint8_t* p = data + h.offset;
  for (size_t i = 0; i < n; ++i, p += h.record_length) {
    double x = i32(p) * h.scale[0] + h.origin[0];
    double y = i32(p + 4) * h.scale[1] + h.origin[1];
    double z = i32(p + 8) * h.scale[2] + h.origin[2];
    if (!add_point(out, x, y, z) || !options.attributes) continue;
    out.intensity.push_back(static_cast<uint16_t>(le(p + 12, 2)));
    for (int c = 0; c < 3 && rgb; ++c) out.colour.push_back(static_cast<uint16_t>(le(p + rgb + 2 * c, 2)));
  }
  settle_intensity(out);
  settle_colour(out);
}

}  // namespace ptz::io::detail
