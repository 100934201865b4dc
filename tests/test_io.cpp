// Tests of the point-file readers, the PLY writer and the atomic file writer
// (native/io).  Most inputs are built in memory; the tests of the shared
// real-world models are skipped where those are absent.
// The tests build compressed PCD files themselves; ptz_io keeps liblzf's
// include folder private, so look for the header in both usual places.
#if __has_include(<lzf.h>)
#include <lzf.h>
#else
#include <liblzf/lzf.h>
#endif

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "io/atomic_file.h"
#include "io/io.h"
#include "skip.h"

namespace fs = std::filesystem;
using ptz::io::PointSet;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

struct Read {
  bool ok = false;
  PointSet points;
  std::string error;
};

Read read_mem(const std::string& name, const std::string& bytes) {
  Read r;
  r.ok = ptz::io::read_points_from_memory(name, reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), r.points,
                                          r.error);
  return r;
}

Read read_mem(const std::string& name, const std::vector<uint8_t>& bytes) {
  return read_mem(name, std::string(bytes.begin(), bytes.end()));
}

Read read_file(const std::string& path) {
  Read r;
  r.ok = ptz::io::read_points(path, r.points, r.error);
  return r;
}

// A failed read: one line that names the input and contains `part`.
void require_error(const Read& r, const std::string& name, const std::string& part) {
  INFO("error: " << r.error);
  REQUIRE_FALSE(r.ok);
  CHECK(r.error.rfind(name + ": ", 0) == 0);
  CHECK(r.error.find(part) != std::string::npos);
  CHECK(r.error.find('\n') == std::string::npos);
  CHECK(r.points.xyz.empty());
}

void require_points(const Read& r, const std::vector<double>& xyz, uint64_t dropped = 0) {
  INFO("error: " << r.error);
  REQUIRE(r.ok);
  CHECK(r.error.empty());
  CHECK(r.points.xyz == xyz);
  CHECK(r.points.dropped == dropped);
}

// Little- and big-endian byte strings, assembled from the value bits so the
// tests do not depend on the host byte order.
template <typename T>
uint64_t bits_of(T v) {
  if constexpr (std::is_floating_point_v<T>) {
    using U = std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>;
    U u;
    std::memcpy(&u, &v, sizeof u);
    return u;
  } else {
    return static_cast<uint64_t>(static_cast<std::make_unsigned_t<T>>(v));
  }
}

struct Bytes {
  std::string s;
  Bytes& text(const std::string& t) {
    s += t;
    return *this;
  }
  template <typename T>
  Bytes& le(T v) {
    uint64_t b = bits_of(v);
    for (size_t i = 0; i < sizeof(T); ++i) s.push_back(static_cast<char>(b >> (8 * i)));
    return *this;
  }
  template <typename T>
  Bytes& be(T v) {
    uint64_t b = bits_of(v);
    for (size_t i = sizeof(T); i-- > 0;) s.push_back(static_cast<char>(b >> (8 * i)));
    return *this;
  }
  template <typename T>
  Bytes& le3(T x, T y, T z) {
    return le(x).le(y).le(z);
  }
  template <typename T>
  Bytes& be3(T x, T y, T z) {
    return be(x).be(y).be(z);
  }
};

std::string ply_header(const std::string& format, const std::string& body) {
  return "ply\nformat " + format + " 1.0\n" + body + "end_header\n";
}

// PCD binary_compressed body: the two sizes, then LZF data.
std::string lzf_block(const std::string& raw) {
  std::vector<char> packed(raw.size() * 2 + 64);
  unsigned n =
      lzf_compress(raw.data(), static_cast<unsigned>(raw.size()), packed.data(), static_cast<unsigned>(packed.size()));
  REQUIRE(n > 0);
  Bytes b;
  b.le<uint32_t>(n).le<uint32_t>(static_cast<uint32_t>(raw.size()));
  return b.s + std::string(packed.data(), n);
}

std::string pcd_header(const std::string& fields, const std::string& size, const std::string& type,
                       const std::string& count, int width, int height, const std::string& data) {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " + size + "\nTYPE " +
         type + "\nCOUNT " + count + "\nWIDTH " + std::to_string(width) + "\nHEIGHT " + std::to_string(height) +
         "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(width * height) + "\nDATA " + data + "\n";
}

std::string xyz_pcd_binary(int points) {
  Bytes b;
  b.text(pcd_header("x y z", "4 4 4", "F F F", "1 1 1", points, 1, "binary"));
  for (int i = 0; i < points; ++i) b.le3<float>(float(i), float(i + 1), float(i + 2));
  return b.s;
}

std::string shared_model(const std::string& file) { return ptz_test::shared_dir("models") + "/" + file; }

// A successful read whose attributes are exactly these (bits 0: none).
void require_colour(const Read& r, const std::vector<uint16_t>& colour, int bits) {
  INFO("error: " << r.error);
  REQUIRE(r.ok);
  CHECK(r.points.colour == colour);
  CHECK(r.points.colour_bits == bits);
  CHECK(ptz::io::check_attributes(r.points).empty());
}

void require_intensity(const Read& r, const std::vector<uint16_t>& intensity, int bits) {
  INFO("error: " << r.error);
  REQUIRE(r.ok);
  CHECK(r.points.intensity == intensity);
  CHECK(r.points.intensity_bits == bits);
  CHECK(ptz::io::check_attributes(r.points).empty());
}

// True when one of the warnings contains `part`.
bool warned(const Read& r, const std::string& part) {
  for (const std::string& w : r.points.warnings)
    if (w.find(part) != std::string::npos) return true;
  return false;
}

Read read_geometry(const std::string& name, const std::string& bytes) {
  Read r;
  ptz::io::ReadOptions options;
  options.attributes = false;
  r.ok = ptz::io::read_points_from_memory(name, reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), r.points,
                                          r.error, options);
  return r;
}

// A fresh empty folder under the system temp dir, removed at scope exit.
struct TempDir {
  fs::path path;
  TempDir() {
    std::random_device rd;
    path = fs::temp_directory_path() / ("ptz_io_test_" + std::to_string(rd()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(path)) names.push_back(e.path().filename().string());
    return names;
  }
};

}  // namespace

// =============================================================== PLY

TEST_CASE("ply: reads ascii vertices with comments and obj_info", "[io][ply]") {
  std::string ply = ply_header("ascii",
                               "comment made by hand\nobj_info scanner 3\nelement vertex 2\n"
                               "property float x\nproperty float y\nproperty float z\n") +
                    "1 2 3\n-4.5 5e-1 +6\n";
  Read r = read_mem("a.ply", ply);
  require_points(r, {1, 2, 3, -4.5, 0.5, 6});
  CHECK(r.points.format == "ply-ascii");
}

TEST_CASE("ply: reads binary little-endian float x,y,z", "[io][ply]") {
  std::string ply = Bytes()
                        .text(ply_header("binary_little_endian",
                                         "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n"))
                        .le3<float>(1.5f, -2.25f, 3.0f)
                        .le3<float>(0.1f, 0.2f, 0.3f)
                        .s;
  Read r = read_mem("a.ply", ply);
  require_points(r, {1.5, -2.25, 3.0, double(0.1f), double(0.2f), double(0.3f)});
  CHECK(r.points.format == "ply-binary_little_endian");
}

TEST_CASE("ply: reads binary big-endian with double x,y,z", "[io][ply]") {
  std::string ply = Bytes()
                        .text(ply_header("binary_big_endian",
                                         "element vertex 2\nproperty double x\nproperty double y\nproperty double z\n"))
                        .be(0.1)
                        .be(-1e300)
                        .be(512743.123456789)
                        .be(1.0 / 3)
                        .be(-0.0)
                        .be(5403547.987654321)
                        .s;
  Read r = read_mem("a.ply", ply);
  require_points(r, {0.1, -1e300, 512743.123456789, 1.0 / 3, -0.0, 5403547.987654321});
  CHECK(r.points.format == "ply-binary_big_endian");
}

TEST_CASE("ply: every scalar type name is accepted for x,y,z", "[io][ply]") {
  struct Type {
    const char* name;
    int size;
    bool is_signed, is_float;
  };
  const Type types[] = {
      {"char", 1, true, false},  {"int8", 1, true, false},   {"uchar", 1, false, false},  {"uint8", 1, false, false},
      {"short", 2, true, false}, {"int16", 2, true, false},  {"ushort", 2, false, false}, {"uint16", 2, false, false},
      {"int", 4, true, false},   {"int32", 4, true, false},  {"uint", 4, false, false},   {"uint32", 4, false, false},
      {"float", 4, true, true},  {"float32", 4, true, true}, {"double", 8, true, true},   {"float64", 8, true, true},
  };
  for (const Type& t : types) {
    for (bool big : {false, true}) {
      INFO("type " << t.name << (big ? " big-endian" : " little-endian"));
      std::string props;
      for (const char* axis : {"x", "y", "z"}) props += std::string("property ") + t.name + " " + axis + "\n";
      Bytes b;
      b.text(ply_header(big ? "binary_big_endian" : "binary_little_endian", "element vertex 1\n" + props));
      const double values[3] = {t.is_signed ? -7.0 : 7.0, 100.0, 0.0};
      for (double v : values) {
        if (t.is_float && t.size == 4)
          big ? b.be(float(v)) : b.le(float(v));
        else if (t.is_float)
          big ? b.be(v) : b.le(v);
        else if (t.size == 1)
          b.le<int8_t>(int8_t(v));
        else if (t.size == 2)
          big ? b.be<int16_t>(int16_t(v)) : b.le<int16_t>(int16_t(v));
        else
          big ? b.be<int32_t>(int32_t(v)) : b.le<int32_t>(int32_t(v));
      }
      require_points(read_mem("t.ply", b.s), {values[0], values[1], values[2]});
      // The same type in an ascii file.
      std::string ascii = ply_header("ascii", "element vertex 1\n" + props) + (t.is_signed ? "-7" : "7") + " 100 0\n";
      require_points(read_mem("t.ply", ascii), {values[0], values[1], values[2]});
    }
  }
}

TEST_CASE("ply: unsigned and signed extremes of 32-bit types convert exactly", "[io][ply]") {
  std::string ply = Bytes()
                        .text(ply_header("binary_little_endian",
                                         "element vertex 1\nproperty uint x\nproperty int y\nproperty ushort z\n"))
                        .le<uint32_t>(4294967295u)
                        .le<int32_t>(-2147483647 - 1)
                        .le<uint16_t>(65535)
                        .s;
  require_points(read_mem("a.ply", ply), {4294967295.0, -2147483648.0, 65535.0});
}

TEST_CASE("ply: finds x,y,z and colour by name among normals", "[io][ply]") {
  std::string header = ply_header("binary_little_endian",
                                  "element vertex 2\nproperty uchar red\nproperty float nx\nproperty float z\n"
                                  "property float ny\nproperty double y\nproperty uchar green\nproperty float x\n"
                                  "property uchar blue\n");
  Bytes b;
  b.text(header);
  b.le<uint8_t>(255).le(0.5f).le(3.0f).le(0.25f).le(2.0).le<uint8_t>(7).le(1.0f).le<uint8_t>(9);
  b.le<uint8_t>(0).le(0.5f).le(6.0f).le(0.25f).le(5.0).le<uint8_t>(7).le(4.0f).le<uint8_t>(10);
  Read r = read_mem("a.ply", b.s);
  require_points(r, {1, 2, 3, 4, 5, 6});
  require_colour(r, {255, 7, 9, 0, 7, 10}, 8);
  CHECK(r.points.intensity_bits == 0);
  CHECK(r.points.warnings.empty());
}

TEST_CASE("ply: skips a face element with list properties before the vertices", "[io][ply]") {
  std::string decl =
      "element face 2\nproperty list uchar int vertex_indices\nproperty uchar flags\n"
      "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
      "element edge 1\nproperty int vertex1\nproperty int vertex2\n";
  SECTION("binary") {
    Bytes b;
    b.text(ply_header("binary_little_endian", decl));
    b.le<uint8_t>(3).le<int32_t>(0).le<int32_t>(1).le<int32_t>(1).le<uint8_t>(9);
    b.le<uint8_t>(4).le<int32_t>(1).le<int32_t>(0).le<int32_t>(1).le<int32_t>(0).le<uint8_t>(9);
    b.le3(1.0f, 2.0f, 3.0f).le3(4.0f, 5.0f, 6.0f);
    b.le<int32_t>(0).le<int32_t>(1);
    require_points(read_mem("a.ply", b.s), {1, 2, 3, 4, 5, 6});
  }
  SECTION("ascii") {
    std::string ply = ply_header("ascii", decl) + "3 0 1 1 9\n4 1 0 1 0 9\n1 2 3\n4 5 6\n0 1\n";
    require_points(read_mem("a.ply", ply), {1, 2, 3, 4, 5, 6});
  }
}

TEST_CASE("ply: skips fixed-size elements and property-less elements before the vertices", "[io][ply]") {
  std::string decl =
      "element camera 1\nproperty float view_px\nproperty double view_py\n"
      "element nothing 1000000000000\n"
      "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n";
  Bytes b;
  b.text(ply_header("binary_little_endian", decl)).le(9.0f).le(8.0).le3(1.0f, 2.0f, 3.0f);
  require_points(read_mem("a.ply", b.s), {1, 2, 3});
  std::string ascii = ply_header("ascii", decl) + "9 8\n1 2 3\n";
  require_points(read_mem("a.ply", ascii), {1, 2, 3});
}

TEST_CASE("ply: faces after the vertices are not needed", "[io][ply]") {
  // The face element claims more data than there is, but only vertices are read.
  std::string decl =
      "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1000\nproperty list uchar int vertex_indices\n";
  Bytes b;
  b.text(ply_header("binary_little_endian", decl)).le3(1.0f, 2.0f, 3.0f).le<uint8_t>(3);
  require_points(read_mem("a.ply", b.s), {1, 2, 3});
}

TEST_CASE("ply: list property inside the vertex element is skipped", "[io][ply]") {
  std::string decl =
      "element vertex 2\nproperty float x\nproperty list uchar float weights\nproperty float y\n"
      "property list ushort uchar tags\nproperty float z\n";
  SECTION("binary little-endian") {
    Bytes b;
    b.text(ply_header("binary_little_endian", decl));
    b.le(1.0f).le<uint8_t>(2).le(0.5f).le(0.5f).le(2.0f).le<uint16_t>(0).le(3.0f);
    b.le(4.0f).le<uint8_t>(0).le(5.0f).le<uint16_t>(3).le<uint8_t>(1).le<uint8_t>(2).le<uint8_t>(3).le(6.0f);
    require_points(read_mem("a.ply", b.s), {1, 2, 3, 4, 5, 6});
  }
  SECTION("binary big-endian") {
    Bytes b;
    b.text(ply_header("binary_big_endian", decl));
    b.be(1.0f).be<uint8_t>(1).be(0.5f).be(2.0f).be<uint16_t>(2).be<uint8_t>(1).be<uint8_t>(2).be(3.0f);
    require_points(read_mem("a.ply", b.s + std::string(15, '\0')), {1, 2, 3, 0, 0, 0});
  }
  SECTION("ascii") {
    std::string ply = ply_header("ascii", decl) + "1 2 0.5 0.5 2 0 3\n4 0 5 3 1 2 3 6\n";
    require_points(read_mem("a.ply", ply), {1, 2, 3, 4, 5, 6});
  }
}

