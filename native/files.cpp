#include "files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <atomic>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace ptz::cli {

namespace {
// The temporary files of write_file_atomic, for the signal handler: fixed slots of
// fixed size, since a handler may not allocate.  A slot is claimed with an atomic
// flag; jobs of a batch write at most one file each at a time.  Every member has an
// initialiser, so the table is constant-initialised (zeroed .bss, untouched until a
// slot is used); without the name's, it was filled in at start-up, one page fault
// for each of its 64 pages (4 KiB apart) before main.
constexpr int kTempSlots = 64;
constexpr size_t kTempName = PATH_MAX + 16;
struct TempSlot {
  std::atomic<bool> used{false};
  std::atomic<bool> live{false};
  char name[kTempName] = {};
};
TempSlot g_temps[kTempSlots];

int claim_temp(const char* name) {
  if (std::strlen(name) >= kTempName) return -1;
  for (int i = 0; i < kTempSlots; ++i) {
    bool expected = false;
    if (g_temps[i].used.compare_exchange_strong(expected, true)) {
      std::strcpy(g_temps[i].name, name);
      g_temps[i].live.store(true);
      return i;
    }
  }
  return -1;  // all taken: this file is just not cleaned up on a signal
}
void release_temp(int slot) {
  if (slot < 0) return;
  g_temps[slot].live.store(false);
  g_temps[slot].used.store(false);
}

extern "C" void on_stop_signal(int sig) {
  for (TempSlot& t : g_temps)
    if (t.live.load()) ::unlink(t.name);  // async-signal-safe
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}
}  // namespace

void remove_temporaries_on_signals() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) std::signal(sig, on_stop_signal);
}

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

namespace {
// The umask, read once before main (reading it means setting it, which must not
// race with the batch's job threads).
const mode_t kUmask = [] {
  const mode_t m = ::umask(022);
  ::umask(m);
  return m;
}();
}  // namespace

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
  // NAME.tmp.XXXXXX beside the output; for a name too long to take the suffix
  // (a file name holds at most NAME_MAX bytes), a short hidden one in its folder.
  std::string tmp = path + ".tmp.XXXXXX";
  if (base_name(path).size() + 11 > NAME_MAX) {
    const size_t slash = path.find_last_of('/');
    tmp = (slash == std::string::npos ? std::string() : path.substr(0, slash + 1)) + ".ptz.tmp.XXXXXX";
  }
  std::vector<char> name(tmp.begin(), tmp.end());
  name.push_back('\0');
  int fd = mkstemp(name.data());
  if (fd < 0) {
    error = path + ": cannot create: " + std::strerror(errno);
    return false;
  }
  const int slot = claim_temp(name.data());
  size_t done = 0;
  while (done < data.size()) {
    ssize_t w = ::write(fd, data.data() + done, data.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      break;
    }
    done += size_t(w);
  }
  bool ok = done == data.size() && ::fsync(fd) == 0;
  int saved = errno;
  ok = (::close(fd) == 0) && ok;
  // mkstemp makes the file 0600: give it what a new file would get (0666 less the
  // umask), or, when it replaces a file (-f), that file's permissions.
  struct stat old;
  ::chmod(name.data(), ::stat(path.c_str(), &old) == 0 ? (old.st_mode & 07777) : (0666 & ~kUmask));
  if (!ok || std::rename(name.data(), path.c_str()) != 0) {
    if (ok) saved = errno;
    ::unlink(name.data());
    release_temp(slot);
    error = path + ": write failed: " + std::strerror(saved);
    return false;
  }
  release_temp(slot);
  return true;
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
