// The ptz command line tool on bad input: one clear line, a non-zero exit status,
// and never a half-written or clobbered output.
#include <catch2/catch.hpp>

#include <dirent.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace {

struct Run {
  int exit;
  std::string err;
};

std::string quote(const std::string& s) { return "'" + s + "'"; }

Run ptz(const std::string& args) {
  std::string cmd = quote(PTZ_CLI) + " " + args + " 2>&1 >/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[512];
  while (p && fgets(buf, sizeof buf, p)) out += buf;
  int status = p ? pclose(p) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// Its standard output (standard error discarded).
std::string ptz_stdout(const std::string& args) {
  std::string cmd = quote(PTZ_CLI) + " " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[512];
  while (p && fgets(buf, sizeof buf, p)) out += buf;
  if (p) pclose(p);
  return out;
}

struct TempDir {
  std::string path;
  TempDir() {
    char t[] = "/tmp/ptz-cli-XXXXXX";
    path = mkdtemp(t);
  }
  ~TempDir() { std::system(("rm -rf " + quote(path)).c_str()); }
  std::string file(const std::string& name, const std::string& body) const {
    std::string p = path + "/" + name;
    std::ofstream(p, std::ios::binary) << body;
    return p;
  }
  std::string at(const std::string& name) const { return path + "/" + name; }
  std::vector<std::string> list() const {
    std::vector<std::string> names;
    DIR* d = opendir(path.c_str());
    while (dirent* e = d ? readdir(d) : nullptr)
      if (std::strcmp(e->d_name, ".") != 0 && std::strcmp(e->d_name, "..") != 0) names.push_back(e->d_name);
    if (d) closedir(d);
    return names;
  }
};

bool exists(const std::string& p) {
  struct stat s;
  return stat(p.c_str(), &s) == 0;
}
std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), {});
}

std::string grid_xyz(int n) {
  std::string s;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      s += std::to_string(i) + " " + std::to_string(j) + " " + std::to_string((i * j) % 3) + "\n";
  return s;
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

std::string base_name_of(const std::string& p) { return p.substr(p.find_last_of('/') + 1); }

}  // namespace

TEST_CASE("cli: a good file encodes, decodes and describes itself", "[cli]") {
  TempDir t;
  std::string in = t.file("g.xyz", grid_xyz(20));
  Run e = ptz("encode " + quote(in) + " -o " + quote(t.at("g.ptz")));
  REQUIRE(e.exit == 0);
  CHECK(e.err.find("400 points") != std::string::npos);
  CHECK(ptz("decode " + quote(t.at("g.ptz")) + " -o " + quote(t.at("g.ply"))).exit == 0);
  CHECK(slurp(t.at("g.ply")).rfind("ply\n", 0) == 0);
  CHECK(ptz("info " + quote(t.at("g.ptz"))).exit == 0);
}

