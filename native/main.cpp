// ptz: encode point clouds to .ptz, decode them to PLY, inspect and benchmark them.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <new>
#include <string>

#include "commands.h"
#include "files.h"
#include "memory.h"
#include "text.h"

using namespace ptz::cli;

namespace {
// --max-memory MIB, the same for every command: parsed here, since CLI11's number
// checks print their bounds as 300-digit doubles and refuse "1e3".
void add_memory_option(CLI::App* app, uint64_t& mib, const std::string& what) {
  app->add_option("--max-memory")
      ->description("Refuse inputs whose " + what +
                    " would need more MiB than this (0 or unset: 80% of the memory the machine and the process's "
                    "limits allow, shared by the jobs)")
      ->type_name("MIB")
      ->check(CLI::Validator(
          [](std::string& text) {
            uint64_t v;
            return parse_mebibytes(text, v);
          },
          "MIB", "MiB"))
      ->each([&mib](const std::string& text) { parse_mebibytes(text, mib); });
}

// A whole number from 1 to 2^64 - 1, said as such when it is not.
void add_count_option(CLI::App* app, const std::string& name, uint64_t& value, const std::string& help) {
  app->add_option(name)
      ->description(help)
      ->type_name("N")
      ->check(CLI::Validator(
          [](std::string& text) {
            char* end = nullptr;
            errno = 0;
            const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
            if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos || errno || !end ||
                *end != '\0' || v == 0)
              return "'" + text + "' is not a whole number from 1 to 18446744073709551615";
            return std::string();
          },
          "N", "count"))
      ->each([&value](const std::string& text) { value = std::strtoull(text.c_str(), nullptr, 10); });
}

void add_verbosity(CLI::App* app, Verbosity& v) {
  app->add_flag("-q,--quiet", v.quiet, "Print errors only");
  app->add_flag("-v,--verbose", v.verbose, "Print more detail");
  app->add_flag("--json", v.json, "Print machine-readable JSON");
}
}  // namespace

