// Writes the hand-made inputs of tests/fuzz/regressions/ (see the README there):
// hostile but well-formed streams built with the codec's own encoder-side
// primitives, for paths a mutation-based fuzzer cannot reach by chance (a
// correction whose Exp-Golomb length is 32 takes 31 "1" decisions of fresh
// adaptive models in a row).
//
//   clang++ -std=c++17 -O1 -Icodec/include -Icodec/src tests/fuzz/craft_regressions.cpp \
//     codec/src/{byte_io,checksum,container,corrections,decoder,normals,predictors,quantize,range_coder,symbol_stream}.cpp
//     \ -o build-fuzz/craft_regressions && build-fuzz/craft_regressions tests/fuzz/regressions
//   build-fuzz/craft_regressions --time-empty-chunks   # decode time of files of many empty chunks
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "chunk_models.h"
#include "container.h"

using namespace ptz;

namespace {

bool save(const std::string& path, const std::vector<uint8_t>& f) {
  std::FILE* o = std::fopen(path.c_str(), "wb");
  bool ok = o && std::fwrite(f.data(), 1, f.size(), o) == f.size();
  if (o) ok &= std::fclose(o) == 0;
  std::printf("%s: %zu bytes%s\n", path.c_str(), f.size(), ok ? "" : " (WRITE FAILED)");
  return ok;
}

// One chunk, radial coder, simple contexts, 12 bits: a root at (5,5,5) and one
// child predicted by B (base) whose correction is an escape (length r > 64) with
// the components of c.  The models are fresh per chunk, so fresh models here
// code exactly what the decoder's RadialCoder::length_[B][0] and escape
// AxialCoder::model_[B][k][0] will read.
std::vector<uint8_t> radial_escape(uint32_t r, Vec3i c) {
  std::vector<uint8_t> tree, geom, out;
  {
    RangeEncoder rc(tree);
    SymbolCoder s;
    s.encode(rc, kRootContext, kListStart, kBase);
    s.encode(rc, kRootContext, kBase, kTerminator);
    rc.finish();
  }
  {
    RangeEncoder rc(geom);
    for (int i = 0; i < 3; ++i) rc.encode_direct(5, 12);  // absolute root
    UIntModel length;
    length.encode(rc, r);
    IntModel m0, m1, m2;
    m0.encode(rc, c.x);
    m1.encode(rc, c.y);
    m2.encode(rc, c.z);
    rc.finish();
  }
  Header h;
  h.points = 2;
  h.bits = 12;
  h.coder = Coder::radial;
  h.contexts = ContextSet::simple;
  h.step = 1;
  ChunkEntry e;
  e.points = e.unique_points = 2;
  e.parts = 1;
  e.tree_bytes = uint32_t(tree.size());
  e.geometry_bytes = uint32_t(geom.size());
  write_container(h, 0, {e}, {tree, geom, {}}, out);
  return out;
}

// n chunks of zero points: 40 bytes of table and 10 of payload (two flushed empty
// range coders) each.  Valid; decodes to an empty cloud.
std::vector<uint8_t> empty_chunks(uint32_t n) {
  std::vector<uint8_t> empty, out;
  {
    RangeEncoder rc(empty);
    rc.finish();
  }
  Header h;
  h.bits = 12;
  h.step = 1;
  ChunkEntry e;
  e.tree_bytes = e.geometry_bytes = uint32_t(empty.size());
  std::vector<std::vector<uint8_t>> streams;
  for (uint32_t i = 0; i < n; ++i) streams.insert(streams.end(), {empty, empty, {}});
  write_container(h, 0, std::vector<ChunkEntry>(n, e), streams, out);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "--time-empty-chunks") == 0) {
    for (uint32_t n : {1000u, 10000u, 100000u}) {
      const std::vector<uint8_t> f = empty_chunks(n);
      Cloud c;
      auto t0 = std::chrono::steady_clock::now();
      Status s = decode(f.data(), f.size(), c);
      double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      std::printf("%u empty chunks: %zu bytes, %s in %.1f ms (%.1f us a chunk)\n", n, f.size(),
                  s.ok() ? "decoded" : s.message.c_str(), ms, 1000 * ms / n);
    }
    return 0;
  }
  if (argc != 2) {
    std::fprintf(stderr, "usage: craft_regressions OUT_DIR | --time-empty-chunks\n");
    return 1;
  }
  const std::string dir = argv[1];
  const int32_t M = INT32_MAX;
  bool ok = true;
  // |c|^2 = 3 (2^31-1)^2 > INT64_MAX: overflow in norm2() (geometry.h) from rounded_length().
  ok &= save(dir + "/radial-escape-norm2-overflow.ptz", radial_escape(3000000000u, {M, M, M}));
  // |c|^2 fits in int64 but is above (3037000499.5)^2: (r + 1) * (r + 1) overflows in isqrt_floor().
  ok &= save(dir + "/radial-escape-isqrt-overflow.ptz", radial_escape(3037000500u, {M, M, 80000}));
  return ok ? 0 : 1;
}
