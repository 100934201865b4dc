// The occupancy coder's walk (FORMAT.md section 6), shared by its encoder and
// decoder: the octree's levels in turn, each one pass over its nodes in Morton
// order, a node's decisions coded and then its children made in the next level.
// The encoder codes the true occupancies, which it knows; the decoder reads them;
// both build the same levels and update the same models.
#pragma once
#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "occupancy_levels.h"
#include "occupancy_models.h"
#include "ptz/ptz.h"
#include "range_coder.h"

namespace ptz::occupancy {

// A level's arrays as raw pointers, for the pass over it.
struct Nodes {
  uint32_t* xyz;
  int32_t* low;
  uint8_t* high;
  uint8_t* occ;
  uint8_t* sib;
  uint32_t* first;
  static Nodes of(Level& l) {
    return {l.xyz.get(), l.low.get(), l.high.get(), l.occ.get(), l.sib.get(), l.first.get()};
  }
};

// The coder's two sides.  The encoder codes the true occupancies, which it knows;
// the decoder's range decoder is a value, copied into the pass over a level so that
// its state stays in registers there (a member of an object in memory would be
// reloaded after every byte stored, which may alias it).
struct EncodingRc {
  static constexpr bool kEncoder = true;
  RangeEncoder* rc;
  PTZ_ALWAYS_INLINE int code(uint32_t p0, int bit) {
    rc->encode_with(p0, bit);
    return bit;
  }
};
struct DecodingRc {
  static constexpr bool kEncoder = false;
  RangeDecoder rc;
  PTZ_ALWAYS_INLINE int code(uint32_t p0, int) { return rc.decode_with(p0); }
};

// One pass over a level: each node coded, then its children made in the next level.
template <class Rc>
class LevelPass {
 public:
  LevelPass(Rc coder, Models* m, PlaneBuffer::Entry* planes, Nodes cur, Nodes next, int level, int bits,
            const uint8_t* truth, const uint8_t* alone)
      : rc(coder),
        m_(m),
        planes_(planes),
        cur_(cur),
        next_(next),
        level_(uint32_t(level)),
        lc_(std::min(bits - level - 1, 3)),
        lc7_(std::min(bits - level - 1, 7)),
        truth_(truth),
        alone_(alone) {}

  // Codes `nodes` nodes; `leaves`, at the last level, receives the children's
  // coordinates instead of the next level.  False when the children would exceed
  // `points`; `made` is then undefined.
  PTZ_ALWAYS_INLINE bool run(size_t nodes, uint64_t points, uint32_t* leaves, uint64_t& made) {
    uint64_t k = 0;
    for (size_t n = 0; n < nodes; ++n) {
      const uint32_t* p = &cur_.xyz[3 * n];
      bool chain = false;
      const uint8_t occ = code_node(n, p, chain);
      cur_.occ[n] = occ;
      PlaneBuffer::remember(planes_, level_, p, occ);
      const uint32_t children = uint32_t(popcount8(occ));
      if (children > points - k) return false;
      cur_.first[n] = uint32_t(k);
      if (leaves)
        make_leaves(p, occ, leaves + 3 * k);
      else if (children == 1)
        make_child(n, p, occ, chain ? 0 : 1, uint32_t(k));
      else
        make_children(n, p, occ, children, uint32_t(k));
      k += children;
    }
    made = k;
    return true;
  }

  Rc rc;

 private:
  static void make_leaves(const uint32_t* p, uint32_t occ, uint32_t* out) {
    for (int c = 0; c < 8; ++c) {
      if (!((occ >> c) & 1)) continue;
      for (int a = 0; a < 3; ++a) *out++ = p[a] << 1 | uint32_t((c >> (2 - a)) & 1);
    }
  }

  // Child c of node n becomes node k of the next level.  Its face neighbour towards
  // -a is a sibling, or the child next to it of the node's own -a neighbour (which
  // precedes it, so its children are made); a neighbour found learns that its +a
  // neighbour exists.
  PTZ_ALWAYS_INLINE void make_node(size_t n, const uint32_t* p, uint32_t occ, int c, uint32_t siblings, uint32_t first,
                                   uint32_t k) {
    uint32_t* q = &next_.xyz[3 * k];
    q[0] = p[0] << 1 | uint32_t(c >> 2);
    q[1] = p[1] << 1 | uint32_t((c >> 1) & 1);
    q[2] = p[2] << 1 | uint32_t(c & 1);
    next_.sib[k] = uint8_t(siblings);
    next_.high[k] = 0;
    const int32_t* nlow = &cur_.low[3 * n];
    for (int a = 0; a < 3; ++a) {
      const int m = axis_bit(a);
      int32_t low = -1;
      if (c & m) {
        if ((occ >> (c ^ m)) & 1) low = int32_t(first) + child_rank(occ, c ^ m);
      } else if (nlow[a] >= 0) {
        const uint32_t o = cur_.occ[nlow[a]];
        if ((o >> (c | m)) & 1) low = int32_t(cur_.first[nlow[a]]) + child_rank(o, c | m);
      }
      next_.low[3 * k + a] = low;
      if (low >= 0) next_.high[low] |= uint8_t(1u << a);
    }
  }
  // The one child of a node; `siblings` 0 marks a node of a chain.
  PTZ_ALWAYS_INLINE void make_child(size_t n, const uint32_t* p, uint32_t occ, uint32_t siblings, uint32_t k) {
    make_node(n, p, occ, __builtin_ctz(occ), siblings, k, k);
  }
  void make_children(size_t n, const uint32_t* p, uint32_t occ, uint32_t siblings, uint32_t k) {
    const uint32_t first = k;
    for (int c = 0; c < 8; ++c)
      if ((occ >> c) & 1) make_node(n, p, occ, c, siblings, first, k++);
  }

