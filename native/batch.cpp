// The batch commands' shared checks: the output folder, outputs that must not
// collide, how many files run side by side, and the batch's exit status.
#include "batch.h"

#include <algorithm>
#include <cstdio>
#include <thread>
#include <utility>

#include "text.h"

namespace ptz::cli {

namespace {
// The first path two outputs share, under any spelling ("" if none; empty paths and
// "-" ignored).
std::string shared_output(const std::vector<std::string>& outputs) {
  std::vector<std::pair<std::string, std::string>> sorted;  // (canonical, as given)
  for (const std::string& o : outputs)
    if (!o.empty() && o != "-") sorted.push_back({canonical_output(o), o});
  std::sort(sorted.begin(), sorted.end());
  auto same =
      std::adjacent_find(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.first == b.first; });
  return same == sorted.end() ? std::string() : same->second;
}
}  // namespace

int check_batch(const std::string& directory, const std::vector<std::string>& outputs) {
  if (!directory.empty() && !is_directory(directory)) {
    const bool missing = !file_exists(directory);
    std::fprintf(stderr, "ptz: %s: %s\n", printable(directory).c_str(),
                 missing ? "no such folder (-d names a folder that must exist)" : "not a folder");
    return kIoError;
  }
  // Two inputs of one name sent to one folder would overwrite each other.
  if (const std::string twice = shared_output(outputs); !twice.empty()) {
    std::fprintf(stderr, "ptz: two inputs would both write %s; give them different names or folders\n",
                 printable(twice).c_str());
    return kUsage;
  }
  return kOk;
}

unsigned batch_threads(int requested, size_t files) {
  const unsigned t = requested > 0 ? unsigned(requested) : std::max(1u, std::thread::hardware_concurrency());
  return std::max(1u, std::min<unsigned>(t, unsigned(files)));
}

int batch_status(const std::vector<int>& exits) {
  int exit = kOk;
  size_t failed = 0;
  for (int e : exits) {
    exit = std::max(exit, e);
    failed += e != kOk;
  }
  if (failed && exits.size() > 1) std::fprintf(stderr, "ptz: %zu of %zu files failed\n", failed, exits.size());
  return exit;
}

}  // namespace ptz::cli
