// The B/L/R/F/T stream of section 3.3.  Each vertex lists the predictors of its
// children in canonical order B, L, R, F and ends the list with T.  A symbol is
// coded as "T or not" and then which predictor, each binary decision with an
// adaptive model chosen by the context
//     (was this vertex itself predicted forward, the previous symbol of its list),
// which is what makes a run of "FT FT FT" nearly free.  (Conditioning on all five
// ways a vertex can be predicted was measured too: the extra contexts learn too
// slowly on small clouds.)
#pragma once
#include "predictors.h"
#include "range_coder.h"

namespace ptz {

constexpr uint8_t kTerminator = 4;   // T
constexpr uint8_t kRootContext = 4;  // "this vertex is a root" in place of a predictor
constexpr uint8_t kListStart = 4;    // "no symbol yet in this list"

class SymbolCoder {
 public:
  void encode(RangeEncoder& rc, uint8_t own, uint8_t prev, uint8_t sym) {
    Ctx& c = ctx_[own == kForward][prev];
    rc.encode_bit(c.terminal, sym == kTerminator);
    if (sym == kTerminator) return;
    int hi = sym >> 1;
    rc.encode_bit(c.high, hi);
    rc.encode_bit(c.low[hi], sym & 1);
  }
  // Bits encode would take now (for the encoder's choices).
  float cost(uint8_t own, uint8_t prev, uint8_t sym) const {
    const Ctx& c = ctx_[own == kForward][prev];
    if (sym == kTerminator) return bit_cost(c.terminal, 1);
    const int hi = sym >> 1;
    return bit_cost(c.terminal, 0) + bit_cost(c.high, hi) + bit_cost(c.low[hi], sym & 1);
  }
  PTZ_ALWAYS_INLINE uint8_t decode(RangeDecoder& rc, uint8_t own, uint8_t prev) {
    Ctx& c = ctx_[own == kForward][prev];
    if (rc.decode_bit(c.terminal)) return kTerminator;
    int hi = rc.decode_bit(c.high);
    return uint8_t(hi << 1 | rc.decode_bit(c.low[hi]));
  }

 private:
  struct Ctx {
    BitModel terminal, high, low[2];
  };
  Ctx ctx_[2][5];  // [predicted forward][previous symbol or list start]
};

}  // namespace ptz