TEST_CASE("cli: --chunk-points cuts a cloud into chunks that info reports and decode joins", "[cli]") {
  TempDir t;
  std::string in = t.file("g.xyz", grid_xyz(40));  // 1,600 points
  REQUIRE(ptz("encode -q --geometry tree --chunk-points 500 " + quote(in) + " -o " + quote(t.at("c.ptz"))).exit == 0);
  REQUIRE(ptz("encode -q --geometry tree " + quote(in) + " -o " + quote(t.at("one.ptz"))).exit == 0);
  CHECK(ptz_stdout("info " + quote(t.at("c.ptz"))).find("4 chunks") != std::string::npos);
  CHECK(ptz_stdout("info --json " + quote(t.at("c.ptz"))).find("\"chunks\":4") != std::string::npos);
  CHECK(ptz_stdout("info " + quote(t.at("one.ptz"))).find("1 tree, 1 chunk)") != std::string::npos);  // singular
  CHECK(ptz_stdout("info " + quote(t.at("c.ptz"))).find("4 trees, 4 chunks)") != std::string::npos);
  const std::string json =
      ptz_stdout("encode --json -f --geometry tree --chunk-points 500 " + quote(in) + " -o " + quote(t.at("c.ptz")));
  CHECK(json.find("\"chunks\":4") != std::string::npos);
  CHECK(json.find("\"spanning_tree\":\"paper 4\"") != std::string::npos);  // effort 1: the paper's tree in every chunk
  CHECK(json.find("\"graph_neighbours\":\"6 4\"") != std::string::npos);   // and its graph of the 6 nearest
  CHECK(ptz("encode -v -f --geometry tree " + quote(in) + " -o " + quote(t.at("one.ptz")))
            .err.find("spanning tree paper, graph of 6 nearest;") != std::string::npos);
  // The same points either way (as sorted raw grids).
  REQUIRE(ptz("decode -q " + quote(t.at("c.ptz")) + " --raw-grid " + quote(t.at("c.bin"))).exit == 0);
  REQUIRE(ptz("decode -q " + quote(t.at("one.ptz")) + " --raw-grid " + quote(t.at("one.bin"))).exit == 0);
  auto sorted_points = [](const std::string& raw) {
    std::vector<std::string> pts;
    for (size_t i = 0; i + 12 <= raw.size(); i += 12) pts.push_back(raw.substr(i, 12));
    std::sort(pts.begin(), pts.end());
    return pts;
  };
  const auto a = sorted_points(slurp(t.at("c.bin"))), b = sorted_points(slurp(t.at("one.bin")));
  CHECK(a.size() == 1600);
  CHECK(a == b);
  CHECK(ptz("encode --chunk-points 0 " + quote(in) + " -o " + quote(t.at("z.ptz"))).exit == 1);
}

TEST_CASE("cli: bad inputs fail with one line, exit 2, and missing ones exit 3", "[cli]") {
  TempDir t;
  struct Case {
    const char* name;
    std::string body;
    const char* says;
  };
  const std::vector<Case> cases = {
      {"unknown.bin", std::string("\x01\x02\x03garbage", 10), "unknown format"},
      {"trunc.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n", ""},
      {"short.ply",
       "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 "
       "0\n1 1 1\n",
       ""},
      {"shortbin.ply",
       "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\nproperty float y\nproperty float "
       "z\nend_header\n" +
           std::string(24, '\0'),
       ""},
      {"badtype.ply",
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty quaternion x\nproperty float y\nproperty float "
       "z\nend_header\n0 0 0\n",
       ""},
      {"noz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n", ""},
      {"huge.ply",
       "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float "
       "y\nproperty float z\nend_header\n",
       ""},
      {"trunc.pcd", "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n", ""},
      {"short.pcd",
       "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 10\nHEIGHT 1\nPOINTS 10\nDATA binary\n" +
           std::string(12, '\0'),
       ""},
      {"badlzf.pcd",
       "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 10\nHEIGHT 1\nPOINTS 10\nDATA "
       "binary_compressed\n" +
           std::string("\x10\x00\x00\x00\x78\x00\x00\x00", 8) + std::string(16, '\xff'),
       ""},
      {"short.off", "OFF\n10 0 0\n0 0 0\n", ""},
      {"bad.xyz", "1 2 3\n4 five 6\n", ""},
      {"empty.xyz", "", "no valid points"},
      {"limits.xyz", "-1e308 0 0\n1e308 0 0\n", "too large"},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    std::string in = t.file(c.name, c.body);
    std::string out = t.at(std::string(c.name) + ".ptz");
    Run r = ptz("encode " + quote(in) + " -o " + quote(out));
    CHECK(r.exit == 2);
    CHECK(lines(r.err) == 1);
    CHECK(r.err.find(c.says) != std::string::npos);
    CHECK_FALSE(exists(out));
  }
  // A file that cannot be read at all is an I/O error (3), as README says, for every
  // command alike; one that reads but is not a point file is bad input (2, above).
  for (const char* command : {"encode", "decode", "info", "bench"}) {
    INFO(command);
    Run missing = ptz(
        std::string(command) + " " + quote(t.at("missing.ply")) +
        (std::string(command) == "encode" || std::string(command) == "decode" ? " -o " + quote(t.at("m.out")) : ""));
    CHECK(missing.exit == 3);
    CHECK(lines(missing.err) == 1);
    CHECK(missing.err.find("No such file") != std::string::npos);
    Run dir = ptz(
        std::string(command) + " " + quote(t.path) +
        (std::string(command) == "encode" || std::string(command) == "decode" ? " -o " + quote(t.at("d.out")) : ""));
    CHECK(dir.exit == 3);
    CHECK(dir.err.find("directory") != std::string::npos);
  }
  for (const std::string& n : t.list()) CHECK(n.find(".tmp.") == std::string::npos);
}