TEST_CASE("ply: NaN and infinite coordinates are dropped and counted", "[io][ply]") {
  std::vector<double> xyz = {1, 2, 3, kNaN, 0, 0, 0, kInf, 0, 0, 0, -kInf, 4, 5, 6};
  std::vector<uint8_t> bytes;
  ptz::io::write_ply_to_memory(xyz.data(), 5, 0.0, bytes);
  require_points(read_mem("a.ply", bytes), {1, 2, 3, 4, 5, 6}, 3);
  std::string ascii = ply_header("ascii", "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n") +
                      "nan 0 0\n1 inf 2\n7 8 9\n";
  require_points(read_mem("a.ply", ascii), {7, 8, 9}, 2);
}

TEST_CASE("ply: empty vertex element gives an empty point set", "[io][ply]") {
  std::string ply =
      ply_header("binary_little_endian", "element vertex 0\nproperty float x\nproperty float y\nproperty float z\n");
  Read r = read_mem("a.ply", ply);
  require_points(r, {});
}

TEST_CASE("ply: CRLF line endings are accepted", "[io][ply]") {
  std::string ply =
      "ply\r\nformat ascii 1.0\r\nelement vertex 1\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\n"
      "end_header\r\n1 2 3\r\n";
  require_points(read_mem("a.ply", ply), {1, 2, 3});
  std::string bin = Bytes()
                        .text(
                            "ply\r\nformat binary_little_endian 1.0\r\nelement vertex 1\r\nproperty float x\r\n"
                            "property float y\r\nproperty float z\r\nend_header\r\n")
                        .le3(1.0f, 2.0f, 3.0f)
                        .s;
  require_points(read_mem("a.ply", bin), {1, 2, 3});
}

TEST_CASE("ply: declared vertex count larger than the data is an error", "[io][ply]") {
  std::string decl = "element vertex 5\nproperty float x\nproperty float y\nproperty float z\n";
  SECTION("ascii") {
    Read r = read_mem("bunny.ply", ply_header("ascii", decl) + "1 2 3\n4 5 6\n");
    require_error(r, "bunny.ply", "line 3: vertex count 5 but file ends after 2 vertices");
  }
  SECTION("binary body shorter than declared") {
    Bytes b;
    b.text(ply_header("binary_little_endian", decl)).le3(1.0f, 2.0f, 3.0f).le3(4.0f, 5.0f, 6.0f).le(7.0f);
    require_error(read_mem("bunny.ply", b.s), "bunny.ply", "vertex count 5 but file ends after 2 vertices");
  }
  SECTION("binary with a list property, data ending inside a vertex") {
    std::string with_list =
        "element vertex 3\nproperty list uchar int i\nproperty float x\nproperty float y\n"
        "property float z\n";
    Bytes b;
    b.text(ply_header("binary_little_endian", with_list)).le<uint8_t>(2).le<int32_t>(7).le<int32_t>(8);
    b.le3(1.0f, 2.0f, 3.0f).le<uint8_t>(0);
    b.le(1.0f).le(2.0f).le(3.0f).le<uint8_t>(0).le(1.0f);  // the third vertex is cut short
    require_error(read_mem("b.ply", b.s), "b.ply", "file ends after 2 vertices");
  }
  SECTION("elements before the vertices truncated") {
    Bytes b;
    b.text(ply_header("binary_little_endian", "element face 3\nproperty list uchar int i\n" + decl));
    b.le<uint8_t>(1).le<int32_t>(0);
    require_error(read_mem("b.ply", b.s), "b.ply", "element 'face' count 3");
  }
}

TEST_CASE("ply: a header claiming 10^12 vertices fails fast without allocating", "[io][ply]") {
  std::string decl = "element vertex 1000000000000\nproperty double x\nproperty double y\nproperty double z\n";
  Bytes b;
  b.text(ply_header("binary_little_endian", decl)).le3(1.0, 2.0, 3.0);
  require_error(read_mem("big.ply", b.s), "big.ply", "vertex count 1000000000000 but file ends after 1 vertices");
  Bytes l;
  l.text(ply_header("binary_little_endian",
                    "element vertex 1000000000000\nproperty list uint float v\n"
                    "property float x\nproperty float y\nproperty float z\n"))
      .le<uint32_t>(0)
      .le3(1.0f, 2.0f, 3.0f);
  require_error(read_mem("big.ply", l.s), "big.ply", "cannot fit in the remaining 16 bytes");
  require_error(read_mem("big.ply", ply_header("ascii", decl) + "1 2 3\n"), "big.ply", "file ends after 1 vertices");
  require_error(read_mem("big.ply", ply_header("binary_little_endian", "element vertex 99999999999999999999\n")),
                "big.ply", "not a non-negative integer");
}

TEST_CASE("ply: list property with absurd count is an error", "[io][ply]") {
  SECTION("in a face element before the vertices") {
    Bytes b;
    b.text(ply_header("binary_little_endian",
                      "element face 1\nproperty list uint int vertex_indices\n"
                      "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"))
        .le<uint32_t>(4000000000u)
        .le<int32_t>(0)
        .le3(1.0f, 2.0f, 3.0f);
    require_error(read_mem("a.ply", b.s), "a.ply", "list 'vertex_indices' count 4000000000 exceeds the remaining");
  }
  SECTION("inside the vertex element") {
    Bytes b;
    b.text(ply_header("binary_big_endian",
                      "element vertex 1\nproperty list int double junk\nproperty float x\n"
                      "property float y\nproperty float z\n"))
        .be<int32_t>(2147483647)
        .be3(1.0f, 2.0f, 3.0f);
    require_error(read_mem("a.ply", b.s), "a.ply", "count 2147483647 exceeds");
  }
  SECTION("negative count in binary") {
    Bytes b;
    b.text(ply_header("binary_little_endian",
                      "element face 1\nproperty list char int vertex_indices\n"
                      "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"))
        .le<int8_t>(-3)
        .le3(1.0f, 2.0f, 3.0f);
    require_error(read_mem("a.ply", b.s), "a.ply", "negative count");
  }
  SECTION("ascii") {
    std::string decl =
        "element face 1\nproperty list uint int vertex_indices\nelement vertex 1\n"
        "property float x\nproperty float y\nproperty float z\n";
    require_error(read_mem("a.ply", ply_header("ascii", decl) + "4000000000 0 1 2\n1 2 3\n"), "a.ply",
                  "line 10: list 'vertex_indices' declares 4000000000 values but the line has 3");
    require_error(read_mem("a.ply", ply_header("ascii", decl) + "-1 0 1 2\n1 2 3\n"), "a.ply",
                  "line 10: list count '-1' is not a non-negative integer");
  }
}

TEST_CASE("ply: truncated header is an error", "[io][ply]") {
  std::string full =
      ply_header("binary_little_endian", "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n");
  require_error(read_mem("a.ply", full.substr(0, full.find("end_header"))), "a.ply", "without 'end_header'");
  require_error(read_mem("a.ply", "ply\n"), "a.ply", "without 'end_header'");
  require_error(read_mem("a.ply", "ply"), "a.ply", "without 'end_header'");
  require_error(read_mem("a.ply", full.substr(0, full.find("property float z"))), "a.ply", "without 'end_header'");
  require_error(read_mem("a.ply", full.substr(0, full.find("property float z") + 12)), "a.ply",
                "line 6: unknown property type 'flo'");
  require_error(read_mem("a.ply", ""), "a.ply", "first line is not 'ply'");
}

TEST_CASE("ply: missing x/y/z property is an error", "[io][ply]") {
  std::string decl = "element vertex 1\nproperty float x\nproperty float z\n";
  require_error(read_mem("a.ply", ply_header("ascii", decl) + "1 2\n"), "a.ply",
                "line 3: vertex element has no 'y' property");
  require_error(read_mem("a.ply", ply_header("ascii",
                                             "element vertex 1\nproperty list uchar float x\n"
                                             "property float y\nproperty float z\n")),
                "a.ply", "vertex property 'x' is a list");
  require_error(read_mem("a.ply", ply_header("ascii", "element face 0\nproperty list uchar int vertex_indices\n")),
                "a.ply", "no 'vertex' element");
}

TEST_CASE("ply: unknown property type is an error", "[io][ply]") {
  require_error(read_mem("a.ply", ply_header("ascii", "element vertex 1\nproperty half x\n")), "a.ply",
                "line 4: unknown property type 'half'");
  require_error(read_mem("a.ply", ply_header("ascii", "element vertex 1\nproperty list float int x\n")), "a.ply",
                "list count type must be an integer type");
  require_error(read_mem("a.ply", ply_header("ascii", "element vertex 1\nproperty list uchar quad x\n")), "a.ply",
                "unknown property type 'quad'");
  require_error(read_mem("a.ply", ply_header("ascii", "element vertex 1\nproperty float\n")), "a.ply",
                "missing property name");
}

TEST_CASE("ply: malformed header lines are errors", "[io][ply]") {
  require_error(read_mem("a.ply", ply_header("binary_middle_endian", "")), "a.ply", "unknown PLY format");
  require_error(read_mem("a.ply", "ply\nelement vertex 0\nend_header\n"), "a.ply", "end_header before any 'format'");
  require_error(read_mem("a.ply", ply_header("ascii", "property float x\n")), "a.ply",
                "property declared before any element");
  require_error(read_mem("a.ply", ply_header("ascii", "element vertex -1\n")), "a.ply", "not a non-negative integer");
  require_error(read_mem("a.ply", ply_header("ascii", "element vertex\n")), "a.ply", "missing element count");
  require_error(read_mem("a.ply", ply_header("ascii", "elephant vertex 3\n")), "a.ply",
                "unknown header keyword 'elephant'");
}

TEST_CASE("ply: ascii vertex lines with wrong values are errors naming the line", "[io][ply]") {
  std::string header = ply_header("ascii", "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n");
  require_error(read_mem("a.ply", header + "1 2\n3 4 5\n"), "a.ply", "line 8: too few values for element 'vertex'");
  require_error(read_mem("a.ply", header + "1 2 3 4\n3 4 5\n"), "a.ply", "line 8: more values than the properties");
  require_error(read_mem("a.ply", header + "1 2 3\n3 four 5\n"), "a.ply", "line 9: 'four' is not a number");
}

// ---- PLY colour and intensity

