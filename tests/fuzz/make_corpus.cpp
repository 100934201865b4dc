// Writes the seed corpus of the decoder fuzzer: real .ptz files made by the encoder.
//
//   make_corpus OUT_DIR [--models DIR] [--max-bytes N]
//   make_corpus --readers OUT_DIR [--models DIR]    (seeds of the readers' fuzzer instead)
//   make_corpus --roundtrip OUT_DIR                 (seeds of the encoder's fuzzer instead)
//
// Synthetic clouds (grid, sphere, noise, duplicates, two parts, one point, ...)
// with both correction coders and several bit depths, files of two or more chunks
// (the encoder writes one; they are spliced from encoder output here), and, with
// --models, small subsets of the real models (a strided subsample and a dense
// patch of each, each file at most --max-bytes, default 20000).  Every file is
// decoded back before it is written and must reproduce its points exactly.
// The output is deterministic (own PRNG arithmetic, no std distributions).
//
// With --readers it writes the seeds of fuzz_readers.cpp instead: small files of
// every format the tool reads (PLY ascii and binary both ways, PCD ascii, binary
// and binary_compressed, XYZ, PTS, CSV, OBJ, OFF, LAS), with and without colour
// and intensity, each behind the byte that picks its file name there, and with
// --models the first 4 KB of each real model and the header and first points of
// each LAS file in the models' sibling folder lidar/.
//
// With --roundtrip it writes the seeds of fuzz_roundtrip.cpp: its three option
// bytes, then small clouds in each of its encodings (a plane and a sheet of int8
// and int16 triples, walks along rows, raw doubles with a NaN, with extreme and
// with tiny ranges).
//
// Built and run by scripts/fuzz.sh; tests/fuzz/corpus/ holds the synthetic part.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <lzf.h>

#include "container.h"
#include "io/io.h"
#include "ptz/ptz.h"

namespace fs = std::filesystem;
using Points = std::vector<double>;

namespace {

// Uniform in [0, 1) from the raw 32-bit output (std::mt19937 output is standardised).
struct Rng {
  std::mt19937 g;
  explicit Rng(uint32_t seed) : g(seed) {}
  double uniform() { return g() * (1.0 / 4294967296.0); }
  double symmetric() { return 2 * uniform() - 1; }
};

Points grid(int nx, int ny, int nz, double s) {
  Points p;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) p.insert(p.end(), {i * s, j * s, k * s});
  return p;
}

Points wavy_sheet(int n) {
  Points p;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      double u = i * 0.02, v = j * 0.02;
      p.insert(p.end(), {u, v, 0.15 * std::sin(5 * u) * std::cos(3 * v)});
    }
  return p;
}

Points sphere(int n) {  // Fibonacci sphere: even, regular, curved
  Points p;
  const double golden = M_PI * (3 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    double z = 1 - 2 * (i + 0.5) / n, r = std::sqrt(1 - z * z), t = golden * i;
    p.insert(p.end(), {r * std::cos(t), r * std::sin(t), z});
  }
  return p;
}

Points noise(int n, uint32_t seed) {
  Rng rng(seed);
  Points p;
  for (int i = 0; i < 3 * n; ++i) p.push_back(rng.symmetric());
  return p;
}

Points duplicates(uint32_t seed) {  // points repeated 1..5 times, some many times
  Rng rng(seed);
  Points base = grid(6, 6, 1, 1.0), p;
  for (size_t i = 0; i < base.size(); i += 3) {
    int copies = 1 + int(rng.g() % 5);
    if (i == 0) copies = 40;
    for (int c = 0; c < copies; ++c) p.insert(p.end(), {base[i], base[i + 1], base[i + 2]});
  }
  return p;
}

Points two_parts() {
  Points a = grid(5, 5, 1, 0.01), p = a;
  for (size_t i = 0; i < a.size(); i += 3) p.insert(p.end(), {a[i] + 10, a[i + 1] - 3, a[i + 2] + 7});
  return p;
}

Points many_parts(uint32_t seed) {  // 24 small clusters: many trees, relative roots
  Rng rng(seed);
  Points p;
  for (int c = 0; c < 24; ++c) {
    double cx = 100 * rng.uniform(), cy = 100 * rng.uniform(), cz = 100 * rng.uniform();
    for (int k = 0; k < 4; ++k) p.insert(p.end(), {cx + 0.01 * k, cy, cz + 0.005 * k});
  }
  return p;
}

