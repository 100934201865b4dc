// What encode and decode share as batch commands: the output folder, outputs that
// must not collide, file-level threads, and the exit status of the whole batch.
#pragma once
#include <algorithm>
#include <atomic>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "files.h"

namespace ptz::cli {

// Checks a batch before any file is read: an existing -d folder, and no two inputs
// writing one output.  Prints one line and returns its exit code, or kOk.
int check_batch(const std::string& directory, const std::vector<std::string>& outputs);

// Files handled side by side: `requested`, or one per core for 0; never more than files.
unsigned batch_threads(int requested, size_t files);

// job(i) for every file on `threads` threads, each followed by report(i) under one
// lock, so that a file's lines are printed together.
template <class Job, class Report>
void run_batch(size_t files, unsigned threads, const Job& job, const Report& report) {
  std::mutex print;
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t i; (i = next++) < files;) {
      job(i);
      std::lock_guard<std::mutex> lock(print);
      report(i);
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
}

// The batch's exit code (the worst of its files'); says how many failed out of several.
int batch_status(const std::vector<int>& exits);

}  // namespace ptz::cli
