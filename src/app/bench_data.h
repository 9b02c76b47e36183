#pragma once
// Scattered data for the benchmarks and the tests that check their figures: points over the
// central 80 % of a size² canvas, displaced by a smooth random field of up to 20 px (the shape
// of a face's displacements; `rotowarp bench` solves the same field).
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <glm/vec2.hpp>

namespace rw::app {

struct ScatteredData {
  std::vector<glm::dvec2> points, values;
};

inline ScatteredData smooth_scattered(int size, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.1, 0.9), phase(0, 6.283);
  const double p1 = phase(rng), p2 = phase(rng);
  ScatteredData d;
  for (int k = 0; k < n; ++k) {
    const glm::dvec2 p{u(rng) * (size - 1), u(rng) * (size - 1)};  // braces: x is drawn first
    const double x = p.x / size, y = p.y / size;
    d.points.push_back(p);
    d.values.push_back(20.0 / std::sqrt(2.0) *
                       glm::dvec2(std::sin(3.1 * x + 1.3 * y + p1), std::cos(2.7 * y - 1.7 * x + p2)));
  }
  return d;
}

}  // namespace rw::app