Points line(int n) {  // one long path: deepest possible stack
  Points p;
  for (int i = 0; i < n; ++i) p.insert(p.end(), {i * 0.1, 0.02 * std::sin(0.3 * i), 0.0});
  return p;
}

Points far_offset() {  // georeferenced: large origin, small extent
  Points p = wavy_sheet(12);
  for (size_t i = 0; i < p.size(); i += 3) {
    p[i] += 512345.25;
    p[i + 1] += 6789012.5;
    p[i + 2] += 1200;
  }
  return p;
}

Points sparse_shell(uint32_t seed) {  // long corrections: radial escape path
  Rng rng(seed);
  Points p;
  for (int i = 0; i < 60; ++i) {
    double x = rng.symmetric(), y = rng.symmetric(), z = rng.symmetric() * 0.001;
    p.insert(p.end(), {x, y, z});
  }
  return p;
}

const char* coder_tag(ptz::Coder c) { return c == ptz::Coder::radial ? "radial" : "axial"; }

// Writes `size` bytes to `path`; false (with a message) when it cannot.
bool write_file(const fs::path& path, const void* data, size_t size) {
  std::FILE* out = std::fopen(path.c_str(), "wb");
  if (!out || std::fwrite(data, 1, size, out) != size || std::fclose(out) != 0) {
    std::fprintf(stderr, "make_corpus: cannot write %s\n", path.c_str());
    return false;
  }
  return true;
}

// The model files of `dir` (not its README), sorted.
std::vector<fs::path> model_paths(const std::string& dir) {
  std::vector<fs::path> paths;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() != ".md") paths.push_back(e.path());
  std::sort(paths.begin(), paths.end());
  return paths;
}

struct Writer {
  fs::path dir;
  size_t files = 0, bytes = 0;
  size_t by_contexts[2] = {0, 0};
  std::map<std::string, std::vector<uint8_t>> encoded;  // name -> file, for splicing

  bool check(const std::vector<uint8_t>& f, uint64_t points) {
    ptz::Cloud c;
    ptz::Status s = ptz::decode(f.data(), f.size(), c);
    if (!s.ok() || c.header.points != points) {
      std::fprintf(stderr, "make_corpus: a seed does not decode: %s\n", s.message.c_str());
      return false;
    }
    return true;
  }
  bool write(const std::string& name, const std::vector<uint8_t>& f) {
    if (!write_file(dir / name, f.data(), f.size())) return false;
    ++files;
    bytes += f.size();
    ptz::Header h;
    if (ptz::read_header(f.data(), f.size(), h).ok()) ++by_contexts[int(h.contexts)];
    return true;
  }
  // Encodes and writes; returns the size, 0 on failure.
  size_t encode(const std::string& name, const Points& p, ptz::Coder coder, int bits, bool keep = true,
                ptz::GeometryChoice geometry = ptz::GeometryChoice::tree) {
    ptz::EncodeOptions o;
    o.bits = bits;
    o.coder = coder == ptz::Coder::axial ? ptz::CoderChoice::axial : ptz::CoderChoice::radial;
    o.geometry = geometry;
    std::vector<uint8_t> f;
    ptz::Status s = ptz::encode(p.data(), p.size() / 3, o, f);
    if (!s.ok()) {
      std::fprintf(stderr, "make_corpus: %s: %s\n", name.c_str(), s.message.c_str());
      return 0;
    }
    if (!check(f, p.size() / 3)) return 0;
    if (keep && !write(name, f)) return 0;
    encoded[name] = f;
    return f.size();
  }
};

// Splices single-chunk files that share bits, coder and context set into one file
// with one chunk per input (the grid of the first; the decoder takes chunks as they are).
bool splice(const std::vector<std::vector<uint8_t>>& parts, std::vector<uint8_t>& out) {
  std::vector<ptz::ChunkEntry> chunks;
  std::vector<std::vector<uint8_t>> streams;
  ptz::Header h;
  uint16_t flags = 0;
  for (const auto& f : parts) {
    ptz::FileLayout L;
    if (!ptz::read_container(f.data(), f.size(), L).ok() || L.chunks.size() != 1) return false;
    if (chunks.empty()) {
      h = L.header;
      h.points = 0;
    } else if (L.header.bits != h.bits || L.header.coder != h.coder || L.header.contexts != h.contexts)
      return false;
    flags |= L.flags;
    h.points += L.header.points;
    const ptz::ChunkEntry& c = L.chunks[0];
    chunks.push_back(c);
    size_t at = L.payload_offset;
    for (uint32_t n : {c.tree_bytes, c.geometry_bytes, c.duplicate_bytes}) {
      streams.emplace_back(f.begin() + long(at), f.begin() + long(at + n));
      at += n;
    }
  }
  ptz::write_container(h, flags, chunks, streams, out);
  return true;
}

