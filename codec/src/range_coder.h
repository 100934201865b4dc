// Binary adaptive range coder (the "progressive arithmetic coding" of the paper).
//
// Every symbol the codec writes is binarised and each binary decision is coded
// with an adaptive probability (BitModel).  The coder is the carry-less range
// coder of LZMA: 32-bit range, 64-bit low with a cache byte for carries.  All of
// its arithmetic is on integers, so encoder and decoder agree on every platform.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "geometry.h"  // bit_length

namespace ptz {

// Probability that the next bit is 0, in 1/65536, as the mean of a fast (1/16) and
// a slow (1/128) adapting estimate: quick to learn, steady once learnt.  A young
// model adapts faster still (rate about 1/(n+1) after n bits), so that the many
// contexts of a small cloud learn from their first few symbols.
struct BitModel {
  uint16_t fast = 32768, slow = 32768;
  uint8_t seen = 0;
  PTZ_ALWAYS_INLINE uint32_t p0() const { return (uint32_t(fast) + slow) >> 1; }
  PTZ_ALWAYS_INLINE void update(int bit) {
    if (__builtin_expect(seen == 63, 1)) {  // settled (most decisions of a large cloud): the fixed rates, no look-up
      if (bit) {
        fast -= fast >> 4;
        slow -= slow >> 7;
      } else {
        fast += (65536 - fast) >> 4;
        slow += (65536 - slow) >> 7;
      }
      return;
    }
    static constexpr uint8_t kSlowShift[64] = {1, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5, 5, 5, 5, 5,
                                               5, 5, 5, 5, 5, 5, 5, 5, 5, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6,
                                               6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 7};
    const int ss = kSlowShift[seen], fs = ss < 4 ? ss : 4;
    ++seen;
    if (bit) {
      fast -= fast >> fs;
      slow -= slow >> ss;
    } else {
      fast += (65536 - fast) >> fs;
      slow += (65536 - slow) >> ss;
    }
  }
};

// Bits an adaptive decision would cost now, -log2 P(bit), for the encoder's
// rate-based choices (not part of the format): P quantised to 1/4096, as
// table[min(4095, (bit ? 65536 - p0 : p0) >> 4)] at the step's midpoint.  The table
// is kept per bit and indexed so that one load, with no branch or clamp, gives
// that: for bit 1, (65536 - p0) >> 4 = 4096 - ((p0 + 15) >> 4).
extern const float* const kBitCost;  // [bit * 4097 + ((p0 + 15 * bit) >> 4)], rate.cpp (encoder library)
inline float bit_cost(const BitModel& m, int bit) {
  return kBitCost[uint32_t(bit) * 4097 + ((m.p0() + 15 * uint32_t(bit)) >> 4)];
}

constexpr uint32_t kTop = 1u << 24;
constexpr uint32_t kMaxUniform = 1u << 16;  // largest alphabet encode_uniform accepts

class RangeEncoder {
 public:
  explicit RangeEncoder(std::vector<uint8_t>& out) : out_(out) {}

  void encode_bit(BitModel& m, int bit) {
    uint32_t bound = (range_ >> 16) * m.p0();
    if (bit) {
      low_ += bound;
      range_ -= bound;
    } else {
      range_ = bound;
    }
    m.update(bit);
    normalize();
  }
  // A decision whose probability the caller computed (the occupancy coder mixes
  // several models into one): P(0) = p0 / 65536, 0 < p0 < 65536; no model to update.
  PTZ_ALWAYS_INLINE void encode_with(uint32_t p0, int bit) {
    const uint32_t bound = (range_ >> 16) * p0;
    if (bit) {
      low_ += bound;
      range_ -= bound;
    } else {
      range_ = bound;
    }
    normalize();
  }
  // n equiprobable bits, n <= 16, most significant first.
  void encode_direct(uint32_t value, int n) {
    while (n--) {
      range_ >>= 1;
      if ((value >> n) & 1) low_ += range_;
      normalize();
    }
  }
  // value in [0, total), total <= kMaxUniform, each value equally likely.
  void encode_uniform(uint32_t value, uint32_t total) {
    if (total <= 1) return;
    uint32_t r = range_ / total;
    low_ += uint64_t(r) * value;
    range_ = r;
    normalize();
  }
  void finish() {
    for (int i = 0; i < 5; ++i) shift_low();
  }

