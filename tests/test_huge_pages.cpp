// The ptz tool's allocator (native/huge_pages.cpp), which this test executable
// (ptz_allocator_tests) alone links.  Not built with the sanitizers, whose
// runtimes replace operator new themselves.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <new>
#include <vector>

namespace {
constexpr std::uintptr_t kHugePage = std::uintptr_t(2) << 20;
constexpr std::size_t kHeader = 16;
}  // namespace

#if defined(__linux__) && defined(__GLIBC__)  // where native/huge_pages.cpp replaces the operators
TEST_CASE("allocator: blocks of 1 MiB and more start one header past a 2 MiB boundary", "[huge_pages]") {
  for (std::size_t n : {std::size_t(1) << 20, (std::size_t(4) << 20) + 123, std::size_t(9) << 20}) {
    char* p = static_cast<char*>(::operator new(n));
    CHECK((std::uintptr_t(p) - kHeader) % kHugePage == 0);
    std::memset(p, 0xA5, n);  // every byte is writable
    CHECK(static_cast<unsigned char>(p[n - 1]) == 0xA5);
    ::operator delete(p);
  }
}
#endif

TEST_CASE("allocator: small blocks keep the 16-byte alignment and their contents", "[huge_pages]") {
  std::vector<char*> blocks;
  for (std::size_t n = 1; n < (std::size_t(1) << 20); n = n * 3 + 1) {
    char* p = new char[n];
    CHECK(std::uintptr_t(p) % 16 == 0);
    std::memset(p, int(n & 0xFF), n);
    blocks.push_back(p);
  }
  std::size_t n = 1;
  for (char* p : blocks) {
    CHECK(p[0] == char(n & 0xFF));
    CHECK(p[n - 1] == char(n & 0xFF));
    delete[] p;
    n = n * 3 + 1;
  }
}

TEST_CASE("allocator: a vector growing through the threshold keeps its elements", "[huge_pages]") {
  std::vector<uint32_t> v;
  for (uint32_t i = 0; i < (3u << 20); ++i) v.push_back(i * 2654435761u);
  bool same = true;
  for (uint32_t i = 0; i < v.size(); ++i) same = same && v[i] == i * 2654435761u;
  CHECK(same);
  v.clear();
  v.shrink_to_fit();
  CHECK(v.capacity() == 0);
}

TEST_CASE("allocator: impossible sizes fail as the standard says", "[huge_pages]") {
  volatile std::size_t too_big = SIZE_MAX - 8;  // volatile: the compiler would reject the constant
  volatile std::size_t unmappable = std::size_t(1) << 62;
  CHECK_THROWS_AS(::operator new(too_big), std::bad_alloc);
  CHECK(::operator new(too_big, std::nothrow) == nullptr);
  CHECK(::operator new(unmappable, std::nothrow) == nullptr);  // no such mapping, nor such a malloc
}

#if defined(__linux__) && defined(__GLIBC__)
#include <cctype>
#include <fstream>
#include <string>

TEST_CASE("allocator: the heap that small blocks come from is marked for huge pages as it grows", "[huge_pages]") {
  // 40 MB in blocks under 1 MiB: the heap must grow past its first step.
  std::vector<char*> blocks;
  for (int i = 0; i < 640; ++i) {
    blocks.push_back(new char[64 << 10]);
    blocks.back()[0] = char(i);
  }
  // Some part of the heap carries the advice: "hg" among its VmFlags.
  std::ifstream smaps("/proc/self/smaps");
  REQUIRE(smaps.good());
  std::string line;
  bool in_heap = false, advised = false;
  size_t heap_areas = 0;
  // An area's first line is "start-end perms offset dev inode [name]", its first
  // word hex digits around a '-'; its attribute lines start with a name and ':'.
  auto area_line = [](const std::string& l) {
    const size_t dash = l.find('-'), space = l.find(' ');
    if (dash == std::string::npos || space == std::string::npos || dash > space || dash == 0) return false;
    for (size_t i = 0; i < space; ++i)
      if (i != dash && !std::isxdigit(static_cast<unsigned char>(l[i]))) return false;
    return true;
  };
  while (std::getline(smaps, line)) {
    if (area_line(line)) {
      in_heap = line.find("[heap]") != std::string::npos;
      heap_areas += in_heap;
    } else if (in_heap && line.rfind("VmFlags:", 0) == 0 && (line + " ").find(" hg ") != std::string::npos) {
      advised = true;
    }
  }
  for (char* p : blocks) delete[] p;
  CHECK(heap_areas > 0);
  CHECK(advised);
}
#endif
