// LSD radix sort of 64-bit keys, shared by the encoder's two sorts of points (the
// duplicate merge, and the neighbour search's cells).
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ptz {

// Sorts keys below 2^key_bits ascending, 11 bits a pass (2,048 counters, which stay
// in the first-level cache): a 12-bit grid's 36-bit keys take 4 passes.  Stable, so
// equal keys keep their order; `payload`, when given, is permuted with the keys.
// Much quicker than std::sort on the keys of a scan.
inline void radix_sort(std::vector<uint64_t>& keys, int key_bits, std::vector<uint32_t>* payload = nullptr) {
  constexpr int kDigit = 11;
  constexpr uint64_t kMask = (uint64_t(1) << kDigit) - 1;
  const size_t n = keys.size();
  std::vector<uint64_t> keys2(n);
  std::vector<uint32_t> payload2(payload ? n : 0);
  std::vector<size_t> count(size_t(kMask) + 1);
  for (int shift = 0; shift < key_bits; shift += kDigit) {
    std::fill(count.begin(), count.end(), 0);
    for (uint64_t k : keys) ++count[(k >> shift) & kMask];
    size_t sum = 0;
    for (size_t& c : count) {
      const size_t here = c;
      c = sum;
      sum += here;
    }
    for (size_t i = 0; i < n; ++i) {
      const size_t at = count[(keys[i] >> shift) & kMask]++;
      keys2[at] = keys[i];
      if (payload) payload2[at] = (*payload)[i];
    }
    keys.swap(keys2);
    if (payload) payload->swap(payload2);
  }
}

}  // namespace ptz
