#pragma once
// Whole-file writes that never leave a truncated file or clobber a good one: the
// one writer of every output file, the tool's and the tests' alike.
#include <cstddef>
#include <cstdint>
#include <string>

namespace ptz::io {

// What an output path names now, links followed: nothing yet, a regular file (which
// a write replaces), a character device or a FIFO (which a write streams into), a
// folder, a link to nothing, or something else (a block device, a socket: refused).
enum class OutputKind { none, file, stream, directory, dangling, other };
OutputKind output_kind(const std::string& path);

// Writes `size` bytes to `path` through a temporary file beside it (NAME.tmp.XXXXXX,
// or a short hidden name in the same folder when NAME is too long to take the
// suffix), flushed to disk and then renamed into place.  The file gets the
// permissions of the file it replaces, else those of a new file (0666 less the
// umask).  A symbolic link is followed: its target is replaced that way and the
// link kept (a link to nothing is refused).  A character device or a FIFO is
// written in place (a terminal refused); a folder, a block device or a socket is
// refused.  False with a one-line reason naming `path`; the temporary is removed.
bool write_file_atomic(const std::string& path, const uint8_t* data, size_t size, std::string& error);

// Makes SIGINT, SIGTERM, SIGHUP and SIGPIPE remove the temporaries being written
// before the signal takes its default action; a signal the process inherited as
// ignored (nohup, trap '' PIPE) stays ignored.
void remove_temporaries_on_signals();

}  // namespace ptz::io
