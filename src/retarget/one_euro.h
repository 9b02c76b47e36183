#pragma once
// Smoothing the driver's motion over time (`animate --smooth`): the One-Euro filter (Casiez,
// Roussel & Vogel, "1 € Filter", CHI 2012) on every point's x and y, frame after frame. A
// low-pass whose cutoff rises with the point's speed, so that a point at rest loses its jitter
// (cutoff `min_cutoff`) and a point in motion keeps up with it (cutoff + `beta` · speed): causal,
// so that a live video driver is smoothed as it is tracked, and the first frame is kept as it is.
#include <vector>

#include <glm/vec2.hpp>

#include "drawing/drawing.h"

namespace rw {

struct OneEuroOptions {
  double min_cutoff = 0.5;  // Hz
  double beta = 0.05;       // Hz per px/s
  double d_cutoff = 1.0;    // Hz, of the speed's own low-pass
};

class OneEuroCurves {
 public:
  OneEuroCurves(const OneEuroOptions& options, double fps) : options_(options), fps_(fps) {}
  // The next frame's curves, smoothed (the same curves and point counts every frame).
  std::vector<Curve> filter(const std::vector<Curve>& curves);

 private:
  struct State {
    glm::dvec2 x{0.0}, dx{0.0};
  };
  OneEuroOptions options_;
  double fps_;
  bool started_ = false;
  std::vector<std::vector<State>> state_;
};

}  // namespace rw
