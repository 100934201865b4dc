// ptz decode: .ptz to binary PLY (float coordinates when they are exact enough,
// double otherwise), and optionally the raw grid coordinates for bit-exact checks.
#include <algorithm>
#include <chrono>
#include <cstdio>

#include "commands.h"
#include "files.h"
#include "io/io.h"

namespace ptz::cli {

int run_decode(const DecodeArgs& a) {
  std::string output = a.output;
  if (output.empty() && a.raw_grid.empty()) {
    if (a.input == "-") { std::fprintf(stderr, "ptz: decoding standard input needs -o\n"); return kUsage; }
    output = replace_extension(a.input, ".ply");
  }
  for (const std::string& o : {output, a.raw_grid})
    if (!o.empty() && o != "-" && file_exists(o) && !a.force) {
      std::fprintf(stderr, "ptz: %s: already exists (use -f to overwrite)\n", o.c_str());
      return kIoError;
    }
  std::vector<uint8_t> bytes;
  std::string err;
  if (!read_file(a.input, bytes, err)) { std::fprintf(stderr, "ptz: %s\n", err.c_str()); return kIoError; }
  // With --runs N the file is decoded N times in this process and the median time
  // reported, so one-off set-up (page faults, the radial shells) does not count.
  Cloud cloud;
  DecodeLimits limits;
  limits.max_points = a.max_points;
  std::vector<double> times;
  for (int run = 0; run < a.runs; ++run) {
    auto t0 = std::chrono::steady_clock::now();
    Status s = decode(bytes.data(), bytes.size(), cloud, limits);
    times.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (!s.ok()) { std::fprintf(stderr, "ptz: %s: %s\n", a.input.c_str(), s.message.c_str()); return kBadInput; }
  }
  std::sort(times.begin(), times.end());
  const double ms = times[(times.size() - 1) / 2];  // lower middle: from two runs on, not the cold first one

  if (!a.raw_grid.empty()) {
    std::vector<uint8_t> raw(cloud.q.size() * 4);
    for (size_t i = 0; i < cloud.q.size(); ++i)
      for (int b = 0; b < 4; ++b) raw[4 * i + b] = uint8_t(cloud.q[i] >> (8 * b));
    if (!write_file_atomic(a.raw_grid, raw, err)) { std::fprintf(stderr, "ptz: %s\n", err.c_str()); return kIoError; }
  }
  if (!output.empty()) {
    std::vector<double> xyz(cloud.q.size());
    dequantize(cloud, xyz.data());
    // Float is enough when every point stays within a quarter step: it then
    // re-quantises to the same grid point.
    const double tolerance = cloud.header.step / 4;
    std::vector<uint8_t> ply;
    io::write_ply_to_memory(xyz.data(), cloud.size(), tolerance, ply);
    if (!write_file_atomic(output, ply, err)) { std::fprintf(stderr, "ptz: %s\n", err.c_str()); return kIoError; }
  }
  if (!a.say.quiet && output != "-")
    std::fprintf(stderr, "%s: %zu points in %.1f ms (%.1f M points/s)%s%s\n", a.input.c_str(), cloud.size(), ms,
                 cloud.size() / ms / 1000.0, output.empty() ? "" : " -> ", output.c_str());
  return kOk;
}

}  // namespace ptz::cli