TEST_CASE("ply: uchar red green blue give 8-bit colour, dropped with their NaN vertex", "[io][ply][attr]") {
  Bytes b;
  b.text(ply_header("binary_little_endian",
                    "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                    "property uchar red\nproperty uchar green\nproperty uchar blue\n"));
  b.le3(1.f, 2.f, 3.f).le<uint8_t>(10).le<uint8_t>(20).le<uint8_t>(30);
  b.le3(float(kNaN), 0.f, 0.f).le<uint8_t>(99).le<uint8_t>(99).le<uint8_t>(99);
  b.le3(4.f, 5.f, 6.f).le<uint8_t>(255).le<uint8_t>(0).le<uint8_t>(128);
  Read r = read_mem("c.ply", b.s);
  require_points(r, {1, 2, 3, 4, 5, 6}, 1);
  require_colour(r, {10, 20, 30, 255, 0, 128}, 8);
}

TEST_CASE("ply: ushort colour in big-endian PLY stays 16-bit, even when its values are small", "[io][ply][attr]") {
  Bytes b;
  b.text(ply_header("binary_big_endian",
                    "element vertex 2\nproperty double x\nproperty double y\nproperty double z\n"
                    "property ushort red\nproperty ushort green\nproperty ushort blue\n"));
  b.be3(1.0, 2.0, 3.0).be<uint16_t>(65535).be<uint16_t>(256).be<uint16_t>(1);
  b.be3(4.0, 5.0, 6.0).be<uint16_t>(0).be<uint16_t>(2).be<uint16_t>(3);
  require_colour(read_mem("c.ply", b.s), {65535, 256, 1, 0, 2, 3}, 16);
  Bytes small;
  small.text(ply_header("binary_big_endian",
                        "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                        "property uint16 red\nproperty uint16 green\nproperty uint16 blue\n"));
  small.be3(1.f, 2.f, 3.f).be<uint16_t>(1).be<uint16_t>(2).be<uint16_t>(3);
  require_colour(read_mem("c.ply", small.s), {1, 2, 3}, 16);  // the declared type says 16 bits
}

TEST_CASE("ply: diffuse_red diffuse_green diffuse_blue and the uint8 alias are colour", "[io][ply][attr]") {
  std::string file = ply_header("ascii",
                                "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
                                "property uint8 diffuse_red\nproperty uint8 diffuse_green\n"
                                "property uint8 diffuse_blue\n") +
                     "1 2 3 4 5 6\n7 8 9 10 11 12\n";
  Read r = read_mem("d.ply", file);
  require_points(r, {1, 2, 3, 7, 8, 9});
  require_colour(r, {4, 5, 6, 10, 11, 12}, 8);
}

TEST_CASE("ply: colour in a vertex element with list properties is read too", "[io][ply][attr]") {
  Bytes b;
  b.text(ply_header("binary_little_endian",
                    "element vertex 2\nproperty uchar red\nproperty list uchar float extra\nproperty float x\n"
                    "property float y\nproperty float z\nproperty uchar green\nproperty uchar blue\n"
                    "property ushort intensity\n"));
  b.le<uint8_t>(1).le<uint8_t>(2).le(0.5f).le(0.5f).le3(1.f, 2.f, 3.f).le<uint8_t>(2).le<uint8_t>(3).le<uint16_t>(300);
  b.le<uint8_t>(4).le<uint8_t>(0).le3(4.f, 5.f, 6.f).le<uint8_t>(5).le<uint8_t>(6).le<uint16_t>(7);
  Read r = read_mem("l.ply", b.s);
  require_points(r, {1, 2, 3, 4, 5, 6});
  require_colour(r, {1, 2, 3, 4, 5, 6}, 8);
  require_intensity(r, {300, 7}, 16);
}

TEST_CASE("ply: ascii colour values must fit their declared type", "[io][ply][attr]") {
  std::string head = ply_header("ascii",
                                "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                                "property uchar red\nproperty uchar green\nproperty uchar blue\n");
  require_error(read_mem("a.ply", head + "1 2 3 300 0 0\n"), "a.ply", "line 11: 'red' value 300 is not a uchar");
  require_error(read_mem("a.ply", head + "1 2 3 0 -1 0\n"), "a.ply", "'green' value -1 is not a uchar");
  require_error(read_mem("a.ply", head + "1 2 3 0 0 0.5\n"), "a.ply", "'blue' value 0.5 is not a uchar");
  require_colour(read_mem("a.ply", head + "1 2 3 255 0 7\n"), {255, 0, 7}, 8);
}

TEST_CASE("ply: intensity of any integer type is 8-bit when every value is below 256, else 16-bit", "[io][ply][attr]") {
  for (const char* type : {"uchar", "ushort", "int", "uint", "short", "int32"}) {
    INFO(type);
    std::string head = ply_header("ascii", std::string("element vertex 2\nproperty float x\nproperty float y\n") +
                                               "property float z\nproperty " + type + " intensity\n");
    Read r = read_mem("i.ply", head + "1 2 3 0\n4 5 6 255\n");
    require_intensity(r, {0, 255}, 8);
    CHECK(r.points.colour_bits == 0);
    if (std::string(type) != "uchar") require_intensity(read_mem("i.ply", head + "1 2 3 0\n4 5 6 256\n"), {0, 256}, 16);
  }
}

TEST_CASE("ply: float intensity: integers as they are, fractions 0..1 scaled, others rounded with a warning",
          "[io][ply][attr]") {
  std::string head = ply_header("ascii",
                                "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                                "property float intensity\n");
  Read whole = read_mem("f.ply", head + "0 0 0 0\n1 1 1 17\n2 2 2 40000\n");
  require_intensity(whole, {0, 17, 40000}, 16);
  CHECK(whole.points.warnings.empty());
  Read fractions = read_mem("f.ply", head + "0 0 0 0\n1 1 1 0.5\n2 2 2 1\n");
  require_intensity(fractions, {0, 32768, 65535}, 16);
  CHECK(warned(fractions, "intensity: fractions 0..1 scaled to 0..65535"));
  Read rounded = read_mem("f.ply", head + "0 0 0 2.4\n1 1 1 2.6\n2 2 2 100\n");
  require_intensity(rounded, {2, 3, 100}, 8);
  CHECK(warned(rounded, "intensity: non-integral values rounded to integers"));
}

TEST_CASE("ply: intensity outside 0..65535 is an error naming the property", "[io][ply][attr]") {
  std::string head = ply_header("ascii",
                                "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
                                "property int intensity\n");
  require_error(read_mem("i.ply", head + "0 0 0 5\n1 1 1 -3\n"), "i.ply",
                "vertex property 'intensity': intensity -3 (point 2) is outside 0..65535");
  require_error(read_mem("i.ply", head + "0 0 0 70000\n1 1 1 3\n"), "i.ply", "intensity 70000 (point 1)");
  require_error(read_mem("i.ply", ply_header("ascii",
                                             "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                                             "property list uchar int intensity\n") +
                                      "0 0 0 1 5\n"),
                "i.ply", "vertex property 'intensity' is a list");
}

TEST_CASE("ply: alpha is ignored, with one warning when some point is not opaque", "[io][ply][attr]") {
  std::string head = ply_header("ascii",
                                "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
                                "property uchar red\nproperty uchar green\nproperty uchar blue\n"
                                "property uchar alpha\n");
  Read opaque = read_mem("a.ply", head + "0 0 0 1 2 3 255\n1 1 1 4 5 6 255\n");
  require_colour(opaque, {1, 2, 3, 4, 5, 6}, 8);
  CHECK(opaque.points.warnings.empty());
  Read seen = read_mem("a.ply", head + "0 0 0 1 2 3 0\n1 1 1 4 5 6 128\n");
  require_colour(seen, {1, 2, 3, 4, 5, 6}, 8);
  CHECK(seen.points.warnings == std::vector<std::string>{"alpha ignored: 2 points are not opaque"});
  Bytes b;
  b.text(ply_header("binary_little_endian",
                    "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                    "property ushort diffuse_red\nproperty ushort diffuse_green\nproperty ushort diffuse_blue\n"
                    "property float diffuse_alpha\n"));
  b.le3(1.f, 2.f, 3.f).le<uint16_t>(1).le<uint16_t>(2).le<uint16_t>(3).le(0.5f);
  Read f = read_mem("a.ply", b.s);
  require_colour(f, {1, 2, 3}, 16);
  CHECK(warned(f, "alpha ignored: 1 points are not opaque"));
}

TEST_CASE("ply: a colour property of a strange type is an error naming the property", "[io][ply][attr]") {
  auto with = [](const std::string& red) {
    return ply_header("ascii", "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n" + red +
                                   "property uchar green\nproperty uchar blue\n") +
           "1 2 3 1 2 3\n";
  };
  require_error(read_mem("s.ply", with("property double red\n")), "s.ply",
                "line 3: vertex property 'red' is double: colour must be uchar (8-bit) or ushort (16-bit)");
  require_error(read_mem("s.ply", with("property float red\n")), "s.ply", "vertex property 'red' is float");
  require_error(read_mem("s.ply", with("property int red\n")), "s.ply", "vertex property 'red' is int");
  require_error(read_mem("s.ply", with("property char red\n")), "s.ply", "vertex property 'red' is char");
  require_error(read_mem("s.ply", with("property list uchar uchar red\n")), "s.ply",
                "vertex property 'red' is a list: colour must be uchar");
}

TEST_CASE("ply: a missing colour channel or channels of different types are errors", "[io][ply][attr]") {
  std::string no_blue = ply_header("ascii",
                                   "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                                   "property uchar red\nproperty uchar green\n") +
                        "1 2 3 4 5\n";
  require_error(read_mem("m.ply", no_blue), "m.ply", "vertex element has colour but no 'blue' property");
  std::string mixed = ply_header("ascii",
                                 "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                                 "property uchar red\nproperty ushort green\nproperty uchar blue\n") +
                      "1 2 3 4 5 6\n";
  require_error(read_mem("m.ply", mixed), "m.ply", "vertex properties 'red' and 'green' differ in type");
}

TEST_CASE("ply: reading geometry only gives the points of a file whose colour is malformed", "[io][ply][attr]") {
  std::string file = ply_header("ascii",
                                "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                                "property double red\nproperty int intensity\n") +
                     "1 2 3 0.5 -7\n";
  require_error(read_mem("g.ply", file), "g.ply", "'red' is double");
  Read r = read_geometry("g.ply", file);
  require_points(r, {1, 2, 3});
  CHECK(r.points.colour.empty());
  CHECK(r.points.colour_bits == 0);
  CHECK(r.points.intensity_bits == 0);
}

// =============================================================== PCD

TEST_CASE("pcd: reads ascii data", "[io][pcd]") {
  std::string pcd = pcd_header("x y z rgb", "4 4 4 4", "F F F F", "1 1 1 1", 3, 1, "ascii") +
                    "1 2 3 4.2e6\n\n-1.5 nan 0 0\n7 8 9 1\n";
  Read r = read_mem("a.pcd", pcd);
  require_points(r, {1, 2, 3, 7, 8, 9}, 1);
  CHECK(r.points.format == "pcd-ascii");
}

TEST_CASE("pcd: reads binary data with extra fields and COUNT>1", "[io][pcd]") {
  Bytes b;
  b.text(pcd_header("normal x _ y z", "4 8 1 4 2", "F F U F I", "3 1 4 1 1", 2, 1, "binary"));
  b.le3(0.f, 0.f, 1.f).le(1.5).le<uint32_t>(0).le(2.5f).le<int16_t>(-3);
  b.le3(0.f, 1.f, 0.f).le(4.0).le<uint32_t>(0).le(5.0f).le<int16_t>(6);
  Read r = read_mem("a.pcd", b.s);
  require_points(r, {1.5, 2.5, -3, 4, 5, 6});
  CHECK(r.points.format == "pcd-binary");
}

TEST_CASE("pcd: binary_compressed organised cloud drops NaN points", "[io][pcd]") {
  // 4x3 organised cloud; fields stored one after the other (struct of arrays).
  const int w = 4, h = 3, n = w * h;
  Bytes label, x, y, z, normal, rgba;
  std::vector<double> expected;
  uint64_t dropped = 0;
  for (int i = 0; i < n; ++i) {
    bool hole = i % 3 == 1;  // Kinect-style invalid depth: all three NaN
    float fx = hole ? NAN : 0.5f * i, fy = hole ? NAN : -1.0f * i, fz = hole ? NAN : 2.0f + i;
    if (i == 6) fy = INFINITY;  // a single bad coordinate also drops the point
    label.le<uint32_t>(i);
    x.le(fx), y.le(fy), z.le(fz);
    normal.le3(0.f, 0.f, 1.f);
    rgba.le<uint32_t>(0xff00ff00u);
    if (std::isfinite(fx) && std::isfinite(fy) && std::isfinite(fz)) {
      expected.insert(expected.end(), {double(fx), double(fy), double(fz)});
    } else {
      ++dropped;
    }
  }
  std::string raw = label.s + x.s + y.s + z.s + normal.s + rgba.s;
  std::string pcd =
      pcd_header("label x y z normal rgba", "4 4 4 4 4 4", "U F F F F U", "1 1 1 1 3 1", w, h, "binary_compressed") +
      lzf_block(raw);
  Read r = read_mem("kinect.pcd", pcd);
  require_points(r, expected, dropped);
  CHECK(dropped == 5);
  CHECK(r.points.format == "pcd-binary_compressed");
}

TEST_CASE("pcd: every TYPE/SIZE combination converts to double", "[io][pcd]") {
  struct Case {
    const char* type;
    int size;
    double value;
  };
  const Case cases[] = {{"F", 4, -0.75}, {"F", 8, 0.1}, {"I", 1, -128},  {"I", 2, -32768}, {"I", 4, -2e9},
                        {"I", 8, -9e15}, {"U", 1, 255}, {"U", 2, 65535}, {"U", 4, 4e9},    {"U", 8, 1.8e19}};
  for (const Case& c : cases) {
    INFO("TYPE " << c.type << " SIZE " << c.size);
    Bytes b;
    b.text(pcd_header("x y z", std::to_string(c.size) + " 4 4", std::string(c.type) + " F F", "1 1 1", 1, 1, "binary"));
    if (c.type[0] == 'F')
      c.size == 4 ? b.le(float(c.value)) : b.le(c.value);
    else if (c.type[0] == 'I' && c.size == 1)
      b.le<int8_t>(int8_t(c.value));
    else if (c.type[0] == 'I' && c.size == 2)
      b.le<int16_t>(int16_t(c.value));
    else if (c.type[0] == 'I' && c.size == 4)
      b.le<int32_t>(int32_t(c.value));
    else if (c.type[0] == 'I')
      b.le<int64_t>(int64_t(c.value));
    else if (c.size == 1)
      b.le<uint8_t>(uint8_t(c.value));
    else if (c.size == 2)
      b.le<uint16_t>(uint16_t(c.value));
    else if (c.size == 4)
      b.le<uint32_t>(uint32_t(c.value));
    else
      b.le<uint64_t>(uint64_t(c.value));
    b.le(1.0f).le(2.0f);
    require_points(read_mem("a.pcd", b.s), {c.value, 1, 2});
  }
}

TEST_CASE("pcd: double precision UTM coordinates survive unchanged", "[io][pcd]") {
  Bytes x, y, z;
  std::vector<double> expected;
  for (int i = 0; i < 50; ++i) {
    double px = 512743.123456789 + i * 0.001, py = 5403547.987654321 - i * 0.003, pz = 308.68 + i * 1e-7;
    x.le(px), y.le(py), z.le(pz);
    expected.insert(expected.end(), {px, py, pz});
  }
  std::string pcd =
      pcd_header("x y z", "8 8 8", "F F F", "1 1 1", 50, 1, "binary_compressed") + lzf_block(x.s + y.s + z.s);
  require_points(read_mem("utm.pcd", pcd), expected);
}

TEST_CASE("pcd: older headers without VERSION, TYPE, COUNT or POINTS", "[io][pcd]") {
  std::string v05 = "COLUMNS x y z\nSIZE 4 4 4\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n";
  require_points(read_mem("old.pcd", v05), {1, 2, 3, 4, 5, 6});
  std::string no_points = "FIELDS x y z\nWIDTH 1\nHEIGHT 2\nDATA ascii\n1 2 3\n4 5 6\n";
  require_points(read_mem("old.pcd", no_points), {1, 2, 3, 4, 5, 6});
  std::string only_points = "VERSION .5\nFIELDS x y z\nPOINTS 1\nDATA ascii\n1 2 3\n";
  require_points(read_mem("old.pcd", only_points), {1, 2, 3});
}

TEST_CASE("pcd: uncompressed size not matching POINTS times point size is an error", "[io][pcd]") {
  std::string raw(24, '\0');  // two points of 3 floats
  std::string pcd = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 3, 1, "binary_compressed") + lzf_block(raw);
  require_error(read_mem("a.pcd", pcd), "a.pcd", "uncompressed size 24 but POINTS 3 x point size 12");
}

TEST_CASE("pcd: corrupt LZF data is an error", "[io][pcd]") {
  // 0x20 0x00 is a back-reference to before the start of the output.
  Bytes b;
  b.text(pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 1, 1, "binary_compressed")).le<uint32_t>(2).le<uint32_t>(12);
  b.le<uint8_t>(0x20).le<uint8_t>(0);
  require_error(read_mem("a.pcd", b.s), "a.pcd", "corrupt LZF data");
  // Valid LZF that expands to fewer bytes than declared.
  std::string short_data = lzf_block(std::string(12, 'a'));
  short_data[4] = 24;  // claim 24 uncompressed bytes for 2 points
  std::string pcd = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 2, 1, "binary_compressed") + short_data;
  require_error(read_mem("a.pcd", pcd), "a.pcd", "corrupt LZF data");
}

TEST_CASE("pcd: compressed size beyond the end of the file is an error", "[io][pcd]") {
  std::string block = lzf_block(std::string(24, '\x01'));
  std::string pcd = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 2, 1, "binary_compressed");
  require_error(read_mem("a.pcd", pcd + block.substr(0, block.size() - 1)), "a.pcd", "exceeds the");
  require_error(read_mem("a.pcd", pcd + block.substr(0, 5)), "a.pcd", "missing its 8-byte size header");
  require_error(read_mem("a.pcd", pcd), "a.pcd", "missing its 8-byte size header");
}

TEST_CASE("pcd: impossible compression ratio is rejected before allocating", "[io][pcd]") {
  // 4 bytes of "LZF" cannot expand to 120 MB.
  Bytes b;
  b.text(pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 10000000, 1, "binary_compressed"))
      .le<uint32_t>(4)
      .le<uint32_t>(120000000)
      .le<uint32_t>(0);
  require_error(read_mem("a.pcd", b.s), "a.pcd", "is impossible for 4 bytes of LZF data");
}

TEST_CASE("pcd: binary body shorter than declared is an error", "[io][pcd]") {
  std::string pcd = xyz_pcd_binary(3);
  require_error(read_mem("a.pcd", pcd.substr(0, pcd.size() - 1)), "a.pcd", "POINTS 3 but file ends after 2 points");
}

TEST_CASE("pcd: a header claiming 10^12 points fails fast", "[io][pcd]") {
  std::string header =
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1000000000000\nHEIGHT 1\n"
      "POINTS 1000000000000\n";
  require_error(read_mem("a.pcd", header + "DATA binary\n" + std::string(12, '\0')), "a.pcd",
                "POINTS 1000000000000 but file ends after 1 points");
  require_error(read_mem("a.pcd", header + "DATA binary_compressed\n" + lzf_block(std::string(12, '\0'))), "a.pcd",
                "uncompressed size 12 but POINTS 1000000000000");
  require_error(read_mem("a.pcd", header + "DATA ascii\n1 2 3\n"), "a.pcd", "file ends after 1 points");
  std::string overflow = "FIELDS x y z\nWIDTH 4294967296\nHEIGHT 4294967296\nPOINTS 0\nDATA ascii\n";
  require_error(read_mem("a.pcd", overflow), "a.pcd", "POINTS 0 but WIDTH x HEIGHT");
}

TEST_CASE("pcd: missing x/y/z field or x with COUNT>1 is an error", "[io][pcd]") {
  require_error(read_mem("a.pcd", pcd_header("x y rgb", "4 4 4", "F F F", "1 1 1", 1, 1, "ascii")), "a.pcd",
                "line 3: no 'z' field");
  require_error(read_mem("a.pcd", pcd_header("x y z", "4 4 4", "F F F", "3 1 1", 1, 1, "ascii")), "a.pcd",
                "field 'x' has COUNT > 1");
}

TEST_CASE("pcd: malformed header lines are errors", "[io][pcd]") {
  require_error(read_mem("a.pcd", pcd_header("x y z", "4 4", "F F F", "1 1 1", 1, 1, "ascii")), "a.pcd",
                "SIZE has 2 values but FIELDS has 3");
  require_error(read_mem("a.pcd", pcd_header("x y z", "4 4 4", "F F F F", "1 1 1", 1, 1, "ascii")), "a.pcd",
                "TYPE has 4 values but FIELDS has 3");
  require_error(read_mem("a.pcd", pcd_header("x y z", "4 4 4", "F F F", "1 1", 1, 1, "ascii")), "a.pcd",
                "COUNT has 2 values");
  require_error(read_mem("a.pcd", pcd_header("x y z", "2 4 4", "F F F", "1 1 1", 1, 1, "ascii")), "a.pcd",
                "field 'x': TYPE 'F' with SIZE 2 is not supported");
  require_error(read_mem("a.pcd", pcd_header("x y z", "4 4 4", "F Q F", "1 1 1", 1, 1, "ascii")), "a.pcd", "TYPE 'Q'");
  require_error(read_mem("a.pcd", pcd_header("x y z", "4 4 4", "F F F", "1 0 1", 1, 1, "ascii")), "a.pcd",
                "has COUNT 0");
  require_error(read_mem("a.pcd", pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 1, 1, "binary_lz4")), "a.pcd",
                "unknown DATA kind 'binary_lz4'");
  require_error(read_mem("a.pcd", "VERSION 0.7\nFIELDS x y z\nCOLOUR red\nDATA ascii\n"), "a.pcd",
                "line 3: unknown PCD header keyword 'COLOUR'");
  require_error(read_mem("a.pcd", "VERSION 0.7\nFIELDS x y z\nWIDTH two\nDATA ascii\n"), "a.pcd",
                "line 3: WIDTH value 'two' is not a non-negative integer");
  require_error(read_mem("a.pcd", "VERSION 0.7\nFIELDS x y z\nDATA ascii\n"), "a.pcd", "neither POINTS nor WIDTH");
  require_error(read_mem("a.pcd", "VERSION 0.7\nWIDTH 1\nDATA ascii\n"), "a.pcd", "no FIELDS line");
}

TEST_CASE("pcd: WIDTH x HEIGHT not matching POINTS is an error", "[io][pcd]") {
  std::string pcd = "FIELDS x y z\nWIDTH 640\nHEIGHT 480\nPOINTS 1000\nDATA ascii\n";
  require_error(read_mem("a.pcd", pcd), "a.pcd", "line 4: POINTS 1000 but WIDTH x HEIGHT = 640 x 480");
}

TEST_CASE("pcd: truncated header is an error", "[io][pcd]") {
  std::string full = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 1, 1, "binary");
  require_error(read_mem("a.pcd", full.substr(0, full.find("DATA"))), "a.pcd", "header ends without a DATA line");
  require_error(read_mem("a.pcd", "# .PCD v0.7\n"), "a.pcd", "header ends without a DATA line");
}

TEST_CASE("pcd: ascii body errors name the line", "[io][pcd]") {
  std::string header = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 2, 1, "ascii");
  require_error(read_mem("a.pcd", header + "1 2 3\n"), "a.pcd", "line 10: POINTS 2 but file ends after 1 points");
  require_error(read_mem("a.pcd", header + "1 2 3\n4 5\n"), "a.pcd", "line 13: expected 3 values per point, found 2");
  require_error(read_mem("a.pcd", header + "1 2 3 4\n4 5 6\n"), "a.pcd", "line 12: more than 3 values per point");
  require_error(read_mem("a.pcd", header + "1 2 3\n4 5 z\n"), "a.pcd", "line 13: 'z' is not a number");
}

// ---- PCD colour and intensity

namespace {
// PCL's packed colour: R, G, B in bytes 2, 1, 0 of the little-endian word, alpha in byte 3.
uint32_t packed(uint32_t r, uint32_t g, uint32_t b, uint32_t a = 0) { return a << 24 | r << 16 | g << 8 | b; }
float as_float(uint32_t word) {
  float f;
  std::memcpy(&f, &word, 4);
  return f;
}
}  // namespace

TEST_CASE("pcd: packed float rgb gives R, G, B from bytes 2, 1, 0 of the word", "[io][pcd][attr]") {
  Bytes b;
  b.text(pcd_header("x y z rgb", "4 4 4 4", "F F F F", "1 1 1 1", 2, 1, "binary"));
  b.le3(1.f, 2.f, 3.f).le(as_float(packed(200, 100, 50)));
  b.le3(4.f, 5.f, 6.f).le(as_float(packed(1, 2, 3, 77)));  // rgb's top byte means nothing
  Read r = read_mem("c.pcd", b.s);
  require_points(r, {1, 2, 3, 4, 5, 6});
  require_colour(r, {200, 100, 50, 1, 2, 3}, 8);
  CHECK(r.points.warnings.empty());
}

TEST_CASE("pcd: rgba of an organised binary_compressed cloud is dropped with its NaN holes", "[io][pcd][attr]") {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float xs[4] = {1, nan, 3, 4};
  Bytes raw;  // field after field: x, y, z, rgba, intensity
  for (float x : xs) raw.le(x);
  for (int i = 0; i < 4; ++i) raw.le(float(i));
  for (int i = 0; i < 4; ++i) raw.le(float(-i));
  for (int i = 0; i < 4; ++i) raw.le<uint32_t>(packed(10 * i, 10 * i + 1, 10 * i + 2, 255));
  for (int i = 0; i < 4; ++i) raw.le<uint16_t>(static_cast<uint16_t>(1000 * i));
  std::string file =
      pcd_header("x y z rgba intensity", "4 4 4 4 2", "F F F U U", "1 1 1 1 1", 2, 2, "binary_compressed") +
      lzf_block(raw.s);
  Read r = read_mem("o.pcd", file);
  require_points(r, {1, 0, 0, 3, 2, -2, 4, 3, -3}, 1);
  require_colour(r, {0, 1, 2, 20, 21, 22, 30, 31, 32}, 8);
  require_intensity(r, {0, 2000, 3000}, 16);
  CHECK(r.points.warnings.empty());
}

TEST_CASE("pcd: rgba alpha is ignored, with a warning only when it is neither all 255 nor all 0", "[io][pcd][attr]") {
  auto file = [](uint32_t a0, uint32_t a1) {
    Bytes b;
    b.text(pcd_header("x y z rgba", "4 4 4 4", "F F F U", "1 1 1 1", 2, 1, "binary"));
    b.le3(1.f, 2.f, 3.f).le<uint32_t>(packed(1, 2, 3, a0));
    b.le3(4.f, 5.f, 6.f).le<uint32_t>(packed(4, 5, 6, a1));
    return b.s;
  };
  for (uint32_t a : {0u, 255u}) {
    Read r = read_mem("a.pcd", file(a, a));
    require_colour(r, {1, 2, 3, 4, 5, 6}, 8);
    CHECK(r.points.warnings.empty());
  }
  Read r = read_mem("a.pcd", file(255, 128));
  require_colour(r, {1, 2, 3, 4, 5, 6}, 8);
  CHECK(r.points.warnings == std::vector<std::string>{"alpha ignored: 1 points are not opaque"});
}

TEST_CASE("pcd: ascii rgb as PCL's integer word or as the float an older writer printed", "[io][pcd][attr]") {
  std::string as_uint = pcd_header("x y z rgb", "4 4 4 4", "F F F U", "1 1 1 1", 1, 1, "ascii") + "1 2 3 " +
                        std::to_string(packed(255, 128, 7)) + "\n";
  require_colour(read_mem("a.pcd", as_uint), {255, 128, 7}, 8);
  std::string integer_word = pcd_header("x y z rgb", "4 4 4 4", "F F F F", "1 1 1 1", 1, 1, "ascii") + "1 2 3 " +
                             std::to_string(packed(9, 8, 7)) + "\n";
  require_colour(read_mem("a.pcd", integer_word), {9, 8, 7}, 8);
  char printed[64];
  std::snprintf(printed, sizeof printed, "%.9g", double(as_float(packed(40, 50, 60))));
  std::string old_float =
      pcd_header("x y z rgb", "4 4 4 4", "F F F F", "1 1 1 1", 1, 1, "ascii") + "1 2 3 " + printed + "\n";
  INFO(printed);
  require_colour(read_mem("a.pcd", old_float), {40, 50, 60}, 8);
  std::string bad = pcd_header("x y z rgb", "4 4 4 4", "F F F U", "1 1 1 1", 1, 1, "ascii") + "1 2 3 red\n";
  require_error(read_mem("a.pcd", bad), "a.pcd", "line 12: 'red' is not a packed colour");
}

TEST_CASE("pcd: intensity of integer and float fields", "[io][pcd][attr]") {
  auto one = [](const std::string& size, const std::string& type, const std::string& values) {
    return pcd_header("x y z intensity", "4 4 4 " + size, "F F F " + type, "1 1 1 1", 2, 1, "ascii") + values;
  };
  require_intensity(read_mem("i.pcd", one("1", "U", "0 0 0 3\n1 1 1 255\n")), {3, 255}, 8);
  require_intensity(read_mem("i.pcd", one("2", "U", "0 0 0 3\n1 1 1 4000\n")), {3, 4000}, 16);
  require_intensity(read_mem("i.pcd", one("4", "F", "0 0 0 3\n1 1 1 200\n")), {3, 200}, 8);
  Read fractions = read_mem("i.pcd", one("4", "F", "0 0 0 0.25\n1 1 1 1\n"));
  require_intensity(fractions, {16384, 65535}, 16);
  CHECK(warned(fractions, "fractions 0..1 scaled"));
  require_error(read_mem("i.pcd", one("4", "F", "0 0 0 -0.5\n1 1 1 1\n")), "i.pcd",
                "field 'intensity': intensity -0.5 (point 1) is outside 0..65535");
  require_error(read_mem("i.pcd", one("4", "F", "0 0 0 nan\n1 1 1 1\n")), "i.pcd", "intensity nan (point 1)");
  require_error(read_mem("i.pcd", one("4", "I", "0 0 0 1\n1 1 1 65536\n")), "i.pcd", "intensity 65536 (point 2)");
}

TEST_CASE("pcd: the intensity of a dropped NaN point does not count against the rules", "[io][pcd][attr]") {
  std::string file =
      pcd_header("x y z intensity", "4 4 4 4", "F F F F", "1 1 1 1", 2, 1, "ascii") + "nan nan nan nan\n1 1 1 12\n";
  Read r = read_mem("i.pcd", file);
  require_points(r, {1, 1, 1}, 1);
  require_intensity(r, {12}, 8);
}

TEST_CASE("pcd: a packed colour field that is not one 4-byte value is an error naming it", "[io][pcd][attr]") {
  std::string wide = pcd_header("x y z rgb", "4 4 4 8", "F F F F", "1 1 1 1", 1, 1, "ascii") + "1 2 3 4\n";
  require_error(read_mem("w.pcd", wide), "w.pcd",
                "field 'rgb' has SIZE 8 and COUNT 1: packed colour must be one 4-byte value");
  std::string counted = pcd_header("x y z rgba", "4 4 4 4", "F F F U", "1 1 1 3", 1, 1, "ascii") + "1 2 3 4 5 6\n";
  require_error(read_mem("w.pcd", counted), "w.pcd", "field 'rgba' has SIZE 4 and COUNT 3");
  require_points(read_geometry("w.pcd", wide), {1, 2, 3});
}

// =============================================================== XYZ / PTS / TXT

TEST_CASE("xyz: whitespace- and comma-separated columns, comments and blank lines", "[io][xyz]") {
  std::string text =
      "# exported scan\n"
      "// another comment\n"
      "\n"
      "1 2 3\n"
      "  4\t5   6  \n"
      "7,8,9\n"
      "10, 11 ,12\n"
      "\r\n"
      "1e1 -2.5E-1 +3\r\n"
      "   # indented comment\n";
  Read r = read_mem("scan.xyz", text);
  require_points(r, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 10, -0.25, 3});
  CHECK(r.points.format == "xyz");
}

TEST_CASE("xyz: extra columns are ignored when reading geometry only", "[io][xyz]") {
  require_points(read_geometry("scan.txt", "1 2 3 0.5 255 0 0\n4 5 6 0.7 0 255 0\n"), {1, 2, 3, 4, 5, 6});
  require_points(read_geometry("scan.csv", "X,Y,Z,Intensity\n1,2,3,4\n"), {1, 2, 3});
}

TEST_CASE("xyz: a line with fewer than 3 numbers is an error naming the line", "[io][xyz]") {
  require_error(read_mem("scan.xyz", "1 2 3\n\n4 5\n"), "scan.xyz", "line 3: expected 3 numbers (x y z) but found 2");
  require_error(read_mem("scan.xyz", "1 2 3\n1 2 abc\n"), "scan.xyz", "line 2: 'abc' is not a number");
  require_error(read_mem("scan.xyz", "1 2 3\n7\n"), "scan.xyz", "line 2: expected 3 numbers");
  require_error(read_mem("scan.xyz", "1 2 3\n1.2.3 4 5\n"), "scan.xyz", "line 2: '1.2.3' is not a number");
}

TEST_CASE("xyz: NaN and infinite values are dropped and counted", "[io][xyz]") {
  require_points(read_mem("scan.xyz", "nan 1 2\n1 2 3\n-inf 0 0\n1 NaN 0\n4 5 6\n1e999 0 0\n"), {1, 2, 3, 4, 5, 6}, 4);
}

TEST_CASE("xyz: an empty file or one with only comments is an empty point set", "[io][xyz]") {
  require_points(read_mem("scan.xyz", ""), {});
  require_points(read_mem("scan.xyz", "# nothing here\n\n"), {});
}

TEST_CASE("pts: a leading point-count line is skipped", "[io][xyz]") {
  Read r = read_mem("scan.pts", "3\n1 2 3 -1200 10 20 30\n4 5 6 -1100 10 20 30\n7 8 9 -1000 10 20 30\n");
  require_points(r, {1, 2, 3, 4, 5, 6, 7, 8, 9});
  CHECK(r.points.format == "pts");
}

TEST_CASE("pts: several scans each with their own count line", "[io][xyz]") {
  require_points(read_mem("scan.pts", "2\n1 2 3\n4 5 6\n1\n7 8 9\n"), {1, 2, 3, 4, 5, 6, 7, 8, 9});
}

TEST_CASE("pts: a point count that does not match the points is an error", "[io][xyz]") {
  require_error(read_mem("scan.pts", "5\n1 2 3\n4 5 6\n"), "scan.pts", "line 1: point count 5 but 2 points follow");
  require_error(read_mem("scan.pts", "1\n1 2 3\n4 5 6\n"), "scan.pts", "line 1: point count 1 but 2 points follow");
  // Without a count at the start, a lone number later is simply a bad line.
  require_error(read_mem("scan.xyz", "1 2 3\n2\n"), "scan.xyz", "line 2: expected 3 numbers");
}

TEST_CASE("pts: a huge point count does not allocate for it", "[io][xyz]") {
  require_error(read_mem("scan.pts", "1000000000000000\n1 2 3\n"), "scan.pts", "point count 1000000000000000 but 1");
}

// ---- XYZ colour and intensity

TEST_CASE("xyz: x y z r g b with integers 0..255 gives 8-bit colour", "[io][xyz][attr]") {
  Read r = read_mem("scan.txt", "1 2 3 255 0 0\n4 5 6 0 255 7\n");
  require_points(r, {1, 2, 3, 4, 5, 6});
  require_colour(r, {255, 0, 0, 0, 255, 7}, 8);
  CHECK(r.points.intensity_bits == 0);
  CHECK(r.points.warnings.empty());
}

TEST_CASE("xyz: colour fractions 0..1 become 8-bit, integers above 255 stay 16-bit", "[io][xyz][attr]") {
  require_colour(read_mem("f.xyz", "1 2 3 1 0.5 0\n"), {255, 128, 0}, 8);
  require_colour(read_mem("f.xyz", "1 2 3 1 0 0\n4 5 6 0 1 1\n"), {255, 0, 0, 0, 255, 255}, 8);
  require_colour(read_mem("f.xyz", "1 2 3 65535 0 300\n"), {65535, 0, 300}, 16);
}

TEST_CASE("xyz: x y z i gives intensity, and Leica's -2048..2047 is shifted to 0..4095", "[io][xyz][attr]") {
  Read plain = read_mem("i.xyz", "1 2 3 7\n4 5 6 200\n");
  require_intensity(plain, {7, 200}, 8);
  CHECK(plain.points.colour_bits == 0);
  Read leica = read_mem("i.pts", "2\n1 2 3 -2048\n4 5 6 2047\n");
  require_intensity(leica, {0, 4095}, 16);
  CHECK(warned(leica, "Leica PTS range -2048..2047 shifted to 0..4095"));
}

TEST_CASE("pts: x y z i r g b is Leica's layout", "[io][xyz][attr]") {
  Read r = read_mem("scan.pts", "3\n1 2 3 -1200 10 20 30\n4 5 6 -1100 11 21 31\n7 8 9 -1000 12 22 32\n");
  require_points(r, {1, 2, 3, 4, 5, 6, 7, 8, 9});
  require_colour(r, {10, 20, 30, 11, 21, 31, 12, 22, 32}, 8);
  require_intensity(r, {848, 948, 1048}, 16);
  CHECK(r.points.format == "pts");
}

TEST_CASE("xyz: a header line names the columns, in any order and case", "[io][xyz][attr]") {
  Read csv = read_mem("e.csv", "X,Y,Z,Intensity\n1,2,3,4\n5,6,7,8\n");
  require_points(csv, {1, 2, 3, 5, 6, 7});
  require_intensity(csv, {4, 8}, 8);
  Read cc = read_mem("e.txt", "//X,Y,Z,R,G,B,Nx,Ny,Nz\n1,2,3,9,8,7,0,0,1\n");
  require_points(cc, {1, 2, 3});
  require_colour(cc, {9, 8, 7}, 8);
  CHECK(warned(cc, "columns ignored: 'Nx Ny Nz'"));
  Read shuffled = read_mem("e.txt", "# blue green red z y x\n1 2 3 4 5 6\n");
  require_points(shuffled, {6, 5, 4});
  require_colour(shuffled, {3, 2, 1}, 8);
  require_points(read_geometry("e.txt", "# blue green red z y x\n1 2 3 4 5 6\n"), {6, 5, 4});
  require_points(read_geometry("e.csv", "x,y,z,red,green\n1,2,3,4,5\n"), {1, 2, 3});
  Read quoted = read_mem("q.csv", "\"x\",\"y\",\"z\",\"i\"\n1,2,3,300\n");
  require_intensity(quoted, {300}, 16);
  require_error(read_mem("e.csv", "x,y,z,red,green\n1,2,3,4,5\n"), "e.csv",
                "line 1: the header names some colour columns but not all of r g b");
}

TEST_CASE("xyz: a header naming fewer columns than the lines have says the rest is ignored", "[io][xyz][attr]") {
  Read r = read_mem("h.xyz", "# x y z\n1 2 3 4 5 6 7\n");
  require_points(r, {1, 2, 3});
  CHECK(r.points.colour_bits == 0);
  CHECK(r.points.intensity_bits == 0);
  CHECK(warned(r, "lines have more values than the header names (3): the rest ignored"));
}

TEST_CASE("xyz: columns that are not colour, such as normals, are ignored with a warning", "[io][xyz][attr]") {
  Read normals = read_mem("n.xyz", "1 2 3 0 0.6 -0.8\n4 5 6 1 0 0\n");
  require_points(normals, {1, 2, 3, 4, 5, 6});
  CHECK(normals.points.colour.empty());
  CHECK(normals.points.colour_bits == 0);
  CHECK(warned(normals, "colour columns ignored: colour values range over -0.8..1"));
  Read times = read_mem("t.xyz", "1 2 3 123456789.5\n");
  CHECK(times.points.intensity_bits == 0);
  CHECK(warned(times, "intensity column ignored: intensity 123456790 (point 1) is outside 0..65535"));
}

TEST_CASE("xyz: five or eight values per line keep x y z only, with a warning", "[io][xyz][attr]") {
  for (const char* file : {"1 2 3 4 5\n", "1 2 3 4 5 6 7 8\n"}) {
    Read r = read_mem("w.xyz", file);
    require_points(r, {1, 2, 3});
    CHECK(r.points.colour_bits == 0);
    CHECK(r.points.intensity_bits == 0);
    CHECK(warned(r, "values per line: only x y z read"));
  }
}

TEST_CASE("xyz: a line with other columns than the first point's is an error when they are read", "[io][xyz][attr]") {
  require_error(read_mem("m.xyz", "1 2 3 4 5 6\n1 2 3\n"), "m.xyz", "line 2: 3 values, but the columns read need 6");
  require_error(read_mem("m.xyz", "1 2 3 4\n1 2 3 4 5 6 7\n"), "m.xyz",
                "line 2: 7 values but the first point (line 1) has 4: every line needs the same columns");
  require_error(read_mem("m.csv", "x,y,z,i\n1,2,3\n"), "m.csv", "line 2: 3 values, but the columns read need 4");
  require_points(read_mem("m.xyz", "1 2 3\n4 5 6 7\n"), {1, 2, 3, 4, 5, 6});  // no attribute read: as before
  require_points(read_geometry("m.xyz", "1 2 3 4 5 6\n1 2 3\n"), {1, 2, 3, 1, 2, 3});
}

TEST_CASE("xyz: NaN points drop their colour and a non-number colour is an error", "[io][xyz][attr]") {
  Read r = read_mem("n.xyz", "1 2 3 1 2 3\nnan 0 0 4 5 6\n7 8 9 7 8 9\n");
  require_points(r, {1, 2, 3, 7, 8, 9}, 1);
  require_colour(r, {1, 2, 3, 7, 8, 9}, 8);
  require_error(read_mem("n.xyz", "1 2 3 1 2 x\n"), "n.xyz", "line 1: 'x' is not a number");
}

// =============================================================== OBJ

TEST_CASE("obj: reads only v lines and ignores w, vn, vt and faces", "[io][obj]") {
  std::string obj =
      "# comment\nmtllib a.mtl\no thing\nv 1 2 3\nvn 0 0 1\nvt 0.5 0.5\nv 4 5 6 1.0\n"
      "v\t7 8 9\ng group\nf 1 2 3\nf 1/1/1 2/2/2 3/3/3\nvp 0.1\nusemtl m\nl 1 2\n";
  Read r = read_mem("mesh.obj", obj);
  require_points(r, {1, 2, 3, 4, 5, 6, 7, 8, 9});
  CHECK(r.points.format == "obj");
  CHECK(r.points.colour_bits == 0);
  require_points(read_geometry("mesh.obj", obj + "v 1 1 1 0.1 0.2 0.3\n"), {1, 2, 3, 4, 5, 6, 7, 8, 9, 1, 1, 1});
}

TEST_CASE("obj: a v line with fewer than 3 numbers is an error", "[io][obj]") {
  require_error(read_mem("mesh.obj", "v 1 2 3\nv 1 2\n"), "mesh.obj", "line 2: expected 3 numbers");
  require_error(read_mem("mesh.obj", "v 1 2 3\n\nv\n"), "mesh.obj", "line 3: expected 3 numbers (x y z) but found 0");
  require_error(read_mem("mesh.obj", "v 1 x 3\n"), "mesh.obj", "line 1: 'x' is not a number");
}

TEST_CASE("obj: a file without vertices is an empty point set", "[io][obj]") {
  require_points(read_mem("mesh.obj", "# empty\ng nothing\n"), {});
}

TEST_CASE("obj: v x y z r g b fractions become round(v * 255), 8-bit", "[io][obj][attr]") {
  Read r = read_mem("c.obj", "v 1 2 3 1 0.2 0\nvn 0 0 1\nv 4 5 6 0.2 0.4 0.6\nf 1 2 1\n");
  require_points(r, {1, 2, 3, 4, 5, 6});
  require_colour(r, {255, 51, 0, 51, 102, 153}, 8);
  CHECK(r.points.warnings.empty());  // each is an exact multiple of 1/255
  Read inexact = read_mem("c.obj", "v 1 2 3 0.3333 0 0\n");
  require_colour(inexact, {85, 0, 0}, 8);
  CHECK(warned(inexact, "colour: fractions 0..1 rounded to 8 bits"));
}

TEST_CASE("obj: v colours that are integers with some above 1 are read as 0..255", "[io][obj][attr]") {
  require_colour(read_mem("c.obj", "v 1 2 3 255 0 1\nv 4 5 6 0 0 0\n"), {255, 0, 1, 0, 0, 0}, 8);
  Read bad = read_mem("c.obj", "v 1 2 3 2.5 0 0\n");
  require_points(bad, {1, 2, 3});
  CHECK(bad.points.colour_bits == 0);
  CHECK(warned(bad, "v line colour ignored"));
  Read rgba = read_mem("c.obj", "v 1 2 3 1 0 0 1\n");
  require_points(rgba, {1, 2, 3});
  CHECK(rgba.points.colour_bits == 0);
  CHECK(warned(rgba, "v lines with 4 values after x y z: ignored"));
}

TEST_CASE("obj: colour on some v lines but not others is an error", "[io][obj][attr]") {
  require_error(read_mem("c.obj", "v 1 2 3 1 0 0\nv 4 5 6\n"), "c.obj",
                "line 2: vertex has 3 values but the first (line 1) has 6: colour must be on every v line or none");
  require_points(read_geometry("c.obj", "v 1 2 3 1 0 0\nv 4 5 6\n"), {1, 2, 3, 4, 5, 6});
}

// =============================================================== OFF

TEST_CASE("off: comments before the counts line and extra colour columns", "[io][off]") {
  std::string off =
      "COFF\n# made by hand\n\n3 1 0\n1 2 3 255 0 0 255\n4 5 6 0 255 0 255  # comment\n7 8 9 0 0 255 255\n"
      "3 0 1 2\n";
  Read r = read_mem("m.off", off);
  require_points(r, {1, 2, 3, 4, 5, 6, 7, 8, 9});
  CHECK(r.points.format == "off");
}

TEST_CASE("off: counts on the magic line and NOFF/CNOFF/STOFF variants", "[io][off]") {
  require_points(read_mem("m.off", "OFF 2 0 0\n1 2 3\n4 5 6\n"), {1, 2, 3, 4, 5, 6});
  require_points(read_mem("m.off", "NOFF\n1 0 0\n1 2 3 0 0 1\n"), {1, 2, 3});
  require_points(read_mem("m.off", "CNOFF\n1 0 0\n1 2 3 0 0 1 1 1 1 1\n"), {1, 2, 3});
  require_points(read_mem("m.off", "STOFF\n1 0 0\n1 2 3 0.5 0.5\n"), {1, 2, 3});
  require_points(read_mem("m.off", "OFF\n0 0 0\n"), {});
}

TEST_CASE("off: fewer vertices than declared is an error", "[io][off]") {
  require_error(read_mem("m.off", "OFF\n3 1 0\n1 2 3\n4 5 6\n"), "m.off",
                "line 2: vertex count 3 but file ends after 2 vertices");
  require_error(read_mem("m.off", "OFF\n2 0 0\n1 2 3\n4 5\n"), "m.off",
                "line 4: expected 3 numbers (x y z) but found 2");
}

TEST_CASE("off: 4OFF, nOFF and binary OFF are rejected clearly", "[io][off]") {
  require_error(read_mem("m.off", "4OFF\n1 0 0\n1 2 3 4\n"), "m.off",
                "'4OFF' (4D or n-dimensional OFF) is not supported");
  require_error(read_mem("m.off", "nOFF\n3\n1 0 0\n1 2 3\n"), "m.off", "not supported");
  require_error(read_mem("m.off", "OFF BINARY\n\x01\x02"), "m.off", "binary OFF is not supported");
}

TEST_CASE("off: missing or malformed counts line is an error", "[io][off]") {
  require_error(read_mem("m.off", "OFF\n"), "m.off", "line 1: missing the vertex/face counts line");
  require_error(read_mem("m.off", "OFF\n# only comments\n"), "m.off", "missing the vertex/face counts line");
  require_error(read_mem("m.off", "OFF\n-3 1 0\n"), "m.off", "line 2: vertex count '-3' is not a non-negative integer");
  require_error(read_mem("m.off", "OFF\nthree 1 0\n"), "m.off", "vertex count 'three'");
  require_error(read_mem("m.off", "OFFX\n1 0 0\n1 2 3\n"), "m.off", "line 1: first token 'OFFX' is not OFF");
  require_error(read_mem("m.off", ""), "m.off", "empty OFF file");
}

TEST_CASE("off: an absurd vertex count fails without a huge allocation", "[io][off]") {
  require_error(read_mem("m.off", "OFF\n1000000000000000000 0 0\n1 2 3\n"), "m.off",
                "vertex count 1000000000000000000 but file ends after 1 vertices");
}

TEST_CASE("off: COFF colour per vertex, integers 0..255 or fractions 0..1, opaque alpha silent", "[io][off][attr]") {
  Read ints = read_mem("c.off", "COFF\n2 0 0\n1 2 3 255 0 0 255\n4 5 6 0 128 7 255\n");
  require_points(ints, {1, 2, 3, 4, 5, 6});
  require_colour(ints, {255, 0, 0, 0, 128, 7}, 8);
  CHECK(ints.points.warnings.empty());
  Read fractions = read_mem("c.off", "COFF\n2 0 0\n1 2 3 1 0 0 1\n4 5 6 0 0.2 1\n");
  require_colour(fractions, {255, 0, 0, 0, 51, 255}, 8);
  CHECK(fractions.points.warnings.empty());
  Read alpha = read_mem("c.off", "COFF\n1 0 0\n1 2 3 1 0 0 0.5\n");
  CHECK(warned(alpha, "alpha ignored: 1 points are not opaque"));
}

TEST_CASE("off: CNOFF colour follows the normal and STCOFF's texture follows the colour", "[io][off][attr]") {
  Read cn = read_mem("c.off", "CNOFF\n1 0 0\n1 2 3 0 0 1 10 20 30 255\n");
  require_points(cn, {1, 2, 3});
  require_colour(cn, {10, 20, 30}, 8);
  Read st = read_mem("c.off", "STCOFF\n1 0 0\n1 2 3 10 20 30 0.5 0.5\n");
  require_colour(st, {10, 20, 30}, 8);
}

TEST_CASE("off: a COFF vertex without colour is an error", "[io][off][attr]") {
  require_error(read_mem("c.off", "COFF\n2 0 0\n1 2 3 1 2 3\n4 5 6\n"), "c.off",
                "line 4: 'COFF' vertex needs x y z r g b [a], found 3 values");
  require_points(read_geometry("c.off", "COFF\n2 0 0\n1 2 3 1 2 3\n4 5 6\n"), {1, 2, 3, 4, 5, 6});
}

// =============================================================== LAS

namespace {

struct LasPoint {
  int32_t x, y, z;
  uint16_t intensity;
  uint16_t r = 0, g = 0, b = 0;
};

// What a tiny LAS writer puts in the header; every field can be made to lie.
struct LasSpec {
  int minor = 2;
  int format = 3;
  int format_byte = -1;  // the stored byte, when it differs from `format` (LAZ sets bit 7)
  int record_extra = 0;  // extra bytes after each record
  int header_size = -1;  // -1: the version's size
  int64_t offset = -1;   // -1: right after the header and the VLR bytes
  int vlr_bytes = 0;
  int64_t legacy_count = -1, wide_count = -1;  // -1: the number of points given
  double scale[3] = {0.01, 0.01, 0.01};
  double origin[3] = {0, 0, 0};
};

constexpr uint16_t kLasRecord[] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
constexpr uint16_t kLasRgb[] = {0, 0, 20, 28, 0, 28, 0, 30, 30, 0, 30};

std::string make_las(const LasSpec& s, const std::vector<LasPoint>& points) {
  const int header = s.header_size >= 0 ? s.header_size : s.minor >= 4 ? 375 : s.minor == 3 ? 235 : 227;
  const uint16_t record = static_cast<uint16_t>(kLasRecord[s.format] + s.record_extra);
  const uint64_t n = points.size();
  Bytes b;
  b.text("LASF").le<uint16_t>(0).le<uint16_t>(0).text(std::string(16, '\0'));
  b.le<uint8_t>(1).le<uint8_t>(static_cast<uint8_t>(s.minor));
  b.text(std::string(32, 's')).text(std::string(32, 'g')).le<uint16_t>(1).le<uint16_t>(2024);
  b.le<uint16_t>(static_cast<uint16_t>(header));
  b.le<uint32_t>(static_cast<uint32_t>(s.offset >= 0 ? s.offset : header + s.vlr_bytes));
  b.le<uint32_t>(0);  // VLR count: the test's VLR bytes are opaque filler
  b.le<uint8_t>(static_cast<uint8_t>(s.format_byte >= 0 ? s.format_byte : s.format)).le<uint16_t>(record);
  uint64_t legacy = s.legacy_count >= 0 ? uint64_t(s.legacy_count) : (s.format >= 6 && s.minor >= 4 ? 0 : n);
  b.le<uint32_t>(static_cast<uint32_t>(legacy));
  for (int i = 0; i < 5; ++i) b.le<uint32_t>(0);
  for (double v : s.scale) b.le(v);
  for (double v : s.origin) b.le(v);
  for (int i = 0; i < 6; ++i) b.le(0.0);  // bounds: not read
  if (s.minor >= 3) b.le<uint64_t>(0);
  if (s.minor >= 4) {
    b.le<uint64_t>(0).le<uint32_t>(0).le<uint64_t>(s.wide_count >= 0 ? uint64_t(s.wide_count) : n);
    for (int i = 0; i < 15; ++i) b.le<uint64_t>(0);
  }
  b.s.resize(static_cast<size_t>(header), '\0');
  b.text(std::string(static_cast<size_t>(s.vlr_bytes), 'v'));
  for (const LasPoint& p : points) {
    size_t start = b.s.size();
    b.le(p.x).le(p.y).le(p.z).le(p.intensity);
    b.s.resize(start + record, '\x5a');  // the other fields: not read
    if (kLasRgb[s.format]) {
      Bytes rgb;
      rgb.le(p.r).le(p.g).le(p.b);
      b.s.replace(start + kLasRgb[s.format], 6, rgb.s);
    }
  }
  return b.s;
}

const std::vector<LasPoint> kLasPoints = {{100, 200, 300, 7, 10, 20, 30}, {-5, 0, 12345, 255, 255, 0, 1}};

}  // namespace

TEST_CASE("las: LAS 1.0 format 0 applies each axis's scale and offset and keeps intensity", "[io][las]") {
  LasSpec s;
  s.minor = 0, s.format = 0;
  s.scale[0] = 0.5, s.scale[1] = 0.25, s.scale[2] = 0.001;
  s.origin[0] = 1000, s.origin[1] = -20, s.origin[2] = 0.5;
  Read r = read_mem("f0.las", make_las(s, kLasPoints));
  require_points(r, {1050, 30, 0.8, 997.5, -20, 12.845});
  require_intensity(r, {7, 255}, 8);
  CHECK(r.points.colour_bits == 0);
  CHECK(r.points.format == "las-1.0");
}

TEST_CASE("las: every point format of each version reads x y z, intensity and RGB where it has it", "[io][las]") {
  for (int minor = 0; minor <= 4; ++minor) {
    int last = minor <= 2 ? 3 : minor == 3 ? 5 : 10;  // the formats each version defines
    for (int format = 0; format <= last; ++format) {
      INFO("LAS 1." << minor << " format " << format);
      LasSpec s;
      s.minor = minor, s.format = format;
      Read r = read_mem("f.las", make_las(s, kLasPoints));
      require_points(r, {1, 2, 3, -0.05, 0, 123.45});
      require_intensity(r, {7, 255}, 8);
      CHECK(r.points.format == "las-1." + std::to_string(minor));
      if (kLasRgb[format])
        require_colour(r, {10, 20, 30, 255, 0, 1}, 8);
      else
        CHECK(r.points.colour_bits == 0);
    }
  }
}

TEST_CASE("las: LAS 1.4 takes the 64-bit point count, and counts that disagree are an error", "[io][las]") {
  LasSpec s;
  s.minor = 4, s.format = 6;  // legacy count 0, as 1.4 requires for formats 6-10
  require_points(read_mem("c.las", make_las(s, kLasPoints)), {1, 2, 3, -0.05, 0, 123.45});
  s.format = 1, s.legacy_count = 2;  // both set and equal: fine
  require_points(read_mem("c.las", make_las(s, kLasPoints)), {1, 2, 3, -0.05, 0, 123.45});
  s.legacy_count = 1;
  require_error(read_mem("c.las", make_las(s, kLasPoints)), "c.las",
                "header point counts disagree: 1 (legacy) and 2 (64-bit)");
}

TEST_CASE("las: 16-bit colour holding 8-bit values is stored as 8-bit, true 16-bit colour stays 16-bit", "[io][las]") {
  LasSpec s;
  s.minor = 2, s.format = 2;
  Read small = read_mem("c.las", make_las(s, {{0, 0, 0, 1, 255, 0, 3}, {1, 1, 1, 1, 7, 8, 9}}));
  require_colour(small, {255, 0, 3, 7, 8, 9}, 8);
  CHECK(small.points.warnings.empty());
  Read wide = read_mem("c.las", make_las(s, {{0, 0, 0, 1, 65535, 256, 3}, {1, 1, 1, 1, 1000, 0, 0}}));
  require_colour(wide, {65535, 256, 3, 1000, 0, 0}, 16);
  CHECK(wide.points.warnings.empty());
}

TEST_CASE("las: colour that is 8-bit values times 256 or 257 is stored as those 8-bit values", "[io][las]") {
  LasSpec s;
  s.minor = 3, s.format = 3;
  Read by256 = read_mem("c.las", make_las(s, {{0, 0, 0, 1, 255 * 256, 0, 256}, {1, 1, 1, 1, 512, 768, 1024}}));
  require_colour(by256, {255, 0, 1, 2, 3, 4}, 8);
  CHECK(warned(by256, "colour: 16-bit values are 8-bit values times 256: stored as 8-bit"));
  Read by257 = read_mem("c.las", make_las(s, {{0, 0, 0, 1, 65535, 0, 257}, {1, 1, 1, 1, 514, 771, 1028}}));
  require_colour(by257, {255, 0, 1, 2, 3, 4}, 8);
  CHECK(warned(by257, "times 257"));
}

TEST_CASE("las: intensity above 255 is 16-bit, and intensity or colour 0 everywhere is not kept", "[io][las]") {
  LasSpec s;
  s.minor = 4, s.format = 7;
  Read wide = read_mem("i.las", make_las(s, {{0, 0, 0, 256, 1, 2, 3}, {1, 1, 1, 65535, 4, 5, 6}}));
  require_intensity(wide, {256, 65535}, 16);
  Read zeros = read_mem("i.las", make_las(s, {{0, 0, 0, 0, 0, 0, 0}, {1, 1, 1, 0, 0, 0, 0}}));
  REQUIRE(zeros.ok);
  CHECK(zeros.points.size() == 2);
  CHECK(zeros.points.intensity_bits == 0);
  CHECK(zeros.points.intensity.empty());
  CHECK(zeros.points.colour_bits == 0);
  CHECK(zeros.points.colour.empty());
  CHECK(warned(zeros, "intensity is 0 for every point: not kept"));
  CHECK(warned(zeros, "colour is 0 for every point: not kept"));
}

TEST_CASE("las: VLRs before the points and extra bytes after each record are skipped", "[io][las]") {
  LasSpec s;
  s.minor = 4, s.format = 8, s.vlr_bytes = 54 + 192, s.record_extra = 5;
  Read r = read_mem("x.las", make_las(s, kLasPoints));
  require_points(r, {1, 2, 3, -0.05, 0, 123.45});
  require_colour(r, {10, 20, 30, 255, 0, 1}, 8);
}

TEST_CASE("las: reading geometry only leaves intensity and colour out", "[io][las]") {
  Read r = read_geometry("g.las", make_las(LasSpec(), kLasPoints));
  require_points(r, {1, 2, 3, -0.05, 0, 123.45});
  CHECK(r.points.intensity_bits == 0);
  CHECK(r.points.colour_bits == 0);
  CHECK(r.points.warnings.empty());
}

TEST_CASE("las: compressed LAZ is an error that says how to decompress it", "[io][las]") {
  LasSpec s;
  s.format = 3, s.format_byte = 0x83;
  for (const char* name : {"scan.laz", "scan.las", "scan"}) {
    Read r = read_mem(name, make_las(s, kLasPoints));
    require_error(r, name, "compressed LAS (LAZ: point format byte 0x83)");
    CHECK(r.error.find("laszip -i in.laz -o out.las") != std::string::npos);
    CHECK(r.error.find("pdal translate in.laz out.las") != std::string::npos);
  }
  require_error(read_mem("scan.laz", "not a point file\n"), "scan.laz", "not a LAS file: no 'LASF' signature");
}

TEST_CASE("las: a truncated or lying header is a clear error, never a huge allocation", "[io][las]") {
  const std::string good = make_las(LasSpec(), kLasPoints);
  require_error(read_mem("t.las", good.substr(0, 100)), "t.las", "truncated LAS header: 100 bytes, at least 227");
  require_error(read_mem("t.las", good.substr(0, good.size() - 1)), "t.las",
                "header claims 2 points of 34 bytes but 67 bytes follow the offset to point data (room for 1)");
  auto lie = [&](auto change, const std::string& part) {
    LasSpec s;
    change(s);
    INFO(part);
    require_error(read_mem("l.las", make_las(s, kLasPoints)), "l.las", part);
  };
  lie([](LasSpec& s) { s.minor = 5; }, "LAS version 1.5 is not supported (1.0 to 1.4)");
  lie([](LasSpec& s) { s.header_size = 200; }, "header size 200 is smaller than the 227 bytes of a LAS 1.2 header");
  lie([](LasSpec& s) { s.minor = 4, s.header_size = 227; }, "smaller than the 375 bytes of a LAS 1.4 header");
  lie([](LasSpec& s) { s.offset = 100; }, "offset to point data 100 is inside the 227-byte header");
  lie([](LasSpec& s) { s.offset = 1 << 20; }, "offset to point data 1048576 is past the end of the file");
  lie([](LasSpec& s) { s.format_byte = 11; }, "point data format 11 is not defined (0 to 10)");
  lie([](LasSpec& s) { s.format = 0, s.record_extra = -1; },
      "point record length 19 is shorter than the 20 bytes of point format 0");
  lie([](LasSpec& s) { s.format = 7, s.format_byte = 7, s.record_extra = -6; },
      "point record length 30 is shorter than the 36 bytes of point format 7");
  lie([](LasSpec& s) { s.legacy_count = 4000000000; }, "header claims 4000000000 points of 34 bytes");
  lie([](LasSpec& s) { s.minor = 4, s.wide_count = int64_t(1) << 60, s.legacy_count = 0; },
      "header claims 1152921504606846976 points");
  lie([](LasSpec& s) { s.scale[1] = 0; }, "header's Y scale 0 is not a finite non-zero number");
  lie([](LasSpec& s) { s.scale[0] = kNaN; }, "header's X scale nan is not a finite non-zero number");
  lie([](LasSpec& s) { s.origin[2] = kInf; }, "header's Z offset inf is not finite");
  require_error(read_mem("t.las", "LASF"), "t.las", "truncated LAS header: 4 bytes");
}

TEST_CASE("las: found by the LASF signature whatever the name, and by the .las extension", "[io][las]") {
  const std::string file = make_las(LasSpec(), kLasPoints);
  for (const char* name : {"a.las", "a.LAS", "a.ply", "a.xyz", "a", "-"}) {
    INFO(name);
    Read r = read_mem(name, file);
    require_points(r, {1, 2, 3, -0.05, 0, 123.45});
    CHECK(r.points.format == "las-1.2");
  }
  require_error(read_mem("a.las", "1 2 3\n"), "a.las", "not a LAS file: no 'LASF' signature");
}

// =============================================================== detection

TEST_CASE("detect: content beats a misleading extension", "[io][detect]") {
  std::vector<double> xyz = {1, 2, 3};
  std::vector<uint8_t> ply;
  ptz::io::write_ply_to_memory(xyz.data(), 1, 0, ply);
  CHECK(read_mem("scan.xyz", ply).points.format == "ply-binary_little_endian");
  CHECK(read_mem("scan.ply", xyz_pcd_binary(2)).points.format == "pcd-binary");
  CHECK(read_mem("scan.obj", "OFF\n1 0 0\n1 2 3\n").points.format == "off");
}

TEST_CASE("detect: PCD headers are recognised by '# .PCD', VERSION or FIELDS", "[io][detect]") {
  require_points(read_mem("cloud", "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nPOINTS 1\nDATA ascii\n1 2 3\n"), {1, 2, 3});
  require_points(read_mem("cloud", "VERSION 0.7\nFIELDS x y z\nPOINTS 1\nDATA ascii\n1 2 3\n"), {1, 2, 3});
  require_points(read_mem("cloud", "# some comment\nFIELDS x y z\nPOINTS 1\nDATA ascii\n1 2 3\n"), {1, 2, 3});
}

TEST_CASE("detect: the extension decides for plain text, case-insensitively", "[io][detect]") {
  CHECK(read_mem("SCAN.XYZ", "1 2 3\n").points.format == "xyz");
  CHECK(read_mem("dir.v2/scan.PTS", "1\n1 2 3\n").points.format == "pts");
  CHECK(read_mem("mesh.Obj", "v 1 2 3\n").points.format == "obj");
  CHECK(read_mem("points.asc", "1 2 3\n").points.format == "xyz");
  // .ply and .pcd names with foreign content give the format's own error.
  require_error(read_mem("scan.ply", "1 2 3\n"), "scan.ply", "first line is not 'ply'");
  require_error(read_mem("scan.pcd", "1 2 3\n"), "scan.pcd", "unknown PCD header keyword '1'");
}

TEST_CASE("detect: stdin without an extension sniffs OBJ and numeric text", "[io][detect]") {
  CHECK(read_mem("-", "# obj\nv 1 2 3\nf 1 1 1\n").points.format == "obj");
  CHECK(read_mem("-", "1,2,3\n").points.format == "xyz");
  CHECK(read_mem("<stdin>",
                 "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                 "property float z\nend_header\n")
            .points.format == "ply-ascii");
}

TEST_CASE("detect: an unknown format is an error", "[io][detect]") {
  require_error(read_mem("notes.md", "# Title\nsome text\n"), "notes.md", "unknown format");
  require_error(read_mem("blob.bin", std::string("\x89PNG\r\n\x1a\n\0\0", 10)), "blob.bin", "unknown format");
  require_error(read_mem("scan.e57", "ASTM-E57\x01\x02"), "scan.e57", "unknown format");
  require_error(read_mem("empty", ""), "empty", "unknown format");
  PointSet ps;
  std::string error;
  CHECK_FALSE(ptz::io::read_points_from_memory("null", nullptr, 0, ps, error));
  CHECK(error.find("unknown format") != std::string::npos);
}

TEST_CASE("detect: a UTF-8 byte order mark is ignored", "[io][detect]") {
  require_points(read_mem("scan.xyz",
                          "\xEF\xBB\xBF"
                          "1 2 3\n"),
                 {1, 2, 3});
  require_points(read_mem("mesh", "\xEF\xBB\xBFOFF\n1 0 0\n1 2 3\n"), {1, 2, 3});
}

TEST_CASE("detect: results from an earlier read do not leak into a failed one", "[io][detect]") {
  PointSet ps;
  std::string error;
  std::string good = "1 2 3\n", bad = "1 2\n";
  REQUIRE(
      ptz::io::read_points_from_memory("a.xyz", reinterpret_cast<const uint8_t*>(good.data()), good.size(), ps, error));
  REQUIRE_FALSE(
      ptz::io::read_points_from_memory("a.xyz", reinterpret_cast<const uint8_t*>(bad.data()), bad.size(), ps, error));
  CHECK(ps.xyz.empty());
  CHECK(ps.format.empty());
  REQUIRE(
      ptz::io::read_points_from_memory("a.xyz", reinterpret_cast<const uint8_t*>(good.data()), good.size(), ps, error));
  CHECK(error.empty());
}

// =============================================================== files

TEST_CASE("read_points: a missing file is an error", "[io][file]") {
  Read r = read_file("/nonexistent/folder/scan.ply");
  require_error(r, "/nonexistent/folder/scan.ply", "No such file");
}

TEST_CASE("read_points: a directory is an error", "[io][file]") {
  TempDir dir;
  require_error(read_file(dir.path.string()), dir.path.string(), "is a directory");
}

TEST_CASE("read_points: an unreadable file is an error", "[io][file]") {
  TempDir dir;
  std::string path = (dir.path / "secret.xyz").string();
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    REQUIRE(f);
    std::fputs("1 2 3\n", f);
    std::fclose(f);
  }
  fs::permissions(path, fs::perms::none);
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {  // root ignores permissions
    std::fclose(f);
    PTZ_SKIP("this user reads files whatever their permissions (root)");
  }
  require_error(read_file(path), path, "cannot open");
}

TEST_CASE("read_points: reads the hand-written files in tests/data/io", "[io][file]") {
  const std::string dir = std::string(PTZ_TEST_DATA) + "/io/";
  Read cube = read_file(dir + "cube-ascii.ply");
  require_points(cube, {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1});
  require_colour(cube, {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 0, 255, 0, 255, 0, 255, 255, 255, 255, 255, 0, 0, 0},
                 8);
  Read pts = read_file(dir + "scan.pts");
  require_points(pts, {1.5, 2.5, 3.5, -1, -2, -3, 1000000.25, 2000000.5, 3.125});
  require_colour(pts, {255, 0, 0, 0, 255, 0, 0, 0, 255}, 8);
  require_intensity(pts, {845, 1148, 548}, 16);  // Leica's -1203, -900, -1500 plus 2048
  Read off = read_file(dir + "tetra.off");
  require_points(off, {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1});
  Read pcd = read_file(dir + "organised-ascii.pcd");
  require_points(pcd, {0, 0, 1, 0.5, 0, 1, 0.5, 0.5, 1.25}, 1);
  // 4.2108e+06 in an F field is the float whose bits PCL takes as the colour: 0x4A8080E0.
  require_colour(pcd, {128, 128, 224, 128, 128, 224, 128, 128, 224}, 8);
  Read csv = read_file(dir + "export.csv");
  require_points(csv, {10.5, 20.25, -3, 11.5, 21.25, -4});
  require_colour(csv, {255, 0, 0, 0, 255, 0}, 8);
}

// =============================================================== writer

TEST_CASE("write_ply: float path round trip gives the same floats", "[io][write]") {
  std::vector<double> xyz;
  for (int i = 0; i < 100; ++i) xyz.insert(xyz.end(), {double(0.1f * i), double(-3.7f * i), double(1e6f + i)});
  REQUIRE(ptz::io::ply_fits_float(xyz.data(), 100, 0.0));
  std::vector<uint8_t> bytes;
  ptz::io::write_ply_to_memory(xyz.data(), 100, 0.0, bytes);
  std::string text(bytes.begin(), bytes.end());
  CHECK(text.find("property float x\n") != std::string::npos);
  CHECK(bytes.size() == text.find("end_header\n") + 11 + 100 * 12);
  require_points(read_mem("out.ply", bytes), xyz);
}

TEST_CASE("write_ply: double path round trip keeps every double", "[io][write]") {
  std::vector<double> xyz = {0.1, 1.0 / 3, 512743.123456789, -1e-300, 1e300, 5403547.987654321, -0.0, 2.5, 3.0};
  REQUIRE_FALSE(ptz::io::ply_fits_float(xyz.data(), 3, 1e-9));
  std::vector<uint8_t> bytes;
  ptz::io::write_ply_to_memory(xyz.data(), 3, 1e-9, bytes);
  std::string text(bytes.begin(), bytes.end());
  CHECK(text.find("property double x\n") != std::string::npos);
  Read r = read_mem("out.ply", bytes);
  require_points(r, xyz);
  CHECK(std::signbit(r.points.xyz[6]));
}

TEST_CASE("write_ply: the tolerance decides between float and double", "[io][write]") {
  const double xyz[3] = {0.1, 0.2, 512743.12};  // float errors about 1.5e-9, 3e-9 and 5e-3
  CHECK(ptz::io::ply_fits_float(xyz, 1, 0.01));
  CHECK_FALSE(ptz::io::ply_fits_float(xyz, 1, 0.001));
  CHECK(ptz::io::ply_fits_float(xyz, 0, 0.0));  // nothing to lose
  const double out_of_range[3] = {1e39, 0, 0}, nan[3] = {kNaN, 0, 0};
  CHECK_FALSE(ptz::io::ply_fits_float(out_of_range, 1, 1e300));
  CHECK_FALSE(ptz::io::ply_fits_float(nan, 1, 1e300));
  CHECK_FALSE(ptz::io::ply_fits_float(xyz, 1, -1.0));
  std::vector<uint8_t> bytes;
  ptz::io::write_ply_to_memory(xyz, 1, 0.01, bytes);
  Read r = read_mem("out.ply", bytes);
  REQUIRE(r.ok);
  for (int i = 0; i < 3; ++i) CHECK(std::fabs(r.points.xyz[i] - xyz[i]) <= 0.01);
}

TEST_CASE("write_ply: zero points give a valid empty PLY", "[io][write]") {
  std::vector<uint8_t> bytes;
  ptz::io::write_ply_to_memory(nullptr, 0, 0.0, bytes);
  require_points(read_mem("out.ply", bytes), {});
}

namespace {
// `xyz` as PLY, written to `path` the way the tool writes its outputs.
bool write_ply_file(const std::string& path, const std::vector<double>& xyz, std::string& error) {
  std::vector<uint8_t> bytes;
  ptz::io::write_ply_to_memory(xyz.data(), xyz.size() / 3, 0.0, bytes);
  return ptz::io::write_file_atomic(path, bytes.data(), bytes.size(), error);
}
}  // namespace

TEST_CASE("write_file_atomic: writes the file through a temporary and leaves nothing else", "[io][write]") {
  TempDir dir;
  std::string path = (dir.path / "out.ply").string();
  std::vector<double> xyz = {1, 2, 3, 4.25, 5.5, 6.125};
  std::string error;
  REQUIRE(write_ply_file(path, xyz, error));
  CHECK(error.empty());
  require_points(read_file(path), xyz);
  // Overwriting an existing file works too.
  std::vector<double> other = {0.1, 0.2, 0.3};
  REQUIRE(write_ply_file(path, other, error));
  require_points(read_file(path), other);
  CHECK(dir.entries() == std::vector<std::string>{"out.ply"});
}

TEST_CASE("write_file_atomic: a failure leaves no file behind", "[io][write]") {
  TempDir dir;
  std::vector<double> xyz = {1, 2, 3};
  std::string error;
  std::string missing = (dir.path / "no" / "such" / "out.ply").string();
  CHECK_FALSE(write_ply_file(missing, xyz, error));
  CHECK(error.find(missing + ": cannot create: ") == 0);
  // The target is a directory: refused before any temporary is made.
  fs::create_directory(dir.path / "taken.ply");
  std::string taken = (dir.path / "taken.ply").string();
  CHECK_FALSE(write_ply_file(taken, xyz, error));
  CHECK(error == taken + ": is a directory");
  CHECK(dir.entries() == std::vector<std::string>{"taken.ply"});
}

TEST_CASE("write_ply: colour and intensity follow x y z as uchar or ushort and read back", "[io][write][attr]") {
  const std::vector<double> xyz = {1, 2, 3, 4, 5, 6};
  const std::vector<uint16_t> colour8 = {255, 0, 7, 1, 2, 3}, colour16 = {65535, 256, 0, 1, 2, 3};
  const std::vector<uint16_t> intensity8 = {0, 200}, intensity16 = {4095, 0};
  for (int cbits : {0, 8, 16})
    for (int ibits : {0, 8, 16}) {
      INFO("colour " << cbits << " intensity " << ibits);
      ptz::io::PlyAttributes a;
      const std::vector<uint16_t>& colour = cbits == 16 ? colour16 : colour8;
      const std::vector<uint16_t>& intensity = ibits == 16 ? intensity16 : intensity8;
      a.colour = cbits ? colour.data() : nullptr, a.colour_bits = cbits;
      a.intensity = ibits ? intensity.data() : nullptr, a.intensity_bits = ibits;
      std::vector<uint8_t> bytes;
      std::string error;
      REQUIRE(ptz::io::write_ply_to_memory(xyz.data(), 2, 0.0, a, bytes, error));
      CHECK(error.empty());
      std::string text(bytes.begin(), bytes.end());
      const char* ctype = cbits == 8 ? "uchar" : "ushort";
      const char* itype = ibits == 8 ? "uchar" : "ushort";
      CHECK((text.find(std::string("property ") + ctype + " red\nproperty " + ctype + " green\nproperty " + ctype +
                       " blue\n") != std::string::npos) == (cbits != 0));
      CHECK((text.find(std::string("property ") + itype + " intensity\nend_header") != std::string::npos) ==
            (ibits != 0));
      CHECK(text.find("property float z\n") < text.find("red"));
      CHECK(bytes.size() == text.find("end_header\n") + 11 + 2 * (12 + 3 * cbits / 8 + ibits / 8));
      Read r = read_mem("w.ply", bytes);
      require_points(r, xyz);
      require_colour(r, cbits ? colour : std::vector<uint16_t>{}, cbits);
      if (ibits) require_intensity(r, intensity, ibits == 16 ? 16 : 8);
      CHECK(r.points.warnings.empty());
    }
}

TEST_CASE("write_ply: without attributes the bytes are those of the plain writer", "[io][write][attr]") {
  const std::vector<double> xyz = {1, 2, 3, 4.5, 5, 6.25, 1e-3, 0, 0};
  std::vector<uint8_t> plain, with_none;
  ptz::io::write_ply_to_memory(xyz.data(), 3, 0.0, plain);
  std::string error;
  REQUIRE(ptz::io::write_ply_to_memory(xyz.data(), 3, 0.0, ptz::io::PlyAttributes(), with_none, error));
  CHECK(plain == with_none);
  const std::string expected_header =
      "ply\nformat binary_little_endian 1.0\ncomment written by ptz\nelement vertex 3\nproperty double x\n"
      "property double y\nproperty double z\nend_header\n";
  CHECK(std::string(plain.begin(), plain.begin() + long(expected_header.size())) == expected_header);
  CHECK(plain.size() == expected_header.size() + 3 * 24);
}

TEST_CASE("write_ply: a bad bit depth, a missing array or a value beyond its bits is an error", "[io][write][attr]") {
  const std::vector<double> xyz = {1, 2, 3};
  const std::vector<uint16_t> colour = {256, 0, 0}, intensity = {9};
  auto attempt = [&](ptz::io::PlyAttributes a, const std::string& part) {
    std::vector<uint8_t> bytes = {1, 2, 3};
    std::string error;
    INFO(part);
    CHECK_FALSE(ptz::io::write_ply_to_memory(xyz.data(), 1, 0.0, a, bytes, error));
    CHECK(error.find(part) != std::string::npos);
    CHECK(bytes.empty());
  };
  ptz::io::PlyAttributes a;
  a.colour = colour.data(), a.colour_bits = 8;
  attempt(a, "colour value 256 does not fit 8 bits");
  a.colour_bits = 12;
  attempt(a, "colour bits 12 (0, 8 or 16)");
  a.colour_bits = 0, a.intensity_bits = 8;
  attempt(a, "intensity values missing");
  a.intensity = intensity.data(), a.intensity_bits = 16;
  std::vector<uint8_t> bytes;
  std::string error;
  CHECK(ptz::io::write_ply_to_memory(xyz.data(), 1, 0.0, a, bytes, error));
}

TEST_CASE("check_attributes: an attribute count that disagrees with the points is reported", "[io][attr]") {
  PointSet p;
  p.xyz = {1, 2, 3, 4, 5, 6};
  CHECK(ptz::io::check_attributes(p).empty());
  p.colour = {1, 2, 3}, p.colour_bits = 8;
  CHECK(ptz::io::check_attributes(p) == "colour has 3 values for 2 points (3 per point)");
  p.colour = {1, 2, 3, 4, 5, 300};
  CHECK(ptz::io::check_attributes(p) == "colour value 300 of point 1 does not fit 8 bits");
  p.colour_bits = 16;
  CHECK(ptz::io::check_attributes(p).empty());
  p.intensity = {1, 2, 3}, p.intensity_bits = 8;
  CHECK(ptz::io::check_attributes(p) == "intensity has 3 values for 2 points (1 per point)");
  p.intensity = {1, 2}, p.intensity_bits = 0;
  CHECK(ptz::io::check_attributes(p) == "intensity has values but 0 bits");
  p.intensity_bits = 10;
  CHECK(ptz::io::check_attributes(p) == "intensity has 10 bits (8 or 16)");
  p.intensity_bits = 16;
  CHECK(ptz::io::check_attributes(p).empty());
  p.xyz.push_back(7);
  CHECK(ptz::io::check_attributes(p) == "xyz has 7 values, not whole points");
}

// =============================================================== robustness

namespace {
std::vector<std::string> sample_files() {
  std::vector<double> xyz = {1, 2, 3, 4, 5, 6, 0.1, 0.2, 0.3};
  std::vector<uint8_t> ply_float, ply_double;
  ptz::io::write_ply_to_memory(xyz.data(), 3, 0.0, ply_double);
  ptz::io::write_ply_to_memory(xyz.data(), 3, 1.0, ply_float);
  Bytes faces;
  faces.text(ply_header("binary_big_endian",
                        "element face 2\nproperty list uchar int vertex_indices\n"
                        "element vertex 2\nproperty float x\nproperty list ushort uchar l\n"
                        "property float y\nproperty float z\n"));
  faces.be<uint8_t>(3).be<int32_t>(0).be<int32_t>(1).be<int32_t>(2).be<uint8_t>(1).be<int32_t>(0);
  faces.be(1.0f).be<uint16_t>(2).be<uint8_t>(1).be<uint8_t>(1).be(2.0f).be(3.0f);
  faces.be(4.0f).be<uint16_t>(0).be(5.0f).be(6.0f);
  std::string raw = Bytes()
                        .le3(1.f, 2.f, 3.f)
                        .le3(4.f, 5.f, 6.f)
                        .le3(7.f, 8.f, 9.f)
                        .le<uint32_t>(1)
                        .le<uint32_t>(2)
                        .le<uint32_t>(3)
                        .s;
  return {
      std::string(ply_float.begin(), ply_float.end()),
      std::string(ply_double.begin(), ply_double.end()),
      faces.s,
      ply_header("ascii",
                 "element face 1\nproperty list uchar int vertex_indices\nelement vertex 2\n"
                 "property float x\nproperty float y\nproperty float z\n") +
          "3 0 1 1\n1 2 3\n4 5 6\n",
      pcd_header("x y z rgb", "4 4 4 4", "F F F U", "1 1 1 1", 3, 1, "binary_compressed") + lzf_block(raw),
      xyz_pcd_binary(3),
      pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 2, 1, "ascii") + "1 2 3\n4 5 6\n",
      "OFF\n3 1 0\n1 2 3\n4 5 6\n7 8 9\n3 0 1 2\n",
      "v 1 2 3\nv 4 5 6\nf 1 2 3\n",
      "2\n1,2,3\n4,5,6\n",
      ply_header("ascii",
                 "element vertex 2\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
                 "property uchar green\nproperty uchar blue\nproperty uchar alpha\nproperty ushort intensity\n") +
          "1 2 3 4 5 6 7 8\n4 5 6 7 8 9 10 11\n",
      pcd_header("x y z rgb intensity", "4 4 4 4 4", "F F F U F", "1 1 1 1 1", 2, 1, "ascii") +
          "1 2 3 16777215 0.5\n4 5 6 65280 1\n",
      "# x,y,z,r,g,b,i\n1,2,3,4,5,6,7\n4,5,6,7,8,9,10\n",
      "3\n1 2 3 -2000 4 5 6\n4 5 6 2000 7 8 9\nnan 0 0 0 0 0 0\n",
      "COFF\n2 0 0\n1 2 3 1 0 0 1\n4 5 6 0 1 0 0.5\n",
      "v 1 2 3 0.5 0.5 0.5\nv 4 5 6 1 1 1\n",
      make_las(LasSpec(), kLasPoints),
  };
}

void require_clean_result(const Read& r, const std::string& name) {
  if (r.ok) {
    CHECK(r.error.empty());
    CHECK(r.points.xyz.size() % 3 == 0);
    CHECK(ptz::io::check_attributes(r.points).empty());
  } else {
    CHECK(r.error.rfind(name + ": ", 0) == 0);
    CHECK(r.error.find('\n') == std::string::npos);
    CHECK(r.error.size() < 400);
  }
}
}  // namespace

