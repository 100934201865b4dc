// Public entry points: file loading, format detection and the PLY writer.
#include "io/io.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "io/parse_util.h"
#include "io/readers.h"

#if defined(__unix__) || defined(__APPLE__)
#include <unistd.h>
#endif

namespace ptz::io {
namespace {

using namespace detail;

enum class Kind { Unknown, Ply, Pcd, Off, Obj, Xyz, Pts };

// ---------------------------------------------------------------- detection

// First line that is neither blank nor a '#' comment.
std::string_view first_content_line(std::string_view text) {
  LineReader lines(text.data(), text.data() + text.size());
  std::string_view line;
  while (lines.next(line)) {
    line = trim(line);
    if (!line.empty() && line.front() != '#') return line;
  }
  return {};
}

std::string_view first_token(std::string_view line, bool commas = false) {
  Tokens tokens(line, commas);
  std::string_view t;
  return tokens.next(t) ? t : std::string_view();
}

bool looks_like_pcd(std::string_view head) {
  LineReader lines(head.data(), head.data() + head.size());
  std::string_view line;
  while (lines.next(line)) {
    line = trim(line);
    if (starts_with(line, "# .PCD")) return true;
    if (line.empty() || line.front() == '#') continue;
    std::string_view kw = first_token(line);
    return kw == "VERSION" || kw == "FIELDS";
  }
  return false;
}

Kind sniff_content(std::string_view text) {
  std::string_view head = text.substr(0, 4096);  // headers are small; binary bodies need not be scanned
  LineReader lines(head.data(), head.data() + head.size());
  std::string_view line;
  if (lines.next(line) && trim(line) == "ply") return Kind::Ply;
  if (looks_like_pcd(head)) return Kind::Pcd;
  if (is_off_magic(first_token(first_content_line(head)))) return Kind::Off;
  return Kind::Unknown;
}

Kind kind_from_extension(const std::string& name) {
  size_t slash = name.find_last_of("/\\");
  std::string base = name.substr(slash == std::string::npos ? 0 : slash + 1);
  size_t dot = base.rfind('.');
  if (dot == std::string::npos) return Kind::Unknown;
  std::string ext = lower(std::string_view(base).substr(dot + 1));
  if (ext == "ply") return Kind::Ply;
  if (ext == "pcd") return Kind::Pcd;
  if (ext == "off") return Kind::Off;
  if (ext == "obj") return Kind::Obj;
  if (ext == "pts") return Kind::Pts;
  if (ext == "xyz" || ext == "txt" || ext == "csv" || ext == "asc") return Kind::Xyz;
  return Kind::Unknown;
}

// Last resort for stdin and extension-less names: OBJ keywords, or a first
// line that starts with a number.
Kind sniff_text(std::string_view text) {
  std::string_view line = first_content_line(text.substr(0, 4096));
  std::string_view kw = first_token(line);
  for (const char* obj : {"v", "vn", "vt", "vp", "f", "o", "g", "s", "l", "mtllib", "usemtl"})
    if (kw == obj) return Kind::Obj;
  double v;
  if (parse_double(first_token(line, true), v)) return Kind::Xyz;
  return Kind::Unknown;
}

Kind detect(const std::string& name, std::string_view text) {
  Kind k = sniff_content(text);
  if (k == Kind::Unknown) k = kind_from_extension(name);
  if (k == Kind::Unknown) k = sniff_text(text);
  return k;
}

void read_any(const std::string& name, const uint8_t* data, size_t size, PointSet& out) {
  if (size >= 3 && std::memcmp(data, "\xEF\xBB\xBF", 3) == 0) data += 3, size -= 3;  // UTF-8 BOM from Windows editors
  std::string_view text(reinterpret_cast<const char*>(data), size);
  switch (detect(name, text)) {
    case Kind::Ply: return read_ply(data, size, out);
    case Kind::Pcd: return read_pcd(data, size, out);
    case Kind::Off: return read_off(text, out);
    case Kind::Obj: return read_obj(text, out);
    case Kind::Xyz: return read_xyz(text, "xyz", out);
    case Kind::Pts: return read_xyz(text, "pts", out);
    case Kind::Unknown: break;
  }
  fail(
      "unknown format: content is not PLY, PCD or OFF and the name has no known extension "
      "(.ply .pcd .off .obj .xyz .pts .txt .csv .asc)");
}

// ---------------------------------------------------------------- files

using File = std::unique_ptr<FILE, int (*)(FILE*)>;

// One fread for a regular file (its size is known); a loop for pipes and
// devices, and for a file that grew since it was measured.
bool load_file(const std::string& path, std::vector<uint8_t>& bytes, std::string& error) {
  std::error_code ec;
  auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    error = path + ": " + (ec ? ec.message() : std::string("no such file"));
    return false;
  }
  if (std::filesystem::is_directory(status)) {
    error = path + ": is a directory";
    return false;
  }
  File f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) {
    error = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  size_t expected = 0;
  if (std::filesystem::is_regular_file(status)) {
    uintmax_t s = std::filesystem::file_size(path, ec);
    if (!ec) expected = static_cast<size_t>(s);
  }
  bytes.resize(expected);
  size_t got = expected ? std::fread(bytes.data(), 1, expected, f.get()) : 0;
  bytes.resize(got);
  constexpr size_t kChunk = size_t(1) << 20;
  for (bool more = got == expected; more;) {
    size_t old = bytes.size();
    bytes.resize(old + kChunk);
    size_t n = std::fread(bytes.data() + old, 1, kChunk, f.get());
    bytes.resize(old + n);
    more = n == kChunk;
  }
  if (std::ferror(f.get())) {
    error = path + ": read error: " + std::strerror(errno);
    return false;
  }
  return true;
}

// ---------------------------------------------------------------- writer

void store_le(uint8_t* p, uint64_t bits, int bytes) {
  for (int i = 0; i < bytes; ++i) p[i] = static_cast<uint8_t>(bits >> (8 * i));
}

size_t bytes_per_point(bool as_float) { return as_float ? 12 : 24; }

void encode_points(const double* xyz, size_t count, bool as_float, uint8_t* out) {
  for (size_t i = 0; i < count * 3; ++i) {
    if (as_float) {
      float f = static_cast<float>(xyz[i]);  // in range: ply_fits_float checked
      uint32_t bits;
      std::memcpy(&bits, &f, 4);
      store_le(out + 4 * i, bits, 4);
    } else {
      uint64_t bits;
      std::memcpy(&bits, &xyz[i], 8);
      store_le(out + 8 * i, bits, 8);
    }
  }
}

std::string ply_header(size_t count, bool as_float) {
  std::string type = as_float ? "float" : "double";
  return "ply\nformat binary_little_endian 1.0\ncomment written by ptz\nelement vertex " + std::to_string(count) +
         "\nproperty " + type + " x\nproperty " + type + " y\nproperty " + type + " z\nend_header\n";
}

// A uniquely named file beside the target; removed again unless committed.
class TempFile {
 public:
  ~TempFile() {
    if (file_) std::fclose(file_);
    if (!name_.empty() && !committed_) std::remove(name_.c_str());
  }

