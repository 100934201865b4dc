// The tool's file helpers: inputs checked before work starts, output names, and
// standard input and output in place of files ("-").
#include "files.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "io/atomic_file.h"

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

bool read_file(const std::string& path, std::vector<uint8_t>& out, std::string& error) {
  out.clear();
  if (path != "-" && is_directory(path)) {
    error = path + ": is a directory";
    return false;
  }
  FILE* f = path == "-" ? stdin : std::fopen(path.c_str(), "rb");
  if (!f) {
    error = path + ": " + std::strerror(errno);
    return false;
  }
  uint8_t buf[1 << 16];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.insert(out.end(), buf, buf + n);
  bool bad = std::ferror(f);
  if (f != stdin) std::fclose(f);
  if (bad) {
    error = path + ": read error";
    return false;
  }
  return true;
}

std::string would_clobber(const std::string& path, bool force) {
  if (force || path.empty() || path == "-" || !file_exists(path)) return "";
  return path + ": already exists (use -f to overwrite)";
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
      error = "write error on standard output";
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
