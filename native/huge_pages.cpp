// Large allocations in transparent huge pages (the ptz tool only; not the library).
//
// Encoding touches tens of megabytes of fresh memory, and on a virtual machine
// every page fault is costly; on large clouds TLB misses add to the faults.
// Linux's default THP mode, "madvise", backs a range with 2 MiB pages only where
// madvise(MADV_HUGEPAGE) marked it, and a 2 MiB page needs a 2 MiB-aligned range,
// which malloc's blocks seldom contain.  glibc's glibc.malloc.hugetlb=1 tunable
// does much the same, but a program cannot set a tunable for itself, so the tool
// replaces the global operator new and delete: blocks of 1 MiB and more are mapped
// on their own, 2 MiB-aligned and marked; smaller ones come from malloc, tuned
// below.  The codec library is unchanged: it only calls operator new.  Where THP
// is off, the advice is ignored and the blocks are plain mappings.  (The faults
// and times measured: docs/engineering-log.md, "The tool's allocator".)
//
// Every block starts with a header saying which kind it is, so that operator
// delete, which every block returns through, frees it the right way.  (The
// sanitizer builds leave this file out: their runtimes replace these operators.)
#include <cstdint>
#include <cstdlib>  // first: it defines __GLIBC__
#include <new>

// Linux with glibc only (madvise's MADV_HUGEPAGE, mallopt); elsewhere the tool
// keeps the standard operators.
#if defined(__linux__) && defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <atomic>

namespace {

constexpr std::size_t kHugePage = std::size_t(2) << 20;
constexpr std::size_t kMapFrom = std::size_t(1) << 20;
constexpr std::size_t kHeader = 16;                    // keeps the 16-byte alignment operator new promises
constexpr std::uint64_t kMapped = 0x70747a6d61707065;  // "ptzmappe"; anything else is malloc's

struct Header {
  std::uint64_t kind;
  std::uint64_t mapped_bytes;  // the mapping's length, for munmap
};
static_assert(sizeof(Header) == kHeader, "header size");

// A mapping of whole huge pages holding n bytes after the header, at a 2 MiB
// boundary: map one huge page more than needed and unmap the slack either side.
void* map_aligned(std::size_t n) {
  if (n > SIZE_MAX - kHeader - 2 * kHugePage) return nullptr;
  const std::size_t bytes = (n + kHeader + kHugePage - 1) & ~(kHugePage - 1);
  void* raw = mmap(nullptr, bytes + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) return nullptr;
  const std::uintptr_t start = std::uintptr_t(raw), aligned = (start + kHugePage - 1) & ~std::uintptr_t(kHugePage - 1);
  if (aligned > start) munmap(raw, aligned - start);
  const std::uintptr_t tail = aligned + bytes, end = start + bytes + kHugePage;
  if (end > tail) munmap(reinterpret_cast<void*>(tail), end - tail);
  void* p = reinterpret_cast<void*>(aligned);
  madvise(p, bytes, MADV_HUGEPAGE);  // advice only: its failure changes nothing
  *static_cast<Header*>(p) = {kMapped, bytes};
  return static_cast<char*>(p) + kHeader;
}

// Smaller blocks come from malloc, tuned to keep and reuse what is freed: by
// default glibc maps each block over 128 KiB on its own, faulted in afresh each
// time, and hands freed heap over 128 KiB back to the system.
//
// The heap itself then grows in steps of kHeapStep, and every new stretch is marked
// for huge pages as soon as malloc has taken it (advise_heap, after each malloc,
// before the block is used; only the page of malloc's own header after the block
// may already be in), so that the many blocks under kMapFrom fault in 2 MiB at a
// time too: one such fault costs far less than the 512 small ones it replaces, for
// a little more resident memory (a 2 MiB page is resident whole).  Helper threads'
// malloc arenas are mappings of their own, and keep 4 KiB pages.
constexpr std::size_t kHeapStep = std::size_t(16) << 20;
std::atomic<std::uintptr_t> g_heap_advised{0};  // the heap is marked up to here

const bool kMallocTuned = [] {
  mallopt(M_MMAP_THRESHOLD, int(kMapFrom));  // blocks from kMapFrom are mapped here instead
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  mallopt(M_TOP_PAD, int(kHeapStep));
  g_heap_advised = std::uintptr_t(sbrk(0));  // what is below was in use before
  return true;
}();

// Marks the heap's new stretch, if it grew (sbrk(0) only reads glibc's record of the
// break: no system call); its whole 2 MiB pages, that is.  One thread marks each
// stretch; advice is only advice, so a failure changes nothing.
void advise_heap() {
  const std::uintptr_t end = std::uintptr_t(sbrk(0));
  std::uintptr_t from = g_heap_advised.load(std::memory_order_relaxed);
  if (end <= from || !g_heap_advised.compare_exchange_strong(from, end)) return;
  if (from == 0) return;  // a block asked for before kMallocTuned: the heap's start is not known
  const std::uintptr_t start = (from + kHugePage - 1) & ~std::uintptr_t(kHugePage - 1);
  if (end > start) madvise(reinterpret_cast<void*>(start), end - start, MADV_HUGEPAGE);
}

void* allocate(std::size_t n) {
  if (n >= kMapFrom) {
    if (void* p = map_aligned(n)) return p;
  }
  if (n > SIZE_MAX - kHeader) throw std::bad_alloc();
  void* raw = std::malloc(n + kHeader);
  if (!raw) throw std::bad_alloc();
  advise_heap();
  *static_cast<Header*>(raw) = {0, 0};
  return static_cast<char*>(raw) + kHeader;
}

void release(void* p) noexcept {
  if (!p) return;
  Header* h = reinterpret_cast<Header*>(static_cast<char*>(p) - kHeader);
  if (h->kind == kMapped)
    munmap(h, h->mapped_bytes);
  else
    std::free(h);
}

}  // namespace

// The plain forms.  The standard library's nothrow, array and sized forms call
// these; the aligned (std::align_val_t) forms are left as they are, in pairs.
void* operator new(std::size_t n) { return allocate(n); }
void* operator new[](std::size_t n) { return allocate(n); }
void operator delete(void* p) noexcept { release(p); }
void operator delete[](void* p) noexcept { release(p); }
void operator delete(void* p, std::size_t) noexcept { release(p); }
void operator delete[](void* p, std::size_t) noexcept { release(p); }

#endif  // __linux__ && __GLIBC__
