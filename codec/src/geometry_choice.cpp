#include "geometry_choice.h"

#include <algorithm>
#include <cmath>

#include "morton_order.h"
#include "occupancy_encoder.h"
#include "stage_clock.h"
#include "tree_search.h"

namespace ptz {
namespace {

// The trial's sample: 1/16 of the chunk, at least 4096 points and at most 16384 (a
// large chunk's sample stays a small part of its encoding time).
constexpr size_t kMinSample = 4096, kMaxSample = 16384;
// Both coders are written in full when the trial's sizes are this close (a sample
// misjudged room-scan1, where the trial's margin was 6%) or the chunk is at most
// two samples (the trial would cost as much as writing both).
constexpr double kCloseCall = 0.07;

size_t sample_size(size_t n) { return std::min(kMaxSample, std::max(kMinSample, n / 16)); }

// The sample of `u`, in (x, y, z) order as the tree coder takes a chunk, each point
// once (the trial compares the coders' positions, not their copies).
UniquePoints sample_of(const UniquePoints& u) {
  const size_t s = sample_size(u.points.size()), from = (u.points.size() - s) / 2;
  UniquePoints part;
  part.points.assign(u.points.begin() + long(from), u.points.begin() + long(from + s));
  std::sort(part.points.begin(), part.points.end(), [](const Vec3i& a, const Vec3i& b) {
    return a.x != b.x ? a.x < b.x : a.y != b.y ? a.y < b.y : a.z < b.z;
  });
  part.extra.assign(s, 0);
  return part;
}

// The tree coder's position streams for the sample, in bytes, as effort 1 writes them.
size_t tree_trial(UniquePoints part, const EncodeOptions& opt, int bits, const ContextSet* contexts) {
  EncodeOptions one = opt;
  one.effort = 1;
  one.threads = 1;
  std::vector<uint32_t> rank;
  const UniquePoints u = in_morton_order(std::move(part), bits, rank);
  StageClock lap;
  StageTimes times;
  const TreeSearchResult r = search_trees(u, rank, one, bits, contexts, lap, times);
  return r.kept.streams[0].size() + r.kept.streams[1].size();
}

}  // namespace

GeometryPlan plan_geometry(const UniquePoints& u, const EncodeOptions& opt, int bits, const ContextSet* contexts) {
  if (opt.geometry == GeometryChoice::tree) return GeometryPlan::tree;
  if (opt.geometry == GeometryChoice::occupancy) return GeometryPlan::occupancy;
  if (opt.effort >= 2 || u.points.size() <= 2 * sample_size(u.points.size())) return GeometryPlan::both;
  UniquePoints part = sample_of(u);
  std::vector<uint8_t> occupancy;
  if (!encode_occupancy(part.points, bits, occupancy).ok()) return GeometryPlan::tree;
  const double occ = double(occupancy.size()), tree = double(tree_trial(std::move(part), opt, bits, contexts));
  if (std::abs(occ - tree) < kCloseCall * std::min(occ, tree)) return GeometryPlan::both;
  return occ < tree ? GeometryPlan::occupancy : GeometryPlan::tree;
}

}  // namespace ptz
