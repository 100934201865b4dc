// The adaptive models one chunk's three streams are coded with.  Encoder and
// decoder create them fresh for each chunk and update them identically.
#pragma once
#include "corrections.h"
#include "ptz/ptz.h"
#include "range_coder.h"
#include "symbol_stream.h"

namespace ptz {

struct ChunkModels {
  explicit ChunkModels(ContextSet c) : axial(c), radial(c) {}
  SymbolCoder symbols;      // tree stream
  AxialCoder axial;         // geometry stream, axial coder
  RadialCoder radial;       // geometry stream, radial coder
  IntModel root_delta[3];   // geometry stream: a new tree's root from the previous root
  UIntModel duplicates[3];  // duplicate stream: extra copies, by the previous vertex's count

  static int duplicate_context(uint32_t previous_extra) { return previous_extra < 2 ? int(previous_extra) : 2; }
};

}  // namespace ptz
