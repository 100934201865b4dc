// ptz decode: .ptz to binary PLY (float coordinates when they are exact enough,
// double otherwise), and optionally the raw grid coordinates for bit-exact checks.
// One file, or a batch spread over the cores: a bad file is reported and skipped,
// and the exit status says that something failed.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <new>

#include "batch.h"
#include "commands.h"
#include "files.h"
#include "io/io.h"
#include "memory.h"
#include "text.h"

namespace ptz::cli {
namespace {

struct Job {
  std::string input, output, raw_grid;
  int exit = kOk;
  std::string error, line;  // the failure, or the line that reports success
};

std::string output_for(const DecodeArgs& a, const std::string& in) {
  if (!a.output.empty()) return a.output;
  if (!a.directory.empty()) return a.directory + "/" + stem(in) + ".ply";
  if (!a.raw_grid.empty()) return "";  // only the raw grid was asked for
  return replace_extension(in, ".ply");
}

std::string limit_hint(const Status& s) {
  return s.code == StatusCode::limit_exceeded && s.message.find("memory") != std::string::npos
             ? " (--max-memory raises it)"
             : "";
}

void decode_one(const DecodeArgs& a, uint64_t memory_limit, Job& job) {
  for (const std::string& o : {job.output, job.raw_grid})
    if (std::string e = would_clobber(o, a.force); !e.empty()) {
      job.exit = kIoError;
      job.error = std::move(e);
      return;
    }
  std::vector<uint8_t> bytes;
  std::string err;
  const uint64_t readable = memory_limit > kToolBaseBytes ? memory_limit - kToolBaseBytes : 0;
  if (int code = read_ptz_file(job.input, size_t(std::min<uint64_t>(readable, SIZE_MAX)), bytes, err); code != kOk) {
    job.exit = code;
    job.error = err;
    return;
  }
  // What the outputs need once the points are decoded, from the header's count,
  // before any decoding: a file too large for the limit fails now.
  Header header;
  if (Status s = read_header(bytes.data(), bytes.size(), header); !s.ok()) {
    job.exit = exit_code(s);
    job.error = job.input + ": " + s.message;
    return;
  }
  const uint64_t outputs =
      add_saturated(kToolBaseBytes, decode_output_bytes(header.points, !job.output.empty(), !job.raw_grid.empty()));
  if (outputs > memory_limit && header.points <= a.max_points) {
    job.exit = kBadInput;
    job.error = job.input + ": too many points for the memory limit: writing " + std::to_string(header.points) +
                " points as " + (job.output.empty() ? "a raw grid" : "PLY") + " needs about " +
                io::memory_text(outputs) + ", the limit is " + io::memory_text(memory_limit) +
                " (--max-memory raises it)";
    return;
  }
  // With --runs N the file is decoded N times in this process and the median time
  // reported, so one-off set-up (page faults, the radial shells) does not count.
  Cloud cloud;
  DecodeLimits limits;
  limits.max_points = a.max_points;
  // The decoder gets what the file and the tool's fixed part leave.
  const uint64_t held = kToolBaseBytes + bytes.size();
  limits.max_memory = memory_limit > held ? memory_limit - held : 0;
  std::vector<double> times;
  for (int run = 0; run < a.runs; ++run) {
    auto t0 = std::chrono::steady_clock::now();
    Status s = decode(bytes.data(), bytes.size(), cloud, limits);
    times.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (!s.ok()) {
      job.exit = exit_code(s);
      job.error = job.input + ": " + s.message + limit_hint(s);
      return;
    }
  }
  std::vector<uint8_t>().swap(bytes);
  std::sort(times.begin(), times.end());
  const double ms = times[(times.size() - 1) / 2];  // lower middle: from two runs on, not the cold first one
  const size_t count = cloud.size();

  // Both outputs are made first and written after, the PLY first: a PLY that
  // cannot be written leaves no raw grid behind either.  The grid coordinates go
  // as soon as the raw grid and the doubles are made from them
  // (decode_output_bytes counts the stages).
  std::vector<uint8_t> ply, raw;
  if (!job.raw_grid.empty()) {
    raw.resize(cloud.q.size() * 4);
    for (size_t i = 0; i < cloud.q.size(); ++i)
      for (int b = 0; b < 4; ++b) raw[4 * i + b] = uint8_t(cloud.q[i] >> (8 * b));
  }
  if (!job.output.empty()) {
    std::vector<double> xyz(cloud.q.size());
    dequantize(cloud, xyz.data());
    // Float is enough when every coordinate stays within a sixteenth of a step.
    // Re-encoding takes a new origin and step from the floats' own bounds, each off
    // by up to that rounding error e, and a point's grid index then moves by up to
    // about 4e / step (e of its own, e of the origin, and the step's error times
    // up to 2^bits - 1 steps): e <= step / 16 keeps that under half a step, so a
    // re-encoded file decodes to the same grid points.  (A quarter step is not
    // enough: such points can move by one step where the grid is near float
    // precision, e.g. a 1 m object at 1 km at 12 bits.)
    const double tolerance = cloud.header.step / 16;
    std::vector<uint32_t>().swap(cloud.q);
    io::write_ply_to_memory(xyz.data(), count, tolerance, ply);
  }
  if (!job.output.empty() && !write_file_atomic(job.output, ply, err)) {
    job.exit = kIoError;
    job.error = err;
    return;
  }
  if (!job.raw_grid.empty() && !write_file_atomic(job.raw_grid, raw, err)) {
    job.exit = kIoError;
    job.error = err + (job.output.empty() || job.output == "-" ? "" : " (" + job.output + " was written)");
    return;
  }
  char buf[512];
  std::snprintf(buf, sizeof buf, "%s: %zu point%s in %.1f ms (%.1f M points/s)%s%s", job.input.c_str(), count,
                count == 1 ? "" : "s", ms, count / ms / 1000.0, job.output.empty() ? "" : " -> ", job.output.c_str());
  job.line = buf;
}

// decode_one, with memory that ran out below the limit (another process took it)
// an error of its file rather than an abort.
void decode_guarded(const DecodeArgs& a, uint64_t memory_limit, Job& job) {
  try {
    decode_one(a, memory_limit, job);
  } catch (const std::bad_alloc&) {
    job.exit = kBadInput;
    job.error = job.input + ": out of memory (lower -j or --max-memory, or free memory)";
  }
}

}  // namespace

int run_decode(const DecodeArgs& a) {
  if (a.inputs.size() > 1 && (!a.output.empty() || !a.raw_grid.empty())) {
    std::fprintf(stderr, "ptz: -o and --raw-grid take one input; use -d DIR for several\n");
    return kUsage;
  }
  if (a.output == "-" && a.raw_grid == "-") {
    std::fprintf(stderr, "ptz: -o - and --raw-grid - would both write to standard output\n");
    return kUsage;
  }
  if ((a.output == "-" || a.raw_grid == "-") && refuse_binary_on_terminal()) return kUsage;  // now, not after decoding
  if (!a.output.empty() && !a.raw_grid.empty() && a.output != "-" &&
      canonical_output(a.output) == canonical_output(a.raw_grid)) {
    std::fprintf(stderr, "ptz: -o and --raw-grid name the same file\n");
    return kUsage;
  }
  std::vector<Job> jobs(a.inputs.size());
  for (size_t i = 0; i < jobs.size(); ++i) {
    if (a.inputs[i] == "-" && a.output.empty() && a.raw_grid.empty()) {
      std::fprintf(stderr, "ptz: decoding standard input needs -o\n");
      return kUsage;
    }
    jobs[i].input = a.inputs[i];
    jobs[i].output = output_for(a, a.inputs[i]);
    jobs[i].raw_grid = a.raw_grid;
  }
  std::vector<std::string> outputs;
  for (const Job& j : jobs) outputs.push_back(j.output);
  if (int bad = check_batch(a.directory, outputs); bad != kOk) return bad;
  outputs.push_back(a.raw_grid);
  if (const std::string same = output_is_input(a.inputs, outputs); !same.empty()) {
    std::fprintf(stderr, "ptz: %s\n", printable(same).c_str());
    return kUsage;
  }
  // Timings (--runs) are only meaningful one file at a time.
  const unsigned threads = a.runs > 1 ? 1 : batch_threads(a.threads, jobs.size());
  const uint64_t memory_limit = memory_per_job(a.max_memory_mib, threads);
  if (const std::string why = limit_too_small(memory_limit); !why.empty()) {
    std::fprintf(stderr, "ptz: %s\n", why.c_str());
    return kBadInput;
  }
  run_batch(
      jobs.size(), threads, [&](size_t i) { decode_guarded(a, memory_limit, jobs[i]); },
      [&](size_t i) {
        const Job& j = jobs[i];
        if (j.exit != kOk)
          std::fprintf(stderr, "ptz: %s\n", printable(j.error).c_str());
        else if (!a.say.quiet && j.output != "-")
          std::fprintf(stderr, "%s\n", printable(j.line).c_str());
      });
  std::vector<int> exits;
  for (const Job& j : jobs) exits.push_back(j.exit);
  return batch_status(exits);
}

}  // namespace ptz::cli