TEST_CASE("cli: NaN and infinite points are dropped and counted in a warning", "[cli]") {
  TempDir t;
  Run none = ptz("encode " + quote(t.file("nan.xyz", "nan nan nan\ninf 0 0\n")) + " -o " + quote(t.at("nan.ptz")));
  CHECK(none.exit == 2);
  CHECK(none.err == "ptz: warning: " + t.at("nan.xyz") +
                        ": dropped 2 points with NaN or infinite coordinates\n"
                        "ptz: " +
                        t.at("nan.xyz") + ": no valid points to encode\n");
  std::string in = t.file("n.xyz", grid_xyz(10) + "nan 1 1\n1 inf 1\n");
  Run r = ptz("encode " + quote(in) + " -o " + quote(t.at("n.ptz")));
  CHECK(r.exit == 0);
  CHECK(r.err.find("dropped 2 points") != std::string::npos);
  Run info = ptz("info " + quote(t.at("n.ptz")));
  CHECK(info.exit == 0);
}

// The raw text of a field in the tool's one-line JSON ("key":value), or "".
std::string json_raw(const std::string& json, const std::string& key) {
  const std::string k = "\"" + key + "\":";
  const size_t at = json.find(k);
  if (at == std::string::npos) return "";
  const size_t from = at + k.size();
  const size_t to = json[from] == '[' ? json.find(']', from) + 1 : json.find_first_of(",}", from);
  return json.substr(from, to - from);
}

// A rough sheet where the two coders choose their predictors differently (axial
// wins; radial uses far more lateral predictions).
std::string rough_sheet_xyz() {
  std::string s;
  uint32_t seed = 12345;
  char line[64];
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j) {
      seed = seed * 1103515245u + 12345u;
      std::snprintf(line, sizeof line, "%d %d %.3f\n", i, j, 3 * std::sin(i / 7.0) + 0.7 * ((seed >> 8) / 16777216.0));
      s += line;
    }
  return s;
}

TEST_CASE("cli: bench reports the predictors and correction of the file it keeps", "[cli]") {
  TempDir t;
  const std::string in = t.file("w.xyz", rough_sheet_xyz());
  const std::string best = ptz_stdout("encode --json -q --geometry tree " + quote(in) + " -o " + quote(t.at("w.ptz")));
  const std::string radial =
      ptz_stdout("encode --json -q --geometry tree --coder radial " + quote(in) + " -o " + quote(t.at("r.ptz")));
  REQUIRE(json_raw(best, "coder") == "\"axial\"");
  REQUIRE(json_raw(radial, "predictors_percent") !=
          json_raw(best, "predictors_percent"));  // else the test shows nothing
  REQUIRE(ptz("bench --runs 1 --json-out " + quote(t.at("b.json")) + " " + quote(in)).exit == 0);
  const std::string bench = slurp(t.at("b.json"));
  CHECK(json_raw(bench, "predictors_percent") == json_raw(best, "predictors_percent"));
  CHECK(json_raw(bench, "correction") == json_raw(best, "correction"));
  CHECK(json_raw(bench, "best_bpp") == json_raw(best, "bpp"));
}

