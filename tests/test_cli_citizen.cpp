// The ptz tool as a good citizen: outputs that are devices, FIFOs, links or its own
// inputs; signals its caller ignores; memory under a cap (--max-memory, prlimit);
// endless inputs; and the exit codes and messages of the README's table.
#include <catch2/catch.hpp>

#include <dirent.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "container.h"  // seal_checksums: a header patched and sealed again
#include "skip.h"

namespace {

struct Run {
  int exit;
  std::string err, out;
};

std::string quote(const std::string& s) { return "'" + s + "'"; }

// `command` through sh, with PTZ standing for the tool: its exit status (128 + the
// signal's number when a signal stopped it), standard error and standard output.
Run sh(const std::string& command) {
  char err_name[] = "/tmp/ptz-citizen-err-XXXXXX";
  const int fd = mkstemp(err_name);
  if (fd >= 0) close(fd);
  std::string cmd = command;
  for (size_t at; (at = cmd.find("PTZ")) != std::string::npos;) cmd.replace(at, 3, quote(PTZ_CLI));
  FILE* p = popen(("(" + cmd + ") 2>" + quote(err_name)).c_str(), "r");
  Run r{-1, "", ""};
  char buf[4096];
  size_t n;
  while (p && (n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = p ? pclose(p) : -1;
  r.exit = WIFEXITED(status) ? WEXITSTATUS(status) : WIFSIGNALED(status) ? 128 + WTERMSIG(status) : -1;
  std::ifstream e(err_name, std::ios::binary);
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  std::remove(err_name);
  return r;
}

struct TempDir {
  std::string path;
  TempDir() {
    char t[] = "/tmp/ptz-citizen-XXXXXX";
    path = mkdtemp(t);
  }
  ~TempDir() { std::system(("rm -rf " + quote(path)).c_str()); }
  std::string file(const std::string& name, const std::string& body) const {
    std::ofstream(at(name), std::ios::binary) << body;
    return at(name);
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
  bool no_temporaries() const {
    for (const std::string& n : list())
      if (n.find(".tmp.") != std::string::npos) return false;
    return true;
  }
};

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), {});
}

mode_t kind(const std::string& p) {
  struct stat s;
  return ::lstat(p.c_str(), &s) == 0 ? (s.st_mode & S_IFMT) : 0;
}

std::string grid_xyz(int n) {
  std::string s;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      s += std::to_string(i) + " " + std::to_string(j) + " " + std::to_string((i + j) % 4) + "\n";
  return s;
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A .ptz file of `n` copies of one point and one other: small on disk, large decoded.
std::string duplicates_ptz(const TempDir& t, int n) {
  std::string xyz;
  for (int i = 0; i < n; ++i) xyz += "1 2 3\n";
  xyz += "4 5 6\n";
  const std::string in = t.file("dups.xyz", xyz), out = t.at("dups.ptz");
  REQUIRE(sh("PTZ encode -q " + quote(in) + " -o " + quote(out)).exit == 0);
  std::remove(in.c_str());
  return out;
}

}  // namespace

TEST_CASE("citizen: a character device as output is written into, never replaced", "[cli][citizen]") {
  if (geteuid() != 0) PTZ_SKIP("mknod needs root: the device-node outputs are not checked");
  TempDir t;
  const std::string in = t.file("g.xyz", grid_xyz(8)), null = t.at("null"), full = t.at("full");
  REQUIRE(::mknod(null.c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0);  // as /dev/null
  REQUIRE(::mknod(full.c_str(), S_IFCHR | 0666, makedev(1, 7)) == 0);  // as /dev/full
  REQUIRE(sh("PTZ encode -q " + quote(in) + " -o " + quote(t.at("g.ptz"))).exit == 0);
  // No -f needed: nothing is overwritten.
  for (const std::string& cmd :
       {"PTZ encode -q " + quote(in) + " -o " + quote(null), "PTZ encode -q -f " + quote(in) + " -o " + quote(null),
        "PTZ decode -q -f " + quote(t.at("g.ptz")) + " -o " + quote(null)}) {
    INFO(cmd);
    CHECK(sh(cmd).exit == 0);
    CHECK(kind(null) == S_IFCHR);
  }
  Run r = sh("PTZ encode -f " + quote(in) + " -o " + quote(full));
  CHECK(r.exit == 3);
  CHECK(has(r.err, "No space left on device"));
  CHECK(kind(full) == S_IFCHR);
  CHECK(t.no_temporaries());
}

TEST_CASE("citizen: a FIFO as output streams the file to its reader", "[cli][citizen]") {
  TempDir t;
  const std::string in = t.file("g.xyz", grid_xyz(8)), fifo = t.at("pipe");
  REQUIRE(sh("PTZ encode -q " + quote(in) + " -o " + quote(t.at("g.ptz"))).exit == 0);
  REQUIRE(sh("PTZ decode -q " + quote(t.at("g.ptz")) + " -o " + quote(t.at("g.ply"))).exit == 0);
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  Run r = sh("cat " + quote(fifo) + " > " + quote(t.at("copy")) + " & PTZ decode -q " + quote(t.at("g.ptz")) + " -o " +
             quote(fifo) + "; s=$?; wait; exit $s");
  CHECK(r.exit == 0);
  CHECK(kind(fifo) == S_IFIFO);
  CHECK(slurp(t.at("copy")) == slurp(t.at("g.ply")));
}

TEST_CASE("citizen: -o LINK -f replaces the link's target and keeps the link, a link to nothing is refused",
          "[cli][citizen]") {
  TempDir t;
  const std::string in = t.file("g.xyz", grid_xyz(8)), target = t.file("target.ptz", "old");
  REQUIRE(::symlink("target.ptz", t.at("link.ptz").c_str()) == 0);
  Run without = sh("PTZ encode " + quote(in) + " -o " + quote(t.at("link.ptz")));
  CHECK(without.exit == 3);  // the target exists: -f is needed
  CHECK(slurp(target) == "old");
  REQUIRE(sh("PTZ encode -q -f " + quote(in) + " -o " + quote(t.at("link.ptz"))).exit == 0);
  CHECK(kind(t.at("link.ptz")) == S_IFLNK);
  CHECK(kind(target) == S_IFREG);
  CHECK(slurp(target).substr(0, 4) == "\x89PTZ");
  REQUIRE(::symlink("nowhere.ptz", t.at("dangling.ptz").c_str()) == 0);
  Run dangling = sh("PTZ encode -f " + quote(in) + " -o " + quote(t.at("dangling.ptz")));
  CHECK(dangling.exit == 3);
  CHECK(has(dangling.err, "a link to a file that does not exist"));
  CHECK(kind(t.at("nowhere.ptz")) == 0);
  CHECK(t.no_temporaries());
}

TEST_CASE("citizen: an output that is an input, under any name, is refused before any work", "[cli][citizen]") {
  TempDir t;
  const std::string body = grid_xyz(8), in = t.file("g.xyz", body);
  REQUIRE(::link(in.c_str(), t.at("hard.xyz").c_str()) == 0);
  REQUIRE(::symlink("g.xyz", t.at("soft.xyz").c_str()) == 0);
  for (const std::string& out : {in, t.path + "/./g.xyz", t.at("hard.xyz"), t.at("soft.xyz")}) {
    INFO(out);
    Run r = sh("PTZ encode -f " + quote(in) + " -o " + quote(out));
    CHECK(r.exit == 1);
    CHECK(lines(r.err) == 1);
    CHECK(has(r.err, "is the input"));
    CHECK(slurp(in) == body);
  }
  REQUIRE(sh("PTZ encode -q " + quote(in) + " -o " + quote(t.at("g.ptz"))).exit == 0);
  const std::string ptz = slurp(t.at("g.ptz"));
  CHECK(sh("PTZ decode -f " + quote(t.at("g.ptz")) + " --raw-grid " + quote(t.at("g.ptz"))).exit == 1);
  CHECK(sh("PTZ decode -f " + quote(t.at("g.ptz")) + " -o - >> " + quote(t.at("g.ptz"))).exit == 1);
  CHECK(sh("PTZ encode -f - -o " + quote(in) + " < " + quote(in)).exit == 1);
  CHECK(slurp(t.at("g.ptz")) == ptz);
  CHECK(slurp(in) == body);
}

// strace delivers the signal as the tool calls fsync on its temporary file, the
// moment an interrupted run would leave it behind (scripts/setup.sh installs it).
TEST_CASE("citizen: signals the caller ignores stay ignored, the others still clean up", "[cli][citizen]") {
  TempDir t;
  const std::string in = t.file("g.xyz", grid_xyz(20)), out = t.at("g.ptz");
  // LeakSanitizer cannot run under ptrace: a sanitized tool that exits normally
  // here must not try (the variable is ignored elsewhere).
  const auto at_fsync = [&](const std::string& sig) {
    return "ASAN_OPTIONS=detect_leaks=0 strace -f -qq -o /dev/null -e trace=fsync -e inject=fsync:signal=SIG" + sig +
           " ";
  };
  const std::string encode = "PTZ encode -q -f " + quote(in) + " -o " + quote(out);
  struct Case {
    std::string name, command;
  };
  for (const Case& c : std::vector<Case>{
           {"nohup", at_fsync("HUP") + "nohup " + encode + " 2>/dev/null"},
           {"trap '' PIPE", "trap '' PIPE; " + at_fsync("PIPE") + encode},
           {"trap '' HUP", "trap '' HUP; " + at_fsync("HUP") + encode},
           {"SIGINT of a background job", at_fsync("INT") + encode + " & wait $!"},
       }) {
    INFO(c.name);
    std::remove(out.c_str());
    Run r = sh("cd " + quote(t.path) + " && " + c.command);
    CHECK(r.exit == 0);
    CHECK(slurp(out).substr(0, 4) == "\x89PTZ");
  }
  std::remove(out.c_str());
  Run stopped = sh(at_fsync("HUP") + encode);
  CHECK(stopped.exit == 128 + SIGHUP);
  CHECK(kind(out) == 0);
  CHECK(t.no_temporaries());
}

TEST_CASE("citizen: decode keeps its buffers within --max-memory and says the need and the limit", "[cli][citizen]") {
  TempDir t;
  const std::string dups = duplicates_ptz(t, 2000000);  // a 141-byte file of 2 M points
  for (const std::string& args : {"decode --max-memory 64 " + quote(dups) + " -o " + quote(t.at("d.ply")),
                                  "decode --max-memory 40 " + quote(dups) + " --raw-grid " + quote(t.at("d.bin"))}) {
    INFO(args);
    Run r = sh("PTZ " + args);
    CHECK(r.exit == 2);
    CHECK(lines(r.err) == 1);
    CHECK(has(r.err, "needs about"));
    CHECK(has(r.err, "the limit is"));
    CHECK(has(r.err, "--max-memory"));
  }
  CHECK(t.list() == std::vector<std::string>{"dups.ptz"});
  Run info = sh("PTZ info --max-memory 20 " + quote(dups));
  CHECK(info.exit == 2);
  CHECK(has(info.err, "the limit is"));
  CHECK(sh("PTZ decode -q --max-memory 200 " + quote(dups) + " -o " + quote(t.at("d.ply"))).exit == 0);
  CHECK(sh("PTZ info -q --max-memory 200 " + quote(dups)).exit == 0);
}

TEST_CASE("citizen: under an address-space cap every command fails with exit 2, never an abort", "[cli][citizen]") {
#ifdef PTZ_SANITIZED
  PTZ_SKIP("the sanitizers' shadow memory needs terabytes of address space: not checked under them");
#endif
  if (std::system("prlimit --version >/dev/null 2>&1") != 0) PTZ_SKIP("prlimit (util-linux) is missing");
  TempDir t;
  const std::string dups = duplicates_ptz(t, 2000000), xyz = t.file("g.xyz", grid_xyz(400));
  for (const char* cap : {"60000000", "150000000"})
    for (const std::string& cmd : {"decode -f " + quote(dups) + " -o " + quote(t.at("d.ply")), "info " + quote(dups),
                                   "encode -f " + quote(xyz) + " -o " + quote(t.at("g.ptz"))}) {
      INFO(cap << " " << cmd);
      Run r = sh(std::string("prlimit --as=") + cap + " PTZ " + cmd + " >/dev/null");
      CHECK((r.exit == 0 || r.exit == 2));
      if (r.exit == 2) {
        CHECK(lines(r.err) == 1);
        CHECK(has(r.err, "memory"));
      }
      CHECK_FALSE(has(r.err, "bad_alloc"));
    }
  CHECK(t.no_temporaries());
}

TEST_CASE("citizen: endless and huge inputs stop at the limit with a clear error", "[cli][citizen]") {
  TempDir t;
  struct Case {
    std::string command, says;
  };
  for (const Case& c : std::vector<Case>{
           {"PTZ decode /dev/zero -o " + quote(t.at("z.ply")), "not a .ptz file"},
           {"PTZ info /dev/urandom", "not a .ptz file"},
           {"PTZ encode - -o " + quote(t.at("z.ptz")) + " < /dev/zero", "unknown format"},
           {"yes '1 2 3' | PTZ encode --max-memory 24 - -o " + quote(t.at("y.ptz")), "larger than"},
           {"(printf '\\211\\120\\124\\132'; cat /dev/zero 2>/dev/null) | PTZ decode --max-memory 24 - -o " +
                quote(t.at("p.ply")),
            "larger than"},
       }) {
    INFO(c.command);
    Run r = sh(c.command);
    INFO(r.err);
    CHECK(r.exit == 2);
    CHECK(lines(r.err) == 1);
    CHECK(has(r.err, c.says));
  }
  CHECK(t.list().empty());
}

TEST_CASE("citizen: a grid step that reaches infinity is a corrupt file for decode and info", "[cli][citizen]") {
  TempDir t;
  const std::string in = t.file("g.xyz", grid_xyz(8)), ptz = t.at("g.ptz");
  REQUIRE(sh("PTZ encode -q " + quote(in) + " -o " + quote(ptz)).exit == 0);
  std::string bytes = slurp(ptz);
  const double step = 1e306;  // finite, but 4095 steps of it are not
  std::memcpy(&bytes[48], &step, 8);
  ptz::seal_checksums(reinterpret_cast<uint8_t*>(&bytes[0]), bytes.size());
  const std::string huge = t.file("huge.ptz", bytes);
  Run d = sh("PTZ decode " + quote(huge) + " -o " + quote(t.at("huge.ply")));
  CHECK(d.exit == 2);
  CHECK(has(d.err, "infinite"));
  CHECK(kind(t.at("huge.ply")) == 0);
  Run i = sh("PTZ info " + quote(huge));
  CHECK(i.exit == 2);
  CHECK_FALSE(has(i.out, "inf"));
}

TEST_CASE("citizen: each message case exits as the README's table says, with a line a user can act on",
          "[cli][citizen]") {
  TempDir t;
  const std::string in = t.file("g.xyz", grid_xyz(8)), ptz = t.at("g.ptz");
  REQUIRE(sh("PTZ encode -q " + quote(in) + " -o " + quote(ptz)).exit == 0);
  struct Case {
    std::string command;
    int exit;
    std::string says;
  };
  const std::string renamed = t.file("scan.xyz", slurp(ptz)), big = t.file("big.xyz", grid_xyz(300)),
                    huge = t.file("huge.xyz", grid_xyz(500));  // 2.6 MB
  const std::string ply_extra = t.file("extra.ply",
                                       "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                                       "property float z\nend_header\n0 0 0\n1 1 1\n2 2 2\n");
  const std::string off_extra = t.file("extra.off", "OFF\n2 0 0\n0 0 0\n1 1 1\n2 2 2\n");
  for (const Case& c : std::vector<Case>{
           {"PTZ info " + quote(ptz) + " > /dev/full", 3, "write error on standard output"},
           {"PTZ encode -f --json " + quote(in) + " -o " + quote(t.at("j.ptz")) + " > /dev/full", 3,
            "write error on standard output"},
           {"PTZ encode /proc/self/mem -o " + quote(t.at("m.ptz")), 3, "read error"},
           {"PTZ decode /proc/self/mem -o " + quote(t.at("m.ply")), 3, "read error"},
           {"PTZ decode " + quote(ptz) + " -d " + quote(t.at("missing")), 3, "no such folder"},
           {"PTZ encode " + quote(in) + " -d " + quote(in), 3, "not a folder"},
           {"PTZ encode " + quote(in) + " --max-memory -5", 1, "not a whole number of MiB"},
           {"PTZ decode " + quote(ptz) + " --max-points -5", 1, "not a whole number"},
           {"PTZ encode " + quote(in) + " -o " + quote(t.at("small.ptz")) + " --max-memory 1", 2,
            "the tool needs for itself"},
           {"PTZ encode " + quote(big) + " -o " + quote(t.at("tight.ptz")) + " --max-memory 12", 2,
            "the limit is 12 MiB (--max-memory raises it)"},
           {"PTZ encode " + quote(huge) + " -o " + quote(t.at("cap.ptz")) + " --max-memory 9", 2,
            "larger than the 1 MiB the memory limit allows for it"},
           {"PTZ bench " + quote(in) + " --json-out " + quote(t.at("no/such/b.json")), 3, "no such folder"},
           {"PTZ encode " + quote(renamed) + " -o " + quote(t.at("r.ptz")), 2, "a .ptz file, not a point file"},
           {"PTZ encode " + quote(ply_extra) + " -o " + quote(t.at("pe.ptz")), 2, "more lines than the header"},
           {"PTZ encode " + quote(off_extra) + " -o " + quote(t.at("oe.ptz")), 2, "more lines than the 2 vertices"},
       }) {
    INFO(c.command);
    Run r = sh(c.command);
    CHECK(r.exit == c.exit);
    CHECK(lines(r.err) <= 2);  // CLI11 adds "Run with --help" to usage errors
    CHECK(has(r.err, c.says));
    CHECK(r.err.size() < 400);  // no 300-digit bounds
    for (char ch : r.err) CHECK((ch == '\n' || (ch >= ' ' && ch <= '~')));
  }
  // Bench refused its folder before measuring anything.
  CHECK_FALSE(has(sh("PTZ bench -v " + quote(in) + " --json-out " + quote(t.at("no/b.json"))).err, "measured"));
  // A whole number written as a float is a number of MiB.
  CHECK(sh("PTZ encode -q -f " + quote(in) + " -o " + quote(t.at("e3.ptz")) + " --max-memory 1e3").exit == 0);
}

TEST_CASE("citizen: file names are escaped on the terminal and in JSON", "[cli][citizen]") {
  TempDir t;
  const std::string body = grid_xyz(6);
  const std::string odd = t.file("bad\xff\x1b[31mred.xyz", body);
  Run r = sh("PTZ encode --json " + quote(odd) + " -o " + quote(t.at("o.ptz")));
  REQUIRE(r.exit == 0);
  CHECK(has(r.out, "bad\\udcff\\u001b[31mred.xyz"));
  Run missing = sh("PTZ decode " + quote(t.at("gone\x1b]0;title\x07.ptz")) + " -o " + quote(t.at("x.ply")));
  CHECK(missing.exit == 3);
  CHECK(has(missing.err, "gone\\x1b]0;title\\x07.ptz"));
  for (char ch : missing.err) CHECK((ch == '\n' || (ch >= ' ' && ch <= '~')));
  Run text = sh("PTZ encode " + quote(odd) + " -o " + quote(t.at("p.ptz")));
  CHECK(text.exit == 0);
  CHECK(has(text.err, "bad\\xff\\x1b[31mred.xyz"));
  Run info = sh("PTZ info --json " + quote(t.at("o.ptz")) + " " + quote(odd));
  CHECK(info.exit == 2);
  CHECK(has(info.out, "bad\\udcff\\u001b[31mred.xyz"));
}
