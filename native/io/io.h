#pragma once
// Readers and writer for the point formats laser and depth scans come in.
// Every reader returns false with a one-line reason for malformed input; no
// exception escapes these functions.
#include <cstdint>
#include <string>
#include <vector>

namespace ptz::io {

struct PointSet {
  std::vector<double> xyz;  // interleaved x,y,z of the valid points
  uint64_t dropped = 0;     // points dropped because a coordinate was NaN or infinite
  std::string format;       // "ply-ascii", "ply-binary_little_endian", "ply-binary_big_endian",
                            // "pcd-ascii", "pcd-binary", "pcd-binary_compressed",
                            // "xyz", "pts", "obj", "off"
  size_t size() const { return xyz.size() / 3; }
};

// Reads the vertices of a point file.  Format by content sniffing first (PLY magic 'ply', PCD header
// with '# .PCD' or 'VERSION'/'FIELDS' lines, 'OFF'/'COFF'/'NOFF' first token), then by extension
// (.xyz .pts .txt .csv .asc .obj .off .ply .pcd); a name with no known extension whose text looks
// like OBJ or like columns of numbers is read as such.  Returns false with a one-line reason in
// `error` (e.g. "bunny.ply: line 12: vertex count 35947 but file ends after 100 vertices").
bool read_points(const std::string& path, PointSet& out, std::string& error);

// Same from memory (for tests and for stdin): `name` is used for messages and extension fallback.
bool read_points_from_memory(const std::string& name, const uint8_t* data, size_t size, PointSet& out,
                             std::string& error);

// Writes binary little-endian PLY with vertex x,y,z into `out` (replacing its contents; throws
// std::bad_alloc only if the buffer cannot be allocated).  Uses float properties when every point
// survives the float round trip to within `tolerance` (absolute, per coordinate), else double.
// Write the buffer to a file with io/atomic_file.h.
void write_ply_to_memory(const double* xyz, size_t count, double tolerance, std::vector<uint8_t>& out);

// True when write_ply_to_memory would store these points as float (every coordinate within `tolerance`
// of its float rounding).
bool ply_fits_float(const double* xyz, size_t count, double tolerance);

}  // namespace ptz::io