TEST_CASE("cli: two outputs on standard output, or one file under two names, are refused before any work", "[cli]") {
  TempDir t;
  const std::string in = t.file("s.xyz", grid_xyz(10));
  t.file("s.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n");
  Run json = ptz("encode --json " + quote(in) + " -o -");
  CHECK(json.exit == 1);
  CHECK(json.err.find("standard output") != std::string::npos);
  REQUIRE(ptz("encode -q " + quote(in) + " -o " + quote(t.at("s.ptz"))).exit == 0);
  Run both = ptz("decode " + quote(t.at("s.ptz")) + " -o - --raw-grid -");
  CHECK(both.exit == 1);
  CHECK(both.err.find("standard output") != std::string::npos);
  Run same = ptz("decode " + quote(t.at("s.ptz")) + " -o " + quote(t.at("g.out")) + " --raw-grid " +
                 quote(t.path + "/./g.out"));
  CHECK(same.exit == 1);
  CHECK(same.err.find("same file") != std::string::npos);
  CHECK_FALSE(exists(t.at("g.out")));
  // s.xyz and s.off both write s.ptz; spelt differently, they are still one file.
  Run alias = ptz("encode -f " + quote(t.path + "/./s.xyz") + " " + quote(t.at("s.off")));
  CHECK(alias.exit == 1);
  CHECK(alias.err.find("would both write") != std::string::npos);
  Run alias2 =
      ptz("decode -f " + quote(t.at("s.ptz")) + " " + quote(t.path + "/../" + base_name_of(t.path) + "/s.ptz"));
  CHECK(alias2.exit == 1);
}

// Decode, re-encode, decode: the same grid points even where the grid is close to
// float precision (here a step of about 2 float ulps: a 1-unit object near 1024 at
// 12 bits), where a quarter-step float rule moved 73 of these 301 points by a step.
TEST_CASE("cli: re-encoding a decoded file gives the same grid points near float precision", "[cli]") {
  TempDir t;
  const double u = std::ldexp(1.0, -13), s = u * 2.0005, e = 4095 * s, ox = 1024.0, oy = 1024.0 + 100.49 * u;
  std::string xyz;
  char line[96];
  auto add = [&](double x, double y) {
    std::snprintf(line, sizeof line, "%.17g %.17g 0\n", x, y);
    xyz += line;
  };
  add(ox, oy);
  add(ox + e, oy);
  for (int g = 4095 - 300; g < 4095 - 1; ++g) add(ox + (g % 7) * s, oy + g * s);
  const std::string in = t.file("near.xyz", xyz);
  REQUIRE(ptz("encode -q " + quote(in) + " -o " + quote(t.at("a.ptz"))).exit == 0);
  REQUIRE(
      ptz("decode -q " + quote(t.at("a.ptz")) + " -o " + quote(t.at("a.ply")) + " --raw-grid " + quote(t.at("a.grid")))
          .exit == 0);
  REQUIRE(ptz("encode -q " + quote(t.at("a.ply")) + " -o " + quote(t.at("b.ptz"))).exit == 0);
  REQUIRE(ptz("decode -q " + quote(t.at("b.ptz")) + " --raw-grid " + quote(t.at("b.grid"))).exit == 0);
  auto triples = [&](const std::string& file) {
    const std::string bytes = slurp(t.at(file));
    std::vector<std::array<uint32_t, 3>> v(bytes.size() / 12);
    std::memcpy(v.data(), bytes.data(), v.size() * 12);
    std::sort(v.begin(), v.end());
    return v;
  };
  const auto a = triples("a.grid"), b = triples("b.grid");
  REQUIRE(a.size() == 301);
  CHECK(a == b);
}

