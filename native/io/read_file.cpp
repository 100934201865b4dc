// Reading an input whole, with a cap and an early look at its first bytes.
#include "io/read_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <new>

namespace ptz::io {
namespace {

constexpr size_t kStartBytes = 4096;

// A file descriptor that closes itself (not standard input's).
struct Fd {
  int fd = -1;
  bool owned = false;
  ~Fd() {
    if (owned && fd >= 0) ::close(fd);
  }
};

// Reads into out[size, capacity): false on a read error; `eof` when the input ended.
bool fill(int fd, std::vector<uint8_t>& out, size_t& size, size_t want, bool& eof) {
  while (size < want) {
    const ssize_t n = ::read(fd, out.data() + size, want - size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    if (n == 0) {
      eof = true;
      return true;
    }
    size += size_t(n);
  }
  return true;
}

std::string limit_message(const std::string& path, size_t limit) {
  return path + ": larger than the " + memory_text(limit) +
         " the memory limit allows for it (raise --max-memory, or pass a smaller file)";
}

ReadFailure read_fd(const std::string& path, int fd, bool regular, uint64_t file_size, size_t max_bytes,
                    std::vector<uint8_t>& out, std::string& error,
                    const std::function<bool(const uint8_t*, size_t, std::string&)>& check_start) {
  const size_t cap = std::min(regular ? max_bytes : max_bytes / 2, SIZE_MAX - 1);  // cap + 1 must not wrap
  if (regular && file_size > cap) {
    error = limit_message(path, cap);
    return ReadFailure::too_large;
  }
  // A regular file in one go (its size known; one byte more to see it end), a
  // stream by doubling from 64 KiB; at most cap + 1 bytes, to see it go past.
  size_t size = 0, want = regular ? size_t(std::min<uint64_t>(file_size, cap)) + 1 : size_t(1) << 16;
  want = std::min(want, cap + 1);
  bool eof = false, checked = !check_start;
  while (!eof) {
    out.resize(want);
    const size_t first = checked ? want : std::min(want, kStartBytes);
    if (!fill(fd, out, size, first, eof)) {
      error = path + ": read error: " + std::strerror(errno);
      return ReadFailure::io;
    }
    if (!checked && (eof || size >= kStartBytes)) {
      checked = true;
      if (!check_start(out.data(), size, error)) {
        error = path + ": " + error;
        return ReadFailure::refused;
      }
    }
    if (eof || size < want) continue;
    if (size > cap) {
      error = limit_message(path, cap);
      return ReadFailure::too_large;
    }
    want = std::min(cap + 1, std::max(want * 2, size_t(1) << 16));
  }
  out.resize(size);
  return ReadFailure::none;
}

}  // namespace

std::string memory_text(uint64_t bytes) {
  if (bytes < 1024) return std::to_string(bytes) + " bytes";
  if (bytes < (uint64_t(1) << 20)) return std::to_string((bytes + 1023) >> 10) + " KiB";
  return std::to_string((bytes + (uint64_t(1) << 20) - 1) >> 20) + " MiB";
}

size_t readable_bytes(const std::string& path, size_t max_bytes) {
  struct stat s;
  const bool known = path != "-" ? ::stat(path.c_str(), &s) == 0 : ::fstat(STDIN_FILENO, &s) == 0;
  return known && S_ISREG(s.st_mode) && s.st_size > 0 ? max_bytes : max_bytes / 2;
}

ReadFailure read_whole_file(const std::string& path, size_t max_bytes, std::vector<uint8_t>& out, std::string& error,
                            const std::function<bool(const uint8_t*, size_t, std::string&)>& check_start) {
  out.clear();
  error.clear();
  Fd f;
  if (path == "-") {
    f.fd = STDIN_FILENO;
  } else {
    f.fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY);
    f.owned = true;
  }
  const std::string name = path == "-" ? "standard input" : path;
  struct stat s;
  if (f.fd < 0 || ::fstat(f.fd, &s) != 0) {
    error = name + ": " + std::strerror(errno);
    return ReadFailure::io;
  }
  if (S_ISDIR(s.st_mode)) {
    error = name + ": is a directory";
    return ReadFailure::io;
  }
  // /proc files say 0 bytes and hold more: read those as streams.
  const bool regular = S_ISREG(s.st_mode) && s.st_size > 0;
  ReadFailure r;
  try {
    r = read_fd(name, f.fd, regular, uint64_t(s.st_size), max_bytes, out, error, check_start);
  } catch (const std::bad_alloc&) {
    error = name + ": out of memory after reading " + memory_text(out.size());
    r = ReadFailure::too_large;
  }
  if (r != ReadFailure::none) std::vector<uint8_t>().swap(out);
  return r;
}

}  // namespace ptz::io
