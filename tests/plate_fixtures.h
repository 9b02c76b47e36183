#pragma once
// Constraint sets shared by the solver tests and the benchmark.
#include <cmath>
#include <random>
#include <vector>

#include "solve/plate_system.h"

namespace rw::test {

// n points spread uniformly over the central `span` of a w × h canvas, displaced by a smooth
// random field of at most `amp` px: what a drawing's curves ask of the plate, without the
// regularity of curves.
inline std::vector<PlateConstraint> scattered_constraints(int w, int h, int n, double amp, uint32_t seed,
                                                          double span = 0.8) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.5 - span / 2, 0.5 + span / 2), phase(0, 6.283);
  const double p1 = phase(rng), p2 = phase(rng), p3 = phase(rng);
  std::vector<PlateConstraint> out;
  for (int k = 0; k < n; ++k) {
    const glm::dvec2 p(u(rng) * (w - 1), u(rng) * (h - 1));
    const double x = p.x / w, y = p.y / h;
    const glm::dvec2 d(std::sin(3.1 * x + 1.3 * y + p1), std::cos(2.7 * y - 1.7 * x + p2) * std::cos(1.1 * x + p3));
    out.push_back({p, amp * d / std::sqrt(2.0)});
  }
  return out;
}

// Lips on a 128 × 96 canvas: points just above a horizontal seam move up, points just below
// move down, far anchors hold the rest still; the seam is the tear between them.
struct LipSeam {
  int w = 128, h = 96;
  std::vector<PlateConstraint> constraints;
  Polyline seam = {{30.0, 48.0}, {98.0, 48.0}};
};
inline LipSeam lip_seam() {
  LipSeam c;
  for (int x = 40; x <= 88; x += 4) {
    c.constraints.push_back({{double(x), 45.0}, {0.0, 4.0}});
    c.constraints.push_back({{double(x), 51.0}, {0.0, -4.0}});
  }
  for (int x = 8; x < c.w; x += 20) {
    c.constraints.push_back({{double(x), 6.0}, {0.0, 0.0}});
    c.constraints.push_back({{double(x), 90.0}, {0.0, 0.0}});
  }
  return c;
}

}  // namespace rw::test