TEST_CASE("cli: bench refuses to clobber its JSON, skips table cells that are not numbers, checks --paper", "[cli]") {
  TempDir t;
  const std::string in = t.file("tri.xyz", grid_xyz(8));
  const std::string paper = t.file("paper.tsv", "model\taxial\tradial\tL\ntri\t\xe2\x80\x93\tn/a\t1\n");
  Run r = ptz("bench --runs 1 --paper " + quote(paper) + " --json-out " + quote(t.at("b.json")) + " " + quote(in));
  CHECK(r.exit == 0);
  const std::string json = slurp(t.at("b.json"));
  CHECK(json.find("\"model\":\"tri\"") != std::string::npos);
  CHECK(json.find("paper_axial_bpp") == std::string::npos);
  Run again = ptz("bench --runs 1 --json-out " + quote(t.at("b.json")) + " " + quote(in));
  CHECK(again.exit == 3);
  CHECK(again.err.find("already exists") != std::string::npos);
  CHECK(slurp(t.at("b.json")) == json);
  CHECK(ptz("bench -f --runs 1 --json-out " + quote(t.at("b.json")) + " " + quote(in)).exit == 0);
  Run nopaper = ptz("bench --paper " + quote(t.at("nope.tsv")) + " " + quote(in));
  CHECK(nopaper.exit == 3);  // cannot be read: I/O, as every other input
  CHECK(nopaper.err.find("nope.tsv") != std::string::npos);
}

TEST_CASE("cli: info --json keeps a failed file in its place, info -q prints only errors", "[cli]") {
  TempDir t;
  REQUIRE(ptz("encode -q " + quote(t.file("g.xyz", grid_xyz(6))) + " -o " + quote(t.at("g.ptz"))).exit == 0);
  const std::string bad = t.file("bad.ptz", "not a ptz file");
  const std::string json = ptz_stdout("info --json " + quote(bad) + " " + quote(t.at("g.ptz")));
  const size_t failed = json.find("\"ok\":false"), good = json.find("\"ok\":true");
  CHECK(failed != std::string::npos);
  CHECK(good != std::string::npos);
  CHECK(failed < good);
  CHECK(json.find("bad magic") != std::string::npos);
  CHECK(ptz_stdout("info -q " + quote(t.at("g.ptz"))).empty());
  CHECK(ptz("info -q " + quote(bad)).exit == 2);
}

TEST_CASE("cli: an origin and step in JSON read back exactly", "[cli]") {
  TempDir t;
  const std::string in =
      t.file("utm.xyz", "512700.875 5403547.5 295.25\n512710.125 5403550.25 297.5\n512705 5403549 296\n");
  REQUIRE(ptz("encode -q " + quote(in) + " -o " + quote(t.at("u.ptz"))).exit == 0);
  const std::string json = ptz_stdout("info --json " + quote(t.at("u.ptz")));
  CHECK(json.find("\"origin\":[512700.875,5403547.5,295.25]") != std::string::npos);
}

TEST_CASE("cli: outputs get the umask's permissions, and keep a replaced file's", "[cli]") {
  TempDir t;
  const std::string in = t.file("g.xyz", grid_xyz(6));
  const std::string cmd = quote(PTZ_CLI) + " encode -q " + quote(in) + " -o " + quote(t.at("g.ptz"));
  REQUIRE(std::system(("umask 027; " + cmd).c_str()) == 0);
  struct stat st;
  REQUIRE(::stat(t.at("g.ptz").c_str(), &st) == 0);
  CHECK((st.st_mode & 0777) == 0640);
  REQUIRE(::chmod(t.at("g.ptz").c_str(), 0600) == 0);
  REQUIRE(std::system(("umask 022; " + cmd + " -f").c_str()) == 0);
  REQUIRE(::stat(t.at("g.ptz").c_str(), &st) == 0);
  CHECK((st.st_mode & 0777) == 0600);
}

// strace (scripts/setup.sh installs it) sends SIGINT as the tool calls fsync on its
// temporary file: the very moment an interrupted run would leave it behind.
TEST_CASE("cli: Ctrl-C while writing removes the temporary file and leaves no output", "[cli]") {
  TempDir t;
  const std::string in = t.file("g.xyz", grid_xyz(30));
  REQUIRE(ptz("encode -q " + quote(in) + " -o " + quote(t.at("g.ptz"))).exit == 0);
  for (const std::string& command : {"encode -f " + quote(in) + " -o " + quote(t.at("again.ptz")),
                                     "decode " + quote(t.at("g.ptz")) + " -o " + quote(t.at("g.ply"))}) {
    INFO(command);
    const std::string cmd = "strace -f -qq -o /dev/null -e trace=fsync -e inject=fsync:signal=SIGINT " +
                            quote(PTZ_CLI) + " " + command + " 2>/dev/null";
    const int status = std::system(cmd.c_str());
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 130);  // stopped by SIGINT (strace exits 128 + signal)
  }
  for (const std::string& n : t.list()) CHECK(n.find(".tmp.") == std::string::npos);
  CHECK_FALSE(exists(t.at("again.ptz")));
  CHECK_FALSE(exists(t.at("g.ply")));
}