TEST_CASE("robustness: every truncation of valid files fails cleanly or succeeds", "[io][robust]") {
  for (const std::string& file : sample_files()) {
    REQUIRE(read_mem("whole", file).ok);
    for (size_t n = 0; n < file.size(); ++n) {
      INFO("prefix of " << n << " bytes of: " << file.substr(0, 30));
      // Copy, so ASan sees any read past the truncated end.
      std::vector<uint8_t> prefix(file.begin(), file.begin() + static_cast<std::ptrdiff_t>(n));
      require_clean_result(read_mem("cut", prefix), "cut");
    }
  }
}

TEST_CASE("robustness: random byte corruption never crashes", "[io][robust]") {
  std::mt19937 rng(12345);
  for (const std::string& file : sample_files()) {
    for (int trial = 0; trial < 400; ++trial) {
      std::string bad = file;
      int flips = 1 + static_cast<int>(rng() % 4);
      for (int k = 0; k < flips; ++k) bad[rng() % bad.size()] = static_cast<char>(rng());
      require_clean_result(read_mem("bad", bad), "bad");
    }
  }
}

// =============================================================== shared models

namespace {
// Reads a shared model; checks its point count, dropped count and format.
PointSet check_model(const std::string& file, size_t points, uint64_t dropped, const std::string& format) {
  Read r = read_file(shared_model(file));
  INFO(file << ": " << r.error);
  REQUIRE(r.ok);
  CHECK(r.points.size() == points);
  CHECK(r.points.dropped == dropped);
  CHECK(r.points.format == format);
  return r.points;
}
}  // namespace

