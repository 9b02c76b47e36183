#pragma once
// Timing for the benchmarks: this machine is shared and noisy, so every figure is the median of
// several runs.
#include <algorithm>
#include <vector>

#include "io/elapsed.h"

namespace rw::app {

using BenchClock = Clock;

template <class F>
double median_ms(int repeat, F&& f) {
  std::vector<double> t;
  for (int k = 0; k < repeat; ++k) {
    const auto t0 = BenchClock::now();
    f();
    t.push_back(ms_since(t0));
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace rw::app
