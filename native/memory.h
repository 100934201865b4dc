// The memory a command may use, and what its own buffers need of it.
#pragma once
#include <cstdint>
#include <string>

namespace ptz::cli {

// What the process holds whatever its input (code, libraries, the radial coder's
// tables, the allocator's arenas), measured as the peak of encoding a 2-point file;
// every command counts it in its need.
constexpr uint64_t kToolBaseBytes = uint64_t(8) << 20;

// The most --max-memory takes, in MiB: 1 PiB (MiB << 20 stays in 64 bits).
constexpr uint64_t kMaxMemoryMiB = uint64_t(1) << 30;

// Bytes each of `jobs` commands running side by side may use: `mib` MiB when it is
// not 0, else 80% of the least of the machine's memory, the process's address-space
// limit (ulimit -v, prlimit --as) and its cgroup's memory.max, shared by the jobs.
uint64_t memory_per_job(uint64_t mib, unsigned jobs);

// "" when `limit` leaves room beside the tool's fixed part, else why it does not
// (the caller prints it and exits 2 before any work).
std::string limit_too_small(uint64_t limit);

// "" when `text` is a whole number of MiB from 0 to kMaxMemoryMiB (written as an
// integer or as a whole number in floating point: "1024", "1e3"), with it in `mib`;
// else why not.
std::string parse_mebibytes(const std::string& text, uint64_t& mib);

// What `ptz decode` holds beside the decoder for a file of `points` points once it
// is decoded: the grid coordinates, the raw grid file if asked for, and the PLY
// with the doubles it is made from (24 bytes a coordinate at most).  Saturates at
// UINT64_MAX.
uint64_t decode_output_bytes(uint64_t points, bool ply, bool raw_grid);

// "a + b" and "a * b" that stop at UINT64_MAX instead of wrapping round.
uint64_t add_saturated(uint64_t a, uint64_t b);
uint64_t mul_saturated(uint64_t a, uint64_t b);

}  // namespace ptz::cli