TEST_CASE("models: bunny.obj has 35947 vertices", "[io][models]") {
  PTZ_SKIP_WITHOUT_SHARED("models");
  PointSet p = check_model("bunny.obj", 35947, 0, "obj");
  CHECK(p.xyz[0] == -0.037830);
}

TEST_CASE("models: bunny-scan00.off has 37706 vertices", "[io][models]") {
  PTZ_SKIP_WITHOUT_SHARED("models");
  PointSet p = check_model("bunny-scan00.off", 37706, 0, "off");
  CHECK(p.xyz[0] == -0.167662);
}

TEST_CASE("models: igea.ply has 134345 float vertices", "[io][models]") {
  PTZ_SKIP_WITHOUT_SHARED("models");
  check_model("igea.ply", 134345, 0, "ply-binary_little_endian");
}

TEST_CASE("models: horse.ply has 48485 vertices among normals", "[io][models]") {
  PTZ_SKIP_WITHOUT_SHARED("models");
  check_model("horse.ply", 48485, 0, "ply-binary_little_endian");
}

TEST_CASE("models: fandisk.off has 6475 vertices", "[io][models]") {
  PTZ_SKIP_WITHOUT_SHARED("models");
  check_model("fandisk.off", 6475, 0, "off");
}

TEST_CASE("models: triceratops.off has 2832 vertices", "[io][models]") {
  PTZ_SKIP_WITHOUT_SHARED("models");
  check_model("triceratops.off", 2832, 0, "off");
}

