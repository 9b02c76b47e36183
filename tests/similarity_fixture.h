#pragma once
// A similarity about a centre, for the head-pose tests: p ↦ s·R(degrees)·(p − centre) + centre + shift.
#include <cmath>
#include <numbers>

#include "track/robust_fit.h"

namespace rw::test {

inline Affine2 similarity(double degrees, double scale, glm::dvec2 centre, glm::dvec2 shift) {
  const double a = degrees * std::numbers::pi / 180.0;
  Affine2 m;
  m.linear = glm::dmat2(scale * std::cos(a), scale * std::sin(a), -scale * std::sin(a), scale * std::cos(a));
  m.shift = centre + shift - m.linear * centre;
  return m;
}

}  // namespace rw::test
