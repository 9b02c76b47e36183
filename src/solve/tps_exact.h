#pragma once
// The exact thin-plate spline through scattered 2-vector data (Duchon 1976, Bookstein 1989):
// the continuum minimiser of the bending energy that the multigrid solver of the discrete
// thin-plate energy is measured against, and the CPU baseline its timings are compared with.
#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include <glm/vec2.hpp>

namespace rw {

// f(p) = a0 + a1 x + a2 y + sum_i w_i U(|p - p_i|), U(r) = r^2 log r, U(0) = 0, with the side
// conditions sum_i w_i = 0 and sum_i w_i p_i = 0. Both components of the value share one
// factorisation. Internally every position is normalised as q = (p - centroid) / scale, and
// the weights and affine coefficients belong to that frame (see tps_exact.cpp for why this
// gives the same function as a fit in pixels).
struct ThinPlateSpline {
  // Throws std::invalid_argument for fewer than 3 points, mismatched spans, non-finite input,
  // points that are collinear or coincide (both judged relative to the spread of the points).
  static ThinPlateSpline fit(std::span<const glm::dvec2> points, std::span<const glm::dvec2> values);

  glm::dvec2 eval(glm::dvec2 p) const;

  // Writes f(origin_x + i*step, origin_y + j*step) for i < width, j < height into out_xy as
  // interleaved (x, y) floats, row-major, resizing it to 2*width*height. Rows are shared out
  // among `threads` std::threads; 0 means std::thread::hardware_concurrency(). Computed in
  // double with a log good to 1e-14, so it matches eval() up to the float rounding of the
  // output: about 4e-6 px for +-50 px values at 300 random points over 4096^2 px.
  void eval_grid(int width, int height, double origin_x, double origin_y, double step, std::vector<float>& out_xy,
                 int threads = 0) const;

  // f at every point, shared among `threads` threads (parallel_for; 0: the machine's cores).
  std::vector<glm::dvec2> eval_points(std::span<const glm::dvec2> points, int threads = 0) const;

  std::size_t size() const { return centres_.size(); }
  glm::dvec2 centroid() const { return centroid_; }
  double scale() const { return scale_; }
  // Kernel weights w_i (for U evaluated on normalised distances) in the order of the points.
  std::span<const glm::dvec2> weights() const { return weights_; }
  // a0, a1, a2 of the affine part as a function of the normalised position q.
  const std::array<glm::dvec2, 3>& affine() const { return affine_; }

 private:
  glm::dvec2 centroid_{0.0};
  double scale_ = 1.0;
  std::vector<glm::dvec2> centres_;  // normalised positions q_i
  std::vector<glm::dvec2> weights_;
  std::array<glm::dvec2, 3> affine_{};

  // Structure-of-arrays copy for eval_grid's vectorised loop; the weights are halved there
  // because it evaluates r^2 log r as r^2 log(r^2) / 2.
  std::vector<double> centre_x_, centre_y_;
  std::vector<double> half_weight_x_, half_weight_y_;
};

}  // namespace rw
