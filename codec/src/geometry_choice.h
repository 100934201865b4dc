// Which geometry coder the encoder writes in full for a chunk: the spanning tree,
// the occupancy coder, or both (the smaller kept).  Effort 1 decides by a trial of
// both coders on a sample of the chunk, a run of points consecutive in Morton order
// (a compact region) from its middle; effort 2 writes both.  The format does not
// depend on the choice (FORMAT.md section 8).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "duplicates.h"
#include "ptz/ptz.h"

namespace ptz {

enum class GeometryPlan : uint8_t { tree, occupancy, both };

// The plan for a chunk of the unique points `u`, in Morton order.  `contexts`, if
// given, is the one context set the tree coder may write.
GeometryPlan plan_geometry(const UniquePoints& u, const EncodeOptions& opt, int bits, const ContextSet* contexts);

}  // namespace ptz
