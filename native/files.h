// File helpers of the command line tool: whole-file reads and atomic writes.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "io/atomic_file.h"

namespace ptz::cli {

// Exit codes (documented in README.md).
enum Exit : int { kOk = 0, kUsage = 1, kBadInput = 2, kIoError = 3 };

// Reads a whole .ptz file ("-" = standard input) of at most max_bytes (a stream:
// half, io/read_file.h).  kOk; kIoError when it cannot be read; kBadInput when it is
// larger or does not start with the .ptz magic (found before the rest is read).
int read_ptz_file(const std::string& path, size_t max_bytes, std::vector<uint8_t>& out, std::string& error);

// Writes through io::write_file_atomic, so a failed or interrupted run never leaves a
// truncated file or clobbers a good one.  "-" writes to standard output (refused when
// it is a terminal).
bool write_file_atomic(const std::string& path, const std::vector<uint8_t>& data, std::string& error);

// Whether binary output to standard output ("-") must be refused because it is a
// terminal; says so on stderr.  Commands ask before doing any work.
bool refuse_binary_on_terminal();

// Why writing `path` is refused before any work ("" if it is not): the file exists
// and -f was not given, or it is a folder, a block device or a socket.  "" (no
// output), "-" (standard output), a character device and a FIFO never are: they
// are written into, not replaced.
std::string would_clobber(const std::string& path, bool force);

// Why the outputs cannot be written ("" if they can): one is the same file as an
// input (the same device and inode, under any name or link; "-" as standard input
// or output), which writing would replace while it is read.
std::string output_is_input(const std::vector<std::string>& inputs, const std::vector<std::string>& outputs);

// Flushes standard output: false, with why, when what was printed did not all get
// there (a full disk, /dev/full, a closed pipe), which is exit 3.
bool flush_standard_output(std::string& error);

// Why `path` cannot be read as an input file ("" if it can): missing, a directory,
// no permission.  Checked before reading so that such a file is an I/O error (exit 3).
std::string unreadable(const std::string& path);

// The same file under any spelling ("./a.ptz", "a.ptz", "dir/../a.ptz"): the real
// path of its folder, then its name; `path` itself when its folder does not exist.
std::string canonical_output(const std::string& path);

// Temporary files being written: removed if the run is stopped by SIGINT, SIGTERM,
// SIGHUP or SIGPIPE, before the signal takes its default action.
using io::remove_temporaries_on_signals;

bool file_exists(const std::string& path);
bool is_directory(const std::string& path);
std::string base_name(const std::string& path);  // "a/b/bunny.obj" -> "bunny.obj"
std::string stem(const std::string& path);       // "a/b/bunny.obj" -> "bunny"
std::string replace_extension(const std::string& path, const std::string& ext);
std::string human_bytes(uint64_t bytes);  // "52.1 KB"

}  // namespace ptz::cli