int main(int argc, char** argv) {
  remove_temporaries_on_signals();  // Ctrl-C leaves no NAME.tmp.XXXXXX behind
  CLI::App app{"ptz: spanning-tree compression of dense point clouds (Merry, Marais & Gain)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("ptz ") + ptz::version() + " (format version " +
                                        std::to_string(ptz::kFormatMajor) + ")");

  EncodeArgs enc;
  std::map<std::string, ptz::CoderChoice> coders;
  for (ptz::CoderChoice c : {ptz::CoderChoice::automatic, ptz::CoderChoice::axial, ptz::CoderChoice::radial})
    coders[ptz::coder_choice_name(c)] = c;
  CLI::App* e = app.add_subcommand("encode", "Encode point files (PLY, PCD, XYZ/PTS/TXT/CSV/ASC, OBJ, OFF) to .ptz");
  e->add_option("inputs", enc.inputs, "Input files ('-' for standard input)")->required();
  auto* out_opt = e->add_option("-o,--output", enc.output, "Output file (one input only; '-' for standard output)");
  e->add_option("-d,--directory", enc.directory, "Output folder (one NAME.ptz per input)")->excludes(out_opt);
  e->add_option("-b,--bits", enc.bits, "Bits per coordinate")->check(CLI::Range(ptz::kMinBits, ptz::kMaxBits));
  // Parsed as a name and mapped here: a CheckedTransformer straight onto the enum
  // prints its uint8_t values as characters in --help.
  e->add_option("--coder", "Correction coder: auto keeps the smaller of axial and radial")
      ->type_name("NAME")
      ->check(CLI::IsMember({"auto", "axial", "radial"}, CLI::ignore_case))
      ->each([&enc, coders](std::string name) {
        for (char& ch : name) ch = char(std::tolower(static_cast<unsigned char>(ch)));
        enc.coder = coders.at(name);
      });
  std::map<std::string, ptz::GeometryChoice> geometries;
  for (ptz::GeometryChoice g :
       {ptz::GeometryChoice::automatic, ptz::GeometryChoice::tree, ptz::GeometryChoice::occupancy})
    geometries[ptz::geometry_choice_name(g)] = g;
  e->add_option("--geometry",
                "Geometry coder of each chunk: auto keeps the smaller of the spanning tree (dense, regular scans) "
                "and the occupancy octree (sparse scans, LiDAR, depth frames)")
      ->type_name("NAME")
      ->check(CLI::IsMember({"auto", "tree", "occupancy"}, CLI::ignore_case))
      ->each([&enc, geometries](std::string name) {
        for (char& ch : name) ch = char(std::tolower(static_cast<unsigned char>(ch)));
        enc.geometry = geometries.at(name);
      });
  e->add_option("--effort", enc.effort,
                "1: one spanning tree on the 6 nearest (default); 2: four neighbour graphs and five tree costs, "
                "smallest kept (about 6x slower)")
      ->check(CLI::Range(1, 2));
  e->add_option("--chunk-points", enc.chunk_points,
                "Most unique points per chunk; a larger cloud is cut into independent chunks, encoded in parallel "
                "(default: 1048576)")
      ->check(CLI::Range(uint64_t(1), uint64_t(UINT32_MAX)));
  e->add_option("-j,--threads", enc.threads, "Files encoded in parallel (default: one per core)")
      ->check(CLI::Range(0, 256));
  add_memory_option(e, enc.max_memory_mib, "reading and encoding");
  e->add_flag("-f,--force", enc.force, "Overwrite existing outputs");
  add_verbosity(e, enc.say);

  DecodeArgs dec;
  CLI::App* d = app.add_subcommand("decode", "Decode .ptz files to binary PLY");
  d->add_option("inputs", dec.inputs, "Input .ptz files ('-' for standard input)")->required();
  auto* dec_out = d->add_option("-o,--output", dec.output, "Output .ply (one input only; '-' for standard output)");
  d->add_option("-d,--directory", dec.directory, "Output folder (one NAME.ply per input)")->excludes(dec_out);
  d->add_option("--raw-grid", dec.raw_grid,
                "Write the grid coordinates as little-endian uint32 x,y,z (one input only); with -o, as well as the "
                "PLY, else instead of it");
  d->add_option("-j,--threads", dec.threads, "Files decoded in parallel (default: one per core)")
      ->check(CLI::Range(0, 256));
  add_count_option(d, "--max-points", dec.max_points, "Refuse files with more points than this (at least 1)");
  add_memory_option(d, dec.max_memory_mib, "decoding and PLY");
  d->add_option("--runs", dec.runs, "Decode this many times and report the median time")->check(CLI::Range(1, 1000));
  d->add_flag("-f,--force", dec.force, "Overwrite existing outputs");
  d->add_flag("-q,--quiet", dec.say.quiet, "Print errors only");

  InfoArgs inf;
  CLI::App* i = app.add_subcommand("info", "Describe .ptz files: points, grid, sizes, predictor mix");
  i->add_option("inputs", inf.inputs, "Input .ptz files")->required();
  i->add_flag("-q,--quiet", inf.say.quiet, "Print errors only (the exit status says whether every file is valid)");
  i->add_flag("--json", inf.say.json, "Print machine-readable JSON");
  add_memory_option(i, inf.max_memory_mib, "decoding");

  BenchArgs ben;
  CLI::App* b = app.add_subcommand("bench", "Measure bits per point and speed on point files");
  b->add_option("inputs", ben.inputs, "Input point files")->required();
  b->add_option("--paper", ben.paper_table, "The paper's Table 1/2 as TSV, printed beside the results");
  b->add_option("--json-out", ben.json_output, "Also write the results as JSON to this file");
  b->add_flag("-f,--force", ben.force, "Overwrite an existing --json-out file");
  b->add_option("-b,--bits", ben.bits, "Bits per coordinate")->check(CLI::Range(ptz::kMinBits, ptz::kMaxBits));
  b->add_option("--runs", ben.runs, "Timed decodes per file, median reported (encodes: up to 3)")
      ->check(CLI::Range(1, 100));
  b->add_flag("-v,--verbose", ben.say.verbose, "Say each file as it is measured");
  add_memory_option(b, ben.max_memory_mib, "encoding and decoding");

  // An unknown command is said as such (CLI11 would only say one is required).
  const std::vector<const CLI::App*> commands{e, d, i, b};
  if (argc > 1 && argv[1][0] != '-' &&
      std::none_of(commands.begin(), commands.end(), [&](const CLI::App* c) { return c->get_name() == argv[1]; })) {
    std::fprintf(stderr, "ptz: unknown command '%s' (encode, decode, info or bench; see ptz --help)\n",
                 printable(argv[1]).c_str());
    return kUsage;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& err) { return app.exit(err) == 0 ? kOk : kUsage; }
  int code = kUsage;
  try {
    if (e->parsed()) code = run_encode(enc);
    if (d->parsed()) code = run_decode(dec);
    if (i->parsed()) code = run_info(inf);
    if (b->parsed()) code = run_bench(ben);
  } catch (const std::bad_alloc&) {
    // The commands account for their buffers; this is memory that ran out below
    // the limit (another process took it): an error, never an abort.
    std::fputs("ptz: out of memory (lower -j, or free memory)\n", stderr);
    return kBadInput;
  }
  // What info, --json and bench printed must have got there (a full disk,
  // /dev/full, a closed pipe with SIGPIPE ignored).
  if (std::string err; !flush_standard_output(err)) {
    std::fprintf(stderr, "ptz: %s\n", err.c_str());
    code = std::max(code, int(kIoError));
  }
  return code;
}
