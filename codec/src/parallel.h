// The encoder's optional threads (EncodeOptions::threads; the decoder starts none).
// Work is split so that the result never depends on the number of threads.
#pragma once
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <future>
#include <vector>

namespace ptz {

// job(i) for every i in `which`, on up to `threads` threads taking the next item as
// they finish (items may differ in size).  A helper's exception (bad_alloc) is
// rethrown here.
template <class Job>
void parallel_for_each(const std::vector<size_t>& which, int threads, const Job& job) {
  const size_t workers = std::min<size_t>(which.size(), size_t(std::max(1, threads)));
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t i; (i = next++) < which.size();) job(which[i]);
  };
  std::vector<std::future<void>> helpers;
  for (size_t t = 1; t < workers; ++t) helpers.push_back(std::async(std::launch::async, work));
  work();
  for (auto& h : helpers) h.get();
}

// job(first, last) over [0, n) cut into up to `threads` contiguous runs of at least
// `min_run` items (fewer runs where threads would cost more than they save).
template <class Job>
void parallel_runs(size_t n, int threads, size_t min_run, const Job& job) {
  const size_t runs = std::max<size_t>(1, std::min<size_t>(size_t(std::max(1, threads)), n / min_run + 1));
  std::vector<size_t> all(runs);
  for (size_t r = 0; r < runs; ++r) all[r] = r;
  parallel_for_each(all, threads, [&](size_t r) { job(uint64_t(n) * r / runs, uint64_t(n) * (r + 1) / runs); });
}

}  // namespace ptz
