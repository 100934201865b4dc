#pragma once
// Readers and writer for the point formats laser and depth scans come in.
// Every reader returns false with a one-line reason for malformed input; no
// exception escapes these functions.
#include <cstdint>
#include <string>
#include <vector>

#include "io/read_file.h"

namespace ptz::io {

// The valid points of a file and their attributes.  Each attribute is a flat
// array of `components` values per point, aligned with xyz (point i's values
// start at i * components), with its bit depth beside it: 8 or 16, or 0 when the
// file has none (the array is then empty).  Every value is below 2^bits.  Points
// dropped for a NaN or infinite coordinate drop their attributes too.  Further
// kinds (normals, classification) follow the same pattern.
struct PointSet {
  std::vector<double> xyz;          // interleaved x,y,z of the valid points
  std::vector<uint16_t> colour;     // interleaved R,G,B; sRGB as the file stores it
  int colour_bits = 0;              // 8 or 16; 0 = no colour
  std::vector<uint16_t> intensity;  // one value per point
  int intensity_bits = 0;           // 8 or 16; 0 = no intensity
  uint64_t dropped = 0;             // points dropped because a coordinate was NaN or infinite
  std::string format;               // "ply-ascii", "ply-binary_little_endian", "ply-binary_big_endian",
                                    // "pcd-ascii", "pcd-binary", "pcd-binary_compressed",
                                    // "xyz", "pts", "obj", "off", "las-1.0" ... "las-1.4"
  // What the reader converted or left out, one line each, each said once (e.g.
  // "alpha ignored: 12 points are not opaque"); for the caller to print.
  std::vector<std::string> warnings;
  size_t size() const { return xyz.size() / 3; }
};

struct ReadOptions {
  // False reads positions only: attributes are neither kept nor checked, so a
  // file whose colour is malformed still gives its points (`--geometry-only`).
  bool attributes = true;
};

// Reads the vertices of a point file.  Format by content sniffing first (PLY magic 'ply', LAS
// signature 'LASF', PCD header with '# .PCD' or 'VERSION'/'FIELDS' lines, 'OFF'/'COFF'/'NOFF' first
// token), then by extension (.xyz .pts .txt .csv .asc .obj .off .ply .pcd .las .laz); a name with no
// known extension whose text looks like OBJ or like columns of numbers is read as such.  Which
// attributes each format gives is in docs/cli.md ("Input formats and attributes").  Returns false
// with a one-line reason in `error` (e.g. "bunny.ply: line 12: vertex count 35947 but file ends
// after 100 vertices").
bool read_points(const std::string& path, PointSet& out, std::string& error, const ReadOptions& options = {});

// The same with a cap on the file's bytes ("-": standard input), and the kind of
// failure: io (the file cannot be read), too_large (past the cap, io/read_file.h),
// refused (not a point file, or a malformed one).  A file whose first 4096 bytes
// name no format, are a .ptz file or put NUL bytes in a text format is refused
// before the rest is read.
ReadFailure read_points(const std::string& path, size_t max_bytes, PointSet& out, std::string& error,
                        const ReadOptions& options = {});

// Same from memory (for tests and for stdin): `name` is used for messages and extension fallback.
bool read_points_from_memory(const std::string& name, const uint8_t* data, size_t size, PointSet& out,
                             std::string& error, const ReadOptions& options = {});

// "" when the attributes of `points` keep the promises above (array sizes agree with the point
// count, bits 0, 8 or 16, values below 2^bits), else what breaks them, e.g. "colour has 9 values
// for 4 points (3 per point)".  For point sets built by hand before they reach the encoder.
std::string check_attributes(const PointSet& points);

// Optional per-point attributes for write_ply_to_memory, laid out as in PointSet.
struct PlyAttributes {
  const uint16_t* colour = nullptr;     // 3 per point; written as uchar red green blue (8 bits) or ushort (16)
  int colour_bits = 0;                  // 0 = none
  const uint16_t* intensity = nullptr;  // 1 per point; written as uchar (8 bits) or ushort (16) intensity
  int intensity_bits = 0;               // 0 = none
};

// Writes binary little-endian PLY with vertex x,y,z into `out` (replacing its contents; throws
// std::bad_alloc only if the buffer cannot be allocated).  Uses float properties when every point
// survives the float round trip to within `tolerance` (absolute, per coordinate), else double.
// Write the buffer to a file with io/atomic_file.h.
void write_ply_to_memory(const double* xyz, size_t count, double tolerance, std::vector<uint8_t>& out);

// The same with attributes after x,y,z (without any, the bytes are those of the overload above).
// Returns false, leaving `out` empty, with the reason in `error` when a bit depth is not 0, 8 or 16,
// an array is missing, or a value does not fit its bits.
bool write_ply_to_memory(const double* xyz, size_t count, double tolerance, const PlyAttributes& attributes,
                         std::vector<uint8_t>& out, std::string& error);

// True when write_ply_to_memory would store these points as float (every coordinate within `tolerance`
// of its float rounding).
bool ply_fits_float(const double* xyz, size_t count, double tolerance);

}  // namespace ptz::io
