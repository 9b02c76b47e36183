#pragma once
// A displacement field on a regular grid: node (i, j) sits at pixel
// (origin_x + i·step, origin_y + j·step) and holds the backward displacement Δ, so that the
// warped image is out(q) = in(q + Δ(q)). A grid coarser than the image (step > 1) is sampled
// bilinearly per pixel.
#include <glm/vec2.hpp>

#include <vector>

namespace rw {

struct Field {
  int nx = 0, ny = 0;
  double origin_x = 0, origin_y = 0, step = 1;
  std::vector<glm::vec2> d;  // nx·ny, row-major

  Field() = default;
  Field(int nx_, int ny_, double ox, double oy, double step_)
      : nx(nx_), ny(ny_), origin_x(ox), origin_y(oy), step(step_), d(size_t(nx_) * ny_, glm::vec2(0)) {}

  glm::vec2& at(int i, int j) { return d[size_t(j) * nx + i]; }
  const glm::vec2& at(int i, int j) const { return d[size_t(j) * nx + i]; }

  // Bilinear, clamped to the grid; the same float arithmetic as shaders/warp.comp.
  glm::vec2 sample(float x, float y) const;

  // Every pixel of a width × height image, interleaved (Δx, Δy), row-major: what .flo holds.
  std::vector<float> per_pixel(int width, int height) const;
};

}  // namespace rw