 private:
  void normalize() {
    while (range_ < kTop) {
      range_ <<= 8;
      shift_low();
    }
  }
  void shift_low() {
    if (uint32_t(low_) < 0xFF000000u || (low_ >> 32) != 0) {
      uint8_t carry = uint8_t(low_ >> 32);
      uint8_t b = cache_;
      do {
        out_.push_back(uint8_t(b + carry));
        b = 0xFF;
      } while (--pending_ != 0);
      cache_ = uint8_t(low_ >> 24);
    }
    ++pending_;
    low_ = (low_ & 0x00FFFFFFu) << 8;
  }
  std::vector<uint8_t>& out_;
  uint64_t low_ = 0;
  uint32_t range_ = 0xFFFFFFFFu;
  uint8_t cache_ = 0;
  uint64_t pending_ = 1;
};

// Reads past the end of its bytes yield zeros and set `overrun`; the decoder turns
// that into a "truncated stream" error, so hostile input cannot read out of bounds.
class RangeDecoder {
 public:
  RangeDecoder() = default;
  // A valid stream holds at least the 5 bytes read here; a shorter one is an overrun.
  RangeDecoder(const uint8_t* data, size_t size) : p_(data), end_(data + size) {
    for (int i = 0; i < 5; ++i) code_ = (code_ << 8) | next();
  }

  // Normalising before (not after) each decision reads exactly the bytes the
  // encoder flushed, so a valid stream never reads past its end.
  PTZ_ALWAYS_INLINE int decode_bit(BitModel& m) {
    normalize();
    uint32_t bound = (range_ >> 16) * m.p0();
    int bit;
    if (code_ < bound) {
      range_ = bound;
      bit = 0;
    } else {
      code_ -= bound;
      range_ -= bound;
      bit = 1;
    }
    m.update(bit);
    return bit;
  }
  // The decision encode_with(p0, bit) wrote.  Branch-free: a mixed decision's bit
  // is as unpredictable as the probability says, and a mispredicted branch would
  // cost more than the select.
  PTZ_ALWAYS_INLINE int decode_with(uint32_t p0) {
    normalize();
    const uint32_t bound = (range_ >> 16) * p0;
    const int bit = code_ >= bound;
    const uint32_t mask = 0u - uint32_t(bit);
    code_ -= bound & mask;
    range_ = (bound & ~mask) | ((range_ - bound) & mask);
    return bit;
  }
  PTZ_ALWAYS_INLINE uint32_t decode_direct(int n) {
    uint32_t v = 0;
    while (n--) {
      normalize();
      range_ >>= 1;
      uint32_t bit = code_ >= range_;
      if (bit) code_ -= range_;
      v = (v << 1) | bit;
    }
    return v;
  }
  PTZ_ALWAYS_INLINE uint32_t decode_uniform(uint32_t total) {
    if (total <= 1) return 0;
    normalize();
    uint32_t r = range_ / total;
    uint32_t v = code_ / r;
    if (v >= total) {
      v = total - 1;
      invalid = true;
    }  // impossible in a valid stream
    code_ -= r * v;
    range_ = r;
    return v;
  }
  bool overrun = false;  // more bytes were needed than the stream holds
  bool invalid = false;  // the stream decoded to an impossible value
  bool failed() const { return overrun || invalid; }

 private:
  PTZ_ALWAYS_INLINE uint8_t next() {
    if (p_ < end_) return *p_++;
    overrun = true;
    return 0;
  }
  PTZ_ALWAYS_INLINE void normalize() {
    while (range_ < kTop) {
      range_ <<= 8;
      code_ = (code_ << 8) | next();
    }
  }
  const uint8_t* p_ = nullptr;
  const uint8_t* end_ = nullptr;
  uint32_t code_ = 0;
  uint32_t range_ = 0xFFFFFFFFu;
};

// Adaptive Exp-Golomb: an unsigned integer as its bit length k (unary, one adaptive
// model per position), then its k-1 bits below the leading one, the top two of
// them adaptive (they carry most of the skew) and the rest equiprobable.
class UIntModel {
 public:
  static constexpr int kMaxLength = 33;  // values up to 2^32 - 1
  void encode(RangeEncoder& rc, uint32_t v);
  uint32_t decode(RangeDecoder& rc);
  float cost(uint32_t v) const;  // bits encode(v) would take now

