#pragma once
// f(i) for every i in [0, n), shared among the machine's cores: for loops whose iterations are
// independent and write only their own results (the region tracker's windows, a few hundred a
// frame), so that the answer is the same to the bit on any number of threads. Iterations are
// handed out in blocks from a shared counter, as they vary in cost (a window that converges at
// once, one that takes every step). Under `min_parallel` iterations, or with one core, it runs
// on the calling thread alone: starting a thread costs tens of microseconds. `threads` 0 is the
// machine's cores (at most 8); the tests set it to compare one thread with several.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace rw {

// The threads parallel_for(…, threads = 0) uses.
inline unsigned parallel_threads() { return std::max(1u, std::min(8u, std::thread::hardware_concurrency())); }

template <class F>
void parallel_for(size_t n, F&& f, size_t min_parallel = 32, unsigned threads = 0) {
  const unsigned cores = threads > 0 ? threads : parallel_threads();
  if (n < min_parallel || cores == 1) {
    for (size_t i = 0; i < n; ++i) f(i);
    return;
  }
  const size_t block = std::max<size_t>(1, n / (8 * cores));
  std::atomic<size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_lock;
  auto work = [&] {
    try {
      for (size_t i0; (i0 = next.fetch_add(block)) < n;)
        for (size_t i = i0; i < std::min(n, i0 + block); ++i) f(i);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(failure_lock);
      if (!failure) failure = std::current_exception();
      next = n;  // the others stop at their next block
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(cores - 1);
  try {
    for (unsigned t = 1; t < cores; ++t) pool.emplace_back(work);
  } catch (...) {
    // The system refused a thread: the ones started and this one share the blocks.
  }
  work();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace rw
