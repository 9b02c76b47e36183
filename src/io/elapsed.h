#pragma once
// Wall time between two points of a job, for the per-stage times every command reports.
#include <chrono>

namespace rw {

using Clock = std::chrono::steady_clock;

inline double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

}  // namespace rw
