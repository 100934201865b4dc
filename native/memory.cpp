// The tool's memory budget: what the machine and the process's limits allow.
#include "memory.h"

#include "io/read_file.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>

namespace ptz::cli {
namespace {

// Address space reserved beside the heap for each thread the tool may start (its
// stack, and the allocator's arena): under an address-space limit it is not free.
constexpr uint64_t kAddressSpacePerThread = uint64_t(16) << 20;

uint64_t physical_memory() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? uint64_t(pages) * uint64_t(page) : UINT64_MAX;
}

// What `ulimit -v` / `prlimit --as` leaves of the address space: the limit less
// what is mapped now (the code and libraries) and what threads will reserve.
uint64_t address_space_left(unsigned threads) {
  rlimit r{};
  if (getrlimit(RLIMIT_AS, &r) != 0 || r.rlim_cur == RLIM_INFINITY) return UINT64_MAX;
  uint64_t mapped = 0;
  std::ifstream statm("/proc/self/statm");
  if (statm >> mapped) mapped *= uint64_t(sysconf(_SC_PAGESIZE));
  const uint64_t reserved = mapped + uint64_t(threads) * kAddressSpacePerThread;
  return uint64_t(r.rlim_cur) > reserved ? uint64_t(r.rlim_cur) - reserved : 0;
}

// cgroup v2's memory.max of this process's group ("max" when there is none).
uint64_t cgroup_memory() {
  std::ifstream groups("/proc/self/cgroup");
  std::string line;
  while (std::getline(groups, line)) {
    if (line.rfind("0::", 0) != 0) continue;
    std::ifstream max("/sys/fs/cgroup" + line.substr(3) + "/memory.max");
    std::string value;
    if (max >> value && value != "max") {
      char* end = nullptr;
      const unsigned long long v = std::strtoull(value.c_str(), &end, 10);
      if (end && *end == '\0') return v;
    }
  }
  return UINT64_MAX;
}

}  // namespace

uint64_t add_saturated(uint64_t a, uint64_t b) { return a > UINT64_MAX - b ? UINT64_MAX : a + b; }
uint64_t mul_saturated(uint64_t a, uint64_t b) { return b && a > UINT64_MAX / b ? UINT64_MAX : a * b; }

uint64_t memory_per_job(uint64_t mib, unsigned jobs) {
  if (mib) return mib << 20;
  jobs = std::max(1u, jobs);
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const uint64_t available =
      std::min({physical_memory(), address_space_left(std::max(jobs, cores) + 1), cgroup_memory()});
  return available / 10 * 8 / jobs;
}

std::string limit_too_small(uint64_t limit) {
  if (limit > kToolBaseBytes) return "";
  return "the memory limit of " + io::memory_text(limit) + " leaves nothing beside the " +
         io::memory_text(kToolBaseBytes) + " the tool needs for itself (raise --max-memory)";
}

std::string parse_mebibytes(const std::string& text, uint64_t& mib) {
  const std::string why = "'" + text + "' is not a whole number of MiB from 0 to " + std::to_string(kMaxMemoryMiB);
  if (text.empty() || text.find_first_not_of("0123456789.eE+") != std::string::npos) return why;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (!end || *end != '\0' || !(v >= 0) || v > double(kMaxMemoryMiB) || v != std::floor(v)) return why;
  mib = uint64_t(v);
  return "";
}

uint64_t decode_output_bytes(uint64_t points, bool ply, bool raw_grid) {
  // The grid coordinates and the raw grid: 12 bytes a point each.  The PLY is made
  // from doubles (24) and is at most 24 a point; the grid coordinates are freed
  // before the PLY is made, so the peak is the larger of the two stages.
  const uint64_t raw = raw_grid ? 12 : 0;
  const uint64_t per_point = ply ? std::max<uint64_t>(12 + raw + 24, raw + 24 + 24) : 12 + raw;
  return mul_saturated(points, per_point);
}

}  // namespace ptz::cli
