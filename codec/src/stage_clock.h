// Wall time per stage of the encoder, for its optional profile: lap(seconds) adds
// the time since the clock started or since the last lap.
#pragma once
#include <chrono>

namespace ptz {

class StageClock {
 public:
  void operator()(double& seconds) {
    const auto now = std::chrono::steady_clock::now();
    seconds += std::chrono::duration<double>(now - mark_).count();
    mark_ = now;
  }

 private:
  std::chrono::steady_clock::time_point mark_ = std::chrono::steady_clock::now();
};

// Seconds spent in each stage (see EncodeProfile).
struct StageTimes {
  double quantize = 0, graph = 0, forest = 0, streams = 0;
  double neighbours = 0, rows = 0, bounds = 0;  // the graph's three parts
  StageTimes& operator+=(const StageTimes& o) {
    quantize += o.quantize;
    graph += o.graph;
    forest += o.forest;
    streams += o.streams;
    neighbours += o.neighbours;
    rows += o.rows;
    bounds += o.bounds;
    return *this;
  }
};

}  // namespace ptz
