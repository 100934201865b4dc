// The tests' main: Catch's own, except that a run in which a test was skipped and
// none failed ends with PTZ_SKIP_RETURN_CODE, which ctest reports as a skip.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <filesystem>

#include "skip.h"

namespace ptz_test {
namespace {
std::atomic<int> g_skips{0};
}  // namespace

void note_skip(const std::string& why) {
  ++g_skips;
  WARN("skipped: " << why);
}

int skips() { return g_skips.load(); }

std::string shared_root() {
  const char* env = std::getenv("PTZ_SHARED_DIR");
  return env && *env ? env : PTZ_SHARED_DIR;
}

std::string shared_dir(const std::string& sub) {
  const std::string dir = shared_root() + "/" + sub;
  std::error_code ec;
  return std::filesystem::is_directory(dir, ec) ? dir : std::string();
}

bool skip_without_shared(const std::string& sub) {
  if (!shared_dir(sub).empty()) return false;
  note_skip(shared_root() + "/" + sub + " is absent (PTZ_SHARED_DIR names the reference data)");
  return true;
}

}  // namespace ptz_test

int main(int argc, char** argv) {
  Catch::Session session;
  const int result = session.run(argc, argv);
  const Catch::ConfigData& config = session.configData();
  if (config.listTests || config.listTestNamesOnly || config.listTags || config.listReporters)
    return result;  // the count of what was listed, which catch_discover_tests reads
  // Catch returns the count of failed assertions: 4 of them must not read as a skip.
  if (result != 0) return 1;
  return ptz_test::skips() > 0 ? PTZ_SKIP_RETURN_CODE : 0;
}
