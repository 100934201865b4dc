// Wall time per stage, for the encoder's EncodeStats: lap(seconds) adds the time
// since the clock started or since the last lap.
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

}  // namespace ptz