// Every stride-th point, and the `n` points nearest to the median point (a dense patch).
Points strided(const Points& p, size_t n) {
  size_t count = p.size() / 3, stride = std::max<size_t>(1, count / n);
  Points out;
  for (size_t i = 0; i < count && out.size() < 3 * n; i += stride)
    out.insert(out.end(), {p[3 * i], p[3 * i + 1], p[3 * i + 2]});
  return out;
}
Points patch(const Points& p, size_t n) {
  size_t count = p.size() / 3;
  const double* c = &p[3 * (count / 2)];
  std::vector<std::pair<double, size_t>> d(count);
  for (size_t i = 0; i < count; ++i) {
    double dx = p[3 * i] - c[0], dy = p[3 * i + 1] - c[1], dz = p[3 * i + 2] - c[2];
    d[i] = {dx * dx + dy * dy + dz * dz, i};
  }
  n = std::min(n, count);
  std::nth_element(d.begin(), d.begin() + long(n - 1), d.end());
  std::sort(d.begin(), d.begin() + long(n), [](auto a, auto b) { return a.second < b.second; });
  Points out;
  for (size_t k = 0; k < n; ++k)
    out.insert(out.end(), {p[3 * d[k].second], p[3 * d[k].second + 1], p[3 * d[k].second + 2]});
  return out;
}

// ---- seeds of the readers' fuzzer ------------------------------------------------

// The name index of fuzz_readers.cpp (kNames) each seed is read under.
enum ReaderName : uint8_t {
  kPly = 0,
  kPcd,
  kXyz,
  kPts,
  kTxt,
  kCsv,
  kAsc,
  kObj,
  kOff,
  kNoExtension,
  kBin,
  kStdin,
  kLas,
  kLaz
};

struct Bytes {
  std::string s;
  template <class T>
  Bytes& le(T v) {
    uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    s.append(reinterpret_cast<const char*>(b), sizeof(T));
    return *this;
  }
  template <class T>
  Bytes& be(T v) {
    uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    for (size_t i = sizeof(T); i-- > 0;) s.push_back(char(b[i]));
    return *this;
  }
};

std::string pcd_header(const std::string& fields, const std::string& size, const std::string& type, int width,
                       int height, const std::string& data) {
  std::string count = " 1";  // one value per field
  for (char c : fields)
    if (c == ' ') count += " 1";
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " + size + "\nTYPE " +
         type + "\nCOUNT" + count + "\nWIDTH " + std::to_string(width) + "\nHEIGHT " + std::to_string(height) +
         "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(width * height) + "\nDATA " + data + "\n";
}

// A small uncompressed LAS file: version 1.minor, point format `format`
// (`format_byte` as stored, to set LAZ's compression bit), each point
// {X, Y, Z, intensity, R, G, B} at scale 0.01.
std::string las_file(int minor, int format, const std::vector<std::vector<int>>& points, int format_byte = -1) {
  static const uint16_t kRecord[] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
  static const uint16_t kRgb[] = {0, 0, 20, 28, 0, 28, 0, 30, 30, 0, 30};
  const uint16_t header = minor >= 4 ? 375 : minor == 3 ? 235 : 227;
  Bytes b;
  b.s = "LASF";
  b.s.append(20, '\0');
  b.le(uint8_t(1)).le(uint8_t(minor));
  b.s.append(68, '\0');
  b.le(header).le(uint32_t(header)).le(uint32_t(0)).le(uint8_t(format_byte >= 0 ? format_byte : format));
  b.le(kRecord[format]).le(uint32_t(format >= 6 ? 0 : points.size()));
  b.s.append(20, '\0');
  for (int a = 0; a < 3; ++a) b.le(0.01);
  for (int a = 0; a < 3; ++a) b.le(a * 100.0);
  b.s.append(48, '\0');
  if (minor >= 3) b.s.append(8, '\0');
  if (minor >= 4) {
    b.s.append(12, '\0');
    b.le(uint64_t(points.size()));
  }
  b.s.resize(header, '\0');
  for (const auto& p : points) {
    size_t start = b.s.size();
    b.le(int32_t(p[0])).le(int32_t(p[1])).le(int32_t(p[2])).le(uint16_t(p[3]));
    b.s.resize(start + kRecord[format], '\0');
    if (kRgb[format])
      for (int c = 0; c < 3; ++c) {
        uint16_t v = uint16_t(p[4 + c]);
        std::memcpy(&b.s[start + kRgb[format] + 2 * c], &v, 2);
      }
  }
  return b.s;
}

