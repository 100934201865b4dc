#include "stream_writer.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "chunk_models.h"
#include "normals.h"
#include "parallel.h"
#include "predictors.h"

namespace ptz {
namespace {

// Step 4a: edges and normals, as the tree computed them (parents first, with the
// normal propagation the decoder repeats).
void edges_and_normals(SpanningForest& f, Plan& plan) {
  plan.edge = std::move(f.edge);
  plan.normal = std::move(f.normal);
  plan.parent = f.parent;
  plan.is_root.assign(f.parent.size(), 0);
  for (uint32_t v : f.order) plan.is_root[v] = f.parent[v] == kNoParent;
}

// Step 4b: each vertex's children, in compressed rows.
void child_lists(const SpanningForest& f, const std::vector<uint32_t>& roots, Plan& plan) {
  const size_t n = f.parent.size();
  plan.child_offsets.assign(n + 1, 0);
  for (uint32_t v = 0; v < n; ++v)
    if (f.parent[v] != kNoParent) ++plan.child_offsets[f.parent[v] + 1];
  for (size_t v = 0; v < n; ++v) plan.child_offsets[v + 1] += plan.child_offsets[v];
  plan.children.resize(plan.child_offsets[n]);
  std::vector<uint32_t> fill(plan.child_offsets.begin(), plan.child_offsets.end() - 1);
  for (uint32_t v : f.order)
    if (f.parent[v] != kNoParent) plan.children[fill[f.parent[v]]++] = v;
  plan.roots = roots;
}

}  // namespace

Plan make_plan(SpanningForest&& forest, const std::vector<uint32_t>& roots) {
  Plan plan;
  edges_and_normals(forest, plan);
  child_lists(forest, roots, plan);
  return plan;
}

namespace {

void encode_root(RangeEncoder& rc, Vec3i p, int bits) {
  for (int32_t c : {p.x, p.y, p.z}) {
    if (bits > 16) {
      rc.encode_direct(uint32_t(c) >> 16, bits - 16);
      rc.encode_direct(uint32_t(c) & 0xFFFF, 16);
    } else
      rc.encode_direct(uint32_t(c), bits);
  }
}

// Steps 5 and 6, with a rate-based choice of predictors: the three streams in
// one depth-first walk, where each vertex's children get the predictor that the
// adaptive models, as they are at that moment, would code in the fewest bits: the
// correction plus the child's symbol and the list's end, priced as if it were
// the only child.  The models price corrections far better than a fixed estimate
// of their length could, above all the many lateral and base predictions of depth
// images and terrain.  The decoder is unaffected: it reads whatever was chosen.
constexpr size_t kMaxListPriced = 16;  // longer lists (rare) keep their per-child choice beyond this

// One candidate's three streams, written in a single depth-first walk.
class StreamWriter {
 public:
  StreamWriter(const UniquePoints& u, const Plan& plan, int bits, Candidate& cand)
      : u_(u),
        plan_(plan),
        bits_(bits),
        cand_(with_streams(cand, u.points.size())),
        m_(std::make_unique<ChunkModels>(cand.contexts)),
        radial_(cand.coder == Coder::radial),
        has_dups_(u.has_duplicates),
        predictor_(u.points.size(), kBase),
        cls_(u.points.size(), 0),
        correction_(u.points.size()) {}
  StreamWriter(const StreamWriter&) = delete;
  StreamWriter& operator=(const StreamWriter&) = delete;

  // Writes the walk's next vertices until `limit` have been written in all, or the
  // walk has ended (so that a candidate can be written in parts).
  void write_until(size_t limit) {
    while (written_ < limit) {
      if (stack_.empty()) {
        if (next_root_ == plan_.roots.size()) return;
        stack_.push_back(plan_.roots[next_root_++]);
      }
      const uint32_t v = stack_.back();
      stack_.pop_back();
      const uint8_t own = plan_.is_root[v] ? kRootContext : predictor_[v];
      write_position(v);
      if (has_dups_) write_duplicates(v);
      choose_predictors(v, own);
      write_list(own);
      for (size_t i = kids_.size(); i-- > 0;) stack_.push_back(kids_[i]);
      ++written_;
    }
  }
  // The whole walk, then the streams' last bytes.
  void finish() {
    write_until(SIZE_MAX);
    tree_.finish();
    geom_.finish();
    if (has_dups_) dup_.finish();
  }
  size_t bytes_so_far() const { return cand_.bytes(); }

 private:
  // The candidate's three streams, before the coders below bind to them, with room
  // up front (address space only; pages are touched as the bytes come), so that
  // they are never copied while they grow.
  static Candidate& with_streams(Candidate& cand, size_t n) {
    cand.streams.assign(3, {});
    cand.streams[0].reserve(n / 2 + 64);
    cand.streams[1].reserve(4 * n + 64);
    return cand;
  }

