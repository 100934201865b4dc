// The WebAssembly decoder's warm-up streams are committed (wasm/warmup/), so that
// its build needs emscripten alone; they must stay what the encoder makes of their
// scan, or the worker would warm up on a stream of another format or encoder.
// After a deliberate change, node wasm/warmup-streams.mjs build/ptz remakes them.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), {});
}

// The command of wasm/warmup-streams.mjs; its exit status.
int encode(const std::string& coder, const std::string& cloud, const std::string& out) {
  const std::string cmd =
      "'" + std::string(PTZ_CLI) + "' encode -q -f --coder " + coder + " '" + cloud + "' -o '" + out + "'";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_CASE("wasm: the committed warm-up streams are what the encoder makes of their scan", "[wasm][cli]") {
  const std::string dir = PTZ_WARMUP_STREAMS;
  char tmp[] = "/tmp/ptz-warmup-XXXXXX";
  REQUIRE(mkdtemp(tmp));
  for (const std::string coder : {"axial", "radial"}) {
    INFO(coder);
    const std::string golden = slurp(dir + "/warmup-" + coder + ".ptz");
    REQUIRE(!golden.empty());
    const std::string made = std::string(tmp) + "/" + coder + ".ptz";
    REQUIRE(encode(coder, dir + "/warmup.xyz", made) == 0);
    const std::string encoded = slurp(made);
    CHECK(encoded.size() == golden.size());
    CHECK((encoded == golden));
    std::remove(made.c_str());
  }
  rmdir(tmp);
}
