// The tool's file helpers: inputs checked before work starts, output names, and
// standard input and output in place of files ("-").
#include "files.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <utility>

#include "io/atomic_file.h"
#include "io/read_file.h"

namespace ptz::cli {

std::string unreadable(const std::string& path) {
  if (path == "-") return "";
  struct stat s;
  if (::stat(path.c_str(), &s) != 0) return path + ": " + std::strerror(errno);
  if (S_ISDIR(s.st_mode)) return path + ": is a directory";
  if (::access(path.c_str(), R_OK) != 0) return path + ": " + std::strerror(errno);
  return "";
}

std::string canonical_output(const std::string& path) {
  if (path.empty() || path == "-") return path;
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  char real[PATH_MAX];
  if (!::realpath(dir.c_str(), real)) return path;
  // The name itself may be a link to another file: follow it when it exists.
  const std::string joined = std::string(real) + (std::strcmp(real, "/") == 0 ? "" : "/") + name;
  char target[PATH_MAX];
  if (::realpath(joined.c_str(), target)) return target;
  return joined;
}

int read_ptz_file(const std::string& path, size_t max_bytes, std::vector<uint8_t>& out, std::string& error) {
  // The magic first, so that /dev/zero or a point file fails at once.
  const auto magic = [](const uint8_t* data, size_t size, std::string& why) {
    if (size >= 4 && std::memcmp(data, "\x89PTZ", 4) == 0) return true;
    why = "not a .ptz file (bad magic: a .ptz file starts with the bytes 89 50 54 5A)";
    return false;
  };
  switch (io::read_whole_file(path, max_bytes, out, error, magic)) {
    case io::ReadFailure::none: return kOk;
    case io::ReadFailure::io: return kIoError;
    case io::ReadFailure::too_large:
    case io::ReadFailure::refused: return kBadInput;
  }
  return kBadInput;
}

std::string would_clobber(const std::string& path, bool force) {
  if (path.empty() || path == "-") return "";
  switch (io::output_kind(path)) {
    case io::OutputKind::none: {
      // A new file needs its folder; said now rather than after the work.
      const size_t slash = path.find_last_of('/');
      const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
      if (!is_directory(dir)) return path + ": cannot create: no such folder " + dir;
      if (::access(dir.c_str(), W_OK | X_OK) != 0) return path + ": cannot create: " + std::strerror(errno);
      return "";
    }
    case io::OutputKind::stream: return "";  // a device or a FIFO is written into, not replaced
    case io::OutputKind::file: return force ? "" : path + ": already exists (use -f to overwrite)";
    case io::OutputKind::directory: return path + ": is a directory";
    case io::OutputKind::dangling: return path + ": a link to a file that does not exist; remove it or name the file";
    case io::OutputKind::other: return path + ": not a regular file, a character device or a FIFO";
  }
  return "";
}

namespace {
// The device and inode of a regular file ("-": standard input or output, as `fd`).
bool regular_file_id(const std::string& path, int fd, dev_t& dev, ino_t& ino) {
  struct stat s;
  if ((path == "-" ? ::fstat(fd, &s) : ::stat(path.c_str(), &s)) != 0 || !S_ISREG(s.st_mode)) return false;
  dev = s.st_dev;
  ino = s.st_ino;
  return true;
}
}  // namespace

std::string output_is_input(const std::vector<std::string>& inputs, const std::vector<std::string>& outputs) {
  std::vector<std::pair<std::pair<dev_t, ino_t>, std::string>> named;
  for (const std::string& in : inputs) {
    dev_t d;
    ino_t i;
    if (regular_file_id(in, STDIN_FILENO, d, i)) named.push_back({{d, i}, in == "-" ? "standard input" : in});
  }
  std::sort(named.begin(), named.end());
  for (const std::string& out : outputs) {
    dev_t d;
    ino_t i;
    if (out.empty() || !regular_file_id(out, STDOUT_FILENO, d, i)) continue;
    auto same = std::lower_bound(named.begin(), named.end(), std::make_pair(std::make_pair(d, i), std::string()));
    if (same != named.end() && same->first == std::make_pair(d, i))
      return (out == "-" ? std::string("standard output") : out) + " is the input " + same->second +
             ": writing it would replace what is being read; choose another output";
  }
  return "";
}

bool flush_standard_output(std::string& error) {
  if (std::fflush(stdout) == 0 && !std::ferror(stdout)) return true;
  error = std::string("write error on standard output: ") + std::strerror(errno);
  return false;
}

// Said by the commands' early check and by write_file_atomic, which keeps its own
// check for callers that did not ask first.
constexpr const char* kBinaryToTerminal = "refusing to write binary data to a terminal";

bool refuse_binary_on_terminal() {
  if (!isatty(STDOUT_FILENO)) return false;
  std::fprintf(stderr, "ptz: %s\n", kBinaryToTerminal);
  return true;
}

bool write_file_atomic(const std::string& path, const std::vector<uint8_t>& data, std::string& error) {
  if (path == "-") {
    if (isatty(STDOUT_FILENO)) {
      error = kBinaryToTerminal;
      return false;
    }
    if (std::fwrite(data.data(), 1, data.size(), stdout) != data.size() || std::fflush(stdout) != 0) {
      error = std::string("write error on standard output: ") + std::strerror(errno);
      return false;
    }
    return true;
  }
  return io::write_file_atomic(path, data.data(), data.size(), error);
}

bool file_exists(const std::string& path) {
  struct stat s;
  return ::stat(path.c_str(), &s) == 0;
}
bool is_directory(const std::string& path) {
  struct stat s;
  return ::stat(path.c_str(), &s) == 0 && S_ISDIR(s.st_mode);
}

std::string base_name(const std::string& path) {
  size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string stem(const std::string& path) {
  std::string b = base_name(path);
  size_t dot = b.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? b : b.substr(0, dot);
}

std::string replace_extension(const std::string& path, const std::string& ext) {
  size_t slash = path.find_last_of('/');
  size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash) || dot == slash + 1) return path + ext;
  return path.substr(0, dot) + ext;
}

std::string human_bytes(uint64_t b) {
  char buf[32];
  if (b < 1024)
    std::snprintf(buf, sizeof buf, "%llu B", (unsigned long long)b);
  else if (b < (1u << 20))
    std::snprintf(buf, sizeof buf, "%.1f KB", b / 1024.0);
  else
    std::snprintf(buf, sizeof buf, "%.2f MB", b / 1048576.0);
  return buf;
}

}  // namespace ptz::cli