 private:
  uint32_t decode_long(RangeDecoder& rc);  // the rest of decode, once the length is known to be 2 or more

  BitModel length_[kMaxLength];
  BitModel mantissa_[kMaxLength][3];
};

// Signed integer: magnitude with UIntModel, then an adaptive sign bit.
class IntModel {
 public:
  void encode(RangeEncoder& rc, int32_t v) {
    uint32_t m = v < 0 ? uint32_t(-int64_t(v)) : uint32_t(v);
    magnitude.encode(rc, m);
    if (m) rc.encode_bit(sign, v < 0);
  }
  float cost(int32_t v) const {
    uint32_t m = v < 0 ? uint32_t(-int64_t(v)) : uint32_t(v);
    return magnitude.cost(m) + (m ? bit_cost(sign, v < 0) : 0.0f);
  }
  PTZ_ALWAYS_INLINE int32_t decode(RangeDecoder& rc) {
    uint32_t m = magnitude.decode(rc);
    if (m > uint32_t(INT32_MAX)) {
      rc.invalid = true;
      m = 0;
    }
    if (m && rc.decode_bit(sign)) return -int32_t(m);
    return int32_t(m);
  }
  UIntModel magnitude;
  BitModel sign;
};

inline void UIntModel::encode(RangeEncoder& rc, uint32_t v) {
  const int k = bit_length(v);
  for (int i = 0; i < k; ++i) rc.encode_bit(length_[i], 1);
  if (k < kMaxLength - 1) rc.encode_bit(length_[k], 0);
  if (k < 2) return;
  int rest = k - 1;  // bits below the leading one
  int node = 0;
  int top = rest < 2 ? rest : 2;
  for (int i = 0; i < top; ++i) {
    int bit = (v >> (rest - 1 - i)) & 1;
    rc.encode_bit(mantissa_[k][i == 0 ? 0 : 1 + node], bit);
    node = bit;
  }
  int low = rest - top;
  uint32_t lowbits = v & ((1u << low) - 1);
  if (low > 16) {
    rc.encode_direct(lowbits >> 16, low - 16);
    rc.encode_direct(lowbits & 0xFFFF, 16);
  } else
    rc.encode_direct(lowbits, low);
}

inline float UIntModel::cost(uint32_t v) const {
  const int k = bit_length(v);
  float bits = 0;
  for (int i = 0; i < k; ++i) bits += bit_cost(length_[i], 1);
  if (k < kMaxLength - 1) bits += bit_cost(length_[k], 0);
  if (k < 2) return bits;
  int rest = k - 1, node = 0, top = rest < 2 ? rest : 2;
  for (int i = 0; i < top; ++i) {
    int bit = (v >> (rest - 1 - i)) & 1;
    bits += bit_cost(mantissa_[k][i == 0 ? 0 : 1 + node], bit);
    node = bit;
  }
  return bits + float(rest - top);
}

// Lengths 0 and 1 (most components of a dense scan's corrections) are decoded
// inline wherever a value is; longer ones in a function of their own: in
// WebAssembly, inlining all of it made V8 decode slower (one large walk).
PTZ_ALWAYS_INLINE uint32_t UIntModel::decode(RangeDecoder& rc) {
  if (!rc.decode_bit(length_[0])) return 0;
  if (!rc.decode_bit(length_[1])) return 1;
  return decode_long(rc);
}

PTZ_INLINE uint32_t UIntModel::decode_long(RangeDecoder& rc) {
  int k = 2;
  while (k < kMaxLength - 1 && rc.decode_bit(length_[k])) ++k;
  int rest = k - 1;
  uint32_t v = 1;
  int node = 0;
  int top = rest < 2 ? rest : 2;
  for (int i = 0; i < top; ++i) {
    int bit = rc.decode_bit(mantissa_[k][i == 0 ? 0 : 1 + node]);
    v = (v << 1) | uint32_t(bit);
    node = bit;
  }
  int low = rest - top;
  if (low > 16) {
    v = (v << (low - 16)) | rc.decode_direct(low - 16);
    v = (v << 16) | rc.decode_direct(16);
  } else
    v = (v << low) | rc.decode_direct(low);
  return v;
}

}  // namespace ptz
