#pragma once
// Internal entry points of the format readers.  Each fills `out` (xyz, dropped,
// format, and the attributes unless options.attributes is false) and throws detail::ParseError with a message that does
// not yet name the input; read_points.cpp catches it and adds the name.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "io/io.h"

namespace ptz::io::detail {

void read_ply(const uint8_t* data, size_t size, const ReadOptions& options, PointSet& out);
void read_pcd(const uint8_t* data, size_t size, const ReadOptions& options, PointSet& out);
void read_las(const uint8_t* data, size_t size, const ReadOptions& options, PointSet& out);
// `format` is "xyz" or "pts"; both accept an optional leading point-count line.
void read_xyz(std::string_view text, const char* format, const ReadOptions& options, PointSet& out);
void read_obj(std::string_view text, const ReadOptions& options, PointSet& out);
void read_off(std::string_view text, const ReadOptions& options, PointSet& out);

// Recognises the OFF family magic ([ST][C][N][4][n]OFF), including the
// variants read_off rejects, so the user gets a clear "not supported" message.
bool is_off_magic(std::string_view token);

}  // namespace ptz::io::detail