  bool open(const std::string& target, std::string& error) {
    static std::atomic<unsigned> counter{0};
    std::random_device entropy;
    for (int attempt = 0; attempt < 100; ++attempt) {
      unsigned tag = entropy() ^ (counter.fetch_add(1) * 2654435761u);
      std::string name = target + ".tmp-" + std::to_string(tag);
      file_ = std::fopen(name.c_str(), "wbx");  // 'x': never reuse a file another writer created
      if (file_) {
        name_ = name;
        return true;
      }
      if (errno != EEXIST) break;
    }
    error = target + ": cannot create a temporary file beside it: " + std::strerror(errno);
    return false;
  }

  bool write(const void* data, size_t size) { return std::fwrite(data, 1, size, file_) == size; }

  // Flushes to disk before the rename, so a crash leaves the old file or the
  // complete new one, never a truncated one.
  bool commit(const std::string& target, std::string& error) {
    bool ok = std::fflush(file_) == 0 && !std::ferror(file_);
#if defined(__unix__) || defined(__APPLE__)
    ok = ok && ::fsync(fileno(file_)) == 0;
#endif
    ok = (std::fclose(file_) == 0) && ok;
    file_ = nullptr;
    if (!ok || std::rename(name_.c_str(), target.c_str()) != 0) {
      error = target + ": " + (ok ? "cannot rename the temporary file into place: " : "write failed: ") +
              std::strerror(errno);
      return false;
    }
    committed_ = true;
    return true;
  }

