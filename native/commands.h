// The subcommands of the ptz tool.  Each returns a process exit code (files.h).
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "files.h"
#include "ptz/ptz.h"

namespace ptz::cli {

// The exit code of a failed codec call.  Every code is the input's fault as far as
// the tool can tell, so each is "bad input" (README's table): the tool checks its
// own options before it calls the codec, so an invalid argument there is the
// input's points, and running out of memory or passing a limit is the input being
// too large.  (Reading and writing files, the tool's own, give kIoError.)
inline int exit_code(const Status& s) {
  switch (s.code) {
    case StatusCode::ok: return kOk;
    case StatusCode::invalid_argument:
    case StatusCode::corrupt:
    case StatusCode::unsupported:
    case StatusCode::limit_exceeded:
    case StatusCode::out_of_memory:
    case StatusCode::internal: return kBadInput;
  }
  return kBadInput;
}

struct Verbosity {
  bool quiet = false, verbose = false, json = false;
};

// Each predictor's share of the points coded with one (every unique point but the
// roots), from the B, L, R, F counts of EncodeStats or DecodeStats: percentages
// that add up to 100 (all 0 when no point was predicted).  Encode, info and bench
// print these.
inline void predictor_percent(const std::array<uint64_t, 4>& counts, double out[4]) {
  const uint64_t predicted = counts[0] + counts[1] + counts[2] + counts[3];
  for (int p = 0; p < 4; ++p) out[p] = predicted ? 100.0 * double(counts[p]) / double(predicted) : 0.0;
}

struct EncodeArgs {
  std::vector<std::string> inputs;
  std::string output, directory;
  int bits = 12;
  CoderChoice coder = CoderChoice::automatic;
  GeometryChoice geometry = GeometryChoice::automatic;
  int effort = 1;
  uint64_t chunk_points = 0;    // 0: the library's default (EncodeOptions::chunk_points)
  int threads = 0;              // 0: one per core
  uint64_t max_memory_mib = 0;  // 0: 80% of the machine's memory, shared by the jobs
  bool force = false;
  Verbosity say;
};
int run_encode(const EncodeArgs& a);

struct DecodeArgs {
  std::vector<std::string> inputs;
  std::string output, directory, raw_grid;
  int threads = 0;  // files decoded in parallel; 0: one per core
  bool force = false;
  uint64_t max_points = DecodeLimits{}.max_points;
  uint64_t max_memory_mib = 0;  // 0: as encode's
  int runs = 1;
  Verbosity say;
};
int run_decode(const DecodeArgs& a);

struct InfoArgs {
  std::vector<std::string> inputs;
  uint64_t max_memory_mib = 0;  // 0: as encode's
  Verbosity say;
};
int run_info(const InfoArgs& a);

struct BenchArgs {
  std::vector<std::string> inputs;
  std::string paper_table, json_output;
  int bits = 12;
  int runs = 5;
  uint64_t max_memory_mib = 0;  // 0: as encode's
  bool force = false;
  Verbosity say;
};
int run_bench(const BenchArgs& a);

}  // namespace ptz::cli
