#pragma once
// Whole-file writes that never leave a truncated file or clobber a good one: the
// one writer of every output file, the tool's and the tests' alike.
#include <cstddef>
#include <cstdint>
#include <string>

namespace ptz::io {

// Writes `size` bytes to `path` through a temporary file beside it (NAME.tmp.XXXXXX,
// or a short hidden name in the same folder when NAME is too long to take the
// suffix), flushed to disk and then renamed into place.  The file gets the
// permissions of the file it replaces, else those of a new file (0666 less the
// umask).  False with a one-line reason naming `path`; the temporary is removed.
bool write_file_atomic(const std::string& path, const uint8_t* data, size_t size, std::string& error);

// Makes SIGINT, SIGTERM, SIGHUP and SIGPIPE remove the temporaries being written
// before the signal takes its default action.
void remove_temporaries_on_signals();

}  // namespace ptz::io