  // A root's position (the first directly, the others from the previous root), or
  // the vertex's correction in its parent's context.
  void write_position(uint32_t v) {
    if (plan_.is_root[v]) {
      const Vec3i p = u_.points[v];
      if (first_root_)
        encode_root(geom_, p, bits_);
      else
        for (int a = 0; a < 3; ++a) m_->root_delta[a].encode(geom_, (&p.x)[a] - (&prev_root_.x)[a]);
      first_root_ = false;
      prev_root_ = p;
      return;
    }
    const uint32_t up = plan_.parent[v];
    const CorrectionContext ctx{Predictor(predictor_[v]), plan_.normal[up], plan_.edge[up], cls_[up]};
    if (radial_)
      m_->radial.encode(geom_, ctx, correction_[v]);
    else
      m_->axial.encode(geom_, ctx, correction_[v]);
    cls_[v] = magnitude_class(correction_[v]);
  }

  void write_duplicates(uint32_t v) {
    m_->duplicates[ChunkModels::duplicate_context(prev_extra_)].encode(dup_, u_.extra[v]);
    prev_extra_ = u_.extra[v];
  }

  // The children's predictors, priced with the models as they are now: first each
  // child alone (its correction, its symbol and a T after it), then, for a list of
  // several, one pass that re-prices each child with the whole list's symbols as
  // they will be coded.
  void choose_predictors(uint32_t v, uint8_t own) {
    kids_.assign(plan_.children.begin() + plan_.child_offsets[v], plan_.children.begin() + plan_.child_offsets[v + 1]);
    const Predictions pr = predict(plan_.edge[v], plan_.normal[v]);
    corr_bits_.resize(kids_.size());
    // What is the same for every child: the axial frame and a lone child's symbols.
    const CorrectionContext base{kBase, plan_.normal[v], plan_.edge[v], cls_[v]};
    const frame::AxisFrame f = radial_ ? m_->radial.escape().frame_of(base) : m_->axial.frame_of(base);
    float first[kPredictors], then_end[kPredictors];  // added to the correction in this order
    for (Predictor p : {kForward, kLeft, kRight, kBase}) {
      first[p] = m_->symbols.cost(own, kListStart, p);
      then_end[p] = m_->symbols.cost(own, p, kTerminator);
    }
    // A lone child's prices are not needed again, so each may stop once it cannot
    // win (CostCutoff: the same choice, in about half the pricing).  A list of
    // several re-prices its children below and needs every price in full.
    const bool lone = kids_.size() == 1;
    for (size_t i = 0; i < kids_.size(); ++i) {
      Predictor best = kForward;
      float best_bits = INFINITY;
      for (Predictor p : {kForward, kLeft, kRight, kBase}) {
        CorrectionContext ctx = base;
        ctx.predictor = p;
        const Vec3i c = plan_.edge[kids_[i]] - pr.p[p];
        const CostCutoff cut = lone ? CostCutoff{first[p], then_end[p], best_bits} : CostCutoff{};
        corr_bits_[i][p] = radial_ ? m_->radial.cost(f, ctx, c, cut) : m_->axial.cost(f, ctx, c, cut);
        const float b = corr_bits_[i][p] + first[p] + then_end[p];
        if (b < best_bits) {
          best_bits = b;
          best = p;
        }
      }
      predictor_[kids_[i]] = best;
    }
    if (kids_.size() > 1) reprice_list(own);
    for (uint32_t w : kids_) {
      correction_[w] = plan_.edge[w] - pr.p[predictor_[w]];
      ++cand_.predictors[predictor_[w]];
      cand_.length_sum += std::sqrt(double(norm2(correction_[w])));
    }
  }

  void reprice_list(uint8_t own) {
    for (size_t i = 0; i < kids_.size() && i < kMaxListPriced; ++i) {
      const uint32_t w = kids_[i];
      Predictor best = Predictor(predictor_[w]);
      float best_bits = corr_bits_[i][best] + list_bits(own);
      for (Predictor p : {kForward, kLeft, kRight, kBase}) {
        if (p == best) continue;
        const uint8_t keep = predictor_[w];
        predictor_[w] = p;
        const float b = corr_bits_[i][p] + list_bits(own);
        predictor_[w] = keep;
        if (b < best_bits) {
          best_bits = b;
          best = p;
        }
      }
      predictor_[w] = best;
    }
  }

  // The tree-stream bits of the current list (its first kMaxListPriced children).
  float list_bits(uint8_t own) const {
    uint8_t sorted[kMaxListPriced];
    const size_t k = std::min(kids_.size(), kMaxListPriced);
    for (size_t i = 0; i < k; ++i) sorted[i] = predictor_[kids_[i]];
    std::sort(sorted, sorted + k);
    float bits = 0;
    uint8_t prev = kListStart;
    for (size_t i = 0; i < k; ++i) {
      bits += m_->symbols.cost(own, prev, sorted[i]);
      prev = sorted[i];
    }
    return bits + m_->symbols.cost(own, prev, kTerminator);
  }