TEST_CASE("models: kinect-test0.pcd keeps 189198 of 307200 points and drops 118002 NaN holes", "[io][models]") {
  PTZ_SKIP_WITHOUT_SHARED("models");
  PointSet p = check_model("kinect-test0.pcd", 189198, 118002, "pcd-binary_compressed");
  CHECK(p.size() + p.dropped == 640 * 480);
}

namespace {
// The colour of a shared model: 8-bit, aligned with its points, and spanning `lo`..`hi`.
void check_colour(const PointSet& p, uint16_t lo, uint16_t hi) {
  CHECK(p.colour_bits == 8);
  REQUIRE(p.colour.size() == 3 * p.size());
  CHECK(ptz::io::check_attributes(p).empty());
  CHECK(*std::min_element(p.colour.begin(), p.colour.end()) == lo);
  CHECK(*std::max_element(p.colour.begin(), p.colour.end()) == hi);
  CHECK(p.intensity_bits == 0);
  CHECK(p.warnings.empty());
}
}  // namespace

TEST_CASE("models: kinect-test0.pcd gives 8-bit rgba colour to each of its 189198 valid points", "[io][models]") {
  PTZ_SKIP_WITHOUT_SHARED("models");
  PointSet p = check_model("kinect-test0.pcd", 189198, 118002, "pcd-binary_compressed");
  check_colour(p, 1, 254);
  CHECK(std::vector<uint16_t>(p.colour.begin(), p.colour.begin() + 3) == std::vector<uint16_t>{167, 150, 145});
}

