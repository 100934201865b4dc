// The library's calls under a process memory cap: memory that runs out, or threads
// that cannot start, inside the DecodeLimits and EncodeOptions given, end in a
// Status (or in the same work done on one thread), never in an exception.  Each case
// runs in a forked child whose address space is capped a few tens of MB above what
// it already uses.  (Left out of the sanitizer build, as test_huge_pages.cpp is:
// ASan and UBSan reserve terabytes of address space for their shadow memory.)
#include <catch2/catch.hpp>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>

#include "test_util.h"

using namespace ptz_test;

namespace {

// The process's current address space, bytes (VmSize in /proc/self/status).
uint64_t address_space() {
  std::ifstream f("/proc/self/status");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("VmSize:", 0) == 0) return std::stoull(line.substr(7)) << 10;
  return 0;
}

// Runs `child` in a forked process whose address space may grow by `headroom`
// bytes; returns its exit status, or -1 if it died of a signal (an exception that
// escaped ends in std::terminate, which aborts).
int capped(uint64_t headroom, const std::function<int()>& child) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    const rlim_t cap = rlim_t(address_space() + headroom);
    rlimit rl{cap, cap};
    if (setrlimit(RLIMIT_AS, &rl) != 0) _exit(90);
    _exit(child());
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_CASE("api: memory that runs out inside the decoder's limits is an error Status", "[api]") {
  // 3 M copies of one point: 36 MB of output from a file of about 130 bytes.  It is
  // encoded in a child of its own, so that this process's heap holds no free space
  // that the capped child could reuse without growing its address space.
  char path[] = "/tmp/ptz-api-XXXXXX";
  const int fd = mkstemp(path);
  REQUIRE(fd >= 0);
  close(fd);
  const int made = capped(uint64_t(1) << 40, [&] {
    std::vector<double> xyz(3 * 3000000, 5.0);
    std::vector<uint8_t> out;
    if (!ptz::encode(xyz.data(), 3000000, {}, out).ok()) return 1;
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(out.data()), std::streamsize(out.size()));
    return 0;
  });
  REQUIRE(made == 0);
  std::ifstream in(path, std::ios::binary);
  const std::vector<uint8_t> f((std::istreambuf_iterator<char>(in)), {});
  std::remove(path);
  REQUIRE(f.size() < 1000);
  const int r = capped(uint64_t(20) << 20, [&] {  // less than the 36 MB of output
    ptz::Cloud c;
    const ptz::Status s = ptz::decode(f.data(), f.size(), c);  // default limits allow it
    if (s.ok()) return 1;
    if (s.code != ptz::StatusCode::out_of_memory || s.message != "out of memory") return 2;
    return c.q.empty() ? 0 : 3;
  });
  CHECK(r == 0);
}

TEST_CASE("api: memory that runs out inside the encoder's limits is an out_of_memory Status", "[api]") {
  // 500,000 points need over 100 MB to encode, and the child may grow by 8 MB
  // (beside what its heap already holds free): the encoder's large arrays fail.
  const Points p = wavy_grid(1000, 500);
  const std::vector<double> xyz(p.begin(), p.end());
  const int r = capped(uint64_t(8) << 20, [&] {
    std::vector<uint8_t> out{1, 2, 3};
    const ptz::Status s = ptz::encode(xyz.data(), xyz.size() / 3, {}, out);
    if (s.ok()) return 1;
    if (s.code != ptz::StatusCode::out_of_memory) {
      std::fprintf(stderr, "encode: %s\n", s.message.c_str());
      return 2;
    }
    return out.empty() ? 0 : 3;
  });
  CHECK(r == 0);
}

TEST_CASE("api: threads that cannot start leave the work to one thread, with the same result", "[api]") {
  // Chunks of 20 points: many chunks, each wanting a thread of its own.
  const Points p = wavy_grid(60, 50);
  std::vector<double> xyz(p.begin(), p.end());
  ptz::EncodeOptions one;
  one.chunk_points = 20;
  std::vector<uint8_t> expected;
  REQUIRE(ptz::encode(xyz.data(), xyz.size() / 3, one, expected).ok());
  ptz::Cloud reference;
  REQUIRE(ptz::decode(expected.data(), expected.size(), reference).ok());
  // Each thread's stack takes 8 MB of address space: with 24 MB to spare, two or
  // three of the 64 start and the next one fails.
  const int encoded = capped(uint64_t(24) << 20, [&] {
    ptz::EncodeOptions many = one;
    many.threads = 64;
    std::vector<uint8_t> out;
    const ptz::Status s = ptz::encode(xyz.data(), xyz.size() / 3, many, out);
    if (!s.ok()) {
      std::fprintf(stderr, "encode: %s\n", s.message.c_str());
      return 1;
    }
    return out == expected ? 0 : 2;
  });
  CHECK(encoded == 0);
  const int decoded = capped(uint64_t(24) << 20, [&] {
    ptz::DecodeLimits limits;
    limits.threads = 64;
    ptz::Cloud c;
    const ptz::Status s = ptz::decode(expected.data(), expected.size(), c, limits);
    if (!s.ok()) {
      std::fprintf(stderr, "decode: %s\n", s.message.c_str());
      return 1;
    }
    return c.q == reference.q ? 0 : 2;
  });
  CHECK(decoded == 0);
}