 private:
  std::string name_;
  FILE* file_ = nullptr;
  bool committed_ = false;
};

bool write_ply_file(const std::string& path, const double* xyz, size_t count, double tolerance, std::string& error) {
  bool as_float = ply_fits_float(xyz, count, tolerance);
  TempFile tmp;
  if (!tmp.open(path, error)) return false;
  std::string header = ply_header(count, as_float);
  bool ok = tmp.write(header.data(), header.size());
  constexpr size_t kChunkPoints = 1 << 16;  // bounded buffer whatever the cloud size
  std::vector<uint8_t> buffer(kChunkPoints * bytes_per_point(as_float));
  for (size_t done = 0; ok && done < count; done += kChunkPoints) {
    size_t n = std::min(kChunkPoints, count - done);
    encode_points(xyz + 3 * done, n, as_float, buffer.data());
    ok = tmp.write(buffer.data(), n * bytes_per_point(as_float));
  }
  if (!ok) {
    error = path + ": write failed: " + std::strerror(errno);
    return false;
  }
  return tmp.commit(path, error);
}

}  // namespace

bool read_points_from_memory(const std::string& name, const uint8_t* data, size_t size, PointSet& out,
                             std::string& error) {
  out = PointSet();
  error.clear();
  try {
    static const uint8_t kNothing = 0;
    if (!data) {
      if (size) fail("null data pointer");
      data = &kNothing;
    }
    read_any(name, data, size, out);
    return true;
  } catch (const ParseError& e) { error = name + ": " + e.what(); } catch (const std::bad_alloc&) {
    error = name + ": out of memory";
  } catch (const std::exception& e) { error = name + ": internal error: " + e.what(); } catch (...) {
    error = name + ": internal error";
  }
  out = PointSet();
  return false;
}

bool read_points(const std::string& path, PointSet& out, std::string& error) {
  out = PointSet();
  error.clear();
  std::vector<uint8_t> bytes;
  try {
    if (!load_file(path, bytes, error)) return false;
  } catch (const std::exception& e) {  // bad_alloc on a file larger than memory, filesystem errors
    error = path + ": cannot read: " + e.what();
    return false;
  }
  return read_points_from_memory(path, bytes.data(), bytes.size(), out, error);
}

bool ply_fits_float(const double* xyz, size_t count, double tolerance) {
  for (size_t i = 0; i < count * 3; ++i) {
    double v = xyz[i];
    if (!(std::fabs(v) <= FLT_MAX)) return false;  // also NaN/inf; out-of-range float casts are undefined
    if (!(std::fabs(static_cast<double>(static_cast<float>(v)) - v) <= tolerance)) return false;
  }
  return true;
}

void write_ply_to_memory(const double* xyz, size_t count, double tolerance, std::vector<uint8_t>& out) {
  bool as_float = ply_fits_float(xyz, count, tolerance);
  std::string header = ply_header(count, as_float);
  out.assign(header.begin(), header.end());
  out.resize(header.size() + count * bytes_per_point(as_float));
  encode_points(xyz, count, as_float, out.data() + header.size());
}

bool write_ply(const std::string& path, const double* xyz, size_t count, double tolerance, std::string& error) {
  error.clear();
  if (!xyz && count) {
    error = path + ": no point data (null pointer)";
    return false;
  }
  try {
    return write_ply_file(path, xyz, count, tolerance, error);
  } catch (const std::exception& e) { error = path + ": " + e.what(); } catch (...) {
    error = path + ": internal error";
  }
  return false;
}

}  // namespace ptz::io
