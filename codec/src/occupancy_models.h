// The occupancy coder's adaptive models.  Each decision mixes three models
// (mixing.h): a fine one that sees every context below, and two coarser ones that
// learn fast on small clouds and carry the estimate while the fine ones are young.
//
// Context terms (all known to the decoder before the decision):
//  sc     occupied children of the parent, this node included: 1, 2, 3-4, 5-8 -> 0..3
//         (0 for a node of a chain)
//  nc     face neighbours of the node that exist at its level, 0..6
//  shift  the bit the node's children add (bits - level - 1); lc = min(shift, 3),
//         lc7 = min(shift, 7)
//  view   the plane buffer's view of the node's plane across an axis (PlaneBuffer)
#pragma once
#include "mixing.h"

namespace ptz::occupancy {

using mixing::Mixer3;
using mixing::Prob;

constexpr uint8_t kSiblingClass[9] = {0, 0, 1, 2, 2, 3, 3, 3, 3};

struct Models {
  // Single-child flag.  both / known: axes whose plane view hints both sides / any.
  Prob single_nb[4][8];        // [sc][nc]
  Prob single_plane[4][4][4];  // [both][known][sc]
  Prob single_level[8][8];     // [lc7][nc]
  Mixer3 single_mixer[4];      // [sc]

  // Alone flag of a single-child node: its one child holds one point, so that the
  // levels below code that point's position only (a chain).
  Prob alone_nb[8][8];     // [lc7][nc]
  Prob alone_plane[4][4];  // [both][known]
  Prob alone_sc[4][4];     // [sc][lc]
  Mixer3 alone_mixer[8];   // [lc7]

  // A single child's side along axis a.  local = (side * 2 + high) * 4 + lc, where
  // side is what the -a neighbour holds next to the node (0 no neighbour, 1 nothing
  // on its high side, 2 children there) and high whether the +a neighbour exists.
  Prob pos_fine[3][4][48][24];  // [a][sc][view][local]
  Prob pos_plane[3][48];        // [a][view]
  Prob pos_local[3][4][24];     // [a][sc][local]
  Mixer3 pos_mixer[3][4][16];   // [a][lc][view / 3]

  // The eight child bits of a node with several children; k = children found so
  // far.  ctx9 = c << 6 | per axis (x, y, z) two bits of what is known of child c's
  // face neighbours there; hints: per axis 0 none, 1 both sides, 2 the plane view
  // hints child c's side, 3 the other side.
  Prob occ_nb[4][512];       // [sc][ctx9]
  Prob occ_plane[8][64][3];  // [c][hints][min(k, 2)]
  Prob occ_coarse[8][4][4];  // [c][min(k, 3)][lc]
  Mixer3 occ_mixer[8][3];    // [c][min(k, 2)]
};

}  // namespace ptz::occupancy