TEST_CASE("cli: an output name of the longest length a file can have is written", "[cli]") {
  TempDir t;
  const std::string in = t.file("g.xyz", grid_xyz(6));
  const std::string name = std::string(255 - 4, 'n') + ".ptz";  // NAME_MAX bytes: no room for .tmp.XXXXXX
  Run r = ptz("encode " + quote(in) + " -o " + quote(t.at(name)));
  CHECK(r.exit == 0);
  CHECK(exists(t.at(name)));
  for (const std::string& n : t.list()) CHECK(n.find(".tmp.") == std::string::npos);
}

TEST_CASE("cli: memory and point limits out of range, and unknown commands, are usage errors", "[cli]") {
  TempDir t;
  const std::string in = t.file("g.xyz", grid_xyz(6));
  for (const char* limit : {"-5", "17592186044417", "99999999999999999999"}) {
    INFO(limit);
    CHECK(ptz("encode --max-memory " + std::string(limit) + " " + quote(in) + " -o " + quote(t.at("m.ptz"))).exit == 1);
  }
  CHECK_FALSE(exists(t.at("m.ptz")));
  REQUIRE(ptz("encode -q " + quote(in) + " -o " + quote(t.at("g.ptz"))).exit == 0);
  for (const char* limit : {"-1", "0"}) {
    INFO(limit);
    CHECK(ptz("decode --max-points " + std::string(limit) + " " + quote(t.at("g.ptz")) + " -o " + quote(t.at("g.ply")))
              .exit == 1);
  }
  Run unknown = ptz("frob " + quote(in));
  CHECK(unknown.exit == 1);
  CHECK(unknown.err.find("unknown command 'frob'") != std::string::npos);
}

TEST_CASE("cli: predictor shares add up to 100% with duplicates and several trees", "[cli]") {
  TempDir t;
  std::string xyz = grid_xyz(12) + grid_xyz(12);                                // every point twice
  for (int i = 0; i < 20; ++i) xyz += std::to_string(500 + 40 * i) + " 0 0\n";  // lone points: trees of their own
  const std::string in = t.file("d.xyz", xyz);
  const std::string json = ptz_stdout("encode --json -q --geometry tree " + quote(in) + " -o " + quote(t.at("d.ptz")));
  std::string list = json_raw(json, "predictors_percent");
  list = list.substr(1, list.size() - 2);  // inside the brackets
  double sum = 0;
  for (size_t at = 0; at < list.size();) {
    size_t end = list.find(',', at);
    sum += std::stod(list.substr(at, end == std::string::npos ? std::string::npos : end - at));
    at = end == std::string::npos ? list.size() : end + 1;
  }
  CHECK(sum == Approx(100.0).epsilon(1e-9));
}

TEST_CASE("cli: one point, one dropped point and one tree are said in the singular", "[cli]") {
  TempDir t;
  Run e =
      ptz("encode --geometry tree " + quote(t.file("one.xyz", "1 2 3\nnan 0 0\n")) + " -o " + quote(t.at("one.ptz")));
  CHECK(e.exit == 0);
  CHECK(e.err.find("dropped 1 point with NaN") != std::string::npos);
  CHECK(e.err.find(": 1 point -> ") != std::string::npos);
  Run d = ptz("decode " + quote(t.at("one.ptz")) + " -o " + quote(t.at("one.ply")));
  CHECK(d.exit == 0);
  CHECK(d.err.find(": 1 point in ") != std::string::npos);
  CHECK(ptz_stdout("info " + quote(t.at("one.ptz"))).find("(1 unique, 1 tree, 1 chunk)") != std::string::npos);
}

