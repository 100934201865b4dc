#pragma once
// Whole-file reads with a cap: every input the tool reads, point files and .ptz
// files, files, pipes and devices alike, so that an endless stream (/dev/zero, a
// pipe that never closes) stops at a known size with a clear error.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace ptz::io {

// Why a read failed: the file could not be read (missing, no permission, a read
// error: the tool's exit 3), it is larger than allowed, or its first bytes were
// refused by the caller's check (both the input's fault: exit 2).
enum class ReadFailure { none, io, too_large, refused };

// The most bytes read_whole_file takes with `max_bytes` of memory: a regular file
// all of it; a pipe or a device, whose size is unknown, half, since its buffer
// grows by doubling and holds the old and the new array for a moment.
size_t readable_bytes(const std::string& path, size_t max_bytes);

// Reads all of `path` ("-": standard input) into `out`.  At most
// readable_bytes(path, max_bytes) bytes: more is refused (too_large) as soon as
// that much was read, or at once for a regular file.  `check_start`, where given,
// sees the first bytes (up to 4096, fewer for a shorter file) before the rest is
// read, and may refuse them with a reason (the wrong magic, binary where text is
// expected).  On failure `out` is empty and `error` a one-line reason naming `path`.
ReadFailure read_whole_file(const std::string& path, size_t max_bytes, std::vector<uint8_t>& out, std::string& error,
                            const std::function<bool(const uint8_t*, size_t, std::string&)>& check_start = {});

// "640 bytes", "12 KiB", "35 MiB": rounded up, so that a need never reads as the limit.
std::string memory_text(uint64_t bytes);

}  // namespace ptz::io