  // One decision mixed from three models.
  PTZ_ALWAYS_INLINE int decide(Prob& a, Prob& b, Prob& c, Mixer3& m, int truth) {
    const int s0 = a.logit(), s1 = b.logit(), s2 = c.logit();
    const int p1 = m.mix(s0, s1, s2);
    const int bit = rc.code(65536 - (uint32_t(p1) << 4), truth);
    m.learn(s0, s1, s2, p1, bit);
    a.update(bit);
    b.update(bit);
    c.update(bit);
    return bit;
  }

  // What a node's decisions are conditioned on, gathered once.
  struct NodeContext {
    int sc, nc, both, known;
    uint32_t low_occ[3];  // occupancy of the -a neighbour (0 when there is none)
    int side[3];          // 0 no -a neighbour, 1 one with no child next to the node, 2 one with
    int high[3];          // the +a neighbour exists
    int view[3], hint[3];
  };

  PTZ_ALWAYS_INLINE void gather(size_t n, const uint32_t* p, NodeContext& x) const {
    const int32_t* low = &cur_.low[3 * n];
    const uint32_t high = cur_.high[n];
    int nc = popcount8(high), both = 0, known = 0;
    for (int a = 0; a < 3; ++a) {
      const int32_t l = low[a];
      const uint32_t o = l >= 0 ? cur_.occ[l] : 0;
      x.low_occ[a] = o;
      x.side[a] = l < 0 ? 0 : (o & ~kLowSide[a] & 0xFF) ? 2 : 1;
      nc += l >= 0;
      x.high[a] = int((high >> a) & 1);
      const PlaneBuffer::View v = PlaneBuffer::view(planes_, level_, p, a);
      x.view[a] = v.context;
      x.hint[a] = v.hint;
      both += v.hint == 1;
      known += v.hint != 0;
    }
    x.nc = nc;
    x.both = both;
    x.known = known;
  }

  // `chain` is set when the node's one child starts or continues a chain.
  PTZ_ALWAYS_INLINE uint8_t code_node(size_t n, const uint32_t* p, bool& chain) {
    const uint8_t truth = Rc::kEncoder ? truth_[n] : 0;
    NodeContext x;
    gather(n, p, x);
    const uint32_t sib = cur_.sib[n];
    x.sc = kSiblingClass[sib];
    Models& m = *m_;
    if (sib == 0) {
      chain = true;
      return code_single_child(x, truth);
    }
    const int nc = x.nc;
    if (!decide(m.single_nb[x.sc][nc], m.single_plane[x.both][x.known][x.sc], m.single_level[lc7_][nc],
                m.single_mixer[x.sc], popcount8(truth) == 1))
      return code_children(x, truth);
    chain = decide(m.alone_nb[lc7_][nc], m.alone_plane[x.both][x.known], m.alone_sc[x.sc][lc_], m.alone_mixer[lc7_],
                   Rc::kEncoder ? alone_[n] : 0);
    return code_single_child(x, truth);
  }

  // The single child's side along each axis in turn.
  PTZ_ALWAYS_INLINE uint8_t code_single_child(const NodeContext& x, uint8_t truth) {
    const int child_truth = truth ? __builtin_ctz(truth) : 0;
    int child = 0;
    Models& m = *m_;
    for (int a = 0; a < 3; ++a) {
      const int local = (x.side[a] * 2 + x.high[a]) * 4 + lc_;
      const int view = x.view[a];
      child |= decide(m.pos_fine[a][x.sc][view][local], m.pos_plane[a][view], m.pos_local[a][x.sc][local],
                      m.pos_mixer[a][lc_][view / 3], (child_truth >> (2 - a)) & 1)
               << (2 - a);
    }
    return uint8_t(1u << child);
  }