  // The list in canonical order B, L, R, F (stable), then T.
  void write_list(uint8_t own) {
    // A stable insertion sort: lists are short, and std::stable_sort would take and
    // free a buffer for each, a noticeable share of the encoder's work.
    for (size_t i = 1; i < kids_.size(); ++i) {
      const uint32_t w = kids_[i];
      size_t j = i;
      for (; j > 0 && predictor_[kids_[j - 1]] > predictor_[w]; --j) kids_[j] = kids_[j - 1];
      kids_[j] = w;
    }
    uint8_t prev = kListStart;
    for (uint32_t w : kids_) {
      m_->symbols.encode(tree_, own, prev, predictor_[w]);
      prev = predictor_[w];
    }
    m_->symbols.encode(tree_, own, prev, kTerminator);
  }

  const UniquePoints& u_;
  const Plan& plan_;
  const int bits_;
  Candidate& cand_;
  std::unique_ptr<ChunkModels> m_;  // large: not on the stack
  const bool radial_, has_dups_;
  std::vector<uint8_t> predictor_, cls_;
  std::vector<Vec3i> correction_;
  std::vector<uint32_t> kids_;                             // the current vertex's children
  std::vector<std::array<float, kPredictors>> corr_bits_;  // per child and predictor
  uint32_t prev_extra_ = 0;
  Vec3i prev_root_{};
  bool first_root_ = true;
  RangeEncoder tree_{cand_.streams[0]}, geom_{cand_.streams[1]}, dup_{cand_.streams[2]};
  std::vector<uint32_t> stack_;  // the walk: vertices still to write
  size_t next_root_ = 0, written_ = 0;
};

// A large cloud settles its context set early: each coder writes both sets for the
// first eighth of the walk, keeps the one whose size, extrapolated from the second
// sixteenth, is smaller, and only that one goes on to the end.  This roughly halves
// the candidates' time; smaller clouds, where the richer set's slower learning
// weighs more, still write every candidate in full.
constexpr size_t kSettleContextsAbove = 65536;  // unique points

bool allows(CoderChoice choice, Coder c) {
  return choice == CoderChoice::automatic || (choice == CoderChoice::axial) == (c == Coder::axial);
}

size_t extrapolated_bytes(size_t at_half, size_t at_prefix, size_t half, size_t prefix, size_t n) {
  const double slope = double(at_prefix - at_half) / double(prefix - half);
  return at_prefix + size_t(slope * double(n - prefix));
}

// The candidates the options allow, each coder's context sets side by side.
std::vector<Candidate> allowed_candidates(CoderChoice choice, const ContextSet* only) {
  std::vector<Candidate> all;
  for (Coder c : {Coder::axial, Coder::radial})
    for (ContextSet cs : {ContextSet::simple, ContextSet::rich})
      if (allows(choice, c) && (!only || *only == cs)) all.push_back({c, cs, {}, {}, 0});
  return all;
}

using Writers = std::vector<std::unique_ptr<StreamWriter>>;

// Of each coder's pair of candidates, all[first] and all[first + 1], the one whose
// size extrapolated from the prefix is smaller (see kSettleContextsAbove): its
// writer is left part-way in `writers`, the other's freed.  Returns the indices
// kept.
std::vector<size_t> settle_contexts(const UniquePoints& u, const Plan& plan, int bits, int threads,
                                    std::vector<Candidate>& all, Writers& writers) {
  const size_t n = u.points.size(), half = n / 16, prefix = n / 8;
  std::vector<size_t> kept;
  // One coder's pair at a time, so that at most three writers are alive.
  for (size_t first = 0; first < all.size(); first += 2) {
    std::vector<size_t> estimate(all.size());
    for (size_t i : {first, first + 1}) writers[i] = std::make_unique<StreamWriter>(u, plan, bits, all[i]);
    parallel_for_each({first, first + 1}, threads, [&](size_t i) {
      writers[i]->write_until(half);
      const size_t at_half = writers[i]->bytes_so_far();
      writers[i]->write_until(prefix);
      estimate[i] = extrapolated_bytes(at_half, writers[i]->bytes_so_far(), half, prefix, n);
    });
    const size_t keep = estimate[first + 1] < estimate[first] ? first + 1 : first;
    writers[keep == first ? first + 1 : first].reset();
    kept.push_back(keep);
  }
  return kept;
}

}  // namespace

std::vector<Candidate> write_candidates(const UniquePoints& u, const Plan& plan, const EncodeOptions& opt, int bits,
                                        const ContextSet* only) {
  std::vector<Candidate> all = allowed_candidates(opt.coder, only);
  Writers writers(all.size());
  std::vector<size_t> kept;
  if (u.points.size() <= kSettleContextsAbove || only) {
    for (size_t i = 0; i < all.size(); ++i) kept.push_back(i);
  } else {
    kept = settle_contexts(u, plan, bits, opt.threads, all, writers);
  }
  // Writers are made here, on the calling thread, so that their large arrays come
  // from its heap: freed on a helper thread's heap they would not be reused, and the
  // peak would grow.
  for (size_t i : kept)
    if (!writers[i]) writers[i] = std::make_unique<StreamWriter>(u, plan, bits, all[i]);
  parallel_for_each(kept, opt.threads, [&](size_t i) { writers[i]->finish(); });
  writers.clear();
  std::vector<Candidate> out;
  for (size_t i : kept) out.push_back(std::move(all[i]));
  return out;
}

}  // namespace ptz