// The header and first points of each real LAS file beside the models, its
// point count cut to what the seed holds.
void lidar_seeds(const std::string& models, const std::function<void(const std::string&, const std::string&)>& put) {
  const fs::path lidar = fs::path(models).parent_path() / "lidar";
  std::error_code ec;
  if (!fs::is_directory(lidar, ec)) return;
  for (const auto& entry : fs::directory_iterator(lidar, ec)) {
    if (entry.path().extension() != ".las") continue;
    std::FILE* in = std::fopen(entry.path().c_str(), "rb");
    if (!in) continue;
    std::string head(8192, '\0');
    head.resize(std::fread(&head[0], 1, head.size(), in));
    std::fclose(in);
    if (head.size() < 227 || head.compare(0, 4, "LASF") != 0) continue;
    uint32_t offset, legacy;
    uint16_t record;
    std::memcpy(&offset, &head[96], 4);
    std::memcpy(&record, &head[105], 2);
    std::memcpy(&legacy, &head[107], 4);
    if (offset > head.size() || record == 0) continue;
    uint32_t fits = std::min<uint32_t>(legacy, std::min<uint32_t>(40, uint32_t((head.size() - offset) / record)));
    std::memcpy(&head[107], &fits, 4);
    head.resize(offset + size_t(fits) * record);
    put(entry.path().filename().string() + ".head", head);
  }
}

