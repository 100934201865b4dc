// ptz info: what a .ptz file holds, from its header and a full decode (the
// predictor mix and the exact bounding box need the points).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <new>

#include "commands.h"
#include "files.h"
#include "json.h"
#include "memory.h"
#include "text.h"

namespace ptz::cli {
namespace {

struct Info {
  Header h;
  DecodeStats ds;
  double lo[3], hi[3];
};

int describe(const std::string& path, uint64_t memory_limit, Info& info, std::string& err) {
  std::vector<uint8_t> bytes;
  const uint64_t readable = memory_limit > kToolBaseBytes ? memory_limit - kToolBaseBytes : 0;
  if (int code = read_ptz_file(path, size_t(std::min<uint64_t>(readable, SIZE_MAX)), bytes, err); code != kOk)
    return code;
  Cloud cloud;
  DecodeLimits limits;
  const uint64_t held = kToolBaseBytes + bytes.size();  // the decoder gets the rest
  limits.max_memory = memory_limit > held ? memory_limit - held : 0;
  Status s = decode(bytes.data(), bytes.size(), cloud, limits, &info.ds);
  if (!s.ok()) {
    err = path + ": " + s.message +
          (s.code == StatusCode::limit_exceeded && s.message.find("memory") != std::string::npos
               ? " (--max-memory raises it)"
               : "");
    return exit_code(s);
  }
  info.h = cloud.header;
  uint32_t qlo[3] = {UINT32_MAX, UINT32_MAX, UINT32_MAX}, qhi[3] = {0, 0, 0};
  for (size_t i = 0; i < cloud.q.size(); i += 3)
    for (int a = 0; a < 3; ++a) {
      qlo[a] = std::min(qlo[a], cloud.q[i + a]);
      qhi[a] = std::max(qhi[a], cloud.q[i + a]);
    }
  for (int a = 0; a < 3; ++a) {
    info.lo[a] = info.h.origin[a] + qlo[a] * info.h.step;
    info.hi[a] = info.h.origin[a] + qhi[a] * info.h.step;
  }
  return kOk;
}

// The chunks' geometry coders: "tree" or "occupancy" when one, else how many of each.
std::string geometry_coders(const Header& h) {
  uint32_t count[2] = {0, 0};
  for (const ChunkInfo& c : h.chunk_table) ++count[c.coder == GeometryCoder::occupancy];
  if (!count[1]) return "tree";
  if (!count[0]) return "occupancy";
  return "tree " + std::to_string(count[0]) + ", occupancy " + std::to_string(count[1]);
}

void print_text(const std::string& path, const Info& i) {
  const Header& h = i.h;
  const double n = double(h.points);
  double pp[4];
  predictor_percent(i.ds.predictors, pp);
  std::printf("%s\n", printable(path).c_str());
  const std::string geometry = geometry_coders(h);
  if (geometry == "occupancy")  // no tree chunk: the header's coder and contexts say nothing
    std::printf("  format       ptz version %d, occupancy geometry\n", h.version);
  else
    std::printf("  format       ptz version %d, %s geometry, %s coder, %s contexts\n", h.version, geometry.c_str(),
                coder_name(h.coder), h.contexts == ContextSet::rich ? "rich" : "simple");
  std::printf("  points       %llu (%llu unique, %llu tree%s, %u chunk%s)\n", (unsigned long long)h.points,
              (unsigned long long)h.unique_points, (unsigned long long)h.parts, h.parts == 1 ? "" : "s", h.chunks,
              h.chunks == 1 ? "" : "s");
  std::printf("  grid         %d bits, step %.9g, origin (%.9g, %.9g, %.9g)\n", h.bits, h.step, h.origin[0],
              h.origin[1], h.origin[2]);
  std::printf("  bounding box (%.9g, %.9g, %.9g) - (%.9g, %.9g, %.9g)\n", i.lo[0], i.lo[1], i.lo[2], i.hi[0], i.hi[1],
              i.hi[2]);
  std::printf("  bytes        %zu\n", h.file_bytes);
  std::printf(
      "  bits/point   %.3f total = tree %.3f + geometry %.3f + occupancy %.3f + duplicates %.3f + header %.3f\n",
      8.0 * h.file_bytes / n, 8.0 * h.tree_bytes / n, 8.0 * h.geometry_bytes / n, 8.0 * h.occupancy_bytes / n,
      8.0 * h.duplicate_bytes / n,
      8.0 * (h.file_bytes - h.tree_bytes - h.geometry_bytes - h.occupancy_bytes - h.duplicate_bytes) / n);
  if (h.chunks > 1) {
    std::printf("  chunks      ");
    for (const ChunkInfo& c : h.chunk_table) std::printf(" %s", geometry_coder_name(c.coder));
    std::printf("\n");
  }
  std::printf("  predictors   base %.1f%%, left %.1f%%, right %.1f%%, forward %.1f%%\n", pp[0], pp[1], pp[2], pp[3]);
  std::printf("  L            %.2f grid steps (largest per-tree bound)\n", double(h.max_L));
}

void print_json(Json& js, const std::string& path, const Info& i) {
  const Header& h = i.h;
  const double n = double(h.points);
  js.begin_object();
  js.field("file", path);
  js.field("ok", true);
  js.field("version", h.version);
  js.field("coder", coder_name(h.coder));
  js.field("contexts", h.contexts == ContextSet::rich ? "rich" : "simple");
  js.field("points", h.points);
  js.field("unique_points", h.unique_points);
  js.field("chunks", uint64_t(h.chunks));
  js.field("parts", h.parts);
  js.field("bits", h.bits);
  js.field("step", h.step);
  js.array_field("origin", h.origin);
  js.array_field("min", i.lo);
  js.array_field("max", i.hi);
  js.field("bytes", uint64_t(h.file_bytes));
  js.field("bpp", 8.0 * h.file_bytes / n);
  js.field("tree_bpp", 8.0 * h.tree_bytes / n);
  js.field("geometry_bpp", 8.0 * h.geometry_bytes / n);
  js.field("occupancy_bpp", 8.0 * h.occupancy_bytes / n);
  js.field("duplicate_bpp", 8.0 * h.duplicate_bytes / n);
  js.key("chunk_coders");
  js.begin_array();
  for (const ChunkInfo& c : h.chunk_table) js.value(geometry_coder_name(c.coder));
  js.end_array();
  js.key("predictors");
  js.begin_object();
  const char* names[4] = {"base", "left", "right", "forward"};
  for (int p = 0; p < 4; ++p) js.field(names[p], i.ds.predictors[p]);
  js.end_object();
  js.field("L", double(h.max_L));
  js.end_object();
}

}  // namespace

int run_info(const InfoArgs& a) {
  int exit = kOk;
  Json js;
  if (a.say.json) js.begin_array();
  const uint64_t memory_limit = memory_per_job(a.max_memory_mib, 1);
  if (const std::string why = limit_too_small(memory_limit); !why.empty()) {
    std::fprintf(stderr, "ptz: %s\n", why.c_str());
    return kBadInput;
  }
  for (const std::string& path : a.inputs) {
    Info info;
    std::string err;
    int code;
    try {
      code = describe(path, memory_limit, info, err);
    } catch (const std::bad_alloc&) {
      code = kBadInput;
      err = path + ": out of memory (lower --max-memory, or free memory)";
    }
    if (code != kOk) {
      std::fprintf(stderr, "ptz: %s\n", printable(err).c_str());
      exit = std::max(exit, code);
      // In JSON a failed file keeps its place, as in encode --json.
      if (a.say.json) {
        js.begin_object();
        js.field("file", path);
        js.field("ok", false);
        js.field("error", err);
        js.end_object();
      }
      continue;
    }
    if (a.say.json)
      print_json(js, path, info);
    else if (!a.say.quiet)
      print_text(path, info);
  }
  if (a.say.json) {
    js.end_array();
    std::printf("%s\n", js.str().c_str());
  }
  return exit;
}

}  // namespace ptz::cli
