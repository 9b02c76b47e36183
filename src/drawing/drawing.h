#pragma once
// A drawing: named curves over an image, in pixels with the origin at the centre of the top-left
// pixel, x right, y down (DESIGN.md, Files).
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec2.hpp>

namespace rw {

struct Curve {
  std::string name;
  bool closed = false;
  // The warp may pull the two sides of this curve apart (a lip seam) instead of keeping the
  // image continuous across it.
  bool tear = false;
  // One point is a point feature, not a curve.
  std::vector<glm::dvec2> points;
  // Indices of the points `rotowarp snap` found to be corners (thesis §3.2), ascending; empty
  // when nobody looked. Tracking keeps them as anchors.
  std::vector<int> corners;
};

struct Drawing {
  int width = 0;
  int height = 0;
  std::vector<Curve> curves;

  // Linear search: drawings hold tens of curves, and the order of `curves` is the user's.
  const Curve* find(std::string_view name) const {
    for (const Curve& c : curves) {
      if (c.name == name) return &c;
    }
    return nullptr;
  }
};

}  // namespace rw