int reader_seeds(const fs::path& dir, const std::string& models) {
  fs::create_directories(dir);
  size_t files = 0;
  bool ok = true;
  auto put = [&](const std::string& name, ReaderName as, const std::string& body) {
    std::string f(1, char(as));
    f += body;
    if (write_file(dir / name, f.data(), f.size()))
      ++files;
    else
      ok = false;
  };
  const float xyz[4][3] = {{0, 0, 0}, {1.5f, 0, 0}, {0, 2.25f, 0}, {0.5f, 0.5f, -1}};

  put("ascii.ply", kPly,
      "ply\nformat ascii 1.0\ncomment seed\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0 255\n1.5 0 0 0\n0 2.25 0 7\n0.5 0.5 -1 1\n3 0 1 2\n");
  {
    Bytes b;
    for (const auto& p : xyz) b.le(p[0]).le(p[1]).le(p[2]).le(uint8_t(9));
    put("binary-le.ply", kPly,
        "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
        "property float z\nproperty uchar alpha\nend_header\n" +
            b.s);
  }
  {
    Bytes b;
    for (const auto& p : xyz)
      b.be(double(p[0])).be(int16_t(p[1] * 4)).be(uint32_t(p[2] + 5)).be(uint8_t(2)).be(int8_t(1)).be(int8_t(-1));
    put("binary-be.ply", kPly,
        "ply\nformat binary_big_endian 1.0\nelement vertex 4\nproperty double x\nproperty short y\n"
        "property uint z\nproperty list uchar char extra\nend_header\n" +
            b.s);
  }
  {
    std::vector<double> pts(&xyz[0][0], &xyz[0][0] + 12);
    std::vector<uint8_t> f;
    ptz::io::write_ply_to_memory(pts.data(), 4, 0.0, f);
    put("written.ply", kPly, std::string(f.begin(), f.end()));
  }
  put("ascii.pcd", kPcd,
      pcd_header("x y z rgb", "4 4 4 4", "F F F U", 4, 1, "ascii") +
          "0 0 0 255\n1.5 0 0 1\nnan nan nan 0\n0.5 0.5 -1 4\n");
  {
    Bytes b;
    for (int i = 0; i < 4; ++i) b.le(xyz[i][0]).le(i == 2 ? NAN : xyz[i][1]).le(xyz[i][2]).le(uint16_t(i));
    put("binary.pcd", kPcd, pcd_header("x y z intensity", "4 4 4 2", "F F F U", 2, 2, "binary") + b.s);
  }
  {
    Bytes raw;  // binary_compressed stores each field's values together
    for (int a = 0; a < 3; ++a)
      for (int i = 0; i < 4; ++i) raw.le(double(xyz[i][a]));
    std::vector<char> packed(raw.s.size() * 2 + 64);
    unsigned n = lzf_compress(raw.s.data(), unsigned(raw.s.size()), packed.data(), unsigned(packed.size()));
    Bytes b;
    b.le(uint32_t(n)).le(uint32_t(raw.s.size()));
    put("compressed.pcd", kPcd,
        pcd_header("x y z", "8 8 8", "F F F", 4, 1, "binary_compressed") + b.s + std::string(packed.data(), n));
  }
  put("points.xyz", kXyz, "# x y z\n0 0 0\n1.5 0 0\n0 2.25 0 1 2 3\n\n0.5 0.5 -1\n");
  put("leica.pts", kPts, "4\n0 0 0 -1200 10 20 30\n1.5 0 0 5 1 2 3\n0 2.25 0 0 0 0 0\n0.5 0.5 -1 7 7 7 7\n");
  put("tabs.txt", kTxt, "0\t0\t0\r\n1.5\t0\t0\r\n0\t2.25\t0\r\n");
  put("header.csv", kCsv, "x,y,z,i\n0,0,0,1\n1.5,0,0,2\n0,2.25,0,3\n0.5,0.5,-1,4\n");
  put("exp.asc", kAsc, "1e-3 2E+2 -0.0\n.5 -.25 3.\ninf 0 0\n");
  put("mesh.obj", kObj,
      "# obj\nmtllib x.mtl\no thing\nv 0 0 0\nv 1.5 0 0 1.0\nv 0 2.25 0 0.1 0.2 0.3\nvn 0 0 1\n"
      "vt 0 1\nf 1//1 2//1 3//1\nv 0.5 0.5 -1\n");
  put("mesh.off", kOff, "OFF\n# comment\n4 1 0\n0 0 0\n1.5 0 0\n0 2.25 0\n0.5 0.5 -1\n3 0 1 2\n");
  put("colour.off", kOff, "COFF\n3 0 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n");
  put("sniffed", kNoExtension, "v 1 2 3\nv 4 5 6\n");
  put("sniffed-columns", kNoExtension, "1 2 3\n4 5 6\n");

  // Colour and intensity in every format that has them.
  put("colour-ascii.ply", kPly,
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n"
      "property float intensity\nend_header\n0 0 0 255 0 0 255 0.5\n1.5 0 0 0 255 0 128 1\nnan 0 0 1 2 3 0 0\n");
  {
    Bytes b;
    for (const auto& p : xyz)
      b.be(p[0])
          .be(p[1])
          .be(p[2])
          .be(uint16_t(p[0] * 1000))
          .be(uint16_t(300))
          .be(uint16_t(7))
          .be(uint8_t(2))
          .be(int8_t(1))
          .be(int8_t(-1))
          .be(uint16_t(p[1] * 100));
    put("colour16-be.ply", kPly,
        "ply\nformat binary_big_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
        "property float z\nproperty ushort diffuse_red\nproperty ushort diffuse_green\nproperty ushort diffuse_blue\n"
        "property list uchar char extra\nproperty ushort intensity\nend_header\n" +
            b.s);
  }
  {
    Bytes b;
    for (int i = 0; i < 4; ++i)
      b.le(xyz[i][0])
          .le(i == 1 ? NAN : xyz[i][1])
          .le(xyz[i][2])
          .le(uint32_t(0xFF000000u | (i * 0x102030u)))
          .le(uint8_t(i * 60));
    put("rgba-intensity.pcd", kPcd, pcd_header("x y z rgba intensity", "4 4 4 4 1", "F F F U U", 2, 2, "binary") + b.s);
  }
  put("rgb-ascii.pcd", kPcd,
      pcd_header("x y z rgb intensity", "4 4 4 4 4", "F F F F F", 3, 1, "ascii") +
          "0 0 0 4.2108e+06 0.25\n1.5 0 0 16711680 1\n0 2.25 0 0 0\n");
  put("colour.xyz", kXyz, "0 0 0 255 0 0\n1.5 0 0 0 255 0\n0 2.25 0 0 0 255\n");
  put("intensity-colour.pts", kPts, "3\n0 0 0 -2048 1 2 3\n1.5 0 0 2047 4 5 6\n0 2.25 0 0 7 8 9\n");
  put("named.csv", kCsv, "//X,Y,Z,R,G,B,Intensity,Nx\n0,0,0,1,2,3,4,0\n1.5,0,0,5,6,7,8,1\n");
  put("colour.obj", kObj, "v 0 0 0 1 0 0\nv 1.5 0 0 0 0.5 0\nv 0 2.25 0 0 0 1\nf 1 2 3\n");
  put("colour.off", kOff, "CNOFF\n2 0 0\n0 0 0 0 0 1 1 0 0 0.5\n1 0 0 0 1 0 0 1 0 1\n");
  const std::vector<std::vector<int>> lidar = {
      {0, 0, 0, 10, 256, 512, 768}, {150, 0, 0, 20, 0, 65280, 256}, {0, 225, 0, 0, 512, 0, 0}};
  put("format3.las", kLas, las_file(2, 3, lidar));
  put("format0-1.0.las", kLas, las_file(0, 0, lidar));
  put("format10-1.4.las", kLas, las_file(4, 10, lidar));
  put("format7-1.4", kNoExtension, las_file(4, 7, lidar));
  put("compressed.laz", kLaz, las_file(2, 3, lidar, 0x83));
  if (!models.empty())
    lidar_seeds(models, [&](const std::string& name, const std::string& body) { put(name, kLas, body); });

  if (!models.empty()) {
    for (const fs::path& path : model_paths(models)) {
      const std::string ext = path.extension().string();
      const ReaderName as = ext == ".ply"   ? kPly
                            : ext == ".pcd" ? kPcd
                            : ext == ".obj" ? kObj
                            : ext == ".off" ? kOff
                            : ext == ".pts" ? kPts
                                            : kXyz;
      std::FILE* in = std::fopen(path.c_str(), "rb");
      if (!in) continue;
      std::string head(4096, '\0');
      head.resize(std::fread(&head[0], 1, head.size(), in));
      std::fclose(in);
      put(path.filename().string() + ".head", as, head);
    }
  }
  std::printf("make_corpus: %zu reader seeds in %s\n", files, dir.c_str());
  return ok ? 0 : 1;
}