TEST_CASE("models: milk-cartoon.pcd gives 8-bit rgba colour to each of its 241407 valid points", "[io][models]") {
  PTZ_SKIP_WITHOUT_SHARED("models");
  PointSet p = check_model("milk-cartoon.pcd", 241407, 307200 - 241407, "pcd-binary_compressed");
  check_colour(p, 0, 255);
  CHECK(std::vector<uint16_t>(p.colour.begin(), p.colour.begin() + 3) == std::vector<uint16_t>{88, 85, 68});
}

TEST_CASE("models: redrocks.ply gives uchar colour to each of its 43041 points", "[io][models]") {
  PTZ_SKIP_WITHOUT_SHARED("models");
  PointSet p = check_model("redrocks.ply", 43041, 0, "ply-binary_little_endian");
  check_colour(p, 0, 254);
  // First and last vertex, as a plain unpack of the file's 15-byte records gives them.
  CHECK(std::vector<uint16_t>(p.colour.begin(), p.colour.begin() + 3) == std::vector<uint16_t>{194, 208, 220});
  CHECK(std::vector<uint16_t>(p.colour.end() - 3, p.colour.end()) == std::vector<uint16_t>{35, 26, 23});
  CHECK(p.xyz[0] == double(194.91595458984375f));
}

TEST_CASE("models: autzen-trim.las has 110000 points with 8-bit intensity and 8-bit colour", "[io][models][las]") {
  PTZ_SKIP_WITHOUT_SHARED("lidar");
  Read r = read_file(ptz_test::shared_dir("lidar") + "/autzen-trim.las");
  INFO(r.error);
  REQUIRE(r.ok);
  const PointSet& p = r.points;
  CHECK(p.format == "las-1.2");
  CHECK(p.size() == 110000);
  CHECK(p.dropped == 0);
  CHECK(ptz::io::check_attributes(p).empty());
  CHECK(p.warnings.empty());
  CHECK(p.intensity_bits == 8);
  CHECK(p.colour_bits == 8);
  REQUIRE(p.intensity.size() == 110000);
  REQUIRE(p.colour.size() == 330000);
  CHECK(*std::max_element(p.intensity.begin(), p.intensity.end()) == 254);
  CHECK(*std::max_element(p.colour.begin(), p.colour.end()) == 236);
  // The first record: X Y Z 63717798 84939395 41119 at scale 0.01, intensity 4, RGB 84 102 93.
  CHECK(p.xyz[0] == 63717798 * 0.01);
  CHECK(p.xyz[1] == 84939395 * 0.01);
  CHECK(p.xyz[2] == 41119 * 0.01);
  CHECK(p.intensity[0] == 4);
  CHECK(std::vector<uint16_t>(p.colour.begin(), p.colour.begin() + 3) == std::vector<uint16_t>{84, 102, 93});
  for (size_t i = 0; i < p.size(); ++i) {
    if (!(p.xyz[3 * i] > 630000 && p.xyz[3 * i] < 645000 && p.xyz[3 * i + 1] > 840000 && p.xyz[3 * i + 1] < 860000))
      FAIL("point " << i << " is outside autzen's extent");
  }
}

