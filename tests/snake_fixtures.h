#pragma once
// Synthetic images with known edges for the snake's tests: a shape drawn dark (60) on light
// (190), antialiased by 4×4 supersampling so its edge sits where the formula says, with
// optional Gaussian noise; and the distance from a point to the true edge.
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "image/image.h"

namespace rw::test {

inline Image shape_image(int w, int h, const std::function<bool(double, double)>& inside, double noise_sigma,
                         uint32_t seed) {
  Image im = Image::blank(w, h);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_sigma > 0 ? noise_sigma : 1.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      int covered = 0;
      for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) covered += inside(x - 0.375 + 0.25 * a, y - 0.375 + 0.25 * b);
      double v = 190.0 - 130.0 * covered / 16.0;
      if (noise_sigma > 0) v += noise(rng);
      uint8_t* p = im.pixel(x, y);
      p[0] = p[1] = p[2] = uint8_t(std::clamp(std::lround(v), 0L, 255L));
      p[3] = 255;
    }
  return im;
}

// Distance from p to a closed polyline (the true edge, densely sampled).
inline double distance_to_polyline(const std::vector<glm::dvec2>& poly, glm::dvec2 p, bool closed = true) {
  double best = 1e300;
  const size_t n = poly.size(), segments = closed ? n : n - 1;
  for (size_t i = 0; i < segments; ++i) {
    const glm::dvec2 a = poly[i], b = poly[(i + 1) % n], ab = b - a;
    const double len2 = glm::dot(ab, ab);
    const double t = len2 > 0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, glm::length(p - (a + t * ab)));
  }
  return best;
}

}  // namespace rw::test
