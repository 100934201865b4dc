#include "occupancy_levels.h"

namespace ptz::occupancy {

void Level::reserve(size_t n) {
  if (n <= capacity) return;
  xyz.reset();  // the old storage goes before the new comes
  low.reset();
  high.reset();
  occ.reset();
  sib.reset();
  first.reset();
  xyz.reset(new uint32_t[3 * n]);
  low.reset(new int32_t[3 * n]);
  high.reset(new uint8_t[n]);
  occ.reset(new uint8_t[n]);
  sib.reset(new uint8_t[n]);
  first.reset(new uint32_t[n]);
  capacity = n;
}

PlaneBuffer::PlaneBuffer() : entries_(new Entry[3u << kBits]) {
  for (size_t i = 0; i < (3u << kBits); ++i) entries_[i] = {~0u, 0, 0, 0, 0};
}

}  // namespace ptz::occupancy
