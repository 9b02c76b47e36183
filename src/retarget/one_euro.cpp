#include "retarget/one_euro.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <glm/geometric.hpp>

namespace rw {

namespace {

// The smoothing factor of an exponential low-pass with this cutoff at this frame rate.
double alpha(double cutoff, double fps) {
  const double tau = 1.0 / (2 * std::numbers::pi * cutoff);
  return 1.0 / (1.0 + tau * fps);
}

}  // namespace

std::vector<Curve> OneEuroCurves::filter(const std::vector<Curve>& curves) {
  if (!started_) {
    started_ = true;
    for (const Curve& c : curves) {
      state_.emplace_back();
      for (const glm::dvec2& p : c.points) state_.back().push_back({p, glm::dvec2(0.0)});
    }
    return curves;
  }
  if (curves.size() != state_.size()) throw std::invalid_argument("OneEuroCurves: another set of curves");
  std::vector<Curve> out = curves;
  const double ad = alpha(options_.d_cutoff, fps_);
  for (size_t c = 0; c < curves.size(); ++c) {
    if (curves[c].points.size() != state_[c].size()) throw std::invalid_argument("OneEuroCurves: another point count");
    for (size_t i = 0; i < curves[c].points.size(); ++i) {
      State& s = state_[c][i];
      const glm::dvec2 x = curves[c].points[i];
      s.dx = s.dx + ad * ((x - s.x) * fps_ - s.dx);  // px/s, smoothed
      const double a = alpha(options_.min_cutoff + options_.beta * glm::length(s.dx), fps_);
      s.x = s.x + a * (x - s.x);
      out[c].points[i] = s.x;
    }
  }
  return out;
}

}  // namespace rw
