#pragma once
// Which reader a point file goes to: by content where the format has a magic or a
// header (PLY, LAS, PCD, OFF), by extension where it has none (XYZ, PTS, OBJ), and by a
// look at the first line for stdin and names with no known extension.
#include <string>
#include <string_view>

namespace ptz::io::detail {

enum class Format { Unknown, Ply, Pcd, Off, Obj, Xyz, Pts, Las };

// The format of `text`, a file called `name` (used for its extension only).
Format detect_format(const std::string& name, std::string_view text);

}  // namespace ptz::io::detail
