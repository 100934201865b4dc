// ptz bench: bits per point and speed per model, with the paper's Table 1/2
// figures beside ours where the paper has the model.  Prints a markdown table and
// optionally writes the same results as JSON.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <new>
#include <sstream>

#include "commands.h"
#include "files.h"
#include "io/io.h"
#include "json.h"
#include "memory.h"
#include "text.h"

namespace ptz::cli {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[(v.size() - 1) / 2];  // lower middle for even counts
}

// model name -> column -> value, from ../shared/paper-table.tsv
using PaperTable = std::map<std::string, std::map<std::string, std::string>>;

PaperTable read_paper(const std::string& path) {
  PaperTable t;
  std::ifstream f(path);
  std::string line;
  std::vector<std::string> cols;
  while (std::getline(f, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, '\t');) cells.push_back(c);
    if (cols.empty()) {
      cols = cells;
      continue;
    }
    if (cells.empty()) continue;
    for (size_t i = 1; i < cells.size() && i < cols.size(); ++i) t[cells[0]][cols[i]] = cells[i];
  }
  return t;
}

struct CoderResult {
  double tree = 0, geometry = 0, duplicates = 0, total = 0, encode_s = 0;
};

struct Row {
  std::string name;
  uint64_t points = 0, unique = 0, parts = 0;
  double L = 0, correction = 0, predictors[4] = {0, 0, 0, 0};
  CoderResult axial, radial;
  double decode_mpps = 0, encode_mpps = 0;
};

// kOk, or the exit code of the failure with its line in `err`.
int measure(const std::string& path, const BenchArgs& a, uint64_t memory_limit, Row& row, std::string& err) {
  io::PointSet pts;
  const uint64_t readable = memory_limit > kToolBaseBytes ? memory_limit - kToolBaseBytes : 0;
  switch (io::read_points(path, size_t(std::min<uint64_t>(readable, SIZE_MAX)), pts, err)) {
    case io::ReadFailure::none: break;
    case io::ReadFailure::io: return kIoError;
    case io::ReadFailure::too_large:
    case io::ReadFailure::refused: return kBadInput;
  }
  if (pts.size() == 0) {
    err = path + ": no points";
    return kBadInput;
  }
  row.name = stem(path);
  std::vector<uint8_t> best;
  for (Coder c : {Coder::axial, Coder::radial}) {
    EncodeOptions opt;
    opt.bits = a.bits;
    opt.coder = c == Coder::axial ? CoderChoice::axial : CoderChoice::radial;
    opt.max_memory = memory_limit;
    // The points, the tool's fixed part and the smaller file so far are held.
    opt.memory_in_use = kToolBaseBytes + pts.xyz.capacity() * sizeof(double) + best.capacity();
    opt.geometry = GeometryChoice::tree;  // the paper's table compares the spanning tree's two coders
    std::vector<uint8_t> out;
    EncodeStats st;
    std::vector<double> times;
    for (int r = 0; r < std::min(a.runs, 3); ++r) {
      auto t0 = Clock::now();
      Status s = encode(pts.xyz.data(), pts.size(), opt, out, &st);
      times.push_back(seconds_since(t0));
      if (!s.ok()) {
        err = path + ": " + s.message;
        return exit_code(s);
      }
    }
    const double n = double(st.points);
    CoderResult& cr = c == Coder::axial ? row.axial : row.radial;
    cr.tree = 8.0 * st.tree_bytes / n;
    cr.geometry = 8.0 * st.geometry_bytes / n;
    cr.duplicates = 8.0 * st.duplicate_bytes / n;
    cr.total = 8.0 * st.total_bytes / n;
    cr.encode_s = median(times);
    row.points = st.points;
    row.unique = st.unique_points;
    row.parts = st.parts;
    row.L = st.max_L;
    // The predictors and mean correction are those of the smaller file (the one
    // decoded below and printed as "ptz best"), not of whichever coder ran last.
    if (best.empty() || out.size() < best.size()) {
      best = out;
      row.correction = st.mean_correction;
      predictor_percent(st.predictors, row.predictors);
    }
  }
  std::vector<double> times;
  DecodeLimits limits;
  const uint64_t held = kToolBaseBytes + pts.xyz.capacity() * sizeof(double) + best.size();
  limits.max_memory = memory_limit > held ? memory_limit - held : 0;
  for (int r = 0; r < a.runs + 1; ++r) {
    Cloud cloud;
    auto t0 = Clock::now();
    Status s = decode(best.data(), best.size(), cloud, limits);
    double t = seconds_since(t0);
    if (!s.ok()) {
      err = path + ": decode failed: " + s.message;
      return exit_code(s);
    }
    if (r > 0) times.push_back(t);  // the first run warms the caches
  }
  row.decode_mpps = row.points / median(times) / 1e6;
  row.encode_mpps = row.points / (row.axial.encode_s + row.radial.encode_s) * 2 / 1e6;
  return kOk;
}

// A number from the paper's table, or false for a cell that is not one ("–", "n/a").
bool paper_number(const std::string& cell, double& out) {
  char* end = nullptr;
  out = std::strtod(cell.c_str(), &end);
  return !cell.empty() && end && *end == '\0' && std::isfinite(out);
}

std::string cell(const PaperTable& paper, const std::string& model, const std::string& col) {
  auto m = paper.find(model);
  if (m == paper.end()) return "";
  auto c = m->second.find(col);
  return c == m->second.end() ? "" : c->second;
}

}  // namespace