TEST_CASE("cli: coordinates near the float limits still encode", "[cli]") {
  TempDir t;
  std::string in = t.file("f.xyz", "-3.4e38 0 0\n3.4e38 1 1\n0 0 0\n");
  CHECK(ptz("encode " + quote(in) + " -o " + quote(t.at("f.ptz"))).exit == 0);
  CHECK(ptz("decode " + quote(t.at("f.ptz")) + " -o " + quote(t.at("f.ply"))).exit == 0);
}

TEST_CASE("cli: a batch reports and skips a bad file and says so in its exit status", "[cli]") {
  TempDir t;
  std::string a = t.file("a.xyz", grid_xyz(12)), bad = t.file("bad.xyz", "1 2\n"), b = t.file("b.xyz", grid_xyz(9));
  std::string out = t.path + "/out";
  mkdir(out.c_str(), 0755);
  Run r = ptz("encode -j 2 " + quote(a) + " " + quote(bad) + " " + quote(b) + " -d " + quote(out));
  CHECK(r.exit == 2);
  CHECK(r.err.find("bad.xyz") != std::string::npos);
  CHECK(r.err.find("1 of 3 files failed") != std::string::npos);
  CHECK(exists(out + "/a.ptz"));
  CHECK(exists(out + "/b.ptz"));
  CHECK_FALSE(exists(out + "/bad.ptz"));
}

TEST_CASE("cli: a decode batch goes to a folder, reports and skips a bad file", "[cli]") {
  TempDir t;
  std::string a = t.file("a.xyz", grid_xyz(12)), b = t.file("b.xyz", grid_xyz(9));
  REQUIRE(ptz("encode " + quote(a) + " " + quote(b) + " -d " + quote(t.path)).exit == 0);
  std::string bad = t.file("bad.ptz", slurp(t.at("a.ptz")).substr(0, 30));
  std::string out = t.path + "/out";
  mkdir(out.c_str(), 0755);
  Run r =
      ptz("decode -j 2 " + quote(t.at("a.ptz")) + " " + quote(bad) + " " + quote(t.at("b.ptz")) + " -d " + quote(out));
  CHECK(r.exit == 2);
  CHECK(r.err.find("bad.ptz") != std::string::npos);
  CHECK(r.err.find("1 of 3 files failed") != std::string::npos);
  CHECK(slurp(out + "/a.ply").rfind("ply\n", 0) == 0);
  CHECK(r.err.find("144 points") != std::string::npos);  // a: 12 x 12
  CHECK(r.err.find("81 points") != std::string::npos);   // b: 9 x 9
  CHECK(exists(out + "/b.ply"));
  CHECK_FALSE(exists(out + "/bad.ply"));
  // One output name for several inputs is a usage error; a missing folder an I/O one.
  const std::string two = quote(t.at("a.ptz")) + " " + quote(t.at("b.ptz"));
  CHECK(ptz("decode " + two + " -o " + quote(t.at("x.ply"))).exit == 1);
  CHECK(ptz("decode " + two + " --raw-grid " + quote(t.at("x.raw"))).exit == 1);
  CHECK(ptz("decode " + two + " -d " + quote(t.at("no-such-dir"))).exit == 3);
  CHECK_FALSE(exists(t.at("x.ply")));
}

TEST_CASE("cli: a batch whose inputs would write one output fails before writing anything", "[cli]") {
  TempDir t;
  mkdir((t.path + "/a").c_str(), 0755);
  mkdir((t.path + "/b").c_str(), 0755);
  mkdir((t.path + "/out").c_str(), 0755);
  std::string a = t.file("a/g.xyz", grid_xyz(12)), b = t.file("b/g.xyz", grid_xyz(9));
  Run e = ptz("encode " + quote(a) + " " + quote(b) + " -d " + quote(t.at("out")));
  CHECK(e.exit == 1);
  CHECK(e.err.find("out/g.ptz") != std::string::npos);
  CHECK_FALSE(exists(t.at("out/g.ptz")));
  REQUIRE(ptz("encode " + quote(a) + " " + quote(b)).exit == 0);  // beside each input: two names
  Run d = ptz("decode " + quote(t.at("a/g.ptz")) + " " + quote(t.at("b/g.ptz")) + " -d " + quote(t.at("out")));
  CHECK(d.exit == 1);
  CHECK(d.err.find("out/g.ply") != std::string::npos);
  CHECK_FALSE(exists(t.at("out/g.ply")));
  CHECK(ptz("decode " + quote(t.at("a/g.ptz")) + " " + quote(t.at("a/g.ptz")) + " -d " + quote(t.at("out"))).exit == 1);
}

