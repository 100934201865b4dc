// Write to a temporary beside the target, fsync, rename: POSIX's rename replaces
// a file atomically, so a reader sees the old file or the whole new one.  What is
// not a regular file is never renamed over: a character device or a FIFO is
// written in place, a link's target replaced.
#include "io/atomic_file.h"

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
#include <vector>

namespace ptz::io {
namespace {

// The temporaries being written, for the signal handler: fixed slots of fixed
// size, since a handler may not allocate.  A slot is claimed with an atomic flag;
// each thread writes one file at a time.  Every member has an initialiser, so the
// table is constant-initialised: zeroed memory that costs nothing until it is used.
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

// The umask, read once before main (reading it means setting it, which must not
// race with other threads).
const mode_t kUmask = [] {
  const mode_t m = ::umask(022);
  ::umask(m);
  return m;
}();

// NAME.tmp.XXXXXX beside the output; for a name too long to take the suffix
// (a file name holds at most NAME_MAX bytes), a short hidden one in its folder.
std::string temp_template(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t name_length = slash == std::string::npos ? path.size() : path.size() - slash - 1;
  if (name_length + 11 <= NAME_MAX) return path + ".tmp.XXXXXX";
  return (slash == std::string::npos ? std::string() : path.substr(0, slash + 1)) + ".ptz.tmp.XXXXXX";
}

bool write_all(int fd, const uint8_t* data, size_t size) {
  size_t done = 0;
  while (done < size) {
    ssize_t w = ::write(fd, data + done, size - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      break;
    }
    done += size_t(w);
  }
  return done == size;
}

constexpr const char* dangling_link = "a link to a file that does not exist; remove it or name the file";

// A character device or a FIFO (`/dev/null`, a named pipe) takes the bytes as a
// stream: there is nothing to replace, and renaming a file over it would.
bool stream_into(const std::string& path, const uint8_t* data, size_t size, std::string& error) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) {
    error = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  if (::isatty(fd)) {
    ::close(fd);
    error = path + ": refusing to write binary data to a terminal";
    return false;
  }
  bool ok = write_all(fd, data, size);
  int saved = errno;
  if (::close(fd) != 0 && ok) ok = false, saved = errno;
  if (!ok) error = path + ": write failed: " + std::strerror(saved);
  return ok;
}

// The file that writing `path` replaces: `path`, or the regular file its links
// lead to (so that the link stays a link).  A link to a device or a pipe
// (/dev/stdout) is opened through the link.  False for a link to nothing.
bool resolve_target(const std::string& path, std::string& target, std::string& error) {
  struct stat s;
  target = path;
  if (::lstat(path.c_str(), &s) != 0 || !S_ISLNK(s.st_mode)) return true;
  char real[PATH_MAX];
  if (::stat(path.c_str(), &s) == 0 && !S_ISREG(s.st_mode)) return true;
  if (::stat(path.c_str(), &s) == 0 && ::realpath(path.c_str(), real)) {
    target = real;
    return true;
  }
  error = path + ": " + dangling_link;
  return false;
}

}  // namespace

OutputKind output_kind(const std::string& path) {
  struct stat s;
  if (::stat(path.c_str(), &s) != 0)
    return ::lstat(path.c_str(), &s) == 0 && S_ISLNK(s.st_mode) ? OutputKind::dangling : OutputKind::none;
  if (S_ISREG(s.st_mode)) return OutputKind::file;
  if (S_ISCHR(s.st_mode) || S_ISFIFO(s.st_mode)) return OutputKind::stream;
  if (S_ISDIR(s.st_mode)) return OutputKind::directory;
  return OutputKind::other;
}

void remove_temporaries_on_signals() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) {
    // A signal the caller ignores stays ignored (nohup's SIGHUP, a shell's
    // trap '' PIPE, SIGINT in a script's background jobs): no temporary is left
    // behind by a signal that does not stop the run.
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) == 0 && !(old.sa_flags & SA_SIGINFO) && old.sa_handler == SIG_IGN) continue;
    std::signal(sig, on_stop_signal);
  }
}

bool write_file_atomic(const std::string& requested, const uint8_t* data, size_t size, std::string& error) {
  std::string path;
  if (!resolve_target(requested, path, error)) return false;
  switch (output_kind(path)) {
    case OutputKind::stream: return stream_into(requested, data, size, error);
    case OutputKind::directory: error = requested + ": is a directory"; return false;
    case OutputKind::dangling: error = requested + ": " + dangling_link; return false;
    case OutputKind::other:
      error = requested + ": not a regular file, a character device or a FIFO: refusing to replace it";
      return false;
    case OutputKind::none:
    case OutputKind::file: break;
  }
  const std::string tmp = temp_template(path);
  std::vector<char> name(tmp.begin(), tmp.end());
  name.push_back('\0');
  int fd = mkstemp(name.data());
  if (fd < 0) {
    error = requested + ": cannot create: " + std::strerror(errno);
    return false;
  }
  const int slot = claim_temp(name.data());
  bool ok = write_all(fd, data, size) && ::fsync(fd) == 0;
  int saved = errno;
  ok = (::close(fd) == 0) && ok;
  // mkstemp makes the file 0600: give it what a new file would get (0666 less the
  // umask), or, when it replaces a file, that file's permissions.
  struct stat old;
  ::chmod(name.data(), ::stat(path.c_str(), &old) == 0 ? (old.st_mode & 07777) : (0666 & ~kUmask));
  if (!ok || std::rename(name.data(), path.c_str()) != 0) {
    if (ok) saved = errno;
    ::unlink(name.data());
    release_temp(slot);
    error = requested + ": write failed: " + std::strerror(saved);
    return false;
  }
  release_temp(slot);
  return true;
}

}  // namespace ptz::io
