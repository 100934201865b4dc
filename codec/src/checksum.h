// CRC-32 (IEEE 802.3, reflected, as in zlib and PNG) over the file, so a damaged
// or truncated download reads as "corrupt file" instead of as wrong points.
#pragma once
#include <cstddef>
#include <cstdint>

namespace ptz {
uint32_t crc32(const uint8_t* data, size_t size, uint32_t crc = 0);
}