TEST_CASE("models: room-scan1.pcd has 112586 points", "[io][models]") {
  PTZ_SKIP_WITHOUT_SHARED("models");
  check_model("room-scan1.pcd", 112586, 0, "pcd-binary_compressed");
}

TEST_CASE("models: terrain-samp11-utm.pcd keeps its large UTM coordinates", "[io][models]") {
  PTZ_SKIP_WITHOUT_SHARED("models");
  PointSet p = check_model("terrain-samp11-utm.pcd", 38010, 0, "pcd-binary_compressed");
  CHECK(p.xyz[0] == 512743.625);
  CHECK(p.xyz[1] == 5403547.5);
  CHECK(p.xyz[2] == double(308.68f));
  for (size_t i = 0; i < p.size(); ++i) {
    if (!(p.xyz[3 * i] > 500000 && p.xyz[3 * i + 1] > 5000000)) FAIL("point " << i << " lost its UTM offset");
  }
  // The stored floats round-trip through PLY exactly, and an offset that
  // floats cannot hold switches the writer to doubles.
  std::vector<uint8_t> bytes;
  ptz::io::write_ply_to_memory(p.xyz.data(), p.size(), 0.0, bytes);
  require_points(read_mem("terrain.ply", bytes), p.xyz);
  std::vector<double> shifted = p.xyz;
  for (double& v : shifted) v += 0.001;
  ptz::io::write_ply_to_memory(shifted.data(), p.size(), 1e-6, bytes);
  CHECK(std::string(bytes.begin(), bytes.begin() + 200).find("property double x") != std::string::npos);
  require_points(read_mem("terrain.ply", bytes), shifted);
}
