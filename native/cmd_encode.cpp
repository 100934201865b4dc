// ptz encode: one file or a batch spread over the cores.  A bad file is reported
// and skipped; the exit status says that something failed.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "batch.h"
#include "commands.h"
#include "files.h"
#include "io/io.h"
#include "json.h"
#include "memory.h"
#include "text.h"

namespace ptz::cli {
namespace {

struct Job {
  std::string input, output;
  int exit = kOk;
  std::string error, warning;
  EncodeStats stats;
  EncodeProfile profile;  // for -v and --json
  double seconds = 0;
};

std::string output_for(const EncodeArgs& a, const std::string& in) {
  if (!a.output.empty()) return a.output;
  if (!a.directory.empty()) return a.directory + "/" + stem(in) + ".ptz";
  return replace_extension(in, ".ptz");
}

// A one-line status on a terminal for a single long file ("bunny.ply: encoding...").
void show_stage(bool on, const Job& job, const char* stage) {
  if (on) std::fprintf(stderr, "\r\033[K%s: %s...", printable(job.input).c_str(), stage);
}

// The tool's part of the need: its fixed part and the input's points; the
// encoder adds its own (EncodeOptions::memory_in_use).
uint64_t tool_bytes(const io::PointSet& points) {
  return kToolBaseBytes + points.xyz.capacity() * sizeof(double) +
         (points.colour.capacity() + points.intensity.capacity()) * sizeof(uint16_t);
}

void encode_one(const EncodeArgs& a, uint64_t memory_limit, int candidate_threads, bool stages, Job& job) {
  auto t0 = std::chrono::steady_clock::now();
  if (std::string e = would_clobber(job.output, a.force); !e.empty()) {
    job.exit = kIoError;
    job.error = std::move(e);
    return;
  }
  show_stage(stages, job, "reading");
  io::PointSet points;
  std::string err;
  // The file is read only if it fits beside the tool's fixed part; its points are
  // then counted in the encoder's need.
  const uint64_t readable = memory_limit > kToolBaseBytes ? memory_limit - kToolBaseBytes : 0;
  switch (io::read_points(job.input, size_t(std::min<uint64_t>(readable, SIZE_MAX)), points, err)) {
    case io::ReadFailure::none: break;
    case io::ReadFailure::io: job.exit = kIoError, job.error = err; return;
    case io::ReadFailure::too_large:
    case io::ReadFailure::refused: job.exit = kBadInput, job.error = err; return;
  }
  if (points.dropped)
    job.warning = job.input + ": dropped " + std::to_string(points.dropped) +
                  (points.dropped == 1 ? " point" : " points") + " with NaN or infinite coordinates";
  if (points.size() == 0) {
    job.exit = kBadInput;
    job.error = job.input + ": no valid points to encode";
    return;
  }
  EncodeOptions opt;
  opt.bits = a.bits;
  opt.coder = a.coder;
  opt.geometry = a.geometry;
  opt.effort = a.effort;
  opt.chunk_points = a.chunk_points;
  opt.max_memory = memory_limit;
  opt.memory_in_use = tool_bytes(points);
  opt.threads = candidate_threads;
  std::vector<uint8_t> out;
  show_stage(stages, job, "encoding");
  Status s = encode(points.xyz.data(), points.size(), opt, out, &job.stats, &job.profile);
  if (!s.ok()) {
    job.exit = exit_code(s);
    job.error = job.input + ": " + s.message +
                (s.code == StatusCode::limit_exceeded && s.message.find("memory") != std::string::npos
                     ? " (--max-memory raises it)"
                     : "");
    return;
  }
  points = io::PointSet();  // the output is all that is left to write
  show_stage(stages, job, "writing");
  if (!write_file_atomic(job.output, out, err)) {
    job.exit = kIoError;
    job.error = err;
    return;
  }
  job.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// encode_one, with memory that ran out below the limit (another process took it)
// an error of its file rather than an abort.
void encode_guarded(const EncodeArgs& a, uint64_t memory_limit, int candidate_threads, bool stages, Job& job) {
  try {
    encode_one(a, memory_limit, candidate_threads, stages, job);
  } catch (const std::bad_alloc&) {
    job.exit = kBadInput;
    job.error = job.input + ": out of memory (lower -j or --max-memory, or free memory)";
  }
}

// The geometry coders of the chunks: "tree" or "occupancy" when all chunks use one,
// else how many use each ("tree 3, occupancy 2").
std::string geometry_coders(const EncodeStats& s) {
  uint32_t count[2] = {0, 0};
  for (GeometryCoder c : s.chunk_coders) ++count[c == GeometryCoder::occupancy];
  if (!count[1]) return "tree";
  if (!count[0]) return "occupancy";
  return "tree " + std::to_string(count[0]) + ", occupancy " + std::to_string(count[1]);
}

// "axial" for tree chunks, the geometry coders when some chunk is an occupancy chunk.
std::string coders_used(const EncodeStats& s) {
  const std::string g = geometry_coders(s);
  if (g == "tree") return coder_name(s.coder);
  if (g == "occupancy") return g;
  return g + ", " + coder_name(s.coder);
}

std::string summary(const Job& j) {
  char buf[512];
  const EncodeStats& s = j.stats;
  std::snprintf(buf, sizeof buf, "%s: %llu point%s -> %s, %.2f bpp (%s), step %.6g, %.2f s", printable(j.input).c_str(),
                (unsigned long long)s.points, s.points == 1 ? "" : "s", human_bytes(s.total_bytes).c_str(),
                8.0 * s.total_bytes / double(s.points), coders_used(s).c_str(), s.step, j.seconds);
  return buf;
}

// What the chunks kept, from per-choice chunk counts: each choice kept by some chunk,
// by its name, with its count when the file has several chunks ("rate", or
// "paper 3, rate 1").
template <class Choice, class Name>
std::string kept(const std::vector<Choice>& choices, uint32_t chunks, Name name) {
  std::string out;
  for (const Choice& c : choices) {
    if (!c.chunks) continue;
    if (!out.empty()) out += ", ";
    out += name(c);
    if (chunks > 1) out += " " + std::to_string(c.chunks);
  }
  return out;
}

// The spanning trees, by edge cost, and the neighbour graphs, as their k nearest,
// that the chunks kept.
std::string trees_kept(const Job& j) {
  return kept(j.profile.trees, j.stats.chunks, [](const EncodeProfile::TreeChoice& c) { return std::string(c.cost); });
}
std::string graphs_kept(const Job& j) {
  return kept(j.profile.graphs, j.stats.chunks,
              [](const EncodeProfile::GraphChoice& c) { return std::to_string(c.neighbours); });
}

std::string details(const Job& j) {
  const EncodeStats& s = j.stats;
  const EncodeProfile& t = j.profile;
  const double n = double(s.points);
  double pp[4];
  predictor_percent(s.predictors, pp);
  char buf[768];
  std::snprintf(
      buf, sizeof buf,
      "  unique %llu, chunks %u, parts %llu, L %.1f, predictors B %.1f%% L %.1f%% R %.1f%% F %.1f%%, correction %.2f,"
      " tree %.2f + geometry %.2f + occupancy %.2f + duplicates %.2f bpp, axial %s, radial %s, geometry coder %s"
      " (tree %s, occupancy %s), spanning tree %s, graph of %s nearest;"
      " seconds: quantise %.3f, graph %.3f (neighbours %.3f, rows %.3f, bounds %.3f), forest %.3f, streams %.3f",
      (unsigned long long)s.unique_points, s.chunks, (unsigned long long)s.parts, s.max_L, pp[0], pp[1], pp[2], pp[3],
      s.mean_correction, 8.0 * s.tree_bytes / n, 8.0 * s.geometry_bytes / n, 8.0 * s.occupancy_bytes / n,
      8.0 * s.duplicate_bytes / n, s.axial_bytes ? human_bytes(s.axial_bytes).c_str() : "-",
      s.radial_bytes ? human_bytes(s.radial_bytes).c_str() : "-", geometry_coders(s).c_str(),
      s.tree_file_bytes ? human_bytes(s.tree_file_bytes).c_str() : "-",
      s.occupancy_file_bytes ? human_bytes(s.occupancy_file_bytes).c_str() : "-", trees_kept(j).c_str(),
      graphs_kept(j).c_str(), t.quantize_seconds, t.graph_seconds, t.neighbours_seconds, t.rows_seconds,
      t.bounds_seconds, t.forest_seconds, t.streams_seconds);
  return buf;
}

void json_job(Json& js, const Job& j) {
  js.begin_object();
  js.field("input", j.input);
  js.field("output", j.output);
  js.field("ok", j.exit == kOk);
  if (j.exit != kOk) js.field("error", j.error);
  if (!j.warning.empty()) js.field("warning", j.warning);
  if (j.exit == kOk) {
    const EncodeStats& s = j.stats;
    js.field("points", s.points);
    js.field("unique_points", s.unique_points);
    js.field("chunks", uint64_t(s.chunks));
    js.field("parts", s.parts);
    js.field("bytes", uint64_t(s.total_bytes));
    js.field("bpp", 8.0 * s.total_bytes / double(s.points));
    js.field("coder", coder_name(s.coder));
    js.key("chunk_coders");
    js.begin_array();
    for (GeometryCoder c : s.chunk_coders) js.value(geometry_coder_name(c));
    js.end_array();
    js.field("occupancy_bpp", 8.0 * s.occupancy_bytes / double(s.points));
    js.field("L", s.max_L);
    js.field("correction", s.mean_correction);
    double predictors[4];  // B, L, R, F
    predictor_percent(s.predictors, predictors);
    js.array_field("predictors_percent", predictors);
    js.field("spanning_tree", trees_kept(j));
    js.field("graph_neighbours", graphs_kept(j));
    const EncodeProfile& t = j.profile;
    js.field("memory_estimate_bytes", s.memory_estimate);
    js.field("seconds", j.seconds);
    js.field("quantize_seconds", t.quantize_seconds);
    js.field("graph_seconds", t.graph_seconds);
    js.field("neighbours_seconds", t.neighbours_seconds);
    js.field("rows_seconds", t.rows_seconds);
    js.field("bounds_seconds", t.bounds_seconds);
    js.field("forest_seconds", t.forest_seconds);
    js.field("streams_seconds", t.streams_seconds);
  }
  js.end_object();
}

}  // namespace

int run_encode(const EncodeArgs& a) {
  if (!a.output.empty() && a.inputs.size() > 1) {
    std::fprintf(stderr, "ptz: -o takes one input; use -d DIR for several\n");
    return kUsage;
  }
  if (a.output == "-" && a.say.json) {
    std::fprintf(stderr, "ptz: --json and -o - would both write to standard output\n");
    return kUsage;
  }
  if (a.output == "-" && refuse_binary_on_terminal()) return kUsage;  // now, not after the encoding
  std::vector<Job> jobs(a.inputs.size());
  for (size_t i = 0; i < jobs.size(); ++i) {
    jobs[i].input = a.inputs[i];
    if (a.inputs[i] == "-" && a.output.empty()) {
      std::fprintf(stderr, "ptz: reading standard input needs -o\n");
      return kUsage;
    }
    jobs[i].output = output_for(a, a.inputs[i]);
  }
  std::vector<std::string> outputs;
  for (const Job& j : jobs) outputs.push_back(j.output);
  if (int bad = check_batch(a.directory, outputs); bad != kOk) return bad;
  if (const std::string same = output_is_input(a.inputs, outputs); !same.empty()) {
    std::fprintf(stderr, "ptz: %s\n", printable(same).c_str());
    return kUsage;
  }
  const unsigned threads = batch_threads(a.threads, jobs.size());
  // Jobs running side by side share 80% of the machine's memory; a cloud that
  // cannot fit fails up front with a clear message instead of thrashing.
  // Cores left over by the file-level jobs go to each file's candidate encodings.
  const int candidate_threads = int(std::max(1u, std::max(1u, std::thread::hardware_concurrency()) / threads));
  const uint64_t memory_limit = memory_per_job(a.max_memory_mib, threads);
  if (const std::string why = limit_too_small(memory_limit); !why.empty()) {
    std::fprintf(stderr, "ptz: %s\n", why.c_str());
    return kBadInput;
  }
  const bool terminal = !a.say.quiet && !a.say.json && isatty(STDERR_FILENO);
  const bool progress = terminal && jobs.size() > 1;  // "[3/120] encoding..." between files
  const bool stages = terminal && jobs.size() == 1;   // "name: encoding..." within one file

  size_t finished = 0;
  auto report = [&](size_t i) {
    ++finished;
    const Job& j = jobs[i];
    if (progress || stages) std::fprintf(stderr, "\r\033[K");
    if (!j.warning.empty() && !a.say.quiet) std::fprintf(stderr, "ptz: warning: %s\n", printable(j.warning).c_str());
    if (j.exit != kOk)
      std::fprintf(stderr, "ptz: %s\n", printable(j.error).c_str());
    else if (!a.say.quiet && !a.say.json) {
      std::fprintf(stderr, "%s\n", summary(j).c_str());
      if (a.say.verbose) std::fprintf(stderr, "%s\n", details(j).c_str());
    }
    if (progress && finished < jobs.size()) std::fprintf(stderr, "[%zu/%zu] encoding...", finished, jobs.size());
  };
  run_batch(
      jobs.size(), threads, [&](size_t i) { encode_guarded(a, memory_limit, candidate_threads, stages, jobs[i]); },
      report);

  if (a.say.json) {
    Json js;
    js.begin_array();
    for (const Job& j : jobs) json_job(js, j);
    js.end_array();
    std::printf("%s\n", js.str().c_str());
  }
  std::vector<int> exits;
  for (const Job& j : jobs) exits.push_back(j.exit);
  return batch_status(exits);
}

}  // namespace ptz::cli