  // Eight child bits of a node known to have at least two children.
  uint8_t code_children(const NodeContext& x, uint8_t truth) {
    uint32_t occ = 0;
    Models& m = *m_;
    for (int c = 0; c < 8; ++c) {
      const int k = popcount8(occ);
      if (k == 0 && c == 6) return uint8_t(occ | 0xC0);  // both remaining children must be there
      if (k == 1 && c == 7) return uint8_t(occ | 0x80);
      int hints = 0, ctx = c;
      for (int a = 0; a < 3; ++a) {
        const int bit = axis_bit(a), other = c ^ bit;
        const int h = x.hint[a], mine = (c & bit) ? 3 : 2;
        hints = hints << 2 | (h <= 1 ? h : h == mine ? 2 : 3);
        // On its low side the neighbour is known (the child of the -a neighbour next to
        // it, which precedes in Morton order); on its high side, a coded sibling and
        // whether the +a neighbour node exists.
        const int state = !(c & bit) ? (x.side[a] ? 1 + int((x.low_occ[a] >> other) & 1) : 0)
                                     : int((occ >> other) & 1) << 1 | x.high[a];
        ctx = ctx << 2 | state;
      }
      const int k2 = k < 2 ? k : 2;
      if (decide(m.occ_nb[x.sc][ctx], m.occ_plane[c][hints][k2], m.occ_coarse[c][k < 3 ? k : 3][lc_],
                 m.occ_mixer[c][k2], (truth >> c) & 1))
        occ |= 1u << c;
    }
    return uint8_t(occ);
  }

  Models* const m_;
  PlaneBuffer::Entry* const planes_;
  const Nodes cur_, next_;
  const uint32_t level_;
  const int lc_, lc7_;
  const uint8_t* const truth_;  // the encoder's: each node's occupancy
  const uint8_t* const alone_;  // the encoder's: whether each node holds one point
};

// The true occupancy of each node of a level, for the encoder, from the points'
// sorted Morton codes.
inline void true_occupancy(const std::vector<uint64_t>& codes, int shift, std::vector<uint8_t>& truth,
                           std::vector<uint8_t>& alone) {
  truth.clear();
  alone.clear();
  const int top = 3 * (shift + 1);
  uint64_t prev = 0;
  for (uint64_t c : codes) {
    const uint64_t node = top >= 64 ? 0 : c >> top;
    if (truth.empty() || node != prev) {
      truth.push_back(0);
      alone.push_back(1);
    } else {
      alone.back() = 0;
    }
    prev = node;
    truth.back() |= uint8_t(1u << ((c >> (3 * shift)) & 7));
  }
}

// The breadth-first walk shared by encoder and decoder, level after level.
template <class Rc>
class Walk {
 public:
  Walk(Rc coder, int bits, uint64_t points) : rc_(coder), bits_(bits), points_(points), m_(new Models) {}

  // `memory`: the most bytes the levels may take.  The leaves, x, y, z interleaved in
  // Morton order, are appended to `leaves`, which grows only at the last level (to
  // what the level above allows), so a stream that lies about its points fails
  // before it gets far.  `codes`: the encoder's points' sorted Morton codes.
  Status run(uint64_t memory, std::vector<uint32_t>& leaves, const std::vector<uint64_t>* codes) {
    const size_t start = leaves.size();
    cur_.reserve(1);
    cur_.nodes = 1;
    cur_.xyz[0] = cur_.xyz[1] = cur_.xyz[2] = 0;
    cur_.sib[0] = 1;
    cur_.high[0] = 0;
    cur_.low[0] = cur_.low[1] = cur_.low[2] = -1;
    std::vector<uint8_t> truth, alone;
    uint64_t made = 0;
    for (int level = 0; level < bits_; ++level) {
      const bool last = level + 1 == bits_;
      uint32_t* out = nullptr;
      // A level has at most one node a point, and at most 8 a node of the level above.
      const uint64_t most = std::min<uint64_t>(points_, 8 * uint64_t(cur_.nodes));
      if (last) {
        leaves.resize(start + 3 * size_t(most));
        out = leaves.data() + start;
      } else if (most > next_.capacity) {
        if ((most + cur_.capacity) * Level::kBytesPerNode > memory)
          return Status::error(StatusCode::limit_exceeded, "decoding would need more memory than the limit");
        next_.reserve(size_t(most));
      }
      if (codes) true_occupancy(*codes, bits_ - level - 1, truth, alone);
      LevelPass<Rc> pass(rc_, m_.get(), planes_.entries(), Nodes::of(cur_), Nodes::of(next_), level, bits_,
                         truth.data(), alone.data());
      const bool fits = pass.run(cur_.nodes, points_, out, made);
      rc_ = pass.rc;
      if (!fits)
        return Status::error(StatusCode::corrupt, "corrupt stream: occupancy describes more points than the chunk");
      if (failed()) return Status::error(StatusCode::corrupt, "corrupt stream: occupancy stream truncated");
      if (!last) {
        next_.nodes = size_t(made);
        std::swap(cur_, next_);
      }
    }
    if (made != points_)
      return Status::error(StatusCode::corrupt, "corrupt stream: occupancy describes fewer points than the chunk");
    return Status::success();
  }

  Rc rc_;

 private:
  bool failed() const {
    if constexpr (Rc::kEncoder)
      return false;
    else
      return rc_.rc.failed();
  }

  const int bits_;
  const uint64_t points_;
  std::unique_ptr<Models> m_;
  PlaneBuffer planes_;
  Level cur_, next_;
};

}  // namespace ptz::occupancy
