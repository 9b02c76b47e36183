// parallel_for (io/parallel_for.h): every index once, the same results as a plain loop, and an
// exception from any iteration carried to the caller.
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "io/parallel_for.h"

using namespace rw;

TEST_CASE("parallel_for: every index once, as a plain loop computes it", "[cpu]") {
  // 4 threads whatever the machine has, so that the threaded path runs on one core too.
  for (unsigned threads : {0u, 1u, 4u})
    for (size_t n : {0u, 1u, 31u, 32u, 1000u, 4097u}) {
      std::vector<std::atomic<int>> visits(n);
      std::vector<double> got(n), want(n);
      parallel_for(
          n,
          [&](size_t i) {
            ++visits[i];
            got[i] = std::sin(double(i)) * std::sqrt(double(i) + 1);
          },
          32, threads);
      for (size_t i = 0; i < n; ++i) want[i] = std::sin(double(i)) * std::sqrt(double(i) + 1);
      INFO("n = " << n << ", threads " << threads);
      for (size_t i = 0; i < n; ++i) REQUIRE(visits[i] == 1);
      CHECK(got == want);
    }
}

TEST_CASE("parallel_for: an iteration's exception reaches the caller", "[cpu]") {
  for (unsigned threads : {1u, 4u})
    CHECK_THROWS_WITH(parallel_for(
                          1000,
                          [&](size_t i) {
                            if (i == 500) throw std::runtime_error("iteration 500");
                          },
                          32, threads),
                      "iteration 500");
}