int run_bench(const BenchArgs& a) {
  // Refused before the measuring, not after it (as encode and decode refuse).
  if (const std::string e = would_clobber(a.json_output, a.force); !e.empty()) {
    std::fprintf(stderr, "ptz: %s\n", printable(e).c_str());
    return kIoError;
  }
  PaperTable paper;
  if (!a.paper_table.empty()) {
    // A table that cannot be read is an I/O error, as for every other input.
    if (std::string why = unreadable(a.paper_table); !why.empty()) {
      std::fprintf(stderr, "ptz: %s\n", printable(why).c_str());
      return kIoError;
    }
    paper = read_paper(a.paper_table);
  }
  if (const std::string same = output_is_input(a.inputs, {a.json_output}); !same.empty()) {
    std::fprintf(stderr, "ptz: %s\n", printable(same).c_str());
    return kUsage;
  }
  std::vector<Row> rows;
  int exit = kOk;
  const uint64_t memory_limit = memory_per_job(a.max_memory_mib, 1);
  if (const std::string why = limit_too_small(memory_limit); !why.empty()) {
    std::fprintf(stderr, "ptz: %s\n", why.c_str());
    return kBadInput;
  }
  for (const std::string& path : a.inputs) {
    Row row;
    std::string err;
    int code;
    try {
      code = measure(path, a, memory_limit, row, err);
    } catch (const std::bad_alloc&) {
      code = kBadInput;
      err = path + ": out of memory (lower --max-memory, or free memory)";
    }
    if (code != kOk) {
      std::fprintf(stderr, "ptz: %s\n", printable(err).c_str());
      exit = std::max(exit, code);
      continue;
    }
    rows.push_back(row);
    if (a.say.verbose) std::fprintf(stderr, "measured %s\n", printable(path).c_str());
  }
  std::printf(
      "Bits per point at %d bits per coordinate (file size x 8 / points); paper = Merry et al. Tables 1-2;\n"
      "B/L/R/F (%% of the points coded with a predictor) and corr (mean correction length) are those of the\n"
      "smaller of the two files; geom is the geometry and duplicate streams together, and each total also\n"
      "counts the file's header and chunk table.\n\n",
      a.bits);
  std::printf(
      "| model | points | L | B/L/R/F %% | corr | axial tree+geom=total | radial tree+geom=total | ptz best | paper "
      "axial | paper radial | paper L | paper tree/geom | encode Mpt/s | decode Mpt/s |\n");
  std::printf("|---|---:|---:|---|---:|---|---|---:|---:|---:|---:|---|---:|---:|\n");
  for (const Row& r : rows) {
    std::string pt = cell(paper, r.name, "tree_bpp"), pg = cell(paper, r.name, "geom_bpp");
    std::printf(
        "| %s | %llu | %.1f | %.0f/%.0f/%.0f/%.0f | %.2f | %.2f+%.2f=%.2f | %.2f+%.2f=%.2f | **%.2f** | %s | %s | %s | "
        "%s | %.2f | %.1f |\n",
        printable(r.name).c_str(), (unsigned long long)r.points, r.L, r.predictors[0], r.predictors[1], r.predictors[2],
        r.predictors[3], r.correction, r.axial.tree, r.axial.geometry + r.axial.duplicates, r.axial.total,
        r.radial.tree, r.radial.geometry + r.radial.duplicates, r.radial.total, std::min(r.axial.total, r.radial.total),
        cell(paper, r.name, "axial").c_str(), cell(paper, r.name, "radial").c_str(), cell(paper, r.name, "L").c_str(),
        pt.empty() ? "" : (pt + "/" + pg).c_str(), r.encode_mpps, r.decode_mpps);
  }
  if (!a.json_output.empty()) {
    Json js;
    js.begin_array();
    for (const Row& r : rows) {
      js.begin_object();
      js.field("model", r.name);
      js.field("points", r.points);
      js.field("unique_points", r.unique);
      js.field("parts", r.parts);
      js.field("L", r.L);
      js.field("correction", r.correction);
      js.array_field("predictors_percent", r.predictors);
      for (const auto* c : {&r.axial, &r.radial}) {
        js.key(c == &r.axial ? "axial" : "radial");
        js.begin_object();
        js.field("tree_bpp", c->tree);
        js.field("geometry_bpp", c->geometry);
        js.field("duplicate_bpp", c->duplicates);
        js.field("total_bpp", c->total);
        js.field("encode_seconds", c->encode_s);
        js.end_object();
      }
      js.field("best_bpp", std::min(r.axial.total, r.radial.total));
      std::string pa = cell(paper, r.name, "axial"), pr = cell(paper, r.name, "radial");
      double v;
      if (paper_number(pa, v)) js.field("paper_axial_bpp", v);
      if (paper_number(pr, v)) js.field("paper_radial_bpp", v);
      js.field("decode_mpoints_per_s", r.decode_mpps);
      js.field("encode_mpoints_per_s", r.encode_mpps);
      js.end_object();
    }
    js.end_array();
    std::vector<uint8_t> bytes(js.str().begin(), js.str().end());
    bytes.push_back('\n');
    std::string err;
    if (!write_file_atomic(a.json_output, bytes, err)) {
      std::fprintf(stderr, "ptz: %s\n", printable(err).c_str());
      return kIoError;
    }
  }
  return exit;
}

}  // namespace ptz::cli