// ---- seeds of the encoder's round-trip fuzzer --------------------------------------

int roundtrip_seeds(const fs::path& dir) {
  fs::create_directories(dir);
  size_t files = 0;
  bool ok = true;
  // fuzz_roundtrip.cpp: byte 0 bits (4 + b % 18) and geometry (b / 18: automatic,
  // tree, occupancy), byte 1 coder | effort << 2 | threads << 3 | small chunks << 4 |
  // chunk size << 5, byte 2 mode | (scale + 32) << 2.
  auto put = [&](const std::string& name, uint8_t bits, uint8_t opts, uint8_t mode, int scale, const std::string& body,
                 int geometry = 0) {
    std::string f{char(bits - 4 + 18 * geometry), char(opts), char(mode | uint8_t(scale + 32) << 2)};
    f += body;
    if (write_file(dir / name, f.data(), f.size()))
      ++files;
    else
      ok = false;
  };
  std::string plane8, sheet16, walk, sheet64, nan64, huge64, tiny64;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j) plane8 += std::string{char(i * 3), char(j * 3), char((i * j) % 5)};
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      const int16_t v[3] = {int16_t(i * 300), int16_t(j * 300), int16_t(2000 * std::sin(i * 0.4) * std::cos(j * 0.3))};
      for (int16_t c : v) sheet16 += std::string{char(uint16_t(c) & 0xFF), char(uint16_t(c) >> 8)};
    }
  for (int row = 0; row < 6; ++row) {  // steps of 16 are one grid unit in the walk
    for (int i = 0; i < 20; ++i) walk += std::string{char(16), char(0), char(i % 4 == 0 ? 16 : 0)};
    walk += std::string{char(-128), char(16), char(0)};
  }
  auto dbl = [](std::string& s, double v) {
    char b[8];
    std::memcpy(b, &v, 8);
    s.append(b, 8);
  };
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) {
      dbl(sheet64, i * 0.1);
      dbl(sheet64, j * 0.1);
      dbl(sheet64, 0.05 * std::sin(i + j));
    }
  nan64 = sheet64.substr(0, 24 * 10);
  dbl(nan64, 1.0);
  dbl(nan64, std::nan(""));
  dbl(nan64, 2.0);
  dbl(huge64, -1.7e308);
  dbl(huge64, 0);
  dbl(huge64, 0);
  dbl(huge64, 1.7e308);
  dbl(huge64, 1);
  dbl(huge64, 2);
  for (int i = 0; i < 5; ++i) {
    dbl(tiny64, 1.0 + i * 1e-300);
    dbl(tiny64, 1.0);
    dbl(tiny64, 1.0);
  }
  put("plane8-axial", 12, 0, 0, 0, plane8);
  put("plane8-radial-chunks", 12, 1 | 1 << 4 | 1 << 5, 0, 0, plane8);
  put("plane8-auto-effort2-threads", 8, 2 | 1 << 2 | 1 << 3, 0, -3, plane8);
  put("sheet16-auto", 16, 2, 1, 0, sheet16);
  put("sheet16-radial-b21", 21, 1, 1, 4, sheet16);
  put("walk-axial-b4", 4, 0, 2, 0, walk);
  put("walk-auto-chunks", 12, 2 | 1 << 4, 2, 0, walk);
  put("sheet64-auto", 12, 2, 3, 0, sheet64);
  put("nan64", 12, 0, 3, 0, nan64);
  put("huge64", 12, 0, 3, 0, huge64);
  put("tiny64", 21, 0, 3, 0, tiny64);
  put("plane8-tree", 12, 0, 0, 0, plane8, 1);
  put("plane8-occupancy-chunks", 12, 1 << 4 | 1 << 5, 0, 0, plane8, 2);
  put("sheet16-occupancy-b21", 21, 2, 1, 4, sheet16, 2);
  put("walk-occupancy-b4", 4, 0, 2, 0, walk, 2);
  put("sheet64-occupancy-effort2", 12, 2 | 1 << 2, 3, 0, sheet64, 2);
  std::printf("make_corpus: %zu round-trip seeds in %s\n", files, dir.c_str());
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--roundtrip") return roundtrip_seeds(argv[2]);
  if (argc >= 3 && std::string(argv[1]) == "--readers") {
    std::string models;
    if (argc == 5 && std::string(argv[3]) == "--models")
      models = argv[4];
    else if (argc != 3) {
      std::fprintf(stderr, "usage: make_corpus --readers OUT_DIR [--models DIR]\n");
      return 1;
    }
    return reader_seeds(argv[2], models);
  }
  Writer w;
  std::string models;
  size_t max_bytes = 20000;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--models" && i + 1 < argc)
      models = argv[++i];
    else if (a == "--max-bytes" && i + 1 < argc)
      max_bytes = std::stoul(argv[++i]);
    else if (w.dir.empty() && a[0] != '-')
      w.dir = a;
    else {
      std::fprintf(stderr, "usage: make_corpus OUT_DIR [--models DIR] [--max-bytes N]\n");
      return 1;
    }
  }
  if (w.dir.empty()) {
    std::fprintf(stderr, "usage: make_corpus OUT_DIR [--models DIR] [--max-bytes N]\n");
    return 1;
  }
  fs::create_directories(w.dir);
  bool ok = true;

  const std::vector<std::pair<std::string, Points>> shapes = {
      {"grid", grid(6, 6, 3, 0.1)},     {"sheet", wavy_sheet(16)},
      {"sphere", sphere(300)},          {"noise", noise(120, 11)},
      {"dups", duplicates(12)},         {"twoparts", two_parts()},
      {"manyparts", many_parts(13)},    {"line", line(200)},
      {"onepoint", {0.5, -2.0, 3.25}},  {"twopoints", {0, 0, 0, 1, 1, 1}},
      {"allsame", Points(3 * 17, 4.0)}, {"faroffset", far_offset()},
      {"sparse", sparse_shell(14)},
  };
  for (const auto& [name, pts] : shapes)
    for (ptz::Coder coder : {ptz::Coder::axial, ptz::Coder::radial})
      for (int bits : {4, 8, 12, 17, 21}) {
        // Every shape at 12 bits; the other depths for a subset, to keep the corpus small.
        bool wide = name == "grid" || name == "sheet" || name == "sphere" || name == "noise" || name == "dups" ||
                    name == "onepoint" || name == "sparse";
        if (bits != 12 && !wide) continue;
        std::string file = name + "-" + coder_tag(coder) + "-b" + std::to_string(bits) + ".ptz";
        ok &= w.encode(file, pts, coder, bits) > 0;
      }

  // Occupancy chunks (FORMAT.md section 6), alone and spliced after a tree chunk.
  for (const auto& [name, pts] : shapes)
    for (int bits : {4, 12, 21}) {
      const std::string file = name + "-occupancy-b" + std::to_string(bits) + ".ptz";
      ok &= w.encode(file, pts, ptz::Coder::axial, bits, true, ptz::GeometryChoice::occupancy) > 0;
    }
  for (const char* name : {"sheet", "dups", "sparse"}) {
    const std::string tree = std::string(name) + "-axial-b12.ptz", occupancy = std::string(name) + "-occupancy-b12.ptz";
    ptz::Header a, b;
    const std::vector<uint8_t>&ft = w.encoded[tree], &fo = w.encoded[occupancy];
    if (!ptz::read_header(ft.data(), ft.size(), a).ok() || !ptz::read_header(fo.data(), fo.size(), b).ok()) continue;
    std::vector<uint8_t> mixed;
    // The occupancy file's header takes the tree chunk's coder and contexts (it has none of its own).
    std::vector<uint8_t> occupancy_like = fo;
    occupancy_like[17] = uint8_t(a.coder);
    occupancy_like[19] = uint8_t(a.contexts);
    ptz::seal_checksums(occupancy_like.data(), occupancy_like.size());
    if (!splice({ft, occupancy_like}, mixed) || !w.check(mixed, a.points + b.points)) {
      ok = false;
      continue;
    }
    ok &= w.write(std::string("mixed-") + name + "-b12.ptz", mixed);
  }

  // Multi-chunk files: splice encoder output that shares bits, coder and contexts.
  size_t spliced = 0;
  for (ptz::Coder coder : {ptz::Coder::axial, ptz::Coder::radial})
    for (int bits : {8, 12, 21}) {
      std::map<int, std::vector<std::vector<uint8_t>>> by_ctx;
      for (const auto& [name, f] : w.encoded) {
        ptz::Header h;
        if (!ptz::read_header(f.data(), f.size(), h).ok() || h.coder != coder || h.bits != bits) continue;
        if (f.size() > 2000) continue;
        by_ctx[int(h.contexts)].push_back(f);
      }
      for (auto& [ctx, files] : by_ctx) {
        if (files.size() < 2) continue;
        std::vector<std::vector<uint8_t>> pick(files.begin(), files.begin() + long(std::min<size_t>(3, files.size())));
        std::vector<uint8_t> out;
        uint64_t points = 0;
        for (const auto& f : pick) {
          ptz::Header h;
          ptz::read_header(f.data(), f.size(), h);
          points += h.points;
        }
        if (!splice(pick, out) || !w.check(out, points)) {
          ok = false;
          continue;
        }
        ok &= w.write(std::string("chunks") + std::to_string(pick.size()) + "-" + coder_tag(coder) + "-b" +
                          std::to_string(bits) + "-ctx" + std::to_string(ctx) + ".ptz",
                      out);
        ++spliced;
      }
    }

  size_t model_files = 0;
  if (!models.empty()) {
    for (const fs::path& path : model_paths(models)) {
      ptz::io::PointSet ps;
      std::string error;
      if (!ptz::io::read_points(path.string(), ps, error) || ps.size() == 0) {
        std::fprintf(stderr, "make_corpus: skipping %s: %s\n", path.c_str(), error.c_str());
        continue;
      }
      struct Variant {
        const char* kind;
        int bits;
      };
      for (Variant v : {Variant{"stride", 12}, Variant{"patch", 16}})
        for (ptz::Coder coder : {ptz::Coder::axial, ptz::Coder::radial}) {
          std::string file =
              path.stem().string() + "-" + v.kind + "-" + coder_tag(coder) + "-b" + std::to_string(v.bits) + ".ptz";
          // Halve the subset until the file fits.
          for (size_t n = 4000; n >= 50; n /= 2) {
            Points sub = std::string(v.kind) == "stride" ? strided(ps.xyz, n) : patch(ps.xyz, n);
            size_t size = w.encode(file, sub, coder, v.bits, false);
            if (size == 0) {
              ok = false;
              break;
            }
            if (size <= max_bytes) {
              ok &= w.write(file, w.encoded[file]);
              ++model_files;
              break;
            }
          }
          w.encoded.erase(file);
        }
    }
  }
  std::printf(
      "make_corpus: %zu files, %zu bytes in %s (%zu multi-chunk, %zu from models; contexts simple %zu, rich %zu)\n",
      w.files, w.bytes, w.dir.c_str(), spliced, model_files, w.by_contexts[0], w.by_contexts[1]);
  return ok ? 0 : 1;
}