TEST_CASE("cli: outputs are never clobbered without -f, nor left half-written", "[cli]") {
  TempDir t;
  std::string in = t.file("g.xyz", grid_xyz(10));
  std::string out = t.file("g.ptz", "precious");
  Run r = ptz("encode " + quote(in) + " -o " + quote(out));
  CHECK(r.exit == 3);
  CHECK(r.err.find("-f") != std::string::npos);
  CHECK(slurp(out) == "precious");
  CHECK(ptz("encode " + quote(in) + " -o " + quote(out) + " -f").exit == 0);
  CHECK(slurp(out) != "precious");
  // A corrupt .ptz decodes to nothing: no output file appears.
  std::string bad = t.file("bad.ptz", slurp(out).substr(0, 40));
  Run d = ptz("decode " + quote(bad) + " -o " + quote(t.at("bad.ply")));
  CHECK(d.exit == 2);
  CHECK_FALSE(exists(t.at("bad.ply")));
  // An unwritable destination fails with exit 3 and leaves no temporary file.
  Run w = ptz("encode " + quote(in) + " -o " + quote(t.at("no/such/dir/g.ptz")));
  CHECK(w.exit == 3);
  for (const std::string& n : t.list()) CHECK(n.find(".tmp.") == std::string::npos);
}

TEST_CASE("cli: a cloud too big for the memory limit fails up front with one line", "[cli]") {
  TempDir t;
  std::string in = t.file("big.xyz", grid_xyz(100));
  Run r = ptz("encode " + quote(in) + " -o " + quote(t.at("big.ptz")) + " --max-memory 1");
  CHECK(r.exit == 2);
  CHECK(lines(r.err) == 1);
  CHECK(r.err.find("memory limit") != std::string::npos);
  CHECK_FALSE(exists(t.at("big.ptz")));
}

TEST_CASE("cli: --coder takes its name in any case, and the help spells the names", "[cli]") {
  TempDir t;
  std::string in = t.file("g.xyz", grid_xyz(12));
  REQUIRE(ptz("encode --geometry tree " + quote(in) + " --coder RADIAL -o " + quote(t.at("r.ptz"))).exit == 0);
  CHECK(ptz_stdout("info " + quote(t.at("r.ptz"))).find("radial coder") != std::string::npos);
  REQUIRE(ptz("encode --geometry tree " + quote(in) + " --coder Axial -o " + quote(t.at("a.ptz"))).exit == 0);
  CHECK(ptz_stdout("info " + quote(t.at("a.ptz"))).find("axial coder") != std::string::npos);
  const std::string help = ptz_stdout("encode --help");
  CHECK(help.find("{auto,axial,radial}") != std::string::npos);
  // It once printed the enum's uint8_t values as raw bytes.
  CHECK(std::all_of(help.begin(), help.end(), [](char c) { return c == '\n' || (c >= ' ' && c <= '~'); }));
}

TEST_CASE("cli: usage errors exit 1", "[cli]") {
  CHECK(ptz("").exit == 1);
  CHECK(ptz("encode").exit == 1);
  CHECK(ptz("encode x.xyz --bits 30").exit == 1);
  CHECK(ptz("encode a.xyz b.xyz -o c.ptz").exit == 1);
  CHECK(ptz("encode x.xyz --coder fancy").exit == 1);
  CHECK(ptz("encode x.xyz --effort 3").exit == 1);
  CHECK(ptz("frobnicate").exit == 1);
}
